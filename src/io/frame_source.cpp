#include "invjac/io/frame_source.hpp"

#include <cctype>
#include <filesystem>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

namespace invjac {

namespace fs = std::filesystem;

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
    capture_.open(pattern.string(), cv::CAP_IMAGES);
  } else if (spec.find('%') != std::string::npos) {
    capture_.open(spec, cv::CAP_IMAGES);
  } else {
    if (!fs::exists(spec, ec)) throw std::runtime_error("frame source: " + spec + " does not exist");
    if (fs::is_directory(spec, ec))
      throw std::runtime_error("frame source: " + spec +
                               " is a directory but not a sequence folder (no frames/ inside); "
                               "use an image pattern such as DIR/%04d.png");
    capture_.open(spec);
  }
  if (!capture_.isOpened()) throw std::runtime_error("frame source: cannot open " + description_);
  cv::Mat frame;
  if (!capture_.read(frame) || frame.empty()) throw std::runtime_error("frame source: " + description_ + " holds no frame");
  if (frame.channels() == 3)
    cv::cvtColor(frame, first_, cv::COLOR_BGR2GRAY);
  else if (frame.channels() == 4)
    cv::cvtColor(frame, first_, cv::COLOR_BGRA2GRAY);
  else
    first_ = frame;
  if (first_.depth() != CV_8U) first_.convertTo(first_, CV_8U);
  first_pending_ = true;
}

bool FrameSource::read(cv::Mat& gray) {
  if (first_pending_) {
    gray = first_;
    first_pending_ = false;
    first_.release();
    ++index_;
    return true;
  }
  cv::Mat frame;
  if (!capture_.read(frame) || frame.empty()) return false;
  if (frame.channels() == 3)
    cv::cvtColor(frame, gray, cv::COLOR_BGR2GRAY);
  else if (frame.channels() == 4)
    cv::cvtColor(frame, gray, cv::COLOR_BGRA2GRAY);
  else
    gray = frame.clone();
  if (gray.depth() != CV_8U) gray.convertTo(gray, CV_8U);
  ++index_;
  return true;
}

}  // namespace invjac
