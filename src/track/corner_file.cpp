#include "invjac/track/corner_file.hpp"

#include <cctype>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "invjac/track/homography.hpp"
#include "invjac/track/sequence_defaults.hpp"
#include "invjac/track/track_file.hpp"

namespace invjac {
namespace {

// The fields of a line, whatever separates them (commas, semicolons, blanks).
std::vector<std::string> fieldsOf(const std::string& text) {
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

std::string joined(const std::vector<std::string>& fields) {
  std::string text;
  for (const auto& f : fields) text += (text.empty() ? "" : ",") + f;
  return text;
}

}  // namespace

Corners parseCorners(const std::string& text) { return parseQuad(joined(fieldsOf(text))); }

Corners readCornerFile(const std::string& path, const std::string& what) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(what + " " + path + ": cannot open the file");
  std::string line;
  while (std::getline(in, line) && fieldsOf(line).empty()) {
  }
  std::vector<std::string> fields = fieldsOf(line);
  if (fields.empty()) throw std::runtime_error(what + " " + path + ": no corners in the file");
  if (fields.front() == "frame") {
    const std::vector<TrackRow> rows = readCornerTrack(path);
    if (rows.empty()) throw std::runtime_error(what + " " + path + ": the track has no rows");
    if (const auto first = firstFrameCorners(rows)) return *first;
    return rows.front().corners;
  }
  // A headerless track row: frame, 8 numbers[, status].
  if (fields.size() == 10 && (fields[9] == "ok" || fields[9] == "lost")) fields.pop_back();
  if (fields.size() == 9) fields.erase(fields.begin());
  try {
    return parseQuad(joined(fields));
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(what + " " + path + ": " + e.what());
  }
}

}  // namespace invjac
