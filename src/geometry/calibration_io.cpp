#include "invjac/geometry/calibration_io.hpp"

#include <cctype>
#include <stdexcept>

#include "calibration_formats.hpp"
#include "invjac/core/atomic_file.hpp"
#include "invjac/geometry/camera_io.hpp"
#include "invjac/io/json.hpp"

namespace invjac {

namespace calibration_detail {

PinholeCamera sized(double fx, double fy, double cx, double cy, int width, int height, const CameraQuery& query,
                    const std::string& context) {
  if (width <= 0 || height <= 0) {
    if (query.width <= 0 || query.height <= 0)
      throw std::runtime_error(context + ": the file gives no image size (image_width, image_height)");
    width = query.width;
    height = query.height;
  }
  PinholeCamera camera(fx, fy, cx, cy, width, height);
  try {
    camera.validate();
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(context + ": " + e.what());
  }
  return camera;
}

}  // namespace calibration_detail

std::string calibrationFormats() {
  return "invjac camera.json, OpenCV FileStorage YAML/XML/JSON (camera_matrix, distortion_coefficients), ROS "
         "camera_info YAML (plumb_bob or rational_polynomial), ViSP XML (vpXmlParserCamera)";
}

CalibratedCamera parseCalibration(const std::string& text, const std::string& context, const CameraQuery& query) {
  using namespace calibration_detail;
  std::size_t b = text.compare(0, 3, "\xEF\xBB\xBF") == 0 ? 3 : 0;
  while (b < text.size() && std::isspace(static_cast<unsigned char>(text[b]))) ++b;
  const std::string head = text.substr(b, 4096);
  CalibratedCamera camera;
  if (head.rfind('{', 0) == 0) {
    // OpenCV writes JSON too; invjac's camera.json has no camera_matrix.
    const nlohmann::json j = io::parseJsonObject(text, context);
    if (j.contains("camera_matrix")) return readFileStorage(text, context, query);
    return CalibratedCamera(parseCameraJson(text, context));
  }
  if (head.rfind('<', 0) == 0) {
    if (head.find("<opencv_storage") != std::string::npos) return readFileStorage(text, context, query);
    return readVispXml(text, context, query);
  }
  // YAML: OpenCV's starts with its %YAML directive, ROS's has none.
  if (head.rfind("%YAML", 0) == 0 || head.find("camera_matrix") != std::string::npos)
    return readFileStorage(text, context, query);
  throw std::runtime_error(context + ": not a camera file of a known format (" + calibrationFormats() + ")");
}

CalibratedCamera loadCalibration(const std::string& path, const CameraQuery& query) {
  return parseCalibration(readText(path), path, query);
}

}  // namespace invjac
