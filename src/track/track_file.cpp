#include "invjac/track/track_file.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <stdexcept>
#include <utility>

#include "invjac/core/atomic_file.hpp"
#include "invjac/io/csv.hpp"

namespace invjac {
namespace {

const std::vector<std::string> kCornerColumns = {"frame", "x0", "y0", "x1", "y1", "x2", "y2", "x3", "y3"};
const std::vector<std::string> kPoseColumns = {"tx", "ty", "tz", "ux", "uy", "uz", "reprojection_px"};
constexpr double kMaxCornerPx = 1e6;

bool allFinite(const Corners& q) {
  for (const auto& p : q)
    if (!p.allFinite()) return false;
  return true;
}

}  // namespace

std::string formatTrackCsv(const std::vector<TrackRow>& rows) {
  CsvTable t{kCornerColumns, {}};
  t.header.push_back("status");
  const bool poses = std::any_of(rows.begin(), rows.end(), [](const TrackRow& r) { return r.cMo.has_value(); });
  if (poses) t.header.insert(t.header.end(), kPoseColumns.begin(), kPoseColumns.end());
  for (const TrackRow& r : rows) {
    std::vector<std::string> row{std::to_string(r.frame)};
    // A lost frame without a usable estimate is written with empty corners.
    const bool known = allFinite(r.corners);
    if (r.ok && !known) throw std::invalid_argument("track: frame " + std::to_string(r.frame) + " is ok but not finite");
    for (const auto& c : r.corners) {
      row.push_back(known ? formatNumber(c.x()) : "");
      row.push_back(known ? formatNumber(c.y()) : "");
    }
    row.push_back(r.ok ? "ok" : "lost");
    if (poses) {
      if (r.cMo) {
        const Eigen::Vector3d tr = r.cMo->translation(), u = r.cMo->thetaU();
        for (double v : {tr.x(), tr.y(), tr.z(), u.x(), u.y(), u.z(), r.reprojection_px}) row.push_back(formatNumber(v));
      } else {
        row.insert(row.end(), kPoseColumns.size(), "");
      }
    }
    t.rows.push_back(std::move(row));
  }
  return formatCsv(t);
}

void writeTrackCsv(const std::string& path, const std::vector<TrackRow>& rows) {
  writeTextAtomic(path, formatTrackCsv(rows));
}

std::vector<TrackRow> readCornerTrack(const std::string& path) {
  // Streamed row by row: a ground truth of millions of rows holds its rows,
  // never its text or a table of strings besides.
  std::vector<TrackRow> rows;
  bool checked = false, has_status = false, has_pose = false;
  // Reserved once from the first rows' length and the file's size: growing
  // by doubling would hold 1.5 times the rows at its peak.
  std::error_code ec;
  const auto file_bytes = static_cast<double>(std::filesystem::file_size(path, ec));
  double row_bytes = 0;
  const auto checkHeader = [&](const std::vector<std::string>& header) {
    has_status = header.size() >= 10 && header[9] == "status";
    has_pose = has_status && header.size() == 10 + kPoseColumns.size() &&
               std::equal(kPoseColumns.begin(), kPoseColumns.end(), header.begin() + 10);
    if (!(header.size() == 9 || (has_status && (header.size() == 10 || has_pose))) ||
        !std::equal(kCornerColumns.begin(), kCornerColumns.end(), header.begin()))
      throw std::runtime_error(path + ": header must be frame,x0,y0,x1,y1,x2,y2,x3,y3[,status[,tx,ty,tz,ux,uy,uz,reprojection_px]]");
    checked = true;
  };
  const auto header = forEachCsvRow(path, [&](const std::vector<std::string>& h, const std::vector<std::string>& f,
                                              std::size_t row) {
    if (!checked) checkHeader(h);
    if (row <= 1000) {
      for (const std::string& field : f) row_bytes += static_cast<double>(field.size()) + 1;
      if (row == 1000 && !ec) rows.reserve(static_cast<std::size_t>(1.05 * file_bytes / (row_bytes / 1000)));
    }
    const std::string where = path + " row " + std::to_string(row);
    TrackRow r;
    const long long frame = parseInteger(f[0], where + " frame");
    if (frame < 0 || frame > std::numeric_limits<int>::max())
      throw std::runtime_error(where + ": frame " + f[0] + " is out of range");
    r.frame = static_cast<int>(frame);
    // Rows are matched to frames by number: a repeated or out-of-order frame
    // would compare a frame with another's corners.
    if (!rows.empty() && r.frame <= rows.back().frame)
      throw std::runtime_error(where + ": frame " + std::to_string(r.frame) +
                               (r.frame == rows.back().frame ? " appears twice" : " comes after frame " + std::to_string(rows.back().frame)) +
                               " (rows must be in increasing frame order)");
    if (has_status) {
      if (f[9] != "ok" && f[9] != "lost") throw std::runtime_error(where + ": status must be ok or lost, got '" + f[9] + "'");
      r.ok = f[9] == "ok";
    }
    bool empty = true;
    for (std::size_t c = 1; c < 9; ++c) empty = empty && f[c].empty();
    if (empty && !r.ok) {
      const double nan = std::numeric_limits<double>::quiet_NaN();
      r.corners.fill(Eigen::Vector2d(nan, nan));
    } else {
      for (std::size_t k = 0; k < 4; ++k) {
        const double x = parseNumber(f[1 + 2 * k], where + " " + h[1 + 2 * k]);
        const double y = parseNumber(f[2 + 2 * k], where + " " + h[2 + 2 * k]);
        // A corner a million pixels off is no image position (and 1e308 overflows every distance).
        for (const auto& [v, c] : {std::pair<double, std::size_t>{x, 1 + 2 * k}, {y, 2 + 2 * k}})
          if (std::abs(v) > kMaxCornerPx)
            throw std::runtime_error(where + " " + h[c] + ": " + f[c] + " lies beyond " +
                                     std::to_string(static_cast<long long>(kMaxCornerPx)) + " px");
        r.corners[k] = Eigen::Vector2d(x, y);
      }
    }
    if (has_pose) {
      bool none = true;
      for (std::size_t c = 10; c < 17; ++c) none = none && f[c].empty();
      if (!none) {
        double v[7];
        for (std::size_t c = 0; c < 7; ++c) v[c] = parseNumber(f[10 + c], where + " " + kPoseColumns[c]);
        r.cMo = Pose::fromThetaU(Eigen::Vector3d(v[0], v[1], v[2]), Eigen::Vector3d(v[3], v[4], v[5]));
        r.reprojection_px = v[6];
      }
    }
    rows.push_back(r);
  });
  if (!checked) checkHeader(header);
  return rows;
}

}  // namespace invjac
