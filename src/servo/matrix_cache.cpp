#include "invjac/servo/matrix_cache.hpp"

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "hash.hpp"
#include "invjac/core/atomic_file.hpp"

namespace fs = std::filesystem;

namespace invjac {
namespace {
constexpr char kMagic[8] = {'I', 'J', 'M', 'A', 'T', '0', '0', '1'};
}

std::uint64_t fnv1a64(const void* data, std::size_t size, std::uint64_t seed) {
  const auto* p = static_cast<const unsigned char*>(data);
  std::uint64_t h = seed;
  for (std::size_t i = 0; i < size; ++i) {
    h ^= p[i];
    h *= 1099511628211ull;
  }
  return h;
}

std::uint64_t fnv1a64(const std::string& text) { return fnv1a64(text.data(), text.size()); }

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
  std::ifstream in(path(name, key), std::ios::binary);
  if (!in) return std::nullopt;
  char magic[8];
  std::uint64_t key_hash = 0, key_len = 0;
  std::int64_t rows = 0, cols = 0;
  in.read(magic, 8);
  in.read(reinterpret_cast<char*>(&key_hash), sizeof key_hash);
  in.read(reinterpret_cast<char*>(&key_len), sizeof key_len);
  if (!in || std::memcmp(magic, kMagic, 8) != 0 || key_len != key.size() || key_len > (1u << 20)) return std::nullopt;
  std::string stored(key_len, '\0');
  in.read(stored.data(), static_cast<std::streamsize>(key_len));
  in.read(reinterpret_cast<char*>(&rows), sizeof rows);
  in.read(reinterpret_cast<char*>(&cols), sizeof cols);
  // The full key is stored, so a hash collision is a miss, not a wrong matrix.
  if (!in || stored != key || rows < 0 || cols < 0 || rows * cols > (std::int64_t{1} << 28)) return std::nullopt;
  Eigen::MatrixXd M(rows, cols);
  in.read(reinterpret_cast<char*>(M.data()), static_cast<std::streamsize>(sizeof(double) * static_cast<std::size_t>(M.size())));
  if (!in || !M.allFinite()) return std::nullopt;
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
