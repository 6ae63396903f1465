#include "invjac/geometry/camera_io.hpp"

#include <stdexcept>

#include "invjac/core/atomic_file.hpp"
#include "invjac/io/json.hpp"

namespace invjac {

PinholeCamera parseCameraJson(const std::string& json_text, const std::string& context) {
  using namespace io;
  const nlohmann::json j = parseJsonObject(json_text, context);
  rejectUnknownFields(j, {"fx", "fy", "cx", "cy", "width", "height"}, context);
  PinholeCamera cam(numberField(j, "fx", context), numberField(j, "fy", context), numberField(j, "cx", context),
                    numberField(j, "cy", context), integerField(j, "width", context),
                    integerField(j, "height", context));
  try {
    cam.validate();
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(context + ": " + e.what());
  }
  return cam;
}

PinholeCamera loadCameraJson(const std::string& path) { return parseCameraJson(readText(path), path); }

std::string cameraToJson(const PinholeCamera& c) {
  nlohmann::ordered_json j;
  j["fx"] = c.fx;
  j["fy"] = c.fy;
  j["cx"] = c.cx;
  j["cy"] = c.cy;
  j["width"] = c.width;
  j["height"] = c.height;
  return j.dump();
}

void saveCameraJson(const std::string& path, const PinholeCamera& camera) {
  camera.validate();
  writeTextAtomic(path, cameraToJson(camera) + "\n");
}

}  // namespace invjac
