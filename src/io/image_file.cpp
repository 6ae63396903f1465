#include "invjac/io/image_file.hpp"

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <cstdint>
#include <opencv2/imgcodecs.hpp>
#include <stdexcept>
#include <vector>

#include "invjac/core/atomic_file.hpp"

namespace invjac {
namespace {

std::uint32_t bigEndian(const std::string& b, std::size_t at, int bytes) {
  std::uint32_t v = 0;
  for (int i = 0; i < bytes; ++i) v = (v << 8) | static_cast<unsigned char>(b[at + static_cast<std::size_t>(i)]);
  return v;
}

std::int64_t littleEndian32(const std::string& b, std::size_t at) {
  std::uint32_t v = 0;
  for (int i = 3; i >= 0; --i) v = (v << 8) | static_cast<unsigned char>(b[at + static_cast<std::size_t>(i)]);
  return static_cast<std::int32_t>(v);
}

cv::Size clampedSize(std::int64_t w, std::int64_t h) {
  // Beyond an int the size is absurd anyway: saturate so the limit refuses it.
  const auto c = [](std::int64_t v) { return static_cast<int>(std::min<std::int64_t>(std::abs(v), 1 << 30)); };
  return {c(w), c(h)};
}

// JPEG: the frame header (SOFn) of the first frame, after the markers before it.
std::optional<cv::Size> jpegSize(const std::string& b) {
  std::size_t at = 2;
  while (at + 9 < b.size()) {
    if (static_cast<unsigned char>(b[at]) != 0xFF) return std::nullopt;
    const unsigned marker = static_cast<unsigned char>(b[at + 1]);
    if (marker == 0xFF) {
      ++at;  // fill byte
      continue;
    }
    const bool sof = marker >= 0xC0 && marker <= 0xCF && marker != 0xC4 && marker != 0xC8 && marker != 0xCC;
    if (sof) return clampedSize(bigEndian(b, at + 7, 2), bigEndian(b, at + 5, 2));
    if (marker == 0xD8 || (marker >= 0xD0 && marker <= 0xD7) || marker == 0x01) {
      at += 2;
      continue;
    }
    at += 2 + bigEndian(b, at + 2, 2);
  }
  return std::nullopt;
}

// PNM: "P1".."P6", then width and height in ASCII, comments (#...) allowed.
std::optional<cv::Size> pnmSize(const std::string& b) {
  std::size_t at = 2;
  std::int64_t v[2] = {0, 0};
  for (std::int64_t& x : v) {
    while (at < b.size() && (std::isspace(static_cast<unsigned char>(b[at])) || b[at] == '#')) {
      if (b[at] == '#')
        while (at < b.size() && b[at] != '\n') ++at;
      else
        ++at;
    }
    if (at >= b.size() || !std::isdigit(static_cast<unsigned char>(b[at]))) return std::nullopt;
    for (int digits = 0; at < b.size() && std::isdigit(static_cast<unsigned char>(b[at])); ++at)
      if (++digits <= 12) x = x * 10 + (b[at] - '0');
  }
  return clampedSize(v[0], v[1]);
}

}  // namespace

std::optional<cv::Size> imageHeaderSize(const std::string& b) {
  if (b.size() >= 24 && b.compare(0, 8, "\x89PNG\r\n\x1a\n") == 0 && b.compare(12, 4, "IHDR") == 0)
    return clampedSize(bigEndian(b, 16, 4), bigEndian(b, 20, 4));
  if (b.size() >= 4 && static_cast<unsigned char>(b[0]) == 0xFF && static_cast<unsigned char>(b[1]) == 0xD8)
    return jpegSize(b);
  if (b.size() >= 26 && b[0] == 'B' && b[1] == 'M') return clampedSize(littleEndian32(b, 18), littleEndian32(b, 22));
  if (b.size() >= 3 && b[0] == 'P' && b[1] >= '1' && b[1] <= '6') return pnmSize(b);
  return std::nullopt;
}

cv::Mat readImageFile(const std::string& path, int flags) {
  const std::string bytes = readText(path);  // missing, a folder, a FIFO, a device: refused, never blocking
  if (const auto size = imageHeaderSize(bytes)) {
    const double pixels = static_cast<double>(size->width) * size->height;
    if (pixels > kMaxImagePixels)
      throw std::runtime_error("image " + path + " claims " + std::to_string(size->width) + "x" +
                               std::to_string(size->height) + " pixels, above the limit of " +
                               std::to_string(static_cast<int>(kMaxImagePixels / 1e6)) + " Mpx");
  }
  try {
    const cv::Mat buffer(1, static_cast<int>(bytes.size()), CV_8U, const_cast<char*>(bytes.data()));
    return bytes.empty() ? cv::Mat() : cv::imdecode(buffer, flags);
  } catch (const cv::Exception&) {
    return {};  // OpenCV's own limits and decoder errors: an unreadable image
  }
}

}  // namespace invjac
