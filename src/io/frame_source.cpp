#include "invjac/io/frame_source.hpp"

#include <cmath>

#include <cctype>
#include <filesystem>
#include <cstdio>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio/registry.hpp>
#include <vector>
#include <stdexcept>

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
  int width = 0;
  while (end < pattern.size() && std::isdigit(static_cast<unsigned char>(pattern[end])))
    width = width * 10 + (pattern[end++] - '0');
  if (pc == std::string::npos || end >= pattern.size() || pattern[end] != 'd' ||
      pattern.find('%', end + 1) != std::string::npos)
    throw std::runtime_error("frame source: image pattern " + pattern + " must contain one %d or %0Nd");
  std::string digits = std::to_string(number);
  if (static_cast<int>(digits.size()) < width) digits.insert(0, static_cast<std::size_t>(width) - digits.size(), zero ? '0' : ' ');
  return pattern.substr(0, pc) + digits + pattern.substr(end + 1);
}

}  // namespace

FrameSource::Status FrameSource::nextImage(cv::Mat& frame) {
  const std::string path = formatPattern(pattern_, next_number_);
  std::error_code ec;
  if (!fs::exists(path, ec)) return Status::End;
  ++next_number_;
  frame = cv::imread(path, cv::IMREAD_UNCHANGED);
  if (frame.empty()) {
    unreadable_ = "frame source: cannot read image " + path + " (corrupt, truncated or not an image)";
    return Status::Unreadable;
  }
  return Status::Frame;
}

FrameSource::Status FrameSource::nextRaw(cv::Mat& frame) {
  if (!pattern_.empty()) return nextImage(frame);
  return capture_.read(frame) && !frame.empty() ? Status::Frame : Status::End;
}

void FrameSource::toGray(const cv::Mat& frame, cv::Mat& gray) const {
  if (frame.channels() == 3)
    cv::cvtColor(frame, gray, cv::COLOR_BGR2GRAY);
  else if (frame.channels() == 4)
    cv::cvtColor(frame, gray, cv::COLOR_BGRA2GRAY);
  else
    gray = frame.clone();
  if (gray.depth() != CV_8U) gray.convertTo(gray, CV_8U);
}

double FrameSource::fps() const {
  if (!pattern_.empty() || !capture_.isOpened()) return 0;
  const double f = capture_.get(cv::CAP_PROP_FPS);
  return std::isfinite(f) && f > 0 && f < 1000 ? f : 0;
}

bool FrameSource::isSequenceFolder(const std::string& path) {
  std::error_code ec;
  return fs::is_directory(path, ec) && fs::is_directory(fs::path(path) / "frames", ec);
}

FrameSource::FrameSource(const std::string& spec) : description_(spec) {
  if (spec.empty()) throw std::runtime_error("frame source: empty --input");
  const bool is_index = spec.find_first_not_of("0123456789") == std::string::npos;
  std::error_code ec;
  if (is_index && !fs::exists(spec, ec)) {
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
    // Numbering starts at 0 or 1.
    if (!fs::exists(formatPattern(pattern_, 0), ec)) next_number_ = 1;
    if (!fs::exists(formatPattern(pattern_, next_number_), ec))
      throw std::runtime_error("frame source: no image matches " + spec + " (tried numbers 0 and 1)");
  } else {
    if (!fs::exists(spec, ec)) throw std::runtime_error("frame source: " + spec + " does not exist");
    if (fs::is_directory(spec, ec))
      throw std::runtime_error("frame source: " + spec +
                               " is a directory but not a sequence folder (no frames/ inside); "
                               "use an image pattern such as DIR/%04d.png");
    // FFmpeg reads every video file format OpenCV does here; trying the
    // other back-ends on a file it rejects only adds noise (GStreamer
    // prints errors and leaks in its device probing).
    if (cv::videoio_registry::hasBackend(cv::CAP_FFMPEG))
      capture_.open(spec, cv::CAP_FFMPEG);
    else
      capture_.open(spec);
  }
  if (pattern_.empty() && !capture_.isOpened()) throw std::runtime_error("frame source: cannot open " + description_);
  cv::Mat frame;
  const Status st = nextRaw(frame);
  // The first frame fixes the geometry: without it there is nothing to track.
  if (st == Status::Unreadable) throw std::runtime_error(unreadable_);
  if (st == Status::End) throw std::runtime_error("frame source: " + description_ + " holds no frame");
  toGray(frame, first_);
  size_ = first_.size();
  first_pending_ = true;
}

FrameSource::Status FrameSource::next(cv::Mat& gray) {
  if (first_pending_) {
    gray = first_;
    first_pending_ = false;
    first_.release();
    ++index_;
    return Status::Frame;
  }
  cv::Mat frame;
  const Status st = nextRaw(frame);
  if (st == Status::End) return st;
  ++index_;
  if (st == Status::Unreadable) {
    gray.release();
    return st;
  }
  if (frame.size() != size_)
    throw std::runtime_error("frame source: frame " + std::to_string(index_) + " of " + description_ + " is " +
                             std::to_string(frame.cols) + "x" + std::to_string(frame.rows) + ", the first frame is " +
                             std::to_string(size_.width) + "x" + std::to_string(size_.height));
  toGray(frame, gray);
  return Status::Frame;
}

bool FrameSource::read(cv::Mat& gray) {
  const Status st = next(gray);
  if (st == Status::Unreadable) throw std::runtime_error(unreadable_);
  return st == Status::Frame;
}

}  // namespace invjac
