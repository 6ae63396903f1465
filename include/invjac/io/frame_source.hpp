#pragma once
// Frames for the tracker from any of the sources invjac-track accepts: a
// video file, an image pattern (frames/%04d.png), a sequence folder
// (docs/design.md: SRC/frames/0000.png, ...) or a camera index ("0").
#include <memory>
#include <opencv2/core.hpp>
#include <opencv2/videoio.hpp>
#include <string>

#include "invjac/core/output_path.hpp"
#include "invjac/io/gray_scale.hpp"

namespace invjac {

class FrameSource {
 public:
  // Throws std::runtime_error naming the source when it cannot be opened or
  // holds no frame. `start_frame` >= 0 starts at that frame number (the
  // image numbered so for patterns and sequence folders; videos and cameras
  // skip that many frames); -1 starts at the source's first frame (0 or 1
  // for a pattern, whichever exists).
  explicit FrameSource(const std::string& spec, int start_frame = -1);

  enum class Status { Frame, Unreadable, End };
  // Next frame as 8-bit gray: colour is converted, 16-bit frames scaled
  // from 0..65535, float frames from [0, 1] (or from the first frame's
  // min..max when they do not lie in it). Unreadable: a numbered image exists but cannot
  // be decoded (corrupt or truncated file); `gray` is emptied, the index
  // advances past it and unreadableReason() says why, so a tracker can report
  // the frame lost and go on. End: no more frames (for videos and cameras
  // this includes a stream that stops delivering or cannot decode further).
  // Throws std::runtime_error naming the frame for a frame whose size,
  // depth or channel count differs from the first's.
  Status next(cv::Mat& gray);
  const std::string& unreadableReason() const { return unreadable_; }
  // Next frame as 8-bit gray; false at the end. Throws std::runtime_error
  // for an unreadable frame (strict readers: dataset checks, benchmarks).
  bool read(cv::Mat& gray);
  // Number of the frame read last: the file's number for an image pattern
  // or a sequence folder (img_0001.png is 1), the position in the stream
  // from 0 for videos and cameras.
  int index() const { return index_; }
  // Number of the first frame next() delivers.
  int firstIndex() const { return first_number_; }
  cv::Size size() const { return size_; }

  // The sequence folder this source came from ("" otherwise): callers look
  // there for groundtruth.csv and camera.json.
  const std::string& sequenceFolder() const { return folder_; }
  const std::string& description() const { return description_; }
  // Frames per second of a video or camera as its container reports it; 0
  // when unknown (image patterns and sequence folders have none).
  double fps() const;
  // Number of frames from the first one next() delivers to the end: the
  // consecutive numbered images of a pattern or sequence folder (counted
  // once, on the first call), a video's frame count as its container
  // reports it less the skipped start frames; -1 when unknown (a camera, a
  // video without a frame count).
  int frameCount() const;

  // True when `path` is a sequence folder (a directory with frames/).
  static bool isSequenceFolder(const std::string& path);

  // What a source `spec` reads, for the output checks made before any work:
  // a sequence folder's frames folder and every file in it, every frame of
  // an image pattern, a video file (or a device); a camera index, nothing.
  // `what` names the source in the messages ("input", "--real").
  static void addInputs(OutputPlan& plan, const std::string& what, const std::string& spec);

 private:
  Status nextImage(cv::Mat& frame);  // image pattern: the next numbered file, End when missing
  Status nextRaw(cv::Mat& frame);
  void toGray(const cv::Mat& frame, cv::Mat& gray) const;
  void fixScale(const cv::Mat& first);

  cv::VideoCapture capture_;
  std::string pattern_;  // printf-style pattern of numbered image files ("" for videos and cameras)
  int next_number_ = 0;
  int number_ = -1;        // of the frame read last by nextRaw
  int first_number_ = 0;
  int skipped_ = 0;        // start frames dropped from a video
  mutable int count_ = -2;  // frameCount(), -2: not counted yet
  int type_ = 0;           // OpenCV type of the first frame; later frames must match
  std::string first_type_name_;
  GrayScale scale_;     // to 8 bits, fixed by the first frame
  cv::Mat first_;       // read ahead at opening to fail early
  bool first_pending_ = false;
  int index_ = -1;
  cv::Size size_;       // of the first frame; later frames must match
  std::string folder_, description_, unreadable_;
};

}  // namespace invjac
