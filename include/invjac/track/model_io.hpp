#pragma once
// Saving and loading tracker models.
//
// Format (version 2, little-endian; docs/design.md, "Tracker model files"):
// the 8 bytes "INVJACTM", a uint32 version, a uint64 length and that many
// bytes of JSON describing the configuration (warp, layout, points,
// normalisation, ranges, template size, camera and target size for the pose
// warp, reference pose, learning seed and samples, and per level whether it
// stores a precision matrix), then the float32 payload: points (m x 2),
// reference features (m), raw reference gray levels (m), per level J⊕ (n x m,
// row-major), and the m x m precision matrix of each level that has one.
// The JSON also records the payload size, so a truncated file is detected
// before anything is used. Version 1 files (no precision matrices) are read
// too.
#include <string>

#include "invjac/track/model.hpp"

namespace invjac {

// Atomic write (writeAtomic). Throws std::runtime_error naming the path.
void saveTrackerModel(const std::string& path, const TrackerModel& model);

// Throws std::runtime_error naming the path and the problem: missing file,
// not a model, unsupported version, truncated or inconsistent contents.
TrackerModel loadTrackerModel(const std::string& path);

// The learning options a caller set explicitly (e.g. on the command line):
// with a loaded model, those must agree with how it was learned; the others
// simply take the model's values.
struct ExplicitLearnOptions {
  bool points = false, layout = false, normalize = false, ranges = false, samples = false, seed = false;
};

// What keeps a model from being used with what the caller asked for.
enum class ModelMismatch { None, Layout, Points, Normalize, Ranges, Samples, Seed, Warp, Camera, TargetSize };

struct ModelFit {
  ModelMismatch mismatch = ModelMismatch::None;
  std::string message;  // what differs, for people ("" when it fits)
  bool ok() const { return mismatch == ModelMismatch::None; }
};

// Whether `model` can be used with what the caller asked for: the same
// warp, for the pose warp the same camera and target size, and every option
// marked in `given` equal to the model's.
ModelFit checkModelFits(const TrackerModel& model, const TrackerLearnOptions& requested, const ExplicitLearnOptions& given = {});

}  // namespace invjac
