#pragma once
// Saving and loading tracker models.
//
// Format (version 1, little-endian): the 8 bytes "INVJACTM", a uint32
// version, a uint64 length and that many bytes of JSON describing the
// configuration (warp, layout, points, normalisation, ranges, template
// size, camera and target size for the pose warp, reference pose, learning
// seed and samples), then the float32 payload: points (m x 2), reference
// features (m), raw reference gray levels (m), and per level J⊕ (n x m,
// row-major). The JSON also records the payload size, so a truncated file
// is detected before anything is used.
#include <string>

#include "invjac/track/model.hpp"

namespace invjac {

// Atomic write (writeAtomic). Throws std::runtime_error naming the path.
void saveTrackerModel(const std::string& path, const TrackerModel& model);

// Throws std::runtime_error naming the path and the problem: missing file,
// not a model, unsupported version, truncated or inconsistent contents.
TrackerModel loadTrackerModel(const std::string& path);

// Why `model` cannot be used with what the caller asked for ("" when it
// can): a different warp, or for the pose warp a different camera or target
// size. Only fields that `requested` sets are compared (points < 0 skips).
std::string modelMismatch(const TrackerModel& model, const LearnConfig& requested);

}  // namespace invjac
