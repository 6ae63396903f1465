#include "invjac/scene/target_io.hpp"

#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <stdexcept>

#include "invjac/core/atomic_file.hpp"
#include "invjac/io/plot.hpp"
#include "invjac/io/json.hpp"

namespace fs = std::filesystem;

namespace invjac {

TargetSpec parseTargetJson(const std::string& json_text, const std::string& context) {
  using namespace io;
  const nlohmann::json j = parseJsonObject(json_text, context);
  rejectUnknownFields(j, {"texture", "width_m", "height_m"}, context);
  TargetSpec spec;
  spec.texture = stringField(j, "texture", context);
  spec.width_m = numberField(j, "width_m", context);
  spec.height_m = numberField(j, "height_m", context);
  if (spec.texture.empty()) throw std::runtime_error(context + ": field 'texture' is empty");
  if (!(spec.width_m > 0) || !(spec.height_m > 0))
    throw std::runtime_error(context + ": width_m and height_m must be positive");
  return spec;
}

std::string targetToJson(const TargetSpec& spec) {
  nlohmann::ordered_json j;
  j["texture"] = spec.texture;
  j["width_m"] = spec.width_m;
  j["height_m"] = spec.height_m;
  return j.dump();
}

PlanarTarget loadTargetJson(const std::string& path) {
  const TargetSpec spec = parseTargetJson(readText(path), path);
  if (spec.texture == "builtin") return PlanarTarget::builtin(spec.width_m, spec.height_m);
  const fs::path texture = fs::path(path).parent_path() / spec.texture;
  if (!fs::exists(texture))
    throw std::runtime_error(path + ": texture file '" + texture.string() + "' does not exist");
  return PlanarTarget::fromImageFile(texture.string(), spec.width_m, spec.height_m);
}

void saveTargetJson(const std::string& dir, const PlanarTarget& target, const std::string& texture_file) {
  const fs::path d(dir);
  const std::string texture_path = (d / texture_file).string();
  saveImage(texture_path, target.texture());
  writeTextAtomic((d / "target.json").string(),
                  targetToJson({texture_file, target.widthMetres(), target.heightMetres()}) + "\n");
}

}  // namespace invjac
