#pragma once
// What a sequence folder (scene/sequence.hpp) given as a tracking input
// stands in for when the command line leaves it out: its ground truth, the
// initial corners from that ground truth's frame 0, its camera and the size
// of its target. Each is looked up only when asked for, so a file the run
// does not need (target.json for a homography) cannot make it fail.
#include <array>
#include <optional>
#include <string>
#include <vector>

#include "invjac/geometry/corners.hpp"
#include "invjac/track/track_file.hpp"

namespace invjac {

// folder/groundtruth.csv when folder is a sequence folder that has one, else "".
std::string sequenceGroundTruthPath(const std::string& folder);

// The corners of frame `frame` (the first tracked one) when the track has
// that frame with finite corners.
std::optional<Corners> firstFrameCorners(const std::vector<TrackRow>& track, int frame = 0);

// folder/camera.json ("" when folder is ""); a sequence folder requires it.
std::string sequenceCameraPath(const std::string& folder);

// Width and height in metres of folder/target.json, when there is one.
std::optional<std::array<double, 2>> sequenceTargetSize(const std::string& folder);

}  // namespace invjac
