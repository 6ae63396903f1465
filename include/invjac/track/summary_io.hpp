#pragma once
// A tracking run's summary as the apps and the comparison tools write it:
// the fields of invjac-track --json (first_lost_frame null when no frame was
// lost; the corner errors only with a ground truth).
#include <nlohmann/json.hpp>

#include "invjac/track/run.hpp"

namespace invjac {

nlohmann::json toJson(const TrackSummary& summary);

}  // namespace invjac
