#include "invjac/track/model.hpp"

#include <cmath>
#include <stdexcept>

namespace invjac {

void LearnConfig::validate() const {
  if (points < 9) throw std::invalid_argument("tracker: points must be at least 9, got " + std::to_string(points));
  if (ranges.empty()) throw std::invalid_argument("tracker: at least one cascade range is needed");
  for (double r : ranges)
    if (!(r > 0 && r < 1)) throw std::invalid_argument("tracker: cascade ranges must lie in (0, 1) of the template size");
  if (samples_per_level < 0) throw std::invalid_argument("tracker: samples_per_level must be >= 0");
  if (!(relative_ridge >= 0 && std::isfinite(relative_ridge)))
    throw std::invalid_argument("tracker: relative_ridge must be finite and >= 0");
  if (template_width < 0 || template_height < 0) throw std::invalid_argument("tracker: negative template size");
  if (max_template_side < 8) throw std::invalid_argument("tracker: max_template_side must be at least 8");
  if (warp == WarpType::Pose) {
    camera.validate();
    if (!(target_width_m > 0 && target_height_m > 0 && std::isfinite(target_width_m) && std::isfinite(target_height_m)))
      throw std::invalid_argument("tracker: the pose warp needs the target size in metres (--target-size W_M,H_M)");
  }
}

std::unique_ptr<WarpModel> TrackerModel::makeWarp() const {
  const double w = config.template_width, h = config.template_height;
  if (config.warp == WarpType::Pose)
    return std::make_unique<PoseWarp>(w, h, config.camera, config.target_width_m, config.target_height_m);
  return std::make_unique<HomographyWarp>(w, h);
}

WarpState TrackerModel::referenceState() const {
  if (config.warp == WarpType::Pose) {
    const PoseWarp warp(config.template_width, config.template_height, config.camera, config.target_width_m,
                        config.target_height_m);
    return warp.fromPose(reference_pose);
  }
  return WarpState{};
}

}  // namespace invjac
