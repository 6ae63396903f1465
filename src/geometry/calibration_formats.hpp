#pragma once
// The readers behind loadCalibration (calibration_io.hpp), one per family of
// formats; each throws std::runtime_error naming `context`.
#include <string>

#include "invjac/geometry/calibration_io.hpp"

namespace invjac::calibration_detail {

// cv::FileStorage text (YAML, XML or JSON): OpenCV's layout and ROS camera_info's.
CalibratedCamera readFileStorage(const std::string& text, const std::string& context, const CameraQuery& query);
// vpXmlParserCamera's XML.
CalibratedCamera readVispXml(const std::string& text, const std::string& context, const CameraQuery& query);

// The image size a file gives (0 x 0: none) checked against the query, and
// the camera completed with it.
PinholeCamera sized(double fx, double fy, double cx, double cy, int width, int height, const CameraQuery& query,
                    const std::string& context);

}  // namespace invjac::calibration_detail
