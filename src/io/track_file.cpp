#include "invjac/io/track_file.hpp"

#include <cmath>
#include <iomanip>
#include <sstream>
#include <stdexcept>

#include "invjac/core/atomic_file.hpp"

namespace invjac {

namespace {

std::vector<std::string> splitCsv(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream ss(line);
  std::string item;
  while (std::getline(ss, item, ',')) {
    while (!item.empty() && (item.back() == '\r' || item.back() == ' ')) item.pop_back();
    while (!item.empty() && item.front() == ' ') item.erase(0, 1);
    out.push_back(item);
  }
  if (!line.empty() && line.back() == ',') out.emplace_back();
  return out;
}

}  // namespace

std::string formatTrackCsv(const std::vector<TrackRow>& rows) {
  std::ostringstream os;
  os << "frame,x0,y0,x1,y1,x2,y2,x3,y3,status\n" << std::setprecision(12);
  for (const TrackRow& r : rows) {
    os << r.frame;
    for (const auto& c : r.corners) os << ',' << c.x() << ',' << c.y();
    os << ',' << (r.ok ? "ok" : "lost") << '\n';
  }
  return os.str();
}

void writeTrackCsv(const std::string& path, const std::vector<TrackRow>& rows) {
  writeTextAtomic(path, formatTrackCsv(rows));
}

std::vector<TrackRow> readCornerTrack(const std::string& path) {
  const std::string text = readText(path);
  std::stringstream ss(text);
  std::string line;
  if (!std::getline(ss, line)) throw std::runtime_error(path + ": empty file (expected a header)");
  const auto header = splitCsv(line);
  const std::vector<std::string> expected = {"frame", "x0", "y0", "x1", "y1", "x2", "y2", "x3", "y3"};
  const bool has_status = header.size() == 10 && header[9] == "status";
  if (!(header.size() == 9 || has_status) || !std::equal(expected.begin(), expected.end(), header.begin()))
    throw std::runtime_error(path + ": header must be frame,x0,y0,x1,y1,x2,y2,x3,y3[,status], got \"" + line + "\"");
  std::vector<TrackRow> rows;
  int lineno = 1;
  while (std::getline(ss, line)) {
    ++lineno;
    if (line.empty() || line == "\r") continue;
    const auto f = splitCsv(line);
    const std::string where = path + ":" + std::to_string(lineno) + ": ";
    if (f.size() != header.size())
      throw std::runtime_error(where + "expected " + std::to_string(header.size()) + " columns, got " +
                               std::to_string(f.size()));
    TrackRow r;
    try {
      std::size_t used = 0;
      r.frame = std::stoi(f[0], &used);
      if (used != f[0].size()) throw std::invalid_argument("frame");
      for (std::size_t i = 0; i < 4; ++i) {
        const double x = std::stod(f[1 + 2 * i], &used);
        if (used != f[1 + 2 * i].size()) throw std::invalid_argument("x");
        const double y = std::stod(f[2 + 2 * i], &used);
        if (used != f[2 + 2 * i].size()) throw std::invalid_argument("y");
        r.corners[i] = Eigen::Vector2d(x, y);
      }
    } catch (const std::exception&) {
      throw std::runtime_error(where + "non-numeric value in \"" + line + "\"");
    }
    if (has_status) {
      if (f[9] != "ok" && f[9] != "lost") throw std::runtime_error(where + "status must be ok or lost, got " + f[9]);
      r.ok = f[9] == "ok";
    }
    rows.push_back(r);
  }
  return rows;
}

}  // namespace invjac
