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
#include "invjac/track/homography.hpp"
#include "invjac/track/learning.hpp"

namespace invjac {
namespace {

void checkOptions(const TrackOptions& options, WarpType warp) {
  options.validate();
  if (options.refine && warp != WarpType::Homography)
    throw std::invalid_argument("TrackOptions::refine is available for the homography warp only");
}

}  // namespace

HyperplaneTracker::HyperplaneTracker(const TrackerLearnOptions& learn, const TrackOptions& options)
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

void HyperplaneTracker::checkTemplateConstraint(const cv::Mat& frame, const Corners& corners) {
  const Eigen::Vector2i size = model_ ? Eigen::Vector2i(model_->config.template_width, model_->config.template_height)
                                      : templateSizeFor(corners, learn_.max_template_side);
  const Eigen::Matrix3d H = homographyFromQuads(rectangleQuad(size.x(), size.y()), corners);
  std::unique_ptr<InverseCompositionalAligner> probe;
  try {
    probe = std::make_unique<InverseCompositionalAligner>(frame, H, size.x(), size.y(), options_.alignment);
  } catch (const std::invalid_argument&) {
    template_constraint_ = 0;  // textureless or mostly outside: learning says which
    return;
  }
  template_constraint_ = probe->weakestConstraint();
  // (NaN: no texture at all, which learning refuses in its own words.)
  if (!(template_constraint_ < options_.min_template_constraint)) return;
  std::ostringstream os;
  os << std::setprecision(2) << "tracker: the template's texture does not fix its corners (weakest constraint "
     << template_constraint_ << " against a minimum of " << options_.min_template_constraint
     << ", TrackOptions::min_template_constraint): some motion of its corners leaves it unchanged (a lone blob, "
        "stripes), so no tracked corner could be vouched for; take a larger region with texture in every direction";
  throw std::invalid_argument(os.str());
}

void HyperplaneTracker::initialize(const cv::Mat& frame, const Corners& corners) {
  const Stopwatch watch;
  if (frame.empty() || frame.channels() != 1) throw std::invalid_argument("tracker: expected a gray first frame");
  checkInitialCorners(corners, frame.cols, frame.rows);
  const bool loaded = model_ != nullptr;  // from a file: learned on some other frame
  checkTemplateConstraint(frame, corners);  // before learning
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
  recent_ncc_.clear();
  recent_match_.clear();
  recent_salient_.clear();
  occluded_ = false;
  frames_since_good_ = 0;
  recovery_turn_ = 0;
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
  const TrackerLearnOptions& cfg = model_->config;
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

namespace {

// 1 - the median of the last good frames' agreement (NCC, or a share that
// agrees); 0 before any.
double usualMismatch(const std::deque<double>& recent) {
  if (recent.empty()) return 0;
  std::vector<double> v(recent.begin(), recent.end());
  return 1.0 - median(v);
}

// The least agreement (NCC, or a share that agrees) a frame may show when
// the last good frames showed `recent`: the disagreement 1 - a may grow to
// `drop` times the usual one or by `slack`, whichever allows more.
double relativeFloor(const std::deque<double>& recent, double drop, double slack) {
  if (recent.empty() || drop <= 0) return -1;
  const double usual = usualMismatch(recent);
  return 1.0 - std::max(drop * usual, usual + slack);
}

void remember(std::deque<double>& recent, double value) {
  recent.push_back(value);
  if (recent.size() > 15) recent.pop_front();
}

}  // namespace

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

void HyperplaneTracker::robustPass(const cv::Mat& frame, const WarpState& start, Candidate& c, TrackStep& step,
                                   RobustRestart* restart) {
  // Run when the match is worse than usual, or when the robust pass won
  // clearly on the previous frame (occluders stay a while).
  const bool was_occluded = occluded_;
  occluded_ = false;
  if (!(options_.robust_below > 0)) return;
  const double below = recent_match_.empty()
                           ? options_.robust_below
                           : std::min(options_.robust_below,
                                      relativeFloor(recent_match_, options_.robust_drop, options_.robust_slack));
  if (!(c.match.ncc < below || was_occluded)) return;
  // From the first pass's result only the fine levels are needed; the
  // coarse ones would only risk a blurred frame's extrapolation again.
  Candidate best = pass(frame, c.state, true, cascade().firstLevelWithin(options_.robust_refine_range), step);
  if (c.match.ncc < options_.astray_below) {
    // The first pass went astray: start over from the frame's start too.
    restart->made = true;
    restart->start = start;
    restart->result = pass(frame, start, true, 0, step);
    if (restart->result.match.ncc > best.match.ncc) best = restart->result;
  }
  if (best.match.ncc > c.match.ncc) {
    // On real footage a robust pass also wins by the noise of the match:
    // only a clear win says that outliers are there.
    occluded_ = best.match.ncc - c.match.ncc > options_.robust_gain * usualMismatch(recent_match_);
    c = best;
  }
}

void HyperplaneTracker::finalAlign(const cv::Mat& frame, Candidate& c, bool robust, int* iterations) const {
  if (!aligner_ || !c.state.H.allFinite()) return;
  const Corners before = warp_->imageCorners(c.state);
  double side = 0;
  for (std::size_t i = 0; i < 4; ++i) side += 0.25 * (before[(i + 1) % 4] - before[i]).norm();
  // Least squares always; with outliers about (the robust pass won) the
  // robust alignment too, from where least squares ended (an occluder drags
  // it by a few px at most), and the verification samples choose: on
  // mire-2, whose texture is a few blurred discs, the robust weights
  // sometimes reject the disc edges that carry the geometry.
  const Candidate start = c;
  for (const bool robust_weights : {false, true}) {
    if (robust_weights && !robust) break;
    const InverseCompositionalAligner::Result r = aligner_->align(frame, c.state.H, robust_weights);
    if (iterations) *iterations += r.iterations;
    if (r.iterations == 0) continue;
    const Candidate aligned = examine(frame, warp_->fromHomography(r.H, c.state));
    // The cascade brings the estimate within a few pixels: an alignment
    // that moves a corner much further fell into another minimum.
    const Corners after = warp_->imageCorners(aligned.state);
    double move = 0;
    for (std::size_t i = 0; i < 4; ++i) move = std::max(move, (after[i] - before[i]).norm());
    if (!(move <= options_.align_max_move * side)) continue;
    // The alignment fits its own points: the verification samples judge it.
    const double bar = c.verification.ncc - (c.state.H == start.state.H ? options_.align_tolerance : 0.0);
    if (aligned.verification.ncc >= bar) {
      c = aligned;
      c.converged = r.converged;
    }
  }
}

void HyperplaneTracker::refine(const cv::Mat& frame, Candidate& c) const {
  if (!refiner_ || !c.state.H.allFinite()) return;
  c = examine(frame, warp_->fromHomography(refiner_->align(frame, c.state.H), c.state));
}

double HyperplaneTracker::correlationFloor(bool doubt) const {
  const double loose = relativeFloor(recent_ncc_, options_.correlation_drop, options_.correlation_slack);
  const double strict = doubt ? relativeFloor(recent_ncc_, options_.doubt_drop, options_.doubt_slack) : -1;
  return std::max({options_.loss.min_correlation, loose, strict});
}

double HyperplaneTracker::salientFloor(bool doubt) const {
  const double strict = doubt ? relativeFloor(recent_salient_, options_.doubt_drop, options_.doubt_salient_slack) : -1;
  return std::max(options_.min_salient_agreement, strict);
}

LossReason HyperplaneTracker::verify(const Candidate& c, std::string* message, bool recovering) const {
  // A non-finite warp gives non-finite corners: the loss test names it.
  const Corners corners = warp_->imageCorners(c.state);
  const LossReason reason = lossTest(options_.loss, corners, c.match, message);
  if (reason != LossReason::None) return reason;
  // Evidence the predictor did not produce: samples it never saw...
  const bool doubt = recovering || !c.converged;
  if (c.verification.ncc < correlationFloor(doubt) || c.verification.inliers < options_.loss.min_inliers ||
      c.verification.salient_inliers < salientFloor(doubt)) {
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
                                                             double* ambiguity, const RobustRestart& known) const {
  // Starts, most promising first: the last good estimate (and its
  // extrapolation by the last motion); the places where
  // the re-detection finds the template (the learned quadrilateral moved
  // there); then starts of a pool in turn, lost frame after lost frame:
  // coarse shifts of the last good estimate by 1.5 times the coarsest range
  // (a target that moved fast) and the last good quadrilateral moved to the
  // places found.
  // A lost frame costs at most recovery_passes passes (and the settling of
  // those that pass), whatever the frame; the search goes on in the next.
  const double r = model().levels.front().range;
  const Corners q = warp_->imageCorners(last_good_);
  const double side_x = 0.5 * ((q[1] - q[0]).norm() + (q[2] - q[3]).norm());
  const double side_y = 0.5 * ((q[3] - q[0]).norm() + (q[2] - q[1]).norm());
  const Eigen::Vector2d centre = 0.25 * (q[0] + q[1] + q[2] + q[3]);
  std::vector<WarpState> starts = {last_good_}, pool;
  // Right after a good frame, where the last motion would carry the target:
  // under fast hand-held motion the pass from the last estimate may stop in
  // another minimum.
  if (have_previous_) {
    try {
      starts.push_back(warp_->extrapolate(state_, previous_));
    } catch (const std::invalid_argument&) {
      // no state fits the extrapolation
    }
  }
  auto add = [&](std::vector<WarpState>& to, const Corners& corners) {
    try {
      to.push_back(warp_->fromCorners(corners));
    } catch (const std::invalid_argument&) {
      // no state fits these corners (the pose warp): skip them
    }
  };
  auto shifted = [&](const Eigen::Vector2d& shift) {
    Corners moved = q;
    for (Eigen::Vector2d& corner : moved) corner += shift;
    return moved;
  };
  for (int k = 0; k < options_.recovery_shifts; ++k) {
    const double a = 2 * kPi * k / std::max(1, options_.recovery_shifts);
    add(pool, shifted(Eigen::Vector2d(1.5 * r * side_x * std::cos(a), 1.5 * r * side_y * std::sin(a))));
  }
  if (redetector_) {
    // The target may come back anywhere: where the frame, within a window
    // growing with the lost frames, looks like the template as it was learned.
    const std::vector<Redetector::Place> places = redetector_->search(frame, centre, frames_since_good_);
    // Every place gets a start at once (two copies of the target must be
    // seen in the same frame to be found ambiguous); the last good
    // quadrilateral moved there waits in the pool.
    for (const Redetector::Place& p : places) {
      add(starts, p.corners);
      add(pool, shifted(0.25 * (p.corners[0] + p.corners[1] + p.corners[2] + p.corners[3]) - centre));
    }
  }
  for (std::size_t k = 0; !pool.empty() && static_cast<int>(starts.size()) < options_.recovery_passes; ++k) {
    starts.push_back(pool[(recovery_turn_ + k) % pool.size()]);
    if (k + 1 >= pool.size()) break;
  }
  if (static_cast<int>(starts.size()) > options_.recovery_passes)
    starts.resize(static_cast<std::size_t>(options_.recovery_passes));
  // Every start that passes the verification is kept: when two of them
  // are far apart, two places match the template as well as the evidence
  // can tell, and picking one by its correlation is a guess (on mire-2, a
  // learning draw once gave a warp 13 px off a better NCC than the right
  // one). The frame is then lost, not guessed.
  std::vector<Candidate> verified;
  const auto same = [](const WarpState& a, const WarpState& b) {
    return a.H == b.H && a.cMo.rotation() == b.cMo.rotation() && a.cMo.translation() == b.cMo.translation();
  };
  for (const WarpState& start : starts) {
    // (A restart is robust: it is made only when robust_below > 0.)
    Candidate cand = known.made && same(start, known.start) ? known.result
                                                           : pass(frame, start, options_.robust_below > 0, 0, step);
    // A pass that ends matching this poorly started nowhere near the target:
    // no alignment would bring it to the verification.
    if (!(cand.match.ncc >= options_.loss.min_correlation - options_.recovery_margin)) continue;
    // Least squares only: the verified candidate's settling passes align
    // robustly too when the frame has outliers.
    finalAlign(frame, cand, false, &step.iterations);
    refine(frame, cand);
    if (verify(cand, nullptr, true) != LossReason::None) continue;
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
    if (verify(again, nullptr, true) != LossReason::None) return false;
    c = std::move(again);
    if (moved < options_.settle_px) return true;
  }
  return false;
}

void HyperplaneTracker::accept(const Candidate& c, TrackStep& step) {
  frames_since_good_ = 0;
  unconfirmed_ = false;
  remember(recent_ncc_, c.verification.ncc);
  remember(recent_match_, c.match.ncc);
  remember(recent_salient_, c.verification.salient_inliers);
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
  ++recovery_turn_;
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
  RobustRestart restart;
  robustPass(frame, start, c, step, &restart);
  finalAlign(frame, c, occluded_, &step.iterations);
  refine(frame, c);
  std::string message;
  const LossReason reason = verify(c, &message);
  step.correlation = c.match.ncc;
  double apart = 0;
  const RecoveryResult recovered =
      reason == LossReason::None ? RecoveryResult::Found : recover(frame, c, step, &apart, restart);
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
