#include "invjac/track/track_file.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "invjac/core/atomic_file.hpp"
#include "invjac/io/csv.hpp"

namespace invjac {
namespace {

const std::vector<std::string> kCornerColumns = {"frame", "x0", "y0", "x1", "y1", "x2", "y2", "x3", "y3"};
const std::vector<std::string> kPoseColumns = {"tx", "ty", "tz", "ux", "uy", "uz", "reprojection_px"};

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
  const CsvTable t = parseCsv(readText(path), path);
  const bool has_status = t.header.size() >= 10 && t.header[9] == "status";
  const bool has_pose = has_status && t.header.size() == 10 + kPoseColumns.size() &&
                        std::equal(kPoseColumns.begin(), kPoseColumns.end(), t.header.begin() + 10);
  if (!(t.header.size() == 9 || (has_status && (t.header.size() == 10 || has_pose))) ||
      !std::equal(kCornerColumns.begin(), kCornerColumns.end(), t.header.begin()))
    throw std::runtime_error(path + ": header must be frame,x0,y0,x1,y1,x2,y2,x3,y3[,status[,tx,ty,tz,ux,uy,uz,reprojection_px]]");
  std::vector<TrackRow> rows;
  rows.reserve(t.rows.size());
  for (std::size_t i = 0; i < t.rows.size(); ++i) {
    const std::vector<std::string>& f = t.rows[i];
    const std::string where = path + " row " + std::to_string(i + 1);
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
      for (std::size_t k = 0; k < 4; ++k)
        r.corners[k] = Eigen::Vector2d(parseNumber(f[1 + 2 * k], where + " " + t.header[1 + 2 * k]),
                                       parseNumber(f[2 + 2 * k], where + " " + t.header[2 + 2 * k]));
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
  }
  return rows;
}

}  // namespace invjac
