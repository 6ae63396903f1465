#pragma once
// On-disk cache of learned matrices, so a second run of a scenario does not
// relearn. The key is a hash of a canonical text of everything that affects
// the result (camera, target texture and size, desired pose, layout,
// perturbation distribution, sample count, seed, format version).
#include <Eigen/Core>
#include <optional>
#include <string>

#include "invjac/geometry/camera.hpp"
#include "invjac/geometry/pose.hpp"
#include "invjac/scene/target.hpp"

namespace invjac {

// Canonical text of a camera, a target (texture hashed) and a pose.
std::string describe(const PinholeCamera& camera);
std::string describe(const PlanarTarget& target);
std::string describe(const Pose& pose);

// The default cache directory: $XDG_CACHE_HOME/invjac, else
// $HOME/.cache/invjac, else "" (no cache: nothing is written to the
// working directory behind the user's back).
std::string defaultCacheDirectory();

class MatrixCache {
 public:
  // Empty directory: a disabled cache (load misses, store does nothing).
  explicit MatrixCache(std::string directory);
  bool enabled() const { return !dir_.empty(); }
  // File of a key: DIR/<name>-<16 hex digits of the hash>.bin
  std::string path(const std::string& name, const std::string& key) const;
  // A missing file, one of an older format or for another key (a hash
  // collision) is a miss. A damaged one (truncated, sizes that do not fit
  // the file, a checksum that does not match, non-finite values) is a miss
  // with a warning on stderr; the caller learns again and store() replaces
  // it. Never an error, and nothing is allocated from unchecked sizes.
  // File: magic "IJMAT002", key hash, key length, key, rows, cols (64-bit),
  // the column-major doubles, then FNV-1a 64 of all the bytes before it.
  std::optional<Eigen::MatrixXd> load(const std::string& name, const std::string& key) const;
  // Writes atomically, creating the directory. A cache that cannot be
  // written (a file in the way, read-only, full) is not the run's failure:
  // prints one warning on stderr and returns false.
  bool store(const std::string& name, const std::string& key, const Eigen::MatrixXd& M) const;

 private:
  std::string dir_;
};

}  // namespace invjac
