#include "invjac/track/learning.hpp"

#include <algorithm>
#include <cmath>
#include <exception>
#include <functional>
#include <sstream>
#include <stdexcept>

#include <opencv2/imgproc.hpp>

#include "sampling.hpp"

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

double insideShare(const Corners& corners, int image_width, int image_height) {
  // A 32 x 32 grid over the template, mapped through the quadrilateral's
  // homography: the share of it that lands on the image's pixels.
  const Eigen::Matrix3d H = homographyFromQuads(rectangleQuad(1, 1), corners);
  int inside = 0;
  const int n = 32;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const Eigen::Vector2d p = applyHomography(H, Eigen::Vector2d((i + 0.5) / n, (j + 0.5) / n));
      inside += p.x() >= -0.5 && p.y() >= -0.5 && p.x() <= image_width - 0.5 && p.y() <= image_height - 0.5;
    }
  return static_cast<double>(inside) / (n * n);
}

void checkInitialCorners(const Corners& corners, int image_width, int image_height) {
  const QuadCheck q = checkQuad(corners, 64.0);
  if (!q.ok()) throw std::invalid_argument("initial corners: " + q.message);
  // A template may cross the border (its samples outside the frame are
  // missing, as they are online), but it must be mostly there to learn from.
  const double share = insideShare(corners, image_width, image_height);
  if (!(share >= 0.5)) {
    std::ostringstream os;
    os << "initial corners: less than half of the template lies inside the " << image_width << " x " << image_height
       << " image (" << std::lround(100 * share) << " %); nothing to learn from outside it";
    throw std::invalid_argument(os.str());
  }
}

std::vector<char> insideFrame(const Eigen::Matrix3d& H, const std::vector<Eigen::Vector2d>& points, int image_width,
                              int image_height, double margin) {
  std::vector<char> in(points.size());
  for (std::size_t k = 0; k < points.size(); ++k) {
    const Eigen::Vector3d q = H * Eigen::Vector3d(points[k].x(), points[k].y(), 1.0);
    const double x = q.x() / q.z(), y = q.y() / q.z();
    in[k] = q.z() > 0 && x >= margin && y >= margin && x <= image_width - 1 - margin && y <= image_height - 1 - margin;
  }
  return in;
}

namespace {

bool allInside(const std::vector<char>& in) { return std::all_of(in.begin(), in.end(), [](char c) { return c != 0; }); }

std::vector<Eigen::Vector2d> convexHullOf(const std::vector<Eigen::Vector2d>& points) {
  std::vector<cv::Point2f> p, h;
  for (const Eigen::Vector2d& q : points) p.emplace_back(static_cast<float>(q.x()), static_cast<float>(q.y()));
  cv::convexHull(p, h);
  std::vector<Eigen::Vector2d> out;
  for (const cv::Point2f& q : h) out.emplace_back(q.x, q.y);
  return out;
}

// The template's samples and their reference values on the first frame.
// Only samples whose reference position is on the frame (a pixel in from
// its border, where the bilinear read is exact) are kept: what lies outside
// the first frame is unknown, and a sample there would be learned from the
// fill value.
void placeTemplate(const cv::Mat& frame, const WarpState& ref, TrackerModel& model) {
  const TrackerLearnOptions& cfg = model.config;
  std::vector<Eigen::Vector2d> points =
      cfg.layout == SampleLayout::Gradient
          ? gradientPoints(rectifyTemplate(frame, ref.H, cfg.template_width, cfg.template_height), cfg.points)
          : gridPoints(cfg.template_width, cfg.template_height, cfg.points);
  // The gradient layout reads the rectified template around a point: the
  // fill outside the frame makes a false edge there, kept off by a wider margin.
  const double margin = cfg.layout == SampleLayout::Gradient ? 3.0 : 1.0;
  const std::vector<char> in = insideFrame(ref.H, points, frame.cols, frame.rows, margin);
  model.points.clear();
  for (std::size_t k = 0; k < points.size(); ++k)
    if (in[k])  // in single precision, as the model file keeps them
      model.points.emplace_back(static_cast<float>(points[k].x()), static_cast<float>(points[k].y()));
  if (model.points.size() < 16)
    throw std::invalid_argument("tracker: fewer than 16 of the template's samples lie inside the first frame");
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
void checkObservable(const LearnResult& r, WarpType type, std::size_t level, double range, Eigen::Index points,
                     int samples) {
  const Eigen::Index n = r.J.rows();
  if (r.diagnostics.rank < n) {
    std::ostringstream os;
    // Few samples explain a low rank better than texture does.
    if (samples < points)
      os << "tracker: " << samples << " learning samples for " << points
         << " sample points leave dX with numerical rank " << r.diagnostics.rank << " < " << n
         << " parameters at cascade level " << level + 1 << "; raise TrackerLearnOptions::samples_per_level (default 3 x points)";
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
      // Beyond the default coarsest range the perturbed templates show too
      // little of the reference: the range, not the texture, is at fault.
      const TrackerLearnOptions defaults;
      if (range > defaults.ranges.front()) {
        os << "tracker: the cascade range " << range << " of level " << level + 1
           << " is too large for the template: parameter " << i << " of the " << toString(type)
           << " warp is not observable at it (the learned predictor explains "
           << std::lround(100 * std::max(0.0, explained)) << " % of it); use ranges up to "
           << defaults.ranges.front() << " of the template size, coarse to fine (TrackerLearnOptions::ranges)";
        throw std::runtime_error(os.str());
      }
      os << "tracker: the template has too little texture: parameter " << i << " of the " << toString(type)
         << " warp is not observable (the learned predictor explains " << std::lround(100 * std::max(0.0, explained))
         << " % of it at cascade level " << level + 1 << "; dX is effectively rank-deficient)";
      throw std::runtime_error(os.str());
    }
  }
}

// Perturbations of one level, redrawn while the perturbed template would
// fold (the tracker would never be in such a state).
// inside (a template crossing the frame's border): also redrawn while a
// sample would leave the frame, whose gray level there is unknown.
FunctionSampler levelSampler(const WarpModel& warp, const WarpState& ref, double fraction,
                             const std::function<bool(const WarpState&)>& inside = {}) {
  const WarpModel* w = &warp;
  return FunctionSampler(warp.dimension(), [w, ref, fraction, inside](Rng& rng) {
    Eigen::VectorXd d;
    for (int attempt = 0;; ++attempt) {
      d = w->drawPerturbation(ref, fraction, rng);
      if (attempt >= (inside ? 1000 : 100)) break;
      const WarpState s = w->perturb(ref, d);
      if (isValidQuad(w->imageCorners(s), 1.0) && (!inside || inside(s))) break;
    }
    return d;
  });
}

// x(dtheta): features of the first frame seen through the perturbed warp.
// Keeps references: frame, warp and points must outlive it.
VectorFunction templateFeatures(const cv::Mat& frame, const WarpModel& warp, const WarpState& ref,
                                const std::vector<Eigen::Vector2d>& pts, bool normalize) {
  const WarpModel* w = &warp;
  return [&frame, w, ref, &pts, normalize](const Eigen::VectorXd& dtheta) -> Eigen::VectorXd {
    Eigen::VectorXf x;
    sampleWarped(frame, w->perturb(ref, dtheta).H, pts, x);
    if (normalize) normalizeFeatures(x);
    return x.cast<double>();
  };
}

// The learner's options shared by every level.
LearnOptions levelLearnOptions(const TrackerLearnOptions& cfg, std::size_t points) {
  LearnOptions options;
  options.samples = cfg.samples_per_level > 0 ? cfg.samples_per_level : 3 * static_cast<int>(points);
  options.relative_ridge = cfg.relative_ridge;
  // Normal equations with the Gram matrix accumulated in single precision:
  // the ridge bounds its condition number, and the factorisation that
  // solves for J also gives the precision matrix of the missing-sample
  // imputer (one Gram matrix per level, no eigen-decomposition).
  options.solver = LearnSolver::NormalEquationsFloat;
  options.keep_precision = true;
  options.seed = cfg.seed;
  options.progress = cfg.progress;
  return options;
}

}  // namespace

TrackerModel learnTrackerModel(const cv::Mat& frame, const Corners& corners, const TrackerLearnOptions& config_in) {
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
  const TrackerLearnOptions& cfg = model.config;
  const auto warp = model.makeWarp();
  const WarpState ref = warp->fromCorners(corners);
  model.reference_pose = ref.cMo;
  placeTemplate(frame, ref, model);
  // Learning never reads a sample outside the frame (a template across or
  // near the border; docs/tracker.md, "Templates at the border"). A
  // homography keeps convex hulls, so the hull of the samples decides.
  const std::vector<Eigen::Vector2d> hull = convexHullOf(model.points);
  const std::function<bool(const WarpState&)> inside = [&frame, hull](const WarpState& s) {
    return allInside(insideFrame(s.H, hull, frame.cols, frame.rows, 0.0));
  };

  const std::vector<Eigen::Vector2d>& pts = model.points;
  const VectorFunction features = templateFeatures(frame, *warp, ref, pts, cfg.normalize);
  const LearnOptions options = levelLearnOptions(cfg, pts.size());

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
                                                     levelSampler(*warp, ref, cfg.ranges[level], inside), o);
          checkObservable(r, cfg.warp, level, cfg.ranges[level], static_cast<Eigen::Index>(pts.size()), o.samples);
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
