#include "invjac/track/model.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace invjac {
namespace {
constexpr double kMaxTemplatePixels = 16e6;  // 4096 x 4096
constexpr std::size_t kMaxCascadeLevels = 16;
}  // namespace

void TrackerLearnOptions::validate() const {
  if (points < 9) throw std::invalid_argument("TrackerLearnOptions::points must be at least 9, got " + std::to_string(points));
  if (ranges.empty()) throw std::invalid_argument("TrackerLearnOptions::ranges: at least one cascade range is needed");
  // Each level is a learning of its own: 900 of them would take hours before the first frame.
  if (ranges.size() > kMaxCascadeLevels)
    throw std::invalid_argument("TrackerLearnOptions::ranges: at most " + std::to_string(kMaxCascadeLevels) +
                                " cascade levels, got " + std::to_string(ranges.size()));
  for (double r : ranges)
    if (!(r > 0 && r < 1))
      throw std::invalid_argument("TrackerLearnOptions::ranges: cascade ranges must lie in (0, 1) of the template size");
  // Each level corrects what the one before leaves: coarse to fine.
  for (std::size_t i = 1; i < ranges.size(); ++i)
    if (!(ranges[i] < ranges[i - 1])) {
      std::ostringstream os;
      for (std::size_t k = 0; k < ranges.size(); ++k) os << (k ? "," : "") << ranges[k];
      throw std::invalid_argument("TrackerLearnOptions::ranges: cascade ranges go coarse to fine, each smaller than the one "
                                  "before; got " + os.str());
    }
  if (samples_per_level < 0)
    throw std::invalid_argument("TrackerLearnOptions::samples_per_level must be >= 0, got " + std::to_string(samples_per_level));
  // Fewer perturbations than twice the parameters cannot determine them
  // (dX would be rank-deficient whatever the texture).
  const int parameters = warp == WarpType::Pose ? 6 : 8;
  if (samples_per_level > 0 && samples_per_level < 2 * parameters)
    throw std::invalid_argument("TrackerLearnOptions::samples_per_level: " + std::to_string(samples_per_level) +
                                " learning samples per level cannot determine the " + std::to_string(parameters) +
                                " parameters of the " + toString(warp) + " warp; at least " +
                                std::to_string(2 * parameters) + " are needed");
  // Learning holds a points x samples matrix of doubles: refuse sizes that
  // would exhaust memory instead of dying in the allocator.
  const double samples = samples_per_level > 0 ? samples_per_level : 3.0 * points;
  const double gb = 8.0 * points * samples / 1e9;
  if (gb > 2.0) {
    std::ostringstream os;
    os << "TrackerLearnOptions::points x TrackerLearnOptions::samples_per_level: " << points << " points x " << samples << " samples per level would need " << gb
       << " GB to learn (limit 2 GB); lower TrackerLearnOptions::points or TrackerLearnOptions::samples_per_level";
    throw std::invalid_argument(os.str());
  }
  if (threads < 0 || threads > 1024)
    throw std::invalid_argument("TrackerLearnOptions::threads must be in [0, 1024] (0: all cores), got " +
                                std::to_string(threads));
  if (!(relative_ridge >= 0 && std::isfinite(relative_ridge)))
    throw std::invalid_argument("TrackerLearnOptions::relative_ridge must be finite and >= 0");
  if (template_width < 0 || template_height < 0)
    throw std::invalid_argument("TrackerLearnOptions::template_width, template_height: negative template size");
  // A model file can claim any template size: refuse one that cannot fit
  // before the tracker allocates its images.
  const double template_px = static_cast<double>(template_width) * static_cast<double>(template_height);
  if (template_px > kMaxTemplatePixels) {
    std::ostringstream os;
    os << "TrackerLearnOptions::template_width, template_height: a " << template_width << "x" << template_height
       << " template would need " << template_px * 4.0 / 1e9 << " GB per image (limit " << kMaxTemplatePixels / 1e6
       << " Mpx)";
    throw std::invalid_argument(os.str());
  }
  if (max_template_side < 8) throw std::invalid_argument("TrackerLearnOptions::max_template_side must be at least 8");
  if (warp == WarpType::Pose) {
    camera.validate();
    if (!(target_width_m > 0 && target_height_m > 0 && std::isfinite(target_width_m) && std::isfinite(target_height_m)))
      throw std::invalid_argument(
          "TrackerLearnOptions::target_width_m, target_height_m: the pose warp needs the target size in metres");
  }
}

std::unique_ptr<WarpModel> TrackerModel::makeWarp() const {
  const double w = config.template_width, h = config.template_height;
  if (config.warp == WarpType::Pose)
    return std::make_unique<PoseWarp>(w, h, config.camera, config.target_width_m, config.target_height_m);
  return std::make_unique<HomographyWarp>(w, h);
}

int TrackerModel::parameters() const { return makeWarp()->dimension(); }

WarpState TrackerModel::referenceState() const {
  if (config.warp == WarpType::Pose) {
    const PoseWarp warp(config.template_width, config.template_height, config.camera, config.target_width_m,
                        config.target_height_m);
    return warp.fromPose(reference_pose);
  }
  return WarpState{};
}

}  // namespace invjac
