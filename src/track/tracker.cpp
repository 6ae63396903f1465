#include "invjac/track/tracker.hpp"

#include <chrono>
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace invjac {

HyperplaneTracker::HyperplaneTracker(const LearnConfig& learn, const TrackOptions& options)
    : learn_(learn), options_(options) {
  learn_.validate();
  if (options.iterations < 1) throw std::invalid_argument("tracker: iterations per level must be >= 1");
  if (options.refine && learn.warp != WarpType::Homography)
    throw std::invalid_argument("tracker: --refine is available for the homography warp only");
}

HyperplaneTracker::HyperplaneTracker(TrackerModel model, const TrackOptions& options)
    : learn_(model.config), options_(options), model_(std::move(model)) {
  if (options.iterations < 1) throw std::invalid_argument("tracker: iterations per level must be >= 1");
  if (options.refine && learn_.warp != WarpType::Homography)
    throw std::invalid_argument("tracker: --refine is available for the homography warp only");
}

const TrackerModel& HyperplaneTracker::model() const {
  if (!model_) throw std::logic_error("tracker: no model before initialize()");
  return *model_;
}

void HyperplaneTracker::initialize(const cv::Mat& frame, const Quad& corners) {
  const auto t0 = std::chrono::steady_clock::now();
  if (frame.empty() || frame.channels() != 1) throw std::invalid_argument("tracker: expected a gray first frame");
  const std::string problem = initialCornersProblem(corners, frame.cols, frame.rows);
  if (!problem.empty()) throw std::invalid_argument(problem);
  if (!model_) model_ = learnTrackerModel(frame, corners, learn_);
  warp_ = model_->makeWarp();
  reference_ = model_->referenceState();
  state_ = warp_->fromCorners(corners);
  last_good_ = state_;
  have_previous_ = false;
  if (options_.refine) {
    const cv::Mat tmpl = rectifyTemplate(frame, state_.H, model_->config.template_width, model_->config.template_height);
    refiner_ = std::make_unique<PhotometricAligner>(tmpl, options_.refinement);
  }
  init_ms_ = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

namespace {

// Occlusions and specularities show up as a few samples with residuals far
// above the rest; zeroing them (beyond 3 robust standard deviations, MAD)
// keeps them from dragging the linear prediction.
void suppressOutliers(Eigen::VectorXf& dx, std::vector<float>& scratch) {
  const std::size_t m = static_cast<std::size_t>(dx.size());
  if (m < 16) return;
  scratch.resize(m);
  for (std::size_t k = 0; k < m; ++k) scratch[k] = std::abs(dx(static_cast<Eigen::Index>(k)));
  std::nth_element(scratch.begin(), scratch.begin() + static_cast<std::ptrdiff_t>(m / 2), scratch.end());
  const float limit = std::max(0.3f, 3.0f * 1.4826f * scratch[m / 2]);
  for (Eigen::Index k = 0; k < dx.size(); ++k)
    if (std::abs(dx(k)) > limit) dx(k) = 0.0f;
}

}  // namespace

WarpState HyperplaneTracker::align(const cv::Mat& frame, const WarpState& start, int* iterations, bool robust) const {
  const TrackerModel& m = model();
  WarpState s = start;
  Eigen::VectorXf x;
  int count = 0;
  // Every iteration samples the frame anyway, so the pass can keep the state
  // that matched the template best: a coarse level that overshoots on a
  // frame it was not needed for cannot throw the estimate away.
  std::vector<float> scratch;
  WarpState best = start;
  float best_err = std::numeric_limits<float>::infinity();
  auto residual = [&](const WarpState& st) {
    sampleWarped(frame, st.H, m.points, x);
    if (m.config.normalize) normalizeFeatures(x);
    x -= m.reference;
    const float e = x.squaredNorm();
    if (e < best_err) {
      best_err = e;
      best = st;
    }
  };
  for (const CascadeLevel& level : m.levels) {
    for (int it = 0; it < options_.iterations; ++it) {
      residual(s);
      if (robust) suppressOutliers(x, scratch);
      const Eigen::VectorXd dtheta = (level.J * x).cast<double>();
      ++count;
      WarpState next;
      try {
        next = warp_->correct(s, reference_, dtheta);
      } catch (const std::invalid_argument&) {
        break;  // a folded update: keep the last usable state for this level
      }
      if (!next.H.allFinite()) break;
      s = next;
      if (warp_->cornerMotion(reference_, dtheta) < options_.min_update_px) break;
    }
  }
  residual(s);
  if (iterations) *iterations = count;
  return best;
}

double HyperplaneTracker::correlation(const cv::Mat& frame, const WarpState& s, double* inside, double* inliers) const {
  const TrackerModel& m = model();
  Eigen::VectorXf x;
  const double in = sampleWarped(frame, s.H, m.points, x);
  if (inside) *inside = in;
  return robustCorrelation(x, m.reference_raw, inliers);
}

std::string HyperplaneTracker::lossReason(const cv::Mat& frame, const WarpState& s, double* ncc) const {
  *ncc = 0;
  if (!s.H.allFinite()) return "non-finite warp";
  const std::string q = quadProblem(warp_->imageCorners(s), options_.loss.min_area_px);
  if (!q.empty()) return "degenerate warp: " + q;
  double inside = 0, inliers = 0;
  *ncc = correlation(frame, s, &inside, &inliers);
  if (inside < options_.loss.min_inside) return "target out of view";
  if (inliers < options_.loss.min_inliers) return "too few samples agree with the template";
  if (*ncc < options_.loss.min_correlation) return "low correlation with the template";
  return "";
}

TrackStep HyperplaneTracker::track(const cv::Mat& frame) {
  if (!warp_) throw std::logic_error("tracker: track() before initialize()");
  if (frame.empty() || frame.channels() != 1) throw std::invalid_argument("tracker: expected a gray frame");
  WarpState start = state_;
  if (options_.constant_velocity && have_previous_) {
    try {
      if (warp_->type() == WarpType::Pose) {
        start = static_cast<const PoseWarp&>(*warp_).fromPose(state_.cMo * previous_.cMo.inverse() * state_.cMo);
      } else {
        const Quad c = warp_->imageCorners(state_), p = warp_->imageCorners(previous_);
        Quad pred;
        for (std::size_t i = 0; i < 4; ++i) pred[i] = 2.0 * c[i] - p[i];
        start = warp_->fromCorners(pred);
      }
    } catch (const std::invalid_argument&) {
      start = state_;
    }
  }
  TrackStep step;
  int its = 0;
  WarpState s = align(frame, start, &its);
  step.iterations = its;
  if (options_.robust_below > 0 && correlation(frame, s) < options_.robust_below) {
    // Something covers part of the target (or the pass went astray): a
    // second pass that ignores outlying samples, kept if it matches better.
    int k = 0;
    WarpState r = align(frame, start, &k, true);
    int k2 = 0;
    const WarpState r2 = align(frame, s, &k2, true);
    k += k2;
    if (correlation(frame, r2) > correlation(frame, r)) r = r2;
    step.iterations += k;
    if (correlation(frame, r) > correlation(frame, s)) s = r;
  }
  if (refiner_ && s.H.allFinite()) s.H = refiner_->align(frame, s.H);
  std::string reason = lossReason(frame, s, &step.correlation);

  if (!reason.empty()) {
    // Recovery: the last good estimate, then coarse shifts around it.
    const TrackerModel& m = model();
    const double r = m.levels.front().range;
    std::vector<WarpState> starts = {last_good_};
    const double W = warp_->width(), H = warp_->height();
    for (int k = 0; k < options_.recovery_shifts; ++k) {
      const double a = 6.283185307179586 * k / std::max(1, options_.recovery_shifts);
      Eigen::Matrix3d T = Eigen::Matrix3d::Identity();
      T(0, 2) = 1.5 * r * W * std::cos(a);
      T(1, 2) = 1.5 * r * H * std::sin(a);
      WarpState w = last_good_;
      w.H = last_good_.H * T;
      if (warp_->type() == WarpType::Pose) continue;  // shifts only for the homography warp
      starts.push_back(w);
    }
    double best = -2;
    for (const WarpState& st : starts) {
      int k = 0;
      WarpState cand = align(frame, st, &k, options_.robust_below > 0);
      step.iterations += k;
      if (refiner_ && cand.H.allFinite()) cand.H = refiner_->align(frame, cand.H);
      double ncc = 0;
      const std::string why = lossReason(frame, cand, &ncc);
      if (why.empty() && ncc > best) {
        best = ncc;
        s = cand;
        reason.clear();
        step.correlation = ncc;
      }
    }
  }

  if (reason.empty()) {
    previous_ = state_;
    have_previous_ = true;
    state_ = s;
    last_good_ = s;
    step.ok = true;
  } else {
    state_ = last_good_;
    have_previous_ = false;
    step.ok = false;
    step.reason = reason;
  }
  step.corners = warp_->imageCorners(state_);
  return step;
}

}  // namespace invjac
