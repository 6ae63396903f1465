// cv::FileStorage calibration files: OpenCV's own layout (camera_matrix and
// distortion_coefficients as !!opencv-matrix, as calibrateCamera users and
// OpenCV's calibration samples write them) and ROS camera_info YAML
// (camera_matrix.data, distortion_model, distortion_coefficients.data).
#include <cmath>
#include <stdexcept>
#include <vector>

#include <opencv2/core.hpp>

#include "calibration_formats.hpp"

namespace invjac::calibration_detail {

namespace {

// A field under one of its usual names.
cv::FileNode field(const cv::FileStorage& fs, std::initializer_list<const char*> names) {
  for (const char* n : names) {
    cv::FileNode node = fs[n];
    if (!node.empty()) return node;
  }
  return {};
}

// The numbers of a matrix: an !!opencv-matrix or a {rows, cols, data} map
// (both have a data sequence), or a plain sequence.
std::vector<double> numbers(const cv::FileNode& node, const std::string& what, const std::string& context) {
  const cv::FileNode data = node.isMap() ? node["data"] : node;
  if (!data.isSeq()) throw std::runtime_error(context + ": '" + what + "' is not a matrix (no data sequence)");
  std::vector<double> v;
  for (const cv::FileNode& x : data) {
    if (!x.isReal() && !x.isInt()) throw std::runtime_error(context + ": '" + what + "' holds a non-number");
    v.push_back(x.real());
    if (!std::isfinite(v.back())) throw std::runtime_error(context + ": '" + what + "' holds a non-finite number");
  }
  if (node.isMap() && !node["rows"].empty() && !node["cols"].empty() &&
      static_cast<int>(node["rows"]) * static_cast<int>(node["cols"]) != static_cast<int>(v.size()))
    throw std::runtime_error(context + ": '" + what + "' has " + std::to_string(v.size()) +
                             " numbers for its rows x cols");
  return v;
}

int integer(const cv::FileStorage& fs, std::initializer_list<const char*> names, const std::string& context) {
  const cv::FileNode n = field(fs, names);
  if (n.empty()) return 0;
  if (!n.isInt() || static_cast<int>(n) <= 0)
    throw std::runtime_error(context + ": '" + std::string(*names.begin()) + "' must be a positive integer");
  return static_cast<int>(n);
}

}  // namespace

CalibratedCamera readFileStorage(const std::string& text, const std::string& context, const CameraQuery& query) {
  // OpenCV's YAML parser wants its directive, which ROS files do not have.
  const std::size_t first = text.find_first_not_of(" \t\r\n");
  const bool yaml = first != std::string::npos && text[first] != '<' && text[first] != '{';
  const std::string source = yaml && text.compare(first, 5, "%YAML") != 0 ? "%YAML:1.0\n" + text : text;
  cv::FileStorage fs;
  try {
    fs.open(source, cv::FileStorage::READ | cv::FileStorage::MEMORY);
  } catch (const cv::Exception& e) {
    throw std::runtime_error(context + ": malformed calibration file: " + e.err);
  }
  if (!fs.isOpened()) throw std::runtime_error(context + ": malformed calibration file");

  const cv::FileNode k_node = field(fs, {"camera_matrix", "cameraMatrix", "K"});
  if (k_node.empty()) throw std::runtime_error(context + ": missing field 'camera_matrix'");
  const std::vector<double> K = numbers(k_node, "camera_matrix", context);
  if (K.size() != 9) throw std::runtime_error(context + ": 'camera_matrix' must be 3x3");
  if (K[1] != 0 || K[3] != 0 || K[6] != 0 || K[7] != 0 || K[8] != 1)
    throw std::runtime_error(context + ": 'camera_matrix' must be [fx 0 cx; 0 fy cy; 0 0 1] (no skew)");

  // ROS names its model; OpenCV's files have only the coefficients.
  const cv::FileNode model_node = fs["distortion_model"];
  const std::string model = model_node.isString() ? static_cast<std::string>(model_node) : "";
  if (!model_node.empty() && model != "plumb_bob" && model != "rational_polynomial")
    throw std::runtime_error(context + ": distortion_model '" + model +
                             "' is not supported (plumb_bob and rational_polynomial are)");
  std::vector<double> d;
  const cv::FileNode d_node = field(fs, {"distortion_coefficients", "dist_coeffs", "distCoeffs", "D"});
  if (!d_node.empty()) d = numbers(d_node, "distortion_coefficients", context);
  if (model == "plumb_bob" && d.size() != 5)
    throw std::runtime_error(context + ": plumb_bob has 5 distortion coefficients, got " + std::to_string(d.size()));
  if (model == "rational_polynomial" && d.size() != 8)
    throw std::runtime_error(context + ": rational_polynomial has 8 distortion coefficients, got " +
                             std::to_string(d.size()));

  CalibratedCamera camera;
  camera.pinhole = sized(K[0], K[4], K[2], K[5], integer(fs, {"image_width", "width"}, context),
                         integer(fs, {"image_height", "height"}, context), query, context);
  if (!d.empty() && query.distortion) {
    try {
      camera.lens = LensDistortion::opencv(d);
    } catch (const std::invalid_argument& e) {
      throw std::runtime_error(context + ": " + e.what());
    }
  }
  return camera;
}

}  // namespace invjac::calibration_detail
