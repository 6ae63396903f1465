// OpenCV's FileStorage calibration files (YAML, XML, JSON: camera_matrix and
// distortion_coefficients as opencv-matrix, as calibrateCamera users and
// OpenCV's calibration samples write them) and ROS camera_info YAML
// (camera_matrix.data, distortion_model, distortion_coefficients.data).
// Read with invjac's own readers into one tree: cv::FileStorage crashes on
// some truncated files, and a half-copied calibration must be an error.
#include <cmath>
#include <cstdlib>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "calibration_formats.hpp"
#include "invjac/io/json.hpp"
#include "io/xml.hpp"
#include "io/yaml.hpp"

namespace invjac::calibration_detail {

namespace {

using io::YamlNode;

YamlNode scalar(std::string text) {
  YamlNode n;
  n.kind = YamlNode::Kind::Scalar;
  n.scalar = std::move(text);
  return n;
}

// OpenCV's XML: an element with children is a map (its <_> children a
// sequence), one with text only a scalar (several numbers in it are split
// by numbers() below).
YamlNode fromXml(const io::XmlElement& e) {
  if (e.children.empty()) return scalar(e.trimmedText());
  YamlNode n;
  const bool seq = e.children.front().name == "_";
  n.kind = seq ? YamlNode::Kind::Sequence : YamlNode::Kind::Map;
  for (const io::XmlElement& c : e.children) {
    if (seq) n.items.push_back(fromXml(c));
    else n.fields.emplace_back(c.name, fromXml(c));
  }
  return n;
}

YamlNode fromJson(const nlohmann::json& j) {
  YamlNode n;
  if (j.is_object()) {
    n.kind = YamlNode::Kind::Map;
    for (auto it = j.begin(); it != j.end(); ++it) n.fields.emplace_back(it.key(), fromJson(*it));
  } else if (j.is_array()) {
    n.kind = YamlNode::Kind::Sequence;
    for (const auto& x : j) n.items.push_back(fromJson(x));
  } else if (j.is_string()) {
    n = scalar(j.get<std::string>());
  } else if (!j.is_null()) {
    n = scalar(j.dump());
  }
  return n;
}

// A field under one of its usual names.
const YamlNode* field(const YamlNode& root, std::initializer_list<const char*> names) {
  for (const char* n : names)
    if (const YamlNode* f = root.find(n)) return f;
  return nullptr;
}

double number(const std::string& text, const std::string& what, const std::string& context) {
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || end != text.c_str() + text.size())
    throw std::runtime_error(context + ": '" + what + "' holds '" + text + "', not a number");
  if (!std::isfinite(v)) throw std::runtime_error(context + ": '" + what + "' holds a non-finite number");
  return v;
}

// The numbers of a matrix: an opencv-matrix or a {rows, cols, data} map
// (both have data), a sequence, or a scalar of blank-separated numbers (XML).
std::vector<double> numbers(const YamlNode& node, const std::string& what, const std::string& context) {
  const YamlNode* data = node.kind == YamlNode::Kind::Map ? node.find("data") : &node;
  if (!data) throw std::runtime_error(context + ": '" + what + "' is not a matrix (no data)");
  std::vector<double> v;
  if (data->kind == YamlNode::Kind::Sequence) {
    for (const YamlNode& x : data->items) {
      if (x.kind != YamlNode::Kind::Scalar) throw std::runtime_error(context + ": '" + what + "' holds a non-number");
      v.push_back(number(x.scalar, what, context));
    }
  } else if (data->kind == YamlNode::Kind::Scalar) {
    std::istringstream in(data->scalar);
    std::string token;
    while (in >> token) v.push_back(number(token, what, context));
  } else {
    throw std::runtime_error(context + ": '" + what + "' is not a matrix");
  }
  if (node.kind == YamlNode::Kind::Map && node.find("rows") && node.find("cols")) {
    const double rows = number(node.find("rows")->scalar, what + ".rows", context);
    const double cols = number(node.find("cols")->scalar, what + ".cols", context);
    if (rows * cols != static_cast<double>(v.size()))
      throw std::runtime_error(context + ": '" + what + "' has " + std::to_string(v.size()) +
                               " numbers for its rows x cols");
  }
  return v;
}

int integer(const YamlNode& root, std::initializer_list<const char*> names, const std::string& context) {
  const YamlNode* n = field(root, names);
  if (!n) return 0;
  const std::string what = *names.begin();
  const double v = n->kind == YamlNode::Kind::Scalar ? number(n->scalar, what, context) : 0;
  if (!(v >= 1 && v <= 1e9 && v == std::floor(v)))
    throw std::runtime_error(context + ": '" + what + "' must be a positive integer");
  return static_cast<int>(v);
}

CalibratedCamera interpret(const YamlNode& root, const std::string& context, const CameraQuery& query) {
  if (root.kind != YamlNode::Kind::Map) throw std::runtime_error(context + ": expected a map of calibration fields");
  const YamlNode* k_node = field(root, {"camera_matrix", "cameraMatrix", "K"});
  if (!k_node) throw std::runtime_error(context + ": missing field 'camera_matrix'");
  const std::vector<double> K = numbers(*k_node, "camera_matrix", context);
  if (K.size() != 9) throw std::runtime_error(context + ": 'camera_matrix' must be 3x3");
  if (K[1] != 0 || K[3] != 0 || K[6] != 0 || K[7] != 0 || K[8] != 1)
    throw std::runtime_error(context + ": 'camera_matrix' must be [fx 0 cx; 0 fy cy; 0 0 1] (no skew)");

  // ROS names its model; OpenCV's files have only the coefficients.
  const YamlNode* model_node = root.find("distortion_model");
  const std::string model = model_node ? model_node->scalar : "";
  if (model_node && model != "plumb_bob" && model != "rational_polynomial")
    throw std::runtime_error(context + ": distortion_model '" + model +
                             "' is not supported (plumb_bob and rational_polynomial are)");
  std::vector<double> d;
  if (const YamlNode* d_node = field(root, {"distortion_coefficients", "dist_coeffs", "distCoeffs", "D"}))
    d = numbers(*d_node, "distortion_coefficients", context);
  if (model == "plumb_bob" && d.size() != 5)
    throw std::runtime_error(context + ": plumb_bob has 5 distortion coefficients, got " + std::to_string(d.size()));
  if (model == "rational_polynomial" && d.size() != 8)
    throw std::runtime_error(context + ": rational_polynomial has 8 distortion coefficients, got " +
                             std::to_string(d.size()));

  CalibratedCamera camera;
  camera.pinhole = sized(K[0], K[4], K[2], K[5], integer(root, {"image_width", "width"}, context),
                         integer(root, {"image_height", "height"}, context), query, context);
  if (!d.empty() && query.distortion) {
    try {
      camera.lens = LensDistortion::opencv(d);
    } catch (const std::invalid_argument& e) {
      throw std::runtime_error(context + ": " + e.what());
    }
  }
  return camera;
}

}  // namespace

CalibratedCamera readFileStorage(const std::string& text, const std::string& context, const CameraQuery& query) {
  const std::size_t first = text.find_first_not_of(" \t\r\n\xEF\xBB\xBF");
  if (first != std::string::npos && text[first] == '<') {
    const io::XmlElement root = io::parseXml(text, context);
    if (root.name != "opencv_storage") throw std::runtime_error(context + ": the XML root is not <opencv_storage>");
    return interpret(fromXml(root), context, query);
  }
  if (first != std::string::npos && text[first] == '{')
    return interpret(fromJson(io::parseJsonObject(text, context)), context, query);
  return interpret(io::parseYaml(text, context), context, query);
}

}  // namespace invjac::calibration_detail
