#pragma once
// Library messages name the option they are about as a field,
// `Struct::field` (`TrackOptions::refine`, `TrackerLearnOptions::points`); each front
// shows its own name for it instead: a command-line flag (`--refine`), a
// Python keyword (`refine`).
#include <string>
#include <utility>
#include <vector>

namespace invjac {

// Pairs of a field's name and the front's name for it.
using FieldNames = std::vector<std::pair<std::string, std::string>>;

// `message` with every field of `names` replaced by the front's name (the
// longest field first, so `LossOptions::min_inliers` is not taken for a
// shorter field it starts with).
std::string renameFields(std::string message, const FieldNames& names);

}  // namespace invjac
