#include "invjac/servo/matrix_cache.hpp"

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "core/hash.hpp"
#include "invjac/core/atomic_file.hpp"

namespace fs = std::filesystem;

namespace invjac {
namespace {

// Version 2 ends with a checksum of everything before it; version 1 files
// (no checksum) are misses, relearned and replaced.
constexpr char kMagic[8] = {'I', 'J', 'M', 'A', 'T', '0', '0', '2'};
constexpr char kMagicV1[8] = {'I', 'J', 'M', 'A', 'T', '0', '0', '1'};
constexpr std::int64_t kMaxEntries = std::int64_t{1} << 28;  // 2 GB of doubles

// What a damaged entry says on stderr before it is relearned.
void warnCorrupt(const std::string& file, const std::string& why) {
  std::fprintf(stderr, "invjac: warning: cache entry %s is damaged (%s); learning again and replacing it\n",
               file.c_str(), why.c_str());
}

template <typename T>
T readAt(const std::string& bytes, std::size_t offset) {
  T v{};
  std::memcpy(&v, bytes.data() + offset, sizeof v);
  return v;
}

}  // namespace

std::string describe(const PinholeCamera& c) {
  std::ostringstream s;
  s.precision(17);
  s << "camera(" << c.fx << "," << c.fy << "," << c.cx << "," << c.cy << "," << c.width << "," << c.height << ")";
  return s.str();
}

std::string describe(const PlanarTarget& t) {
  const cv::Mat& tex = t.texture();
  std::uint64_t h = 14695981039346656037ull;
  for (int r = 0; r < tex.rows; ++r) h = fnv1a64(tex.ptr(r), static_cast<std::size_t>(tex.cols) * tex.elemSize(), h);
  std::ostringstream s;
  s.precision(17);
  s << "target(" << tex.cols << "x" << tex.rows << ",hash=" << h << "," << t.widthMetres() << "," << t.heightMetres()
    << ")";
  return s.str();
}

std::string describe(const Pose& p) {
  std::ostringstream s;
  s.precision(17);
  s << "pose(";
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) s << p.rotation()(i, j) << ",";
  s << p.translation().x() << "," << p.translation().y() << "," << p.translation().z() << ")";
  return s.str();
}

std::string defaultCacheDirectory() {
  if (const char* x = std::getenv("XDG_CACHE_HOME"); x && *x) return (fs::path(x) / "invjac").string();
  if (const char* h = std::getenv("HOME"); h && *h) return (fs::path(h) / ".cache" / "invjac").string();
  return "";
}

MatrixCache::MatrixCache(std::string directory) : dir_(std::move(directory)) {}

std::string MatrixCache::path(const std::string& name, const std::string& key) const {
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(fnv1a64(key)));
  return (fs::path(dir_) / (name + "-" + hex + ".bin")).string();
}

std::optional<Eigen::MatrixXd> MatrixCache::load(const std::string& name, const std::string& key) const {
  if (!enabled()) return std::nullopt;
  const std::string file = path(name, key);
  std::error_code ec;
  if (!fs::exists(file, ec)) return std::nullopt;
  std::string bytes;
  try {
    bytes = readText(file);  // never blocks (a FIFO is refused)
  } catch (const std::exception& e) {
    warnCorrupt(file, e.what());
    return std::nullopt;
  }
  // Every size is checked against the file's own length before anything is
  // allocated from it, and the checksum before anything is used.
  constexpr std::size_t kFixed = 8 + 8 + 8 + 8 + 8 + 8;  // magic, key hash, key length, rows, cols, checksum
  if (bytes.size() >= 8 && std::memcmp(bytes.data(), kMagicV1, 8) == 0) return std::nullopt;  // older format
  if (bytes.size() < kFixed || std::memcmp(bytes.data(), kMagic, 8) != 0) {
    warnCorrupt(file, bytes.size() < kFixed ? "truncated" : "bad magic");
    return std::nullopt;
  }
  const auto key_len = readAt<std::uint64_t>(bytes, 16);
  if (key_len > bytes.size() - kFixed) {
    warnCorrupt(file, "key length " + std::to_string(key_len) + " beyond the file's " + std::to_string(bytes.size()) +
                          " bytes");
    return std::nullopt;
  }
  const std::size_t dims = 24 + static_cast<std::size_t>(key_len);
  const auto rows = readAt<std::int64_t>(bytes, dims), cols = readAt<std::int64_t>(bytes, dims + 8);
  const std::size_t payload = bytes.size() - kFixed - static_cast<std::size_t>(key_len);
  if (rows < 0 || cols < 0 || rows > kMaxEntries || cols > kMaxEntries || (rows > 0 && cols > kMaxEntries / rows) ||
      static_cast<std::size_t>(rows * cols) * sizeof(double) != payload) {
    warnCorrupt(file, "a " + std::to_string(rows) + " x " + std::to_string(cols) + " matrix does not fit its " +
                          std::to_string(payload) + " bytes");
    return std::nullopt;
  }
  const std::size_t body = bytes.size() - 8;
  if (readAt<std::uint64_t>(bytes, body) != fnv1a64(bytes.data(), body)) {
    warnCorrupt(file, "checksum mismatch");
    return std::nullopt;
  }
  // The full key is stored, so a hash collision is a miss, not a wrong matrix.
  if (bytes.compare(24, static_cast<std::size_t>(key_len), key) != 0 || key_len != key.size()) return std::nullopt;
  Eigen::MatrixXd M(rows, cols);
  std::memcpy(M.data(), bytes.data() + dims + 16, payload);
  if (!M.allFinite()) {
    warnCorrupt(file, "non-finite values");
    return std::nullopt;
  }
  return M;
}

bool MatrixCache::store(const std::string& name, const std::string& key, const Eigen::MatrixXd& M) const {
  if (!enabled()) return false;
  const std::string file = path(name, key);
  std::string bytes;
  const auto put = [&bytes](const void* p, std::size_t n) { bytes.append(static_cast<const char*>(p), n); };
  const std::uint64_t key_hash = fnv1a64(key), key_len = key.size();
  const std::int64_t rows = M.rows(), cols = M.cols();
  put(kMagic, 8);
  put(&key_hash, sizeof key_hash);
  put(&key_len, sizeof key_len);
  put(key.data(), key.size());
  put(&rows, sizeof rows);
  put(&cols, sizeof cols);
  put(M.data(), sizeof(double) * static_cast<std::size_t>(M.size()));
  const std::uint64_t checksum = fnv1a64(bytes.data(), bytes.size());
  put(&checksum, sizeof checksum);
  try {
    createDirectories(dir_, "cache directory");
    writeTextAtomic(file, bytes);
    return true;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "invjac: warning: the learned matrix is not cached (%s); the run goes on\n", e.what());
    return false;
  }
}

}  // namespace invjac
