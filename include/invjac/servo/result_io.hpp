#pragma once
// A servo run's outputs as the apps and the comparison tools write them:
// the summary as JSON (the fields of summary.json, stop reasons by name) and
// the trajectory as CSV (iteration, translation_error_m, rotation_error_deg,
// feature_error, u0..v3 the corners in pixels, vx..wz the twist applied).
#include <nlohmann/json.hpp>
#include <string>

#include "invjac/servo/loop.hpp"

namespace invjac {

nlohmann::json toJson(const ServoResult& result);
// Written atomically; throws std::runtime_error naming the file.
void writeTrajectoryCsv(const std::string& path, const ServoResult& result);

}  // namespace invjac
