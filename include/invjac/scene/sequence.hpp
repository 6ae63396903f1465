#pragma once
// Sequence folders (docs/design.md), what datasets/NAME/ holds:
//   frames/0000.png, 0001.png, …   8-bit gray frames
//   groundtruth.csv                frame,x0,y0,x1,y1,x2,y2,x3,y3 (corners TL, TR, BR, BL)
//   poses.csv                      frame,tx,ty,tz,ux,uy,uz (cMo, metres, theta-u radians)
//   camera.json, target.json + its texture, meta.json
//
// The reader requires frames/, camera.json and groundtruth.csv; poses.csv,
// target.json and meta.json are optional but validated when present. Row
// counts must match the frame count, frames must be numbered 0..N-1 without
// gaps. Errors are std::runtime_error naming the folder and the file.
#include <array>
#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "invjac/geometry/camera.hpp"
#include "invjac/geometry/pose.hpp"
#include "invjac/scene/target.hpp"
#include "invjac/scene/view.hpp"

namespace invjac {

// Name of frame i inside frames/: "0000.png" (at least 4 digits).
std::string frameFileName(std::size_t index);

class SequenceReader {
 public:
  explicit SequenceReader(const std::string& dir);  // reads and validates everything but the frames

  const std::string& directory() const { return dir_; }
  std::size_t size() const { return frame_paths_.size(); }
  const PinholeCamera& camera() const { return camera_; }
  const std::vector<Corners>& groundTruth() const { return corners_; }
  bool hasPoses() const { return !poses_.empty(); }
  const std::vector<Pose>& poses() const { return poses_; }   // empty without poses.csv
  bool hasTarget() const { return target_.has_value(); }
  const PlanarTarget& target() const;                         // throws without target.json
  const std::string& metaJson() const { return meta_json_; }  // raw text, empty without meta.json
  const std::string& framePath(std::size_t i) const { return frame_paths_.at(i); }

  // Frame i as CV_8UC1; throws naming the file if it cannot be read or its
  // size differs from the camera's.
  cv::Mat frame(std::size_t i) const;

 private:
  std::string dir_;
  std::vector<std::string> frame_paths_;
  PinholeCamera camera_;
  std::vector<Corners> corners_;
  std::vector<Pose> poses_;
  std::optional<PlanarTarget> target_;
  std::string meta_json_;
};

// Writes a sequence folder. Frames may be written in any order (and from
// several threads); finish() checks that frames 0..N-1 all exist and writes
// the CSV files and meta.json. Every file is written atomically.
class SequenceWriter {
 public:
  // Creates dir and dir/frames (fine if they exist), writes camera.json,
  // target.json and texture.png.
  SequenceWriter(const std::string& dir, const PinholeCamera& camera, const PlanarTarget& target);

  const std::string& directory() const { return dir_; }
  // A rerun into an existing folder: groundtruth.csv, poses.csv and
  // meta.json (written last, they mark the folder complete) and every frame
  // numbered `frames` or above would describe the old sequence, so they go
  // first; an interrupted or failed run then leaves no stale mixture.
  void removeStale(std::size_t frames) const;
  // Writes frames/NNNN.png (8-bit gray of the camera's size). Thread-safe for distinct indices.
  void writeFrame(std::size_t index, const cv::Mat& image) const;
  // groundtruth.csv, poses.csv (if poses is non-empty) and meta.json (if
  // non-empty: JSON text). corners.size() is the frame count.
  void finish(const std::vector<Corners>& corners, const std::vector<Pose>& poses,
              const std::string& meta_json) const;

 private:
  std::string dir_;
  PinholeCamera camera_;
};

// An output folder for a generator (invjac-make-dataset, -heldout), checked
// before any work: checkOutputDirectory, and an existing folder may hold
// only what the generators write (frames/NNNN.png, camera.json,
// target.json, texture.png, groundtruth.csv, poses.csv, meta.json; the
// hidden temporary files of an interrupted write), and a complete sequence
// in it must have been generated (its meta.json names invjac-make-dataset
// or invjac-make-heldout): a user's sequence is never replaced. Throws
// std::invalid_argument "<option> <dir>: ...".
void checkSequenceOutputFolder(const std::string& option, const std::string& dir);

// Ground-truth CSV alone (also what trackers compare against).
std::vector<Corners> readGroundTruthCsv(const std::string& path);
void writeGroundTruthCsv(const std::string& path, const std::vector<Corners>& corners);
std::vector<Pose> readPosesCsv(const std::string& path);
void writePosesCsv(const std::string& path, const std::vector<Pose>& poses);

}  // namespace invjac
