#include "invjac/servo/intensity_laws.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <opencv2/imgproc.hpp>
#include <sstream>
#include <stdexcept>

#include "invjac/core/angles.hpp"
#include "invjac/core/stopwatch.hpp"
#include "invjac/learn/learner.hpp"
#include "invjac/scene/view.hpp"
#include "invjac/servo/interaction.hpp"
#include "invjac/servo/matrix_cache.hpp"
#include "invjac/servo/scene_scale.hpp"
#include "invjac/servo/symmetry.hpp"

namespace invjac {
namespace {

void checkOptions(const IntensityLawOptions& o) {
  if (o.stages.empty()) throw std::invalid_argument("intensity law: no stages");
  if (o.downscale < 1) throw std::invalid_argument("intensity law: downscale must be at least 1");
  if (!(o.switch_margin > 0) || !(o.mu >= 0)) throw std::invalid_argument("intensity law: bad switch margin or mu");
  for (const auto& s : o.stages)
    if (s.samples < 7 || !(s.max_rotation_deg >= 0) || !(s.max_translation_m >= 0) || !(s.ridge >= 0))
      throw std::invalid_argument("intensity law: a stage needs >= 7 samples and non-negative ranges and ridge");
}


// An angle in [-pi, pi).
double wrapAngle(double a) { return a - 2.0 * kPi * std::floor((a + kPi) / (2.0 * kPi)); }

double smallestBlur(const IntensityLawOptions& o) {
  double b = o.stages.front().layout.blur_sigma_px;
  for (const auto& s : o.stages) b = std::min(b, s.layout.blur_sigma_px);
  return b;
}

}  // namespace

DisplacementDistribution stageDistribution(const IntensityLawOptions& o, const IntensityStageSpec& s, double depth) {
  DisplacementDistribution d;
  d.shape = o.shape;
  d.centre = o.centre;
  d.max_rotation_rad = s.max_rotation_deg * kDegree;
  d.max_translation_m = s.max_translation_m;
  d.max_roll_rad = s.max_roll_deg * kDegree;
  d.target_depth_m = depth;
  return d;
}

std::string IntensityLawOptions::describe() const {
  std::ostringstream s;
  s.precision(17);
  s << "downscale=" << downscale << ";shape=" << static_cast<int>(shape) << ";centre=" << static_cast<int>(centre)
    << ";learn=" << toString(learning_render) << ",solver=" << static_cast<int>(learning_solver);
  for (const auto& st : stages)
    s << ";stage(" << st.layout.describe() << ",rot=" << st.max_rotation_deg << ",trans=" << st.max_translation_m
      << ",roll=" << st.max_roll_deg << ",N=" << st.samples << ",ridge=" << st.ridge << ")";
  return s.str();
}

IntensityLawOptions defaultIntensityOptions() {
  IntensityLawOptions o;
  o.downscale = 2;
  IntensityStageSpec coarse;
  coarse.layout.grid = 16;
  coarse.layout.blur_sigma_px = 8;
  coarse.layout.roll_disc = true;  // the roll search reads it rolled
  coarse.max_rotation_deg = 40;
  coarse.max_translation_m = 0.4;
  coarse.samples = 2500;
  IntensityStageSpec middle;
  middle.layout.grid = 20;
  middle.layout.blur_sigma_px = 4;
  middle.max_rotation_deg = 15;
  middle.max_translation_m = 0.15;
  middle.samples = 2000;
  IntensityStageSpec fine;
  fine.layout.grid = 24;
  fine.layout.blur_sigma_px = 2;
  fine.max_rotation_deg = 5;
  fine.max_translation_m = 0.05;
  fine.samples = 1500;
  o.stages = {coarse, middle, fine};
  return o;
}

IntensityLawOptions intensityOptionsFor(const ServoContext& context) {
  if (!context.target) throw std::invalid_argument("intensity law: no target");
  IntensityLawOptions o = defaultIntensityOptions();
  const IntensityLearningOptions& set = context.intensity;
  if (set.downscale) o.downscale = *set.downscale;
  if (set.roll_hypotheses) o.roll_hypotheses = *set.roll_hypotheses;
  if (set.far_refinements) o.far_refinements = *set.far_refinements;
  // The paper's ranges and smoothing, scaled to the scene: translations by
  // depth and apparent size, blur by the visible target's size in working
  // pixels (image motions scale with it), so every stage meets the same
  // relative motions and smoothing as on the paper's scene.
  const SceneScale scale = sceneScale(context.camera, *context.target, context.desired_cMo);
  const double kt = scale.translationFactor(true);
  const double kp = scale.pixelFactor(scale.focal_px / o.downscale);
  for (IntensityStageSpec& st : o.stages) {
    st.max_translation_m *= kt;
    st.layout.blur_sigma_px *= kp;
  }
  if (!set.stages.empty()) {
    std::vector<IntensityStageSpec> stages;
    for (std::size_t k = 0; k < set.stages.size(); ++k) {
      IntensityStageSpec st = o.stages[std::min(k, o.stages.size() - 1)];
      st.layout.roll_disc = k == 0;
      const IntensityStageOptions& g = set.stages[k];
      if (g.samples) st.samples = *g.samples;
      if (g.grid) st.layout.grid = *g.grid;
      if (g.blur_px) st.layout.blur_sigma_px = *g.blur_px;
      if (g.max_rotation_deg) st.max_rotation_deg = *g.max_rotation_deg;
      if (g.max_translation_m) st.max_translation_m = *g.max_translation_m;
      if (g.max_roll_deg) st.max_roll_deg = *g.max_roll_deg;
      if (g.ridge) st.ridge = *g.ridge;
      stages.push_back(st);
    }
    o.stages = std::move(stages);
  }
  return o;
}

void displacementSize(const Pose& cdMc, double depth, double* rotation_rad, double* translation_m) {
  const Eigen::Vector3d p(0, 0, depth);
  *rotation_rad = rotationAngle(cdMc.rotation());
  *translation_m = (cdMc.translation() - (p - cdMc.rotation() * p)).norm();
}

IntensityCascadeLaw::IntensityCascadeLaw(std::string name, const ServoContext& context,
                                         const IntensityLawOptions& options, std::vector<Stage> stages,
                                         double learn_ms)
    : name_(std::move(name)),
      camera_(downscaledCamera(context.camera, options.downscale)),
      lambda_(context.lambda),
      margin_(options.switch_margin),
      depth_(planeDepth(context.desired_cMo, 0, 0)),
      roll_hypotheses_(options.roll_hypotheses),
      far_refinements_(options.far_refinements),
      roll_preference_(options.roll_preference),
      stages_(std::move(stages)),
      learn_ms_(learn_ms) {
  // On a texture that repeats under a roll, a tracked hypothesis may be one
  // of the goal's twins (the dot grid converged to 90° or 180° from 4 of 40
  // tilts): there the unrolled grid stays the incumbent.
  track_roll_ = roll_hypotheses_ > 1 && context.target &&
                !detectRollSymmetry(camera_, *context.target, context.desired_cMo).symmetric();
  // Pans that move the image by the given shares of the visible target's
  // half-size, in 8 directions, each with every roll; but not those under
  // which the goal view looks like itself (a texture shifted by its
  // period): read through them, a start near the goal would match a twin
  // of it.
  // None on a texture that repeats under a roll (the dot grid): a pan with
  // a roll near a twin's settled on that twin (dots-narrow: 4-6 of 20 30°
  // and 45° tilts ended 90° off, without the pans none).
  if (track_roll_ && !stages_.empty() && stages_[0].features->rollSafe()) {
    const double extent = sceneScale(context.camera, *context.target, context.desired_cMo).visible_extent;
    const IntensityFeatures& f0 = *stages_[0].features;
    const cv::Mat goal =
        f0.smooth(ViewRenderer(camera_, *context.target, servoRenderOptions()).renderFloat(context.desired_cMo));
    const int stride = std::max(1, f0.size() / 64);
    std::vector<std::pair<Turn, double>> all;
    for (double share : options.pan_shifts)
      for (int k = 0; k < 8; ++k) {
        const double az = kPi * k / 4;
        const Eigen::Matrix3d pan =
            rotationExp(std::atan(share * extent) * Eigen::Vector3d(-std::sin(az), std::cos(az), 0.0));
        for (int h = 0; h < roll_hypotheses_; ++h) {
          const Turn t{pan, h};
          all.emplace_back(t, f0.turnMatch(goal, stages_[0].x_star, turnOf(t), stride));
        }
      }
    // A turn that reads under half of the grid in the image does so in
    // every view (it depends on the geometry only): it can never win.
    std::vector<double> scores;
    for (const auto& [t, e] : all)
      if (std::isfinite(e)) scores.push_back(e);
    std::nth_element(scores.begin(), scores.begin() + static_cast<std::ptrdiff_t>(scores.size() / 2), scores.end());
    const double median = scores.empty() ? 0.0 : scores[scores.size() / 2];
    for (const auto& [t, e] : all)
      if (std::isfinite(e) && e >= kTwinShare * median) turns_.push_back(t);
  }
  complete_.assign(stages_.size(), true);
  plane_n_ = context.desired_cMo.rotation().col(2);
  plane_d_ = plane_n_.dot(context.desired_cMo.translation());
}

Eigen::Matrix3d IntensityCascadeLaw::warpOf(const Pose& cdMc) const {
  const Pose cMcd = cdMc.inverse();
  return cMcd.rotation() + cMcd.translation() * plane_n_.transpose() / plane_d_;
}

void IntensityCascadeLaw::refineFar(const std::vector<cv::Mat>& smoothed) {
  refined_ = false;
  // Only with the target's outline in the grid to anchor the match: on a
  // painting filling the view the re-reads lowered the residual on wrong
  // estimates (Klimt tilt 60°: 70 -> 40 %).
  if (far_refinements_ <= 0 || stages_.size() < 2 || !stages_[0].features->coversTarget()) return;
  const Stage& s0 = stages_[0];
  // The coarse grid read for a camera at cdMc: its error to the goal's,
  // samples out of the view counted as at the goal; the mean squared error
  // of those read (infinite under half of them).
  const auto read = [&](const Pose& cdMc, Eigen::VectorXd& error) {
    std::vector<bool> inside;
    Eigen::VectorXd x = s0.features->sampleTurned(smoothed[0], warpOf(cdMc), &inside);
    int n = 0;
    double sum = 0;
    for (Eigen::Index i = 0; i < x.size(); ++i)
      if (inside[static_cast<std::size_t>(i)])
        sum += (x(i) - s0.x_star(i)) * (x(i) - s0.x_star(i)), ++n;
      else
        x(i) = s0.x_star(i);
    error = x - s0.x_star;
    return 2 * n < x.size() ? std::numeric_limits<double>::infinity() : sum / n;
  };
  // From the roll search's hypothesis (the grid as the cascade reads it).
  Pose estimate = roll_ == 0 && !panned_ ? Pose() : Pose(turn().transpose(), Eigen::Vector3d::Zero());
  Eigen::VectorXd error;
  double residual = read(estimate, error);
  Vector6d d = *s0.C * error;
  double rot = 0, trans = 0;
  displacementSize(Pose::exp(d), depth_, &rot, &trans);
  if (rot < margin_ * stages_[1].max_rotation_rad && trans < margin_ * stages_[1].max_translation_m) return;
  for (int k = 0; k < far_refinements_; ++k) {
    const Pose next = Pose::exp(d) * estimate;
    Eigen::VectorXd next_error;
    const double next_residual = read(next, next_error);
    if (!(next_residual < residual)) break;
    estimate = next, residual = next_residual, d = *s0.C * next_error;
    refined_ = true;
  }
  if (refined_) refined_cdMc_ = estimate, refined_warp_ = warpOf(estimate);
}

Eigen::Matrix3d IntensityCascadeLaw::turnOf(const Turn& t) const {
  return t.pan * rotationExp(Eigen::Vector3d(0, 0, 2.0 * kPi * t.roll / roll_hypotheses_));
}

Eigen::VectorXd IntensityCascadeLaw::features(const Observation& obs) {
  // One smoothed view per stage; the roll hypothesis is chosen on the
  // coarsest stage, whose smoothing tolerates the residual half-step.
  std::vector<cv::Mat> smoothed(stages_.size());
  for (std::size_t k = 0; k < stages_.size(); ++k) smoothed[k] = stages_[k].features->smooth(obs.view);
  roll_ = 0;
  panned_ = false;
  if (roll_hypotheses_ > 1 && stages_[0].features->rollSafe()) {
    // When the grid sees only texture (the target fills the view), each
    // hypothesis is scored on the grid shifted by up to one blur sigma, so
    // that a translation does not hide the right roll (on a painting at 1 m,
    // 3 cm picked wrong rolls from 135°: 5 of 10 converged, 9 of 10 with
    // the shifts). A grid that holds the whole target has its outline to
    // anchor the match; shifts there let wrong rolls win under large tilts
    // (paper-complex failed).
    const IntensityFeatures& f0 = *stages_[0].features;
    const double shift = f0.coversTarget() ? 0.0 : f0.layout().blur_sigma_px;
    //
    // The incumbent is the hypothesis nearest the roll predicted from the
    // last step (the unrolled grid at the start and while it wins); another replaces it only
    // when it matches far better. Where the smoothed texture looks alike
    // after a half turn (Klimt's coarse disc: 0.28x the 90° residual at
    // 180°), re-deciding from the unrolled grid every iteration flipped the
    // hypothesis by ~180° back and forth and the camera drifted away.
    const double step = 2.0 * kPi / roll_hypotheses_;
    // A predicted roll within the coarse stage's own range is left to the
    // cascade (a 15° hypothesis kept under a 60° tilt held the camera on
    // the coarse stage and it drifted away).
    const double predicted = std::abs(predicted_roll_) < margin_ * stages_[0].max_rotation_rad ? 0.0 : predicted_roll_;
    const int incumbent = static_cast<int>(std::lround(predicted / step) + roll_hypotheses_) % roll_hypotheses_;
    std::vector<double> e(static_cast<std::size_t>(roll_hypotheses_));
    for (int h = 0; h < roll_hypotheses_; ++h)
      e[static_cast<std::size_t>(h)] = f0.rollMatch(smoothed[0], stages_[0].x_star, step * h, shift);
    int pick = incumbent;
    double best = roll_preference_ * e[static_cast<std::size_t>(incumbent)];
    for (int h = 0; h < roll_hypotheses_; ++h)
      if (h != incumbent && e[static_cast<std::size_t>(h)] < best) best = e[static_cast<std::size_t>(h)], pick = h;
    // The camera also turned about its centre (the target off the image
    // centre by up to its own size): the grid read through each pan, with
    // each roll, is an exact warp of the view. No shifts: pans are shifts.
    // Scored on about 64 samples of the grid (a pan that wins is then read
    // whole), so the 576 hypotheses cost about what the rolls do.
    const int stride = std::max(1, f0.size() / 64);
    for (const Turn& t : turns_) {
      const double ep = f0.turnMatch(smoothed[0], stages_[0].x_star, turnOf(t), stride);
      if (ep < best) best = ep, pick = t.roll, pan_ = t.pan, panned_ = true;
    }
    roll_ = step * pick;
  }
  refineFar(smoothed);
  Eigen::Index total = 0;
  for (const auto& s : stages_) total += s.x_star.size();
  Eigen::VectorXd x(total);
  Eigen::Index at = 0;
  for (std::size_t k = 0; k < stages_.size(); ++k) {
    Eigen::VectorXd xk;
    if (panned_ || refined_) {
      // Samples the turned grid cannot read count as at the goal; control()
      // uses a stage beyond the first only when it read all of them.
      std::vector<bool> inside;
      xk = stages_[k].features->sampleTurned(smoothed[k], refined_ ? refined_warp_ : turn(), &inside);
      complete_[k] = std::find(inside.begin(), inside.end(), false) == inside.end();
      for (Eigen::Index i = 0; i < xk.size(); ++i)
        if (!inside[static_cast<std::size_t>(i)]) xk(i) = stages_[k].x_star(i);
    } else {
      // A grid that would leave the image when rolled is read unrolled; control()
      // does not use it while a roll hypothesis is in charge.
      const bool rolled = roll_ != 0 && stages_[k].features->rollSafe();
      xk = stages_[k].features->sample(smoothed[k], rolled ? roll_ : 0.0);
    }
    x.segment(at, xk.size()) = xk;
    at += xk.size();
  }
  return x;
}

void IntensityCascadeLaw::setGoalView(const cv::Mat& view) {
  for (Stage& s : stages_) s.x_star = s.features->extract(view);
}

Eigen::Matrix3d IntensityCascadeLaw::turn() const {
  const Eigen::Matrix3d roll = rotationExp(Eigen::Vector3d(0, 0, roll_));
  return panned_ ? Eigen::Matrix3d(pan_ * roll) : roll;
}

Vector6d IntensityCascadeLaw::control(const Eigen::VectorXd& x, const Observation&) {
  Eigen::Index at = 0;
  Vector6d d = Vector6d::Zero();
  for (std::size_t k = 0; k < stages_.size(); ++k) {
    const Stage& s = stages_[k];
    if (k > 0 && !refined_ && roll_ != 0 && !s.features->rollSafe()) break;  // its features are not the rolled camera's
    if (k > 0 && (panned_ || refined_) && !complete_[k]) break;
    const Eigen::Index m = s.x_star.size();
    const Eigen::VectorXd e = x.segment(at, m) - s.x_star;
    at += m;
    d = *s.C * e;
    last_stage_ = static_cast<int>(k);
    error_ = std::sqrt(e.squaredNorm() / static_cast<double>(m));
    if (k + 1 == stages_.size()) break;
    double rot = 0, trans = 0;
    displacementSize(Pose::exp(d), depth_, &rot, &trans);
    const Stage& next = stages_[k + 1];
    if (!(rot < margin_ * next.max_rotation_rad && trans < margin_ * next.max_translation_m)) break;
  }
  // Features were sampled as the camera turned by turn() (rolled by roll_,
  // panned) would see them, so the estimate is of that virtual camera:
  // cdMc = exp(d) * turn()^-1.
  const Vector6d log_cdMc = refined_ ? (Pose::exp(d) * refined_cdMc_).log()
                            : roll_ == 0 && !panned_
                                ? Vector6d(d)
                                : (Pose::exp(d) * Pose(turn().transpose(), Eigen::Vector3d::Zero())).log();
  const Vector6d twist = -lambda_ * log_cdMc;
  // Once a rolled hypothesis is in charge, the camera rolls by the twist's
  // ωz and the roll estimate -log(cdMc)_z moves by it. Under the unrolled
  // grid the J⊕ stages handle moderate rolls themselves and the incumbent
  // stays the unrolled grid (tracking their estimate there took wrong
  // rolls under tilts: Klimt tilt 45° 85 -> 75 %).
  predicted_roll_ = roll_ == 0 || !track_roll_ ? 0.0 : wrapAngle(-log_cdMc(5) - twist(5));
  return twist;
}

Eigen::MatrixXd luminanceInteractionMatrix(const IntensityFeatures& f, const cv::Mat& smoothed, const Pose& cdMo) {
  cv::Mat gx, gy;
  // Central differences, gray levels per working pixel.
  cv::Sobel(smoothed, gx, CV_32F, 1, 0, 1, 0.5, 0, cv::BORDER_REPLICATE);
  cv::Sobel(smoothed, gy, CV_32F, 0, 1, 1, 0.5, 0, cv::BORDER_REPLICATE);
  Eigen::VectorXf ix, iy;
  sampleBilinear(gx, f.points(), ix, 0.0f);
  sampleBilinear(gy, f.points(), iy, 0.0f);
  const PinholeCamera& cam = f.camera();
  Eigen::MatrixXd L(f.size(), 6);
  for (int k = 0; k < f.size(); ++k) {
    const Eigen::Vector2d q = cam.pixelToNormalized(f.points()[static_cast<std::size_t>(k)]);
    const double Z = planeDepth(cdMo, q.x(), q.y());
    // d(pixel)/d(normalized) = focal length.
    L.row(k) = luminanceInteractionRow(q.x(), q.y(), Z, double(ix(k)) * cam.fx, double(iy(k)) * cam.fy).transpose();
  }
  return L;
}

namespace {

struct Prepared {
  PinholeCamera camera;
  std::shared_ptr<ViewRenderer> renderer;
  double depth;
};

Prepared prepare(const ServoContext& context, const IntensityLawOptions& options) {
  checkOptions(options);
  if (!context.target) throw std::invalid_argument("intensity law: no target");
  Prepared p;
  p.camera = downscaledCamera(context.camera, options.downscale);
  p.renderer = std::make_shared<ViewRenderer>(p.camera, *context.target, servoRenderOptions());
  p.depth = planeDepth(context.desired_cMo, 0, 0);
  return p;
}

}  // namespace

std::unique_ptr<IntensityCascadeLaw> makeJPlusIntensityLaw(const ServoContext& context,
                                                           const IntensityLawOptions& options) {
  const Prepared p = prepare(context, options);
  const Stopwatch watch;
  const MatrixCache cache(context.cache_dir);
  const Pose cdMo = context.desired_cMo;
  const cv::Mat desired_view = p.renderer->renderFloat(cdMo);
  std::vector<IntensityCascadeLaw::Stage> stages;
  bool learned = false;
  std::shared_ptr<const SmoothedPointSampler> sampler;  // built on the first stage that learns, shared
  for (std::size_t k = 0; k < options.stages.size(); ++k) {
    const IntensityStageSpec& spec = options.stages[k];
    IntensityCascadeLaw::Stage stage;
    auto features = std::make_shared<const IntensityFeatures>(p.camera, *context.target, cdMo, spec.layout);
    stage.features = features;
    stage.x_star = features->extract(desired_view);
    stage.max_rotation_rad = (spec.max_rotation_deg + spec.max_roll_deg) * kDegree;
    stage.max_translation_m = spec.max_translation_m;
    const DisplacementDistribution dist = stageDistribution(options, spec, p.depth);
    const std::string key = "jplus-intensity-v5;" + describe(context.camera) + ";" + describe(*context.target) + ";" +
                            describe(cdMo) + ";downscale=" + std::to_string(options.downscale) + ";" +
                            spec.layout.describe() + ";" + dist.describe() + ";N=" + std::to_string(spec.samples) +
                            ";ridge=" + std::to_string(spec.ridge) + ";seed=" + std::to_string(context.seed) +
                            ";stage=" + std::to_string(k) + ";learn=" + toString(options.learning_render) +
                            ",solver=" + std::to_string(static_cast<int>(options.learning_solver));
    if (auto cached = cache.load("jplus-intensity", key); cached && cached->rows() == 6 && cached->cols() == stage.x_star.size()) {
      stage.C = std::make_shared<const Eigen::MatrixXd>(std::move(*cached));
    } else {
      if (!sampler && options.learning_render == IntensityLearningRender::Points)
        sampler = makeLearningSampler(p.camera, *context.target, cdMo, smallestBlur(options));
      // Thin strokes and the like: where the sampler strays from the views the
      // servo sees, this stage learns from rendered views, only the part its
      // samples read (decided from the key's inputs alone, so the cache key
      // need not say which).
      IntensityLearningRender render = options.learning_render;
      if (render == IntensityLearningRender::Points) {
        const SamplerCheck check =
            checkSampler(*p.renderer, *sampler, *features, cdMo, displacementSampler(dist), context.seed, k);
        if (check.fallBack()) render = IntensityLearningRender::Crop;
        if (context.progress)
          std::fprintf(stderr,
                       "jplus-intensity stage %zu: point sampler within %.1f %% of the views (%d draws), learning from %s\n",
                       k + 1, 100 * check.disagreement, check.draws,
                       render == IntensityLearningRender::Points ? "points" : "rendered views");
      }
      const VectorFunction f = stageFeatureFunction(render, p.renderer, sampler, features, cdMo);
      LearnOptions learn;
      learn.solver = options.learning_solver;
      learn.samples = spec.samples;
      learn.relative_ridge = spec.ridge;
      learn.seed = context.seed;
      learn.stream = k;
      learn.threads = context.threads;
      learn.progress = context.progress;
      learn.label = "learning J⊕ intensities, stage " + std::to_string(k + 1) + "/" + std::to_string(options.stages.size());
      LearnResult r = learnInverseJacobian(f, Eigen::VectorXd::Zero(6), displacementSampler(dist), learn);
      cache.store("jplus-intensity", key, r.J);
      stage.C = std::make_shared<const Eigen::MatrixXd>(std::move(r.J));
      learned = true;
    }
    stages.push_back(std::move(stage));
  }
  const double ms = learned ? watch.ms() : 0.0;
  return std::make_unique<IntensityCascadeLaw>("jplus-intensity", context, options, std::move(stages), ms);
}

std::unique_ptr<IntensityCascadeLaw> makePhotometricLaw(const ServoContext& context,
                                                        const IntensityLawOptions& options) {
  const Prepared p = prepare(context, options);
  const cv::Mat desired_view = p.renderer->renderFloat(context.desired_cMo);
  std::vector<IntensityCascadeLaw::Stage> stages;
  for (const IntensityStageSpec& spec : options.stages) {
    IntensityLayout layout = spec.layout;
    layout.normalize = false;  // the luminance model is on raw gray levels
    IntensityCascadeLaw::Stage stage;
    auto features = std::make_shared<const IntensityFeatures>(p.camera, *context.target, context.desired_cMo, layout);
    const cv::Mat smoothed = features->smooth(desired_view);
    stage.features = features;
    stage.x_star = features->sample(smoothed);
    const Eigen::MatrixXd L = luminanceInteractionMatrix(*features, smoothed, context.desired_cMo);
    Eigen::MatrixXd H = L.transpose() * L;
    H.diagonal() *= 1.0 + options.mu;
    // The Levenberg-Marquardt step (H + mu diag H)⁻¹ L_Iᵀ e estimates the
    // displacement; the twist is -lambda times it, as for J⊕.
    stage.C = std::make_shared<const Eigen::MatrixXd>(H.ldlt().solve(L.transpose()));
    stage.max_rotation_rad = (spec.max_rotation_deg + spec.max_roll_deg) * kDegree;
    stage.max_translation_m = spec.max_translation_m;
    stages.push_back(std::move(stage));
  }
  return std::make_unique<IntensityCascadeLaw>("photometric", context, options, std::move(stages), 0.0);
}

}  // namespace invjac
