#include "invjac/io/frame_source.hpp"
#include "invjac/io/gray_scale.hpp"

#include <cmath>

#include <cctype>
#include <cmath>
#include <filesystem>
#include <limits>
#include <mutex>
#include <cstdio>
#include <cstdlib>
#include <opencv2/core/utils/logger.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio/registry.hpp>
#include <vector>
#include <stdexcept>

#include "invjac/io/image_file.hpp"

namespace invjac {

namespace fs = std::filesystem;

namespace {

// Expands the single %d / %0Nd of an image pattern (parsed here rather than
// handed to printf: the pattern comes from the command line).
std::string formatPattern(const std::string& pattern, int number) {
  const std::size_t pc = pattern.find('%');
  std::size_t end = pc + 1;
  bool zero = false;
  if (end < pattern.size() && pattern[end] == '0') {
    zero = true;
    ++end;
  }
  // The width is bounded before it is used: %0999999999d would ask for a
  // gigabyte-long file name (and overflow an int).
  constexpr int kMaxWidth = 32;
  int width = 0;
  while (end < pattern.size() && std::isdigit(static_cast<unsigned char>(pattern[end]))) {
    width = width * 10 + (pattern[end++] - '0');
    if (width > kMaxWidth)
      throw std::runtime_error("frame source: image pattern " + pattern + ": field width is above " +
                               std::to_string(kMaxWidth) + " digits");
  }
  if (pc == std::string::npos || end >= pattern.size() || pattern[end] != 'd' ||
      pattern.find('%', end + 1) != std::string::npos)
    throw std::runtime_error("frame source: image pattern " + pattern + " must contain one %d or %0Nd");
  std::string digits = std::to_string(number);
  if (static_cast<int>(digits.size()) < width) digits.insert(0, static_cast<std::size_t>(width) - digits.size(), zero ? '0' : ' ');
  return pattern.substr(0, pc) + digits + pattern.substr(end + 1);
}

// OpenCV's back-ends report a source they cannot open on stderr (GStreamer
// and V4L warnings for a camera index, FFmpeg's "moov atom not found" for a
// broken video) before the app's own error says the same: quiet while a
// source opens. A level the user set (OPENCV_LOG_LEVEL,
// OPENCV_FFMPEG_LOGLEVEL) is left alone.
class QuietOpening {
 public:
  QuietOpening() {
    static std::once_flag ffmpeg;
    // Read once, when OpenCV first loads FFmpeg: AV_LOG_FATAL (8) only.
    std::call_once(ffmpeg, [] { ::setenv("OPENCV_FFMPEG_LOGLEVEL", "8", 0); });
    if (!std::getenv("OPENCV_LOG_LEVEL")) {
      previous_ = cv::utils::logging::getLogLevel();
      if (previous_ > cv::utils::logging::LOG_LEVEL_ERROR) {
        cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_ERROR);
        restore_ = true;
      }
    }
  }
  ~QuietOpening() {
    if (restore_) cv::utils::logging::setLogLevel(previous_);
  }
  QuietOpening(const QuietOpening&) = delete;
  QuietOpening& operator=(const QuietOpening&) = delete;

 private:
  cv::utils::logging::LogLevel previous_ = cv::utils::logging::LOG_LEVEL_WARNING;
  bool restore_ = false;
};

}  // namespace

FrameSource::Status FrameSource::nextImage(cv::Mat& frame) {
  const std::string path = formatPattern(pattern_, next_number_);
  std::error_code ec;
  if (!fs::exists(path, ec)) return Status::End;
  number_ = next_number_++;
  try {
    frame = readImageFile(path, cv::IMREAD_UNCHANGED);
  } catch (const std::exception& e) {
    unreadable_ = std::string("frame source: ") + e.what();
    return Status::Unreadable;
  }
  if (frame.empty()) {
    unreadable_ = "frame source: cannot read image " + path + " (corrupt, truncated or not an image)";
    return Status::Unreadable;
  }
  return Status::Frame;
}

FrameSource::Status FrameSource::nextRaw(cv::Mat& frame) {
  if (!pattern_.empty()) return nextImage(frame);
  if (!capture_.read(frame) || frame.empty()) return Status::End;
  ++number_;
  return Status::Frame;
}

namespace {

std::string depthName(int depth) {
  switch (depth) {
    case CV_8U: return "8-bit";
    case CV_8S: return "8-bit signed";
    case CV_16U: return "16-bit";
    case CV_16S: return "16-bit signed";
    case CV_32S: return "32-bit integer";
    case CV_32F: return "32-bit float";
    case CV_64F: return "64-bit float";
    default: return "depth " + std::to_string(depth);
  }
}

std::string typeName(const cv::Mat& m) {
  return depthName(m.depth()) + " with " + std::to_string(m.channels()) + " channel" + (m.channels() == 1 ? "" : "s");
}

}  // namespace

void FrameSource::fixScale(const cv::Mat& first) {
  try {
    scale_ = GrayScale::forFirstFrame(first);
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error("frame source: " + std::string(e.what()) + " (" + description_ + ")");
  }
}

void FrameSource::toGray(const cv::Mat& frame, cv::Mat& gray) const {
  try {
    gray = scale_.apply(grayChannel(frame)).clone();
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error("frame source: frame " + std::to_string(number_) + " of " + description_ + " has " +
                             e.what());
  }
}

double FrameSource::fps() const {
  if (!pattern_.empty() || !capture_.isOpened()) return 0;
  const double f = capture_.get(cv::CAP_PROP_FPS);
  return std::isfinite(f) && f > 0 && f < 1000 ? f : 0;
}

void FrameSource::addInputs(OutputPlan& plan, const std::string& what, const std::string& spec) {
  std::error_code ec;
  if (isSequenceFolder(spec)) {
    plan.inputFolder(what + " sequence's frames folder", (fs::path(spec) / "frames").string());
    plan.inputTree(what + " sequence's", spec);
  } else if (spec.find('%') != std::string::npos) {
    plan.inputPattern(what + " image pattern", spec);
  } else if (!fs::is_directory(spec, ec)) {  // a folder that is no sequence: the constructor says so
    plan.input(what + " video", spec, true);
  }
}

int FrameSource::frameCount() const {
  if (count_ != -2) return count_;
  if (!pattern_.empty()) {
    std::error_code ec;
    int n = 0;
    while (first_number_ + n < std::numeric_limits<int>::max() &&
           fs::exists(formatPattern(pattern_, first_number_ + n), ec))
      ++n;
    count_ = n;
  } else {
    const double total = capture_.isOpened() ? capture_.get(cv::CAP_PROP_FRAME_COUNT) : 0;
    count_ = std::isfinite(total) && total >= 1 && total < 1e9 && total > skipped_
                 ? static_cast<int>(total) - skipped_
                 : -1;
  }
  return count_;
}

bool FrameSource::isSequenceFolder(const std::string& path) {
  std::error_code ec;
  return fs::is_directory(path, ec) && fs::is_directory(fs::path(path) / "frames", ec);
}

FrameSource::FrameSource(const std::string& spec, int start_frame) : description_(spec) {
  if (spec.empty()) throw std::runtime_error("frame source: the source name is empty");
  if (start_frame < -1) throw std::runtime_error("frame source: the start frame must be >= 0");
  const bool is_index = spec.find_first_not_of("0123456789") == std::string::npos;
  std::error_code ec;
  if (is_index && !fs::exists(spec, ec)) {
    if (spec.size() > 4)
      throw std::runtime_error("frame source: camera index " + spec + " is out of range (0 to 9999)");
    const QuietOpening quiet;
    capture_.open(std::stoi(spec));
    description_ = "camera " + spec;
  } else if (isSequenceFolder(spec)) {
    folder_ = spec;
    const fs::path pattern = fs::path(spec) / "frames" / "%04d.png";
    if (!fs::exists(fs::path(spec) / "frames" / "0000.png", ec))
      throw std::runtime_error("frame source: sequence folder " + spec + " has no frames/0000.png");
    pattern_ = pattern.string();
  } else if (spec.find('%') != std::string::npos) {
    pattern_ = spec;
    // Numbering starts at 0 or 1 (or at the start frame).
    if (start_frame >= 0) {
      next_number_ = start_frame;
      if (!fs::exists(formatPattern(pattern_, next_number_), ec))
        throw std::runtime_error("frame source: no image " + formatPattern(pattern_, next_number_) +
                                 " for the start frame " + std::to_string(start_frame) + " of " + spec);
    } else {
      if (!fs::exists(formatPattern(pattern_, 0), ec)) next_number_ = 1;
      if (!fs::exists(formatPattern(pattern_, next_number_), ec))
        throw std::runtime_error("frame source: no image matches " + spec + " (tried numbers 0 and 1)");
    }
  } else {
    const bool number_like = !spec.empty() && spec.find_first_not_of("+-0123456789.eE") == std::string::npos;
    if (number_like && !fs::exists(spec, ec))
      throw std::runtime_error("frame source: '" + spec +
                               "' is neither a file nor a camera index (a camera index is a non-negative integer)");
    if (!fs::exists(spec, ec)) throw std::runtime_error("frame source: " + spec + " does not exist");
    if (fs::is_directory(spec, ec))
      throw std::runtime_error("frame source: " + spec +
                               " is a directory but not a sequence folder (no frames/ inside); "
                               "use an image pattern such as DIR/%04d.png");
    // FFmpeg reads every video file format OpenCV does here; trying the
    // other back-ends on a file it rejects only adds noise (GStreamer
    // prints errors and leaks in its device probing).
    const QuietOpening quiet;
    if (cv::videoio_registry::hasBackend(cv::CAP_FFMPEG))
      capture_.open(spec, cv::CAP_FFMPEG);
    else
      capture_.open(spec);
  }
  if (pattern_.empty() && !capture_.isOpened()) throw std::runtime_error("frame source: cannot open " + description_);
  cv::Mat frame;
  if (!folder_.empty() && start_frame >= 0) {
    next_number_ = start_frame;
    if (!fs::exists(formatPattern(pattern_, next_number_), ec))
      throw std::runtime_error("frame source: sequence folder " + spec + " has no frame " + std::to_string(start_frame));
  }
  // Videos and cameras: the frames before the start are read and dropped.
  if (pattern_.empty())
    for (int i = 0; i < start_frame; ++i, ++skipped_)
      if (nextRaw(frame) == Status::End)
        throw std::runtime_error("frame source: " + description_ + " ends at frame " + std::to_string(i) +
                                 ", before the start frame " + std::to_string(start_frame));
  const Status st = nextRaw(frame);
  // The first frame fixes the geometry: without it there is nothing to track.
  if (st == Status::Unreadable) throw std::runtime_error(unreadable_);
  if (st == Status::End) throw std::runtime_error("frame source: " + description_ + " holds no frame");
  type_ = frame.type();
  first_type_name_ = typeName(frame);
  fixScale(frame);
  toGray(frame, first_);
  size_ = first_.size();
  first_number_ = number_;
  first_pending_ = true;
}

FrameSource::Status FrameSource::next(cv::Mat& gray) {
  if (first_pending_) {
    gray = first_;
    first_pending_ = false;
    first_.release();
    index_ = first_number_;
    return Status::Frame;
  }
  cv::Mat frame;
  const Status st = nextRaw(frame);
  if (st == Status::End) return st;
  index_ = number_;
  if (st == Status::Unreadable) {
    gray.release();
    return st;
  }
  if (frame.size() != size_)
    throw std::runtime_error("frame source: frame " + std::to_string(index_) + " of " + description_ + " is " +
                             std::to_string(frame.cols) + "x" + std::to_string(frame.rows) + ", the first frame is " +
                             std::to_string(size_.width) + "x" + std::to_string(size_.height));
  // A change of depth or channels would be scaled wrongly: refused like a size change.
  if (frame.type() != type_)
    throw std::runtime_error("frame source: frame " + std::to_string(index_) + " of " + description_ + " is " +
                             typeName(frame) + ", the first frame is " + first_type_name_);
  toGray(frame, gray);
  return Status::Frame;
}

bool FrameSource::read(cv::Mat& gray) {
  const Status st = next(gray);
  if (st == Status::Unreadable) throw std::runtime_error(unreadable_);
  return st == Status::Frame;
}

}  // namespace invjac
