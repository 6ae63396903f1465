#include "invjac/track/summary_io.hpp"

namespace invjac {

nlohmann::json toJson(const TrackSummary& s) {
  nlohmann::json j = {{"method", s.method},
                      {"frames", s.frames},
                      {"lost_frames", s.lost_frames},
                      {"unreadable_frames", s.unreadable_frames},
                      {"interrupted", s.interrupted},
                      {"first_lost_frame", s.first_lost_frame >= 0 ? nlohmann::json(s.first_lost_frame) : nullptr},
                      {"learn_ms", s.learn_ms},
                      {"ms_per_frame_mean", s.ms_per_frame_mean},
                      {"ms_per_frame_median", s.ms_per_frame_median}};
  if (s.has_gt) {
    // No ground-truth row for any tracked frame: no error to report, not 0 px.
    const auto measured = [&](double v) { return s.gt_frames > 0 ? nlohmann::json(v) : nlohmann::json(nullptr); };
    j["corner_error_mean_px"] = measured(s.corner_error_mean_px);
    j["corner_error_median_px"] = measured(s.corner_error_median_px);
    j["corner_error_max_px"] = measured(s.corner_error_max_px);
    j["share_under_5px"] = measured(s.share_under_5px);
    j["silent_failures"] = s.silent_failures;
    j["gt_frames"] = s.gt_frames;
  }
  return j;
}

}  // namespace invjac
