#include "invjac/track/learning.hpp"

#include <algorithm>
#include <exception>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "invjac/core/parallel.hpp"
#include "invjac/core/stopwatch.hpp"
#include "invjac/learn/learner.hpp"
#include "invjac/learn/missing_features.hpp"
#include "invjac/learn/sampler.hpp"

namespace invjac {

Eigen::Vector2i templateSizeFor(const Corners& c, int max_side) {
  double w = 0.5 * ((c[1] - c[0]).norm() + (c[2] - c[3]).norm());
  double h = 0.5 * ((c[3] - c[0]).norm() + (c[2] - c[1]).norm());
  const double scale = std::min(1.0, max_side / std::max(w, h));
  w = std::max(8.0, std::round(w * scale));
  h = std::max(8.0, std::round(h * scale));
  return {static_cast<int>(w), static_cast<int>(h)};
}

void checkInitialCorners(const Corners& corners, int image_width, int image_height) {
  const QuadCheck q = checkQuad(corners, 64.0);
  if (!q.ok()) throw std::invalid_argument("initial corners: " + q.message);
  for (std::size_t i = 0; i < 4; ++i) {
    const auto& c = corners[i];
    if (c.x() < -0.5 || c.y() < -0.5 || c.x() > image_width - 0.5 || c.y() > image_height - 0.5) {
      std::ostringstream os;
      os << "initial corners: corner " << i << " (" << c.x() << ", " << c.y() << ") lies outside the "
         << image_width << " x " << image_height << " image";
      throw std::invalid_argument(os.str());
    }
  }
}

namespace {

// The template's samples and their reference values on the first frame.
void placeTemplate(const cv::Mat& frame, const WarpState& ref, TrackerModel& model) {
  const LearnConfig& cfg = model.config;
  if (cfg.layout == SampleLayout::Gradient)
    model.points = gradientPoints(rectifyTemplate(frame, ref.H, cfg.template_width, cfg.template_height), cfg.points);
  else
    model.points = gridPoints(cfg.template_width, cfg.template_height, cfg.points);
  sampleWarped(frame, ref.H, model.points, model.reference_raw);
  model.reference = model.reference_raw;
  const bool textureless = cfg.normalize ? !normalizeFeatures(model.reference)
                                         : normalizedCorrelation(model.reference, model.reference) == 0.0;
  if (textureless)
    throw std::runtime_error("tracker: the template is textureless (constant gray level); nothing to track");
}

// Rank alone misses templates that only constrain some motions (a single
// edge: interpolation keeps dX numerically full rank). Each parameter must
// be predicted far better than by guessing zero (less so for the pose,
// whose tilts and sideways shifts look alike in a narrow field of view).
void checkObservable(const LearnResult& r, WarpType type, std::size_t level, Eigen::Index points, int samples) {
  const Eigen::Index n = r.J.rows();
  if (r.diagnostics.rank < n) {
    std::ostringstream os;
    // Few samples explain a low rank better than texture does.
    if (samples < points)
      os << "tracker: " << samples << " learning samples for " << points
         << " sample points leave dX with numerical rank " << r.diagnostics.rank << " < " << n
         << " parameters at cascade level " << level + 1 << "; raise --samples (default 3 x points)";
    else
      os << "tracker: the template has too little texture: dX has numerical rank " << r.diagnostics.rank << " < "
         << n << " parameters at cascade level " << level + 1;
    throw std::runtime_error(os.str());
  }
  const double min_explained = type == WarpType::Homography ? 0.5 : 0.1;
  for (Eigen::Index i = 0; i < n; ++i) {
    const double explained = r.diagnostics.explained(i);
    if (!(explained > min_explained)) {
      std::ostringstream os;
      os << "tracker: the template has too little texture: parameter " << i << " of the " << toString(type)
         << " warp is not observable (the learned predictor explains " << std::lround(100 * std::max(0.0, explained))
         << " % of it at cascade level " << level + 1 << "; dX is effectively rank-deficient)";
      throw std::runtime_error(os.str());
    }
  }
}

// Perturbations of one level, redrawn while the perturbed template would
// fold (the tracker would never be in such a state).
FunctionSampler levelSampler(const WarpModel& warp, const WarpState& ref, double fraction) {
  const WarpModel* w = &warp;
  return FunctionSampler(warp.dimension(), [w, ref, fraction](Rng& rng) {
    Eigen::VectorXd d;
    for (int attempt = 0;; ++attempt) {
      d = w->drawPerturbation(ref, fraction, rng);
      if (attempt >= 100 || isValidQuad(w->imageCorners(w->perturb(ref, d)), 1.0)) break;
    }
    return d;
  });
}

}  // namespace

TrackerModel learnTrackerModel(const cv::Mat& frame, const Corners& corners, const LearnConfig& config_in) {
  const Stopwatch watch;
  config_in.validate();
  if (frame.empty() || frame.channels() != 1) throw std::invalid_argument("tracker: expected a gray first frame");
  checkInitialCorners(corners, frame.cols, frame.rows);

  TrackerModel model;
  model.config = config_in;
  if (model.config.template_width == 0 || model.config.template_height == 0) {
    const Eigen::Vector2i size = templateSizeFor(corners, config_in.max_template_side);
    model.config.template_width = size.x();
    model.config.template_height = size.y();
  }
  const LearnConfig& cfg = model.config;
  const auto warp = model.makeWarp();
  const WarpState ref = warp->fromCorners(corners);
  model.reference_pose = ref.cMo;
  placeTemplate(frame, ref, model);

  // x(dtheta): features of the first frame seen through the perturbed warp.
  const std::vector<Eigen::Vector2d>& pts = model.points;
  const bool normalize = cfg.normalize;
  const WarpModel* w = warp.get();
  const VectorFunction features = [&frame, w, ref, &pts, normalize](const Eigen::VectorXd& dtheta) -> Eigen::VectorXd {
    Eigen::VectorXf x;
    sampleWarped(frame, w->perturb(ref, dtheta).H, pts, x);
    if (normalize) normalizeFeatures(x);
    return x.cast<double>();
  };
  LearnOptions options;
  options.samples = cfg.samples_per_level > 0 ? cfg.samples_per_level : 3 * static_cast<int>(pts.size());
  options.relative_ridge = cfg.relative_ridge;
  // Normal equations with the Gram matrix accumulated in single precision:
  // the ridge bounds its condition number, and the factorisation that
  // solves for J also gives the precision matrix of the missing-sample
  // imputer (one Gram matrix per level, no eigen-decomposition).
  options.solver = LearnSolver::NormalEquationsFloat;
  options.keep_precision = true;
  options.seed = cfg.seed;
  options.progress = cfg.progress;

  // The levels are independent: each is learned on one thread, the levels
  // side by side (their solves are as costly as their samples, and a
  // single 400 x 400 factorisation does not split across cores). A level
  // depends on its own sub-stream of the seed only, so the model is the same
  // whatever the thread count; so is the error reported (the first failing
  // level's).
  const std::size_t levels = cfg.ranges.size();
  std::vector<CascadeLevel> learned(levels);
  std::vector<std::exception_ptr> failed(levels);
  parallelFor(
      levels,
      [&](std::size_t level) {
        try {
          LearnOptions o = options;
          o.threads = 1;
          o.stream = level;
          o.label = "learning tracker level " + std::to_string(level + 1) + "/" + std::to_string(levels);
          const LearnResult r = learnInverseJacobian(features, Eigen::VectorXd::Zero(warp->dimension()),
                                                     levelSampler(*warp, ref, cfg.ranges[level]), o);
          checkObservable(r, cfg.warp, level, static_cast<Eigen::Index>(pts.size()), o.samples);
          CascadeLevel& lv = learned[level];
          lv.range = cfg.ranges[level];
          lv.J = r.J.cast<float>();
          lv.precision = r.precision.cast<float>();  // empty without a ridge (dX = 0)
          lv.rank = r.diagnostics.rank;
          lv.train_residual = r.diagnostics.train_residual;
        } catch (...) {
          failed[level] = std::current_exception();
        }
      },
      cfg.threads);
  for (const std::exception_ptr& e : failed)
    if (e) std::rethrow_exception(e);
  model.levels = std::move(learned);
  model.learn_ms = watch.ms();
  return model;
}

}  // namespace invjac
