#pragma once
// The hyperplane template tracker (Jurie & Dhome, PAMI 2002): a cascade of
// learned linear predictors J⊕, coarse to fine, each applied a few times.
//
// One cascade pass from estimate s: for every level, up to `iterations`
// times: sample the frame at s.H * points, normalise, dx = x - x_ref,
// dtheta = J⊕ dx, s = correct(s, dtheta) (warp.hpp); leave the level early when
// the implied corner motion is small (CascadeOptions). Each level starts
// from the best state visited so far.
//
// A frame goes through named phases: predict (the previous estimate, or a
// constant-velocity extrapolation by the warp), first pass, robust pass
// (when the match is imperfect: occluders), refinement (optional), verify
// (the loss test: a valid quadrilateral, share inside the image, agreement
// and NCC with the template), recover (when the verification fails: passes
// from the last good estimate, coarse shifts around it and the places a
// global search of the frame finds the template at), then accept or reject
// (the frame is lost and the last good estimate kept).
#include <deque>
#include <memory>

#include "invjac/track/alignment.hpp"
#include "invjac/track/cascade_options.hpp"
#include "invjac/track/frame_tracker.hpp"
#include "invjac/track/learning.hpp"
#include "invjac/track/model.hpp"
#include "invjac/track/photometric.hpp"
#include "invjac/track/plausibility.hpp"
#include "invjac/track/redetect.hpp"

namespace invjac {

struct TrackOptions {
  CascadeOptions cascade;
  bool constant_velocity = false;
  // When a pass ends with NCC below this, run a second pass that leaves out
  // samples beyond 3 robust sigmas (occlusions) and keep the better one;
  // recovery passes are robust too. 0: never.
  double robust_below = 0.99;
  // ...and only when the match is worse than usual: a mismatch 1 - NCC
  // over robust_drop times that of the last good frames and over it by
  // robust_slack. Real footage never matches to 0.99 (POT-210: 0.96-0.99),
  // and a robust pass on every frame doubled its cost; a clean sequence
  // (0.998) keeps the threshold above.
  double robust_drop = 2;
  double robust_slack = 0.005;
  // The robust pass runs on the next frame too when it beat the first pass
  // by more than this share of the usual mismatch (occluders stay a while).
  double robust_gain = 0.5;
  // The robust pass refines the first pass's result with the levels of
  // range up to this (an occluder drags the first pass by a few px at most
  // when it does not make it go astray)...
  double robust_refine_range = 0.03;
  // ...and below this NCC the first pass went astray: the robust pass also
  // runs the whole cascade from where the first one started.
  double astray_below = 0.9;
  // Exact final alignment after the cascade: inverse-compositional
  // Gauss-Newton with gain and bias on the template's strongest-gradient
  // points (alignment.hpp). Kept when it does not lower the match of the
  // verification samples (neither the predictor's nor the alignment's).
  bool align = true;
  double align_tolerance = 0.02;  // verification NCC the alignment may lose and still be kept
  double align_max_move = 0.5;    // ... and how far it may move a corner (fraction of the quad's side)
  AlignmentOptions alignment;
  bool refine = false;            // Ceres photometric refinement after the cascade (homography only)
  int recovery_shifts = 8;        // coarse re-tries around the last good estimate
  // Recovery passes a lost frame may cost (the settling of verified
  // candidates comes on top): the last good estimate, the places the
  // re-detection finds, then other starts in turn.
  int recovery_passes = 4;
  // A recovery pass whose robust NCC ends this far below the loss floor is
  // not aligned and verified (it started nowhere near the target).
  double recovery_margin = 0.25;
  // When a frame fails, also search the whole frame for the template as it
  // was learned (redetect.hpp) and start the verified cascade at the best
  // places found there: the target may come back anywhere.
  bool redetect = true;
  RedetectOptions redetection;
  // Recovery candidates that pass the verification but lie further apart
  // than this (RMS corner px) make the frame ambiguous: lost, not guessed.
  double ambiguity_px = 3;
  // ...and each must settle: another pass from it moves the corners by
  // less than this (RMS px).
  double settle_px = 0.5;
  LossOptions loss;
  // A frame is ok only if its quadrilateral can follow from the last good
  // one (plausibility.hpp).
  MotionBounds motion;
  // ...and at least this share of its salient verification samples agree with
  // the template (TemplateMatch::salient_inliers; mire-2: 0.80 or more on
  // the frames tracked right, 0.65 on a wrong warp with NCC 0.996).
  double min_salient_agreement = 0.75;
  // The verification NCC must also stay near what is usual on this
  // footage: the mismatch 1 - NCC at most correlation_drop times the usual
  // one (the median over the last 15 good frames) or the usual one plus
  // correlation_slack, whichever is larger. 0: only loss.min_correlation.
  double correlation_drop = 10;
  double correlation_slack = 0.05;
  // An estimate the final alignment did not converge on (it stopped with
  // steps of a pixel that no longer lower its cost, or at its iteration
  // cap) is in doubt, and must match nearly as well as usual: its mismatch
  // at most doubt_drop times the usual one or the usual plus doubt_slack,
  // and likewise the share of its salient verification samples that
  // disagree, with doubt_salient_slack. Sharp synthetic frames match at
  // 0.9995 and hand-held video at 0.96-0.99, where only a relative floor
  // tells a warp sheared across the target (POT V25_2: 0.936-0.965 against
  // a usual 0.985-0.993, salient 0.90-0.94 against 0.99) from the footage's
  // blur and reflections; no such warp converged, and the frames where the
  // alignment converges keep the loose floors above (motion blur setting in,
  // an occluder coming in: blur-occlusion drops to 0.975 and 0.91).
  double doubt_drop = 3;
  double doubt_slack = 0.015;
  double doubt_salient_slack = 0.05;
  // A template whose texture does not fix its corners is refused at
  // initialize(): its weakest constraint (the RMS change of its gray levels,
  // in standard deviations, per px of RMS corner motion along the motion
  // it sees least; InverseCompositionalAligner::weakestConstraint) must
  // reach this. Below it every frame's corners are a guess that no check
  // can catch: on mire-2 a region holding one disc scores 0.006, and ECC,
  // LK and this tracker all follow it 10 px off on average while matching
  // it perfectly. The templates of the bundled, held-out and real sequences
  // score 0.045-0.19. 0: no check.
  double min_template_constraint = 0.02;
  // The refinement is robust: it runs on frames with occluders too.
  PhotometricOptions refinement = [] {
    PhotometricOptions o;
    o.robust = true;
    return o;
  }();

  // Throws std::invalid_argument naming the bad field (of the nested
  // structs too).
  void validate() const;
};

class Cascade;  // private: one pass of the cascade (src/track/cascade.hpp)

class HyperplaneTracker : public FrameTracker {
 public:
  // Both throw std::invalid_argument for options that do not validate().
  // Learns its model in initialize().
  HyperplaneTracker(const TrackerLearnOptions& learn, const TrackOptions& options = {});
  // Uses a given (e.g. loaded) model; initialize() only places it.
  HyperplaneTracker(TrackerModel model, const TrackOptions& options = {});

  std::string method() const override { return "invjac"; }
  void initialize(const cv::Mat& frame, const Corners& corners) override;
  TrackStep track(const cv::Mat& frame) override;
  double initializeMs() const override { return init_ms_; }

  const TrackerModel& model() const;
  const WarpModel& warp() const;  // throws std::logic_error before initialize()
  const WarpState& state() const { return state_; }
  // The template's weakest constraint (see min_template_constraint), set
  // by initialize().
  double templateConstraint() const { return template_constraint_; }

  // One plain cascade pass from `start` on `frame` and the final alignment
  // (least squares, when on), without the robust pass, refinement or loss
  // test: what a single-frame alignment from a given start reaches
  // (convergence studies). Throws std::logic_error before initialize().
  struct Alignment {
    WarpState state;
    int iterations = 0;  // predictions made, and alignment iterations
  };
  Alignment align(const cv::Mat& frame, const WarpState& start) const;
  // How well state s matches the template on `frame` (the loss test's input).
  TemplateMatch match(const cv::Mat& frame, const WarpState& s) const;

  ~HyperplaneTracker() override;
  HyperplaneTracker(HyperplaneTracker&&) noexcept;
  HyperplaneTracker& operator=(HyperplaneTracker&&) noexcept;

 private:
  // An estimate of the frame's state and how well it matches the template.
  struct Candidate {
    WarpState state;
    TemplateMatch match;         // on the predictor's samples
    TemplateMatch verification;  // on the verification samples
    bool converged = true;       // the final alignment converged on it (or did not run)
  };
  Candidate examine(const cv::Mat& frame, const WarpState& s) const;
  // One cascade pass from `start`, its iterations counted in step.
  Candidate pass(const cv::Mat& frame, const WarpState& start, bool robust, std::size_t first_level,
                 TrackStep& step) const;
  // The phases of track(), in order.
  WarpState predict() const;  // where the search starts
  Candidate firstPass(const cv::Mat& frame, const WarpState& start, TrackStep& step) const;
  // A robust pass from the whole cascade's first level and where it started:
  // the robust pass's restart, which the recovery would make again from the
  // same start (the same frame gives the same candidate).
  struct RobustRestart {
    bool made = false;
    WarpState start;
    Candidate result;
  };
  // Something covers part of the target: a pass that leaves outlying
  // samples out, kept when it matches better; *restart receives its
  // restart from `start` when it made one.
  void robustPass(const cv::Mat& frame, const WarpState& start, Candidate& c, TrackStep& step,
                  RobustRestart* restart);
  // robust: the frame has outliers (the robust pass won).
  // Its iterations are added to *iterations.
  void finalAlign(const cv::Mat& frame, Candidate& c, bool robust, int* iterations = nullptr) const;
  void refine(const cv::Mat& frame, Candidate& c) const;
  // recovering: a candidate of the recovery (the frame's own pass failed),
  // in doubt like one whose alignment did not converge.
  LossReason verify(const Candidate& c, std::string* message, bool recovering = false) const;
  // Sets template_constraint_; throws when under min_template_constraint.
  void checkTemplateConstraint(const cv::Mat& frame, const Corners& corners);
  // Searches from the last good estimate, shifts of it and the places the
  // re-detection finds; Found when candidates pass the verification and agree.
  // Ambiguous: verified candidates disagree by more than ambiguity_px
  // (*ambiguity receives by how much).
  enum class RecoveryResult { NotFound, Found, Ambiguous };
  // known: a robust restart of this frame, not made again.
  RecoveryResult recover(const cv::Mat& frame, Candidate& c, TrackStep& step, double* ambiguity,
                         const RobustRestart& known) const;
  // Whether a verified recovery candidate is where the tracker settles:
  // passes from it until one moves it less than settle_px (c becomes the
  // last), each verified again.
  bool settles(const cv::Mat& frame, Candidate& c, TrackStep& step) const;
  void accept(const Candidate& c, TrackStep& step);
  void reject(LossReason reason, std::string message, TrackStep& step);

  const Cascade& cascade() const;

  TrackerLearnOptions learn_;
  TrackOptions options_;
  // On the heap, as the warp: the cascade refers to both, and a moved
  // tracker keeps them where they are.
  std::unique_ptr<TrackerModel> model_;
  std::unique_ptr<WarpModel> warp_;
  std::unique_ptr<Cascade> cascade_;
  WarpState state_, previous_, last_good_;
  bool have_previous_ = false;
  int frames_since_good_ = 0;
  double template_constraint_ = 0;
  std::size_t recovery_turn_ = 0;  // which start of the recovery pool comes next
  bool unconfirmed_ = false;  // state_ is a recovery after lost frames, not yet confirmed
  // Verification NCC, salient agreement and the template's match NCC of
  // the last good frames.
  std::deque<double> recent_ncc_, recent_salient_, recent_match_;
  // The least verification NCC and salient agreement a frame may show
  // (doubt: the alignment did not converge on it).
  double correlationFloor(bool doubt) const;
  double salientFloor(bool doubt) const;
  bool occluded_ = false;
  std::unique_ptr<InverseCompositionalAligner> aligner_;
  // Verification samples: between the predictor's grid points, with their gray
  // levels on the first frame.
  std::vector<Eigen::Vector2d> verification_points_;
  Eigen::VectorXf verification_raw_;
  std::unique_ptr<PhotometricAligner> refiner_;
  std::unique_ptr<Redetector> redetector_;
  double init_ms_ = 0;
};

}  // namespace invjac
