#pragma once
// Image files read as cv::imread reads them, with what imread lacks for
// input nobody vouches for: a FIFO or a device is refused instead of
// blocking the read, and a header claiming more than kMaxImagePixels
// (a 60000 x 60000 PNG is 3.6 Gpx) is refused before anything is decoded
// or allocated, instead of dying in OpenCV's assertion or the allocator.
#include <opencv2/core.hpp>
#include <optional>
#include <string>

namespace invjac {

// The largest frame or texture invjac reads (8192 x 8192).
constexpr double kMaxImagePixels = 64e6;

// The image (cv::imread's `flags`), or an empty Mat when the bytes do not
// decode (corrupt, truncated, not an image). Throws std::runtime_error
// naming the file when it is missing, not a regular file, or its header
// claims more than kMaxImagePixels.
cv::Mat readImageFile(const std::string& path, int flags);

// Width x height as a PNG, JPEG, BMP or PNM header states it; nullopt for
// other formats or a header too short to say.
std::optional<cv::Size> imageHeaderSize(const std::string& bytes);

}  // namespace invjac
