#pragma once
// Track files (docs/design.md): CSV `frame,x0,y0,x1,y1,x2,y2,x3,y3,status`, status
// `ok` or `lost`, and for a pose track the columns
// `tx,ty,tz,ux,uy,uz,reprojection_px` after them (cMo from the corners). The
// reader also accepts ground-truth files (same columns without status), so
// all load through readCornerTrack.
#include <optional>
#include <string>
#include <vector>

#include "invjac/geometry/pose.hpp"
#include "invjac/track/homography.hpp"

namespace invjac {

struct TrackRow {
  int frame = 0;
  Corners corners;
  bool ok = true;
  // Pose track only: the target's pose from the corners (metres, theta-u
  // radians) and the corners' reprojection RMS (px); empty fields when the
  // frame has none.
  std::optional<Pose> cMo;
  double reprojection_px = 0;
};

// CSV text of a track (shortest round-trip numbers, header included); a lost
// row with non-finite corners is written with empty corner fields.
std::string formatTrackCsv(const std::vector<TrackRow>& rows);

// Writes atomically (writeTextAtomic): an interrupted write leaves the previous file.
void writeTrackCsv(const std::string& path, const std::vector<TrackRow>& rows);

// Reads a track or ground-truth CSV. Throws std::runtime_error naming the
// file and row for a missing file, a bad header, a wrong column count, a
// value that is not a finite number, or a frame number repeated or smaller
// than the previous row's. Rows without status are `ok`; a lost
// row may have empty corners, read back as NaN (no estimate).
std::vector<TrackRow> readCornerTrack(const std::string& path);

}  // namespace invjac
