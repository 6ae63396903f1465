#include "invjac/track/tracker.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>

#include "invjac/core/angles.hpp"
#include "invjac/learn/missing_features.hpp"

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
  occluded_ = false;
  if (options_.refine) {
    const cv::Mat tmpl = rectifyTemplate(frame, state_.H, model_->config.template_width, model_->config.template_height);
    refiner_ = std::make_unique<PhotometricAligner>(tmpl, options_.refinement);
  }
  init_ms_ = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

namespace {

// dx over the present samples (raw gray levels in r.raw); missing ones get 0.
void presentResidual(const TrackerModel& m, SampleResidual& r) {
  const Eigen::Index n = r.raw.size();
  if (!m.config.normalize) {
    for (Eigen::Index k = 0; k < n; ++k) r.dx(k) = r.present[static_cast<std::size_t>(k)] ? r.raw(k) - m.reference(k) : 0.0f;
    return;
  }
  // Map the present samples to the mean and spread the reference has on
  // them: with every sample present this is plain normalisation.
  double sc = 0, scc = 0, sr = 0, srr = 0;
  int count = 0;
  for (Eigen::Index k = 0; k < n; ++k) {
    if (!r.present[static_cast<std::size_t>(k)]) continue;
    const double c = static_cast<double>(r.raw(k)), f = static_cast<double>(m.reference(k));
    sc += c;
    scc += c * c;
    sr += f;
    srr += f * f;
    ++count;
  }
  if (count == 0) {
    r.dx.setZero();
    return;
  }
  const double mc = sc / count, mr = sr / count;
  const double vc = std::max(0.0, scc / count - mc * mc), vr = std::max(0.0, srr / count - mr * mr);
  const double gain = vc > 1e-8 ? std::sqrt(vr / vc) : 0.0;
  for (Eigen::Index k = 0; k < n; ++k)
    r.dx(k) = r.present[static_cast<std::size_t>(k)]
                  ? static_cast<float>(mr + gain * (static_cast<double>(r.raw(k)) - mc)) - m.reference(k)
                  : 0.0f;
}

void listMissing(SampleResidual& r) {
  r.missing.clear();
  for (std::size_t k = 0; k < r.present.size(); ++k)
    if (!r.present[k]) r.missing.push_back(static_cast<int>(k));
}

}  // namespace

void HyperplaneTracker::residual(const cv::Mat& frame, const WarpState& s, bool robust, SampleResidual& r) const {
  const TrackerModel& m = model();
  sampleWarped(frame, s.H, m.points, r.raw, &r.inside);
  const std::size_t n = r.inside.size();
  r.present = r.inside;
  r.dx.resize(static_cast<Eigen::Index>(n));
  presentResidual(m, r);
  if (robust) {
    // Occlusions and specularities show up as samples with residuals far
    // above the rest: beyond 3 robust standard deviations (MAD) they are left
    // out and the rest normalised again without them. A large occluder also
    // skews the normalisation itself, so this is repeated while it changes
    // the set (a few rounds).
    for (int round = 0; round < 4; ++round) {
      r.scratch.clear();
      for (std::size_t k = 0; k < n; ++k)
        if (r.present[k]) r.scratch.push_back(std::abs(r.dx(static_cast<Eigen::Index>(k))));
      if (r.scratch.size() < 16) break;
      const std::size_t mid = r.scratch.size() / 2;
      std::nth_element(r.scratch.begin(), r.scratch.begin() + static_cast<std::ptrdiff_t>(mid), r.scratch.end());
      const float limit = std::max(0.3f, 3.0f * 1.4826f * r.scratch[mid]);
      bool changed = false;
      for (std::size_t k = 0; k < n; ++k)
        if (r.present[k] && std::abs(r.dx(static_cast<Eigen::Index>(k))) > limit) {
          r.present[k] = 0;
          changed = true;
        }
      if (!changed) break;
      presentResidual(m, r);
    }
  }
  listMissing(r);
  // Missing samples count as much as a sample unrelated to the template
  // (the expected squared difference of two normalised values is 2), so a
  // state cannot look better by pushing samples out of the frame; a robust
  // pass also caps the present ones there.
  const double cap = 2.0;
  double cost = cap * static_cast<double>(r.missing.size());
  for (std::size_t k = 0; k < n; ++k) {
    if (!r.present[k]) continue;
    const double e = static_cast<double>(r.dx(static_cast<Eigen::Index>(k)));
    cost += robust ? std::min(e * e, cap) : e * e;
  }
  r.cost = cost;
}

WarpState HyperplaneTracker::align(const cv::Mat& frame, const WarpState& start, int* iterations, bool robust,
                                   std::size_t first_level) const {
  if (!warp_) throw std::logic_error("tracker: align() before initialize()");
  const TrackerModel& m = model();
  // Every iteration samples the frame anyway, so the pass keeps the state
  // that matched the template best and starts each level from it: a level
  // that extrapolates (a blurred frame, a start beyond its range) cannot
  // throw a good estimate away, and the finer levels carry on from the best.
  WarpState s = start, best = start;
  SampleResidual cur, next, best_r;
  residual(frame, s, robust, cur);
  best_r = cur;
  int count = 0;
  const std::size_t max_missing = m.points.size() / 2;
  const double size = std::max(warp_->width(), warp_->height());
  for (std::size_t l = first_level; l < m.levels.size(); ++l) {
    const CascadeLevel& level = m.levels[l];
    // A level's job is to bring the estimate well inside the next one's
    // range; only the last one iterates down to min_update_px.
    const double exit_px = l + 1 < m.levels.size()
                               ? std::max(options_.min_update_px, options_.level_exit * level.range * size)
                               : options_.min_update_px;
    s = best;
    cur = best_r;
    MissingFeatureImputer imputer;
    for (int it = 0; it < options_.iterations; ++it) {
      // Predict from the present samples only (exactly the predictor learned
      // without the missing ones); past half missing the state is hopeless
      // anyway and the loss test will say so.
      if (!cur.missing.empty() && level.precision.size() > 0 && cur.missing.size() <= max_missing)
        imputer.fill(level.precision, cur.missing, cur.dx);
      const Eigen::VectorXd dtheta = (level.J * cur.dx).cast<double>();
      ++count;
      WarpState moved;
      try {
        moved = warp_->correct(s, reference_, dtheta);
      } catch (const std::invalid_argument&) {
        break;  // a folded update: the level stops at its last usable state
      }
      if (!moved.H.allFinite()) break;
      s = moved;
      residual(frame, s, robust, next);
      std::swap(cur, next);
      if (cur.cost < best_r.cost) {
        best = s;
        best_r = cur;
      }
      if (warp_->cornerMotion(reference_, dtheta) < exit_px) break;
    }
  }
  if (iterations) *iterations = count;
  return best;
}

double HyperplaneTracker::correlation(const cv::Mat& frame, const WarpState& s, double* inside, double* inliers) const {
  if (!warp_) throw std::logic_error("tracker: correlation() before initialize()");
  const TrackerModel& m = model();
  Eigen::VectorXf x;
  std::vector<char> in;
  const double share = sampleWarped(frame, s.H, m.points, x, &in);
  if (inside) *inside = share;
  // Over the samples inside the frame only: the fill value outside would
  // weaken the correlation of a target partly out of view.
  Eigen::VectorXf a(x.size()), b(x.size());
  Eigen::Index n = 0;
  for (Eigen::Index k = 0; k < x.size(); ++k)
    if (in[static_cast<std::size_t>(k)]) {
      a(n) = x(k);
      b(n) = m.reference_raw(k);
      ++n;
    }
  return robustCorrelation(a.head(n), b.head(n), inliers);
}

HyperplaneTracker::Match HyperplaneTracker::match(const cv::Mat& frame, const WarpState& s) const {
  Match mt;
  mt.ncc = correlation(frame, s, &mt.inside, &mt.inliers);
  return mt;
}

std::string HyperplaneTracker::lossReason(const WarpState& s, const Match& mt) const {
  if (!s.H.allFinite()) return "non-finite warp";
  const std::string q = quadProblem(warp_->imageCorners(s), options_.loss.min_area_px);
  if (!q.empty()) return "degenerate warp: " + q;
  if (mt.inside < options_.loss.min_inside) return "target out of view";
  if (mt.inliers < options_.loss.min_inliers) return "too few samples agree with the template";
  if (mt.ncc < options_.loss.min_correlation) return "low correlation with the template";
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
  // Something covers part of the target (the match is imperfect, or the
  // robust pass won on the previous frame: occluders stay a while): a
  // second pass that leaves outlying samples out, kept if it matches better.
  // It refines the first pass's result, and starts over from the frame's
  // start too when that pass went astray.
  const bool was_occluded = occluded_;
  occluded_ = false;
  // Measured once per state: the robust pass's decision and the loss test
  // share it.
  Match mt = match(frame, s);
  if (options_.robust_below > 0 && (mt.ncc < options_.robust_below || was_occluded)) {
    int k = 0;
    // From the first pass's result only the fine levels are needed; the
    // coarse ones would only risk a blurred frame's extrapolation again.
    const auto& levels = model().levels;
    std::size_t fine = 0;
    while (fine + 1 < levels.size() && levels[fine].range > options_.robust_refine_range) ++fine;
    WarpState r = align(frame, s, &k, true, fine);
    step.iterations += k;
    Match mr = match(frame, r);
    if (mt.ncc < options_.astray_below) {
      const WarpState r2 = align(frame, start, &k, true);
      step.iterations += k;
      const Match m2 = match(frame, r2);
      if (m2.ncc > mr.ncc) {
        r = r2;
        mr = m2;
      }
    }
    if (mr.ncc > mt.ncc) {
      s = r;
      mt = mr;
      occluded_ = true;
    }
  }
  if (refiner_ && s.H.allFinite()) {
    s.H = refiner_->align(frame, s.H);
    mt = match(frame, s);
  }
  std::string reason = lossReason(s, mt);
  step.correlation = mt.ncc;

  if (!reason.empty()) {
    // Recovery: the last good estimate, then coarse shifts of it across the
    // image, by 1.5 times the coarsest range. The shifted corners give the
    // start, so it works for any warp.
    const double r = model().levels.front().range;
    const Quad q = warp_->imageCorners(last_good_);
    const double side_x = 0.5 * ((q[1] - q[0]).norm() + (q[2] - q[3]).norm());
    const double side_y = 0.5 * ((q[3] - q[0]).norm() + (q[2] - q[1]).norm());
    std::vector<WarpState> starts = {last_good_};
    for (int k = 0; k < options_.recovery_shifts; ++k) {
      const double a = 2 * kPi * k / std::max(1, options_.recovery_shifts);
      const Eigen::Vector2d shift(1.5 * r * side_x * std::cos(a), 1.5 * r * side_y * std::sin(a));
      Quad shifted = q;
      for (Eigen::Vector2d& c : shifted) c += shift;
      try {
        starts.push_back(warp_->fromCorners(shifted));
      } catch (const std::invalid_argument&) {
        // no state fits the shifted corners (the pose warp): skip it
      }
    }
    double best = -2;
    for (const WarpState& st : starts) {
      int k = 0;
      WarpState cand = align(frame, st, &k, options_.robust_below > 0);
      step.iterations += k;
      if (refiner_ && cand.H.allFinite()) cand.H = refiner_->align(frame, cand.H);
      const Match mc = match(frame, cand);
      if (lossReason(cand, mc).empty() && mc.ncc > best) {
        best = mc.ncc;
        s = cand;
        reason.clear();
        step.correlation = mc.ncc;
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
