#include "invjac/track/tracker.hpp"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>
#include <stdexcept>

#include "cascade.hpp"
#include "invjac/core/angles.hpp"
#include "invjac/core/stopwatch.hpp"

namespace invjac {
namespace {

void checkOptions(const TrackOptions& options, WarpType warp) {
  if (options.iterations < 1) throw std::invalid_argument("tracker: iterations per level must be >= 1");
  if (options.refine && warp != WarpType::Homography)
    throw std::invalid_argument("tracker: --refine is available for the homography warp only");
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
  cascade_ = std::make_unique<Cascade>(*model_, *warp_, options_);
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
  if (options_.refine) {
    const cv::Mat tmpl = rectifyTemplate(frame, state_.H, model_->config.template_width, model_->config.template_height);
    refiner_ = std::make_unique<PhotometricAligner>(tmpl, options_.refinement);
  }
  init_ms_ = watch.ms();
}

HyperplaneTracker::Alignment HyperplaneTracker::align(const cv::Mat& frame, const WarpState& start) const {
  const Cascade::Pass p = cascade().run(frame, start);
  return {p.state, p.iterations};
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

HyperplaneTracker::Candidate HyperplaneTracker::pass(const cv::Mat& frame, const WarpState& start, bool robust,
                                                     std::size_t first_level, TrackStep& step) const {
  const Cascade::Pass p = cascade().run(frame, start, robust, first_level);
  step.iterations += p.iterations;
  return {p.state, cascade().match(frame, p.state)};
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

void HyperplaneTracker::refine(const cv::Mat& frame, Candidate& c) const {
  if (!refiner_ || !c.state.H.allFinite()) return;
  c.state.H = refiner_->align(frame, c.state.H);
  c.match = cascade().match(frame, c.state);
}

LossReason HyperplaneTracker::verify(const Candidate& c, std::string* message) const {
  // A non-finite warp gives non-finite corners: the loss test names it.
  return lossTest(options_.loss, warp_->imageCorners(c.state), c.match, message);
}

bool HyperplaneTracker::recover(const cv::Mat& frame, Candidate& c, TrackStep& step) const {
  // The last good estimate, then coarse shifts of it across the image by
  // 1.5 times the coarsest range. The shifted corners give the start, so it
  // works for any warp.
  const double r = model().levels.front().range;
  const Corners q = warp_->imageCorners(last_good_);
  const double side_x = 0.5 * ((q[1] - q[0]).norm() + (q[2] - q[3]).norm());
  const double side_y = 0.5 * ((q[3] - q[0]).norm() + (q[2] - q[1]).norm());
  std::vector<WarpState> starts = {last_good_};
  for (int k = 0; k < options_.recovery_shifts; ++k) {
    const double a = 2 * kPi * k / std::max(1, options_.recovery_shifts);
    const Eigen::Vector2d shift(1.5 * r * side_x * std::cos(a), 1.5 * r * side_y * std::sin(a));
    Corners shifted = q;
    for (Eigen::Vector2d& corner : shifted) corner += shift;
    try {
      starts.push_back(warp_->fromCorners(shifted));
    } catch (const std::invalid_argument&) {
      // no state fits the shifted corners (the pose warp): skip it
    }
  }
  bool found = false;
  for (const WarpState& start : starts) {
    Candidate cand = pass(frame, start, options_.robust_below > 0, 0, step);
    refine(frame, cand);
    if (verify(cand, nullptr) == LossReason::None && (!found || cand.match.ncc > c.match.ncc)) {
      c = cand;
      found = true;
    }
  }
  return found;
}

void HyperplaneTracker::accept(const Candidate& c, TrackStep& step) {
  previous_ = state_;
  have_previous_ = true;
  state_ = c.state;
  last_good_ = c.state;
  step.ok = true;
  step.loss = LossReason::None;
  step.reason.clear();
  step.correlation = c.match.ncc;
}

void HyperplaneTracker::reject(LossReason reason, std::string message, TrackStep& step) {
  state_ = last_good_;
  have_previous_ = false;
  step.ok = false;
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
  refine(frame, c);
  std::string message;
  const LossReason reason = verify(c, &message);
  step.correlation = c.match.ncc;
  if (reason == LossReason::None || recover(frame, c, step))
    accept(c, step);
  else
    reject(reason, std::move(message), step);
  step.corners = warp_->imageCorners(state_);
  return step;
}

}  // namespace invjac
