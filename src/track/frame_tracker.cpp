#include "invjac/track/frame_tracker.hpp"

namespace invjac {

std::string toString(LossReason reason) {
  switch (reason) {
    case LossReason::None: return "tracked";
    case LossReason::AlignmentFailed: return "alignment failed";
    case LossReason::NonFiniteWarp: return "non-finite warp";
    case LossReason::DegenerateWarp: return "degenerate warp";
    case LossReason::OutOfView: return "target out of view";
    case LossReason::FewInliers: return "too few samples agree with the template";
    case LossReason::LowCorrelation: return "low correlation with the template";
    case LossReason::ImplausibleMotion: return "implausible motion";
    case LossReason::VerificationMismatch: return "verification samples do not match the template";
    case LossReason::AmbiguousMatch: return "ambiguous: several places match the template";
    case LossReason::Unconfirmed: return "found again, to be confirmed by the next frame";
  }
  return "unknown";
}

LossReason lossTest(const LossOptions& options, const Corners& corners, const TemplateMatch& match, std::string* message) {
  LossReason reason = LossReason::None;
  std::string detail;
  const QuadCheck q = checkQuad(corners, options.min_area_px);
  if (q.defect == QuadDefect::NonFinite) {
    reason = LossReason::NonFiniteWarp;
  } else if (!q.ok()) {
    reason = LossReason::DegenerateWarp;
    detail = q.message;
  } else if (match.inside < options.min_inside) {
    reason = LossReason::OutOfView;
  } else if (match.inliers < options.min_inliers) {
    reason = LossReason::FewInliers;
  } else if (match.ncc < options.min_correlation) {
    reason = LossReason::LowCorrelation;
  }
  if (message) *message = reason == LossReason::None ? "" : detail.empty() ? toString(reason) : toString(reason) + ": " + detail;
  return reason;
}

}  // namespace invjac
