#pragma once
// Overlay output of invjac-track: each frame with the tracked quadrilateral
// (green when ok, red when lost; the top edge thicker to show orientation),
// the ground truth in blue and a legend (frame number, status, colours),
// and, when the camera is known (OverlayGeometry), the target's pose axes
// (x red, y green, z blue, as cv::drawFrameAxes) and the quadrilateral's
// edges bent as the lens bends straight lines. Drawn on the frames as read,
// written to a video (by extension: .mp4, .avi, .mkv, .mov) or as
// DIR/NNNN.png. The video is written atomically (a temporary file beside it,
// renamed by finish()): a failed or killed run leaves the previous overlay as
// it was.
#include <memory>
#include <optional>
#include <opencv2/core.hpp>
#include <opencv2/videoio.hpp>
#include <string>

#include "invjac/core/atomic_file.hpp"
#include "invjac/geometry/lens.hpp"
#include "invjac/track/track_file.hpp"

namespace invjac {

// The camera and the target size: where the pose's axes go in the frame.
struct OverlayGeometry {
  CalibratedCamera camera;
  double width_m = 0, height_m = 0;
};

class OverlayWriter {
 public:
  // Throws std::runtime_error when the directory cannot be created; the
  // video writer is opened on the first frame (its size is needed) and a
  // failure to open it throws naming the file and the codec.
  // A frame directory is emptied of a previous run's frames (NNNN.png) and
  // marked as the writer's (.invjac-overlay).
  explicit OverlayWriter(const std::string& target, double fps = 30.0);
  ~OverlayWriter();
  void write(const cv::Mat& gray, const TrackRow& row, const TrackRow* gt);
  void setGeometry(const OverlayGeometry& geometry) { geometry_ = geometry; }
  // Closes the video and renames it over the target (nothing for frames).
  // Without it (an exception, a failed run) the temporary video is removed.
  void finish();

  // Checks a target before any work (throws std::invalid_argument "<option>
  // <target>: <reason>"): a video needs a known extension and a writable
  // directory; anything else is a frame directory, refused when it holds
  // files this writer did not write: anything but NNNN.png, and NNNN.png
  // without the marker file (.invjac-overlay) the writer leaves beside them.
  static void checkTarget(const std::string& option, const std::string& target);
  static bool isVideoPath(const std::string& target);
  bool isVideo() const { return video_; }

  // The frame with the quadrilaterals drawn (BGR); with a geometry, the
  // pose axes of a row with a pose and the edges through the lens.
  static cv::Mat draw(const cv::Mat& gray, const TrackRow& row, const TrackRow* gt,
                      const OverlayGeometry* geometry = nullptr);

 private:
  std::string target_;
  bool video_ = false;
  double fps_;
  cv::VideoWriter writer_;
  std::unique_ptr<AtomicFile> file_;  // the video's temporary file
  std::optional<OverlayGeometry> geometry_;
};

}  // namespace invjac
