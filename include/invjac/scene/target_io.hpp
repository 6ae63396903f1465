#pragma once
// target.json (docs/design.md): {"texture": "texture.png", "width_m":…, "height_m":…},
// the texture path relative to the JSON file ("builtin" names the project's
// own texture). All three fields are required; unknown fields are errors.
#include <string>

#include "invjac/scene/target.hpp"

namespace invjac {

struct TargetSpec {
  std::string texture;  // as written in the file: relative path or "builtin"
  double width_m = 1.0;
  double height_m = 1.0;
};

TargetSpec parseTargetJson(const std::string& json_text, const std::string& context = "target JSON");
std::string targetToJson(const TargetSpec& spec);
// Reads target.json and its texture (resolved against the file's directory).
PlanarTarget loadTargetJson(const std::string& path);
// Writes `texture_file` (a name inside dir, e.g. "texture.png") and
// dir/target.json, both atomically.
void saveTargetJson(const std::string& dir, const PlanarTarget& target, const std::string& texture_file = "texture.png");

}  // namespace invjac
