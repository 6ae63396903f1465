#pragma once
// A small XML reader for configuration files (ViSP's camera files): elements,
// attributes, text, comments, processing instructions, a DOCTYPE without an
// internal subset, CDATA and the predefined and numeric entities. No
// namespaces, no validation. Errors are std::runtime_error naming the
// context and the line.
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace invjac::io {

struct XmlElement {
  std::string name;
  std::vector<std::pair<std::string, std::string>> attributes;
  std::string text;  // the character data directly inside, concatenated
  std::vector<XmlElement> children;

  // The first child of that name (nullptr: none).
  const XmlElement* child(const std::string& child_name) const;
  // `text` without the white space around it.
  std::string trimmedText() const;
};

// The document element of `text`.
XmlElement parseXml(const std::string& text, const std::string& context);

}  // namespace invjac::io
