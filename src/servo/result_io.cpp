#include "invjac/servo/result_io.hpp"

#include "invjac/core/angles.hpp"
#include "invjac/io/csv.hpp"

namespace invjac {

nlohmann::json toJson(const ServoResult& r) {
  return {{"converged", r.converged()},
          {"iterations", r.iterations},
          {"final_translation_error_m", r.final_translation_error_m},
          {"final_rotation_error_deg", r.final_rotation_error_deg},
          {"points_left_image", r.points_left_image},
          {"stop_reason", toString(r.stop_reason)},
          {"learn_ms", r.learn_ms},
          {"ms_per_iteration", r.ms_per_iteration},
          {"render_ms", r.render_ms},
          {"feature_ms", r.feature_ms},
          {"control_ms", r.control_ms}};
}

void writeTrajectoryCsv(const std::string& path, const ServoResult& r) {
  CsvTable t;
  t.header = {"iteration", "translation_error_m", "rotation_error_deg", "feature_error", "u0", "v0", "u1", "v1",
              "u2", "v2", "u3", "v3", "vx", "vy", "vz", "wx", "wy", "wz"};
  for (const ServoStep& s : r.steps) {
    std::vector<std::string> row = {std::to_string(s.iteration), formatNumber(s.translation_error_m),
                                    formatNumber(s.rotation_error_rad / kDegree), formatNumber(s.feature_error)};
    for (const auto& c : s.corners_px) row.push_back(formatNumber(c.x())), row.push_back(formatNumber(c.y()));
    for (int i = 0; i < 6; ++i) row.push_back(formatNumber(s.twist(i)));
    t.rows.push_back(row);
  }
  writeCsv(path, t);
}

}  // namespace invjac
