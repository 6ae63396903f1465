#pragma once
// The YAML that configuration files use (OpenCV's FileStorage, ROS's
// camera_info): block mappings and sequences by indentation, flow sequences
// and mappings ([a, b], {k: v}, over several lines), plain and quoted
// scalars, comments, directives (%YAML), document markers and tags
// (!!opencv-matrix, which are dropped). No anchors, aliases or multi-line
// scalars. Errors are std::runtime_error naming the context and the line.
//
// The same tree holds OpenCV's other FileStorage formats once read
// (opencv_calibration.cpp): maps, sequences and text scalars.
#include <string>
#include <utility>
#include <vector>

namespace invjac::io {

struct YamlNode {
  enum class Kind { Null, Scalar, Sequence, Map };
  Kind kind = Kind::Null;
  std::string scalar;                                    // Scalar
  std::vector<YamlNode> items;                           // Sequence
  std::vector<std::pair<std::string, YamlNode>> fields;  // Map, in file order

  // The value of `key` in a map (nullptr: absent, or not a map).
  const YamlNode* find(const std::string& key) const;
};

YamlNode parseYaml(const std::string& text, const std::string& context);

}  // namespace invjac::io
