#pragma once
// camera.json (docs/design.md): {"fx":…, "fy":…, "cx":…, "cy":…, "width":…, "height":…}.
// All six fields are required; width and height are integers; unknown fields
// are errors. Every error is a std::runtime_error naming the file (or the
// `context` given) and the field.
#include <string>

#include "invjac/geometry/camera.hpp"

namespace invjac {

PinholeCamera loadCameraJson(const std::string& path);
// Parses JSON text; `context` names its origin in error messages.
PinholeCamera parseCameraJson(const std::string& json_text, const std::string& context = "camera JSON");
std::string cameraToJson(const PinholeCamera& camera);  // one JSON object, no trailing newline
void saveCameraJson(const std::string& path, const PinholeCamera& camera);  // atomic

}  // namespace invjac
