#include "invjac/track/tracker.hpp"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>
#include <stdexcept>

#include "cascade.hpp"
#include "sampling.hpp"
#include "invjac/core/statistics.hpp"
#include "invjac/core/angles.hpp"
#include "invjac/core/stopwatch.hpp"
#include "invjac/track/plausibility.hpp"
#include "invjac/track/learning.hpp"

namespace invjac {
namespace {

void checkOptions(const TrackOptions& options, WarpType warp) {
  options.validate();
  if (options.refine && warp != WarpType::Homography)
    throw std::invalid_argument("TrackOptions::refine is available for the homography warp only");
}

}  // namespace

HyperplaneTracker::HyperplaneTracker(const LearnConfig& learn, const TrackOptions& options)
    : learn_(learn), options_(options) {
  learn_.validate();
  checkOptions(options_, learn_.warp);
}

HyperplaneTracker::HyperplaneTracker(TrackerModel model, const TrackOptions& options)
    : learn_(model.config), options_(options), model_(std::make_unique<TrackerModel>(std::move(model))) {
  checkOptions(options_, learn_.warp);
}

HyperplaneTracker::~HyperplaneTracker() = default;
HyperplaneTracker::HyperplaneTracker(HyperplaneTracker&&) noexcept = default;
HyperplaneTracker& HyperplaneTracker::operator=(HyperplaneTracker&&) noexcept = default;

const TrackerModel& HyperplaneTracker::model() const {
  if (!model_) throw std::logic_error("tracker: no model before initialize()");
  return *model_;
}

const WarpModel& HyperplaneTracker::warp() const {
  if (!warp_) throw std::logic_error("tracker: no warp before initialize()");
  return *warp_;
}

const Cascade& HyperplaneTracker::cascade() const {
  if (!cascade_) throw std::logic_error("tracker: used before initialize()");
  return *cascade_;
}

void HyperplaneTracker::initialize(const cv::Mat& frame, const Corners& corners) {
  const Stopwatch watch;
  if (frame.empty() || frame.channels() != 1) throw std::invalid_argument("tracker: expected a gray first frame");
  checkInitialCorners(corners, frame.cols, frame.rows);
  const bool loaded = model_ != nullptr;  // from a file: learned on some other frame
  if (!model_) model_ = std::make_unique<TrackerModel>(learnTrackerModel(frame, corners, learn_));
  warp_ = model_->makeWarp();
  cascade_ = std::make_unique<Cascade>(*model_, *warp_, options_.cascade, options_.align);
  state_ = warp_->fromCorners(corners);
  // A model of another target would only give lost frames: say so at once.
  if (loaded) {
    const double ncc = cascade_->match(frame, state_).ncc;
    if (!(ncc >= options_.loss.min_correlation)) {
      std::ostringstream os;
      os << std::fixed << std::setprecision(2)
         << "tracker: the model does not match the first frame: its template correlates " << ncc
         << " with the image at the initial corners (below the minimum " << options_.loss.min_correlation
         << "); was it learned on another target, or are the corners wrong?";
      throw std::runtime_error(os.str());
    }
  }
  last_good_ = state_;
  have_previous_ = false;
  occluded_ = false;
  frames_since_good_ = 0;
  unconfirmed_ = false;
  // The refinement compares every template pixel: it needs them all.
  if (options_.refine && insideShare(corners, frame.cols, frame.rows) < 1.0)
    throw std::invalid_argument(
        "tracker: TrackOptions::refine needs the whole template inside the first frame (this one crosses the image border)");
  const cv::Mat tmpl = rectifyTemplate(frame, state_.H, model_->config.template_width, model_->config.template_height);
  if (options_.align)
    aligner_ = std::make_unique<InverseCompositionalAligner>(frame, state_.H, model_->config.template_width,
                                                             model_->config.template_height, options_.alignment);
  if (options_.refine) refiner_ = std::make_unique<PhotometricAligner>(tmpl, options_.refinement);
  // Verification samples: between the cells of a 20 x 20 grid (the predictor's
  // default layout), those on the first frame only (a template across the
  // border has no gray levels outside it).
  const LearnConfig& cfg = model_->config;
  const int cells = cfg.layout == SampleLayout::Grid
                        ? static_cast<int>(gridPoints(warp_->width(), warp_->height(), cfg.points).size())
                        : cfg.points;
  std::vector<Eigen::Vector2d> grid = interleavedGridPoints(warp_->width(), warp_->height(), cells);
  const std::vector<char> in = insideFrame(state_.H, grid, frame.cols, frame.rows, 1.0);
  verification_points_.clear();
  for (std::size_t k = 0; k < grid.size(); ++k)
    if (in[k]) verification_points_.push_back(grid[k]);
  sampleWarped(frame, state_.H, verification_points_, verification_raw_);
  redetector_.reset();
  if (options_.redetect) redetector_ = std::make_unique<Redetector>(frame, corners, options_.redetection);
  init_ms_ = watch.ms();
}

HyperplaneTracker::Alignment HyperplaneTracker::align(const cv::Mat& frame, const WarpState& start) const {
  const Cascade::Pass p = cascade().run(frame, start);
  Candidate c = examine(frame, p.state);
  int iterations = p.iterations;
  finalAlign(frame, c, false, &iterations);
  return {c.state, iterations};
}

TemplateMatch HyperplaneTracker::match(const cv::Mat& frame, const WarpState& s) const {
  return cascade().match(frame, s);
}

WarpState HyperplaneTracker::predict() const {
  if (!options_.constant_velocity || !have_previous_) return state_;
  try {
    return warp_->extrapolate(state_, previous_);
  } catch (const std::invalid_argument&) {
    return state_;  // no state fits the extrapolation
  }
}

HyperplaneTracker::Candidate HyperplaneTracker::examine(const cv::Mat& frame, const WarpState& s) const {
  return {s, cascade().match(frame, s), matchSamples(frame, s.H, verification_points_, verification_raw_, true)};
}

HyperplaneTracker::Candidate HyperplaneTracker::pass(const cv::Mat& frame, const WarpState& start, bool robust,
                                                     std::size_t first_level, TrackStep& step) const {
  const Cascade::Pass p = cascade().run(frame, start, robust, first_level);
  step.iterations += p.iterations;
  return examine(frame, p.state);
}

HyperplaneTracker::Candidate HyperplaneTracker::firstPass(const cv::Mat& frame, const WarpState& start,
                                                          TrackStep& step) const {
  return pass(frame, start, false, 0, step);
}

void HyperplaneTracker::robustPass(const cv::Mat& frame, const WarpState& start, Candidate& c, TrackStep& step) {
  // Run when the match is imperfect, or when the robust pass won on the
  // previous frame (occluders stay a while).
  const bool was_occluded = occluded_;
  occluded_ = false;
  if (!(options_.robust_below > 0 && (c.match.ncc < options_.robust_below || was_occluded))) return;
  // From the first pass's result only the fine levels are needed; the
  // coarse ones would only risk a blurred frame's extrapolation again.
  Candidate best = pass(frame, c.state, true, cascade().firstLevelWithin(options_.robust_refine_range), step);
  if (c.match.ncc < options_.astray_below) {
    // The first pass went astray: start over from the frame's start too.
    const Candidate restart = pass(frame, start, true, 0, step);
    if (restart.match.ncc > best.match.ncc) best = restart;
  }
  if (best.match.ncc > c.match.ncc) {
    c = best;
    occluded_ = true;
  }
}

void HyperplaneTracker::finalAlign(const cv::Mat& frame, Candidate& c, bool robust, int* iterations) const {
  if (!aligner_ || !c.state.H.allFinite()) return;
  const Corners before = warp_->imageCorners(c.state);
  double side = 0;
  for (std::size_t i = 0; i < 4; ++i) side += 0.25 * (before[(i + 1) % 4] - before[i]).norm();
  // Least squares always; with outliers about (the robust pass won) the
  // robust alignment too, and the verification samples choose: on mire-2, whose
  // texture is a few blurred discs, the robust weights sometimes reject
  // the disc edges that carry the geometry.
  const Candidate start = c;
  for (const bool robust_weights : {false, true}) {
    if (robust_weights && !robust) break;
    const InverseCompositionalAligner::Result r = aligner_->align(frame, start.state.H, robust_weights);
    if (iterations) *iterations += r.iterations;
    if (r.iterations == 0) continue;
    const Candidate aligned = examine(frame, warp_->fromHomography(r.H, start.state));
    // The cascade brings the estimate within a few pixels: an alignment
    // that moves a corner much further fell into another minimum.
    const Corners after = warp_->imageCorners(aligned.state);
    double move = 0;
    for (std::size_t i = 0; i < 4; ++i) move = std::max(move, (after[i] - before[i]).norm());
    if (!(move <= options_.align_max_move * side)) continue;
    // The alignment fits its own points: the verification samples judge it.
    const double bar = c.verification.ncc - (c.state.H == start.state.H ? options_.align_tolerance : 0.0);
    if (aligned.verification.ncc >= bar) c = aligned;
  }
}

void HyperplaneTracker::refine(const cv::Mat& frame, Candidate& c) const {
  if (!refiner_ || !c.state.H.allFinite()) return;
  c = examine(frame, warp_->fromHomography(refiner_->align(frame, c.state.H), c.state));
}

double HyperplaneTracker::correlationFloor() const {
  // How well the template usually matches on this footage: on sharp
  // synthetic frames 0.9995, on mire-2 0.99. A frame far below the usual
  // (a warp off by 20 px at NCC 0.80 on very-fast) is not tracked even when
  // it clears the absolute floor.
  if (recent_ncc_.empty() || options_.correlation_drop <= 0) return options_.loss.min_correlation;
  std::vector<double> v(recent_ncc_.begin(), recent_ncc_.end());
  const double typical = median(v);
  // Interpolation alone moves a sharp template's NCC by 0.002 between
  // frames: the floor never rises above 1 - correlation_slack.
  const double floor = std::min(1.0 - options_.correlation_slack, 1.0 - options_.correlation_drop * (1.0 - typical));
  return std::max(options_.loss.min_correlation, floor);
}

LossReason HyperplaneTracker::verify(const Candidate& c, std::string* message) const {
  // A non-finite warp gives non-finite corners: the loss test names it.
  const Corners corners = warp_->imageCorners(c.state);
  const LossReason reason = lossTest(options_.loss, corners, c.match, message);
  if (reason != LossReason::None) return reason;
  // Evidence the predictor did not produce: samples it never saw...
  if (c.verification.ncc < correlationFloor() || c.verification.inliers < options_.loss.min_inliers ||
      c.verification.salient_inliers < options_.min_salient_agreement) {
    if (message) {
      std::ostringstream os;
      os.precision(3);
      os << toString(LossReason::VerificationMismatch) << ": NCC " << c.verification.ncc << ", " << c.verification.inliers
         << " of them and " << c.verification.salient_inliers << " of the salient ones agree";
      *message = os.str();
    }
    return LossReason::VerificationMismatch;
  }
  // ...and a shape the last good one can have become in the frames since.
  const std::string motion =
      implausibleMotion(options_.motion, warp_->imageCorners(last_good_), corners, frames_since_good_ + 1);
  if (!motion.empty()) {
    if (message) *message = toString(LossReason::ImplausibleMotion) + ": " + motion;
    return LossReason::ImplausibleMotion;
  }
  return LossReason::None;
}

HyperplaneTracker::RecoveryResult HyperplaneTracker::recover(const cv::Mat& frame, Candidate& c, TrackStep& step,
                                                             double* ambiguity) const {
  // The last good estimate, then coarse shifts of it across the image by
  // 1.5 times the coarsest range. The shifted corners give the start, so it
  // works for any warp.
  const double r = model().levels.front().range;
  const Corners q = warp_->imageCorners(last_good_);
  const double side_x = 0.5 * ((q[1] - q[0]).norm() + (q[2] - q[3]).norm());
  const double side_y = 0.5 * ((q[3] - q[0]).norm() + (q[2] - q[1]).norm());
  std::vector<WarpState> starts = {last_good_};
  auto addCorners = [&](const Corners& corners) {
    try {
      starts.push_back(warp_->fromCorners(corners));
    } catch (const std::invalid_argument&) {
      // no state fits these corners (the pose warp): skip them
    }
  };
  auto addStart = [&](const Eigen::Vector2d& shift) {
    Corners shifted = q;
    for (Eigen::Vector2d& corner : shifted) corner += shift;
    addCorners(shifted);
  };
  for (int k = 0; k < options_.recovery_shifts; ++k) {
    const double a = 2 * kPi * k / std::max(1, options_.recovery_shifts);
    addStart(Eigen::Vector2d(1.5 * r * side_x * std::cos(a), 1.5 * r * side_y * std::sin(a)));
  }
  if (redetector_) {
    // The target may come back anywhere: where the whole frame looks like
    // the template as it was learned, with the learned quadrilateral and
    // with the last good one moved there.
    const Eigen::Vector2d centre = 0.25 * (q[0] + q[1] + q[2] + q[3]);
    for (const Redetector::Place& p : redetector_->search(frame)) {
      addCorners(p.corners);
      addStart(0.25 * (p.corners[0] + p.corners[1] + p.corners[2] + p.corners[3]) - centre);
    }
  }
  // Every start that passes the verification is kept: when two of them
  // are far apart, two places match the template as well as the evidence
  // can tell, and picking one by its correlation is a guess (on mire-2, a
  // learning draw once gave a warp 13 px off a better NCC than the right
  // one). The frame is then lost, not guessed.
  std::vector<Candidate> verified;
  for (const WarpState& start : starts) {
    Candidate cand = pass(frame, start, options_.robust_below > 0, 0, step);
    finalAlign(frame, cand, occluded_, &step.iterations);
    refine(frame, cand);
    if (verify(cand, nullptr) != LossReason::None) continue;
    // Starts that end where a verified one settled add nothing.
    const Corners at = warp_->imageCorners(cand.state);
    if (std::any_of(verified.begin(), verified.end(), [&](const Candidate& v) {
          return cornerError(warp_->imageCorners(v.state), at) < options_.settle_px;
        }))
      continue;
    if (settles(frame, cand, step)) verified.push_back(std::move(cand));
  }
  if (verified.empty()) return RecoveryResult::NotFound;
  const auto best = std::max_element(verified.begin(), verified.end(),
                                     [](const Candidate& a, const Candidate& b) { return a.match.ncc < b.match.ncc; });
  const Corners best_corners = warp_->imageCorners(best->state);
  for (const Candidate& v : verified)
    if (cornerError(warp_->imageCorners(v.state), best_corners) > options_.ambiguity_px) {
      if (ambiguity) *ambiguity = cornerError(warp_->imageCorners(v.state), best_corners);
      return RecoveryResult::Ambiguous;
    }
  c = *best;
  return RecoveryResult::Found;
}

bool HyperplaneTracker::settles(const cv::Mat& frame, Candidate& c, TrackStep& step) const {
  // A recovery pass starts far from where it ends and may stop on the way
  // (on a held-out sequence, 6.9 px short after an occluder had passed,
  // at a verification NCC just over the floor). The tracker's fixed point is
  // where another pass from the estimate stays put: passes from it until
  // one moves the corners by less than settle_px, each verified again.
  for (int round = 0; round < 3; ++round) {
    Candidate again = pass(frame, c.state, options_.robust_below > 0, 0, step);
    finalAlign(frame, again, occluded_, &step.iterations);
    refine(frame, again);
    const double moved = cornerError(warp_->imageCorners(again.state), warp_->imageCorners(c.state));
    if (verify(again, nullptr) != LossReason::None) return false;
    c = std::move(again);
    if (moved < options_.settle_px) return true;
  }
  return false;
}

void HyperplaneTracker::accept(const Candidate& c, TrackStep& step) {
  frames_since_good_ = 0;
  unconfirmed_ = false;
  recent_ncc_.push_back(c.verification.ncc);
  if (recent_ncc_.size() > 15) recent_ncc_.pop_front();
  previous_ = state_;
  have_previous_ = true;
  state_ = c.state;
  last_good_ = c.state;
  step.loss = LossReason::None;
  step.reason.clear();
  step.correlation = c.match.ncc;
}

void HyperplaneTracker::reject(LossReason reason, std::string message, TrackStep& step) {
  ++frames_since_good_;
  unconfirmed_ = false;
  state_ = last_good_;
  have_previous_ = false;
  step.loss = reason;
  step.reason = std::move(message);
}

TrackStep HyperplaneTracker::track(const cv::Mat& frame) {
  if (!warp_) throw std::logic_error("tracker: track() before initialize()");
  if (frame.empty() || frame.channels() != 1) throw std::invalid_argument("tracker: expected a gray frame");
  TrackStep step;
  const WarpState start = predict();
  Candidate c = firstPass(frame, start, step);
  robustPass(frame, start, c, step);
  finalAlign(frame, c, occluded_, &step.iterations);
  refine(frame, c);
  std::string message;
  const LossReason reason = verify(c, &message);
  step.correlation = c.match.ncc;
  double apart = 0;
  const RecoveryResult recovered = reason == LossReason::None ? RecoveryResult::Found : recover(frame, c, step, &apart);
  if (recovered == RecoveryResult::Found && frames_since_good_ > 0 && !unconfirmed_) {
    // Found again after lost frames: it starts far from the target and ends,
    // verified, where an occluder leaving or blur may still bias it (a
    // held-out sequence once came back 6 px off, right one frame later).
    // Tracking goes on from it; the next frame confirms it.
    reject(LossReason::Unconfirmed, toString(LossReason::Unconfirmed), step);
    state_ = c.state;
    unconfirmed_ = true;
  } else if (recovered == RecoveryResult::Found) {
    accept(c, step);
  } else if (recovered == RecoveryResult::Ambiguous) {
    std::ostringstream os;
    os.precision(3);
    os << toString(LossReason::AmbiguousMatch) << ": two verified estimates " << apart << " px apart";
    reject(LossReason::AmbiguousMatch, os.str(), step);
  } else {
    reject(reason, std::move(message), step);
  }
  step.corners = warp_->imageCorners(state_);
  return step;
}

}  // namespace invjac
