#include "invjac/track/sequence_defaults.hpp"

#include <filesystem>

#include "invjac/scene/target_io.hpp"

namespace fs = std::filesystem;

namespace invjac {

std::string sequenceGroundTruthPath(const std::string& folder) {
  if (folder.empty()) return "";
  const fs::path p = fs::path(folder) / "groundtruth.csv";
  return fs::exists(p) ? p.string() : "";
}

std::optional<Corners> firstFrameCorners(const std::vector<TrackRow>& track, int frame) {
  for (const TrackRow& r : track)
    if (r.frame == frame) {
      for (const auto& p : r.corners)
        if (!p.allFinite()) return std::nullopt;
      return r.corners;
    }
  return std::nullopt;
}

std::string sequenceCameraPath(const std::string& folder) {
  return folder.empty() ? "" : (fs::path(folder) / "camera.json").string();
}

std::optional<std::array<double, 2>> sequenceTargetSize(const std::string& folder) {
  if (folder.empty() || !fs::exists(fs::path(folder) / "target.json")) return std::nullopt;
  const PlanarTarget t = loadTargetJson((fs::path(folder) / "target.json").string());
  return std::array<double, 2>{t.widthMetres(), t.heightMetres()};
}

}  // namespace invjac
