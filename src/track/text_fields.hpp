#pragma once
// Private: the fields of a line of numbers as people and other tools write
// them (corner files, benchmark annotations), whatever separates them:
// commas, semicolons or blanks.
#include <cctype>
#include <string>
#include <vector>

namespace invjac {

inline std::vector<std::string> textFields(const std::string& text) {
  std::vector<std::string> fields;
  std::string token;
  for (char c : text + " ") {
    if (c == ',' || c == ';' || std::isspace(static_cast<unsigned char>(c))) {
      if (!token.empty()) fields.push_back(token);
      token.clear();
    } else {
      token += c;
    }
  }
  return fields;
}

}  // namespace invjac
