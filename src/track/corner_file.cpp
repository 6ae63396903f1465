#include "invjac/track/corner_file.hpp"

#include <cctype>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "invjac/core/atomic_file.hpp"
#include "invjac/track/homography.hpp"
#include "invjac/track/sequence_defaults.hpp"
#include "invjac/track/track_file.hpp"
#include "text_fields.hpp"

namespace invjac {
namespace {

std::string joined(const std::vector<std::string>& fields) {
  std::string text;
  for (const auto& f : fields) text += (text.empty() ? "" : ",") + f;
  return text;
}

}  // namespace

Corners parseCorners(const std::string& text) { return parseQuad(joined(textFields(text))); }

Corners readCornerFile(const std::string& path, const std::string& what) {
  std::string content;
  try {
    content = readText(path);  // never blocks (a FIFO is refused)
  } catch (const std::exception& e) {
    throw std::runtime_error(what + " " + path + ": " + e.what());
  }
  if (content.rfind("\xEF\xBB\xBF", 0) == 0) content.erase(0, 3);  // the byte-order mark spreadsheet programs write
  std::istringstream in(content);
  std::string line;
  while (std::getline(in, line) && textFields(line).empty()) {
  }
  std::vector<std::string> fields = textFields(line);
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
