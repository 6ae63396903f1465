#pragma once
// Camera calibration files as calibration tools write them, recognised by
// their content (not their name; docs/design.md, "Camera files"):
//  - invjac's camera.json (camera_io.hpp): a pinhole camera;
//  - OpenCV FileStorage YAML, XML or JSON (cv::FileStorage, OpenCV's
//    calibration samples): camera_matrix, distortion_coefficients (4, 5, 8 or
//    12), image_width, image_height;
//  - ROS camera_info YAML (camera_calibration_parsers): camera_matrix.data,
//    distortion_model plumb_bob or rational_polynomial,
//    distortion_coefficients.data, image_width, image_height;
//  - ViSP's vpXmlParserCamera XML: <camera> elements (name, image_width,
//    image_height, <model> perspectiveProjWithoutDistortion (px, py, u0, v0)
//    or perspectiveProjWithDistortion (px, py, u0, v0, kud, kdu)).
// Every error is a std::runtime_error naming the file (or the context) and
// the field; a file of none of these formats gets a message naming them.
#include <string>

#include "invjac/geometry/lens.hpp"

namespace invjac {

// Which camera of a file, for formats that hold several (ViSP's), and the
// size of the frames it is for.
struct CameraQuery {
  // ViSP: the camera's <name> (""; the only camera of the frames' size).
  std::string name;
  // The frames' size (0: unknown). ViSP chooses a camera whose image size is
  // within 15 px of it, as vpXmlParserCamera does, and the camera then takes
  // the frames' size; files without an image size (OpenCV's size fields are
  // optional) take it too.
  int width = 0, height = 0;
  // The lens as the file gives it; false: the pinhole camera alone (ViSP's
  // perspectiveProjWithoutDistortion model when the camera has one: ViSP
  // fits its intrinsics apart).
  bool distortion = true;
};

CalibratedCamera loadCalibration(const std::string& path, const CameraQuery& query = {});
// `context` names the text's origin in error messages.
CalibratedCamera parseCalibration(const std::string& text, const std::string& context, const CameraQuery& query = {});
// The formats this reader knows, for messages.
std::string calibrationFormats();

}  // namespace invjac
