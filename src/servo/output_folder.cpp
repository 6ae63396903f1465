#include "invjac/servo/output_folder.hpp"

#include <filesystem>
#include <stdexcept>

#include "invjac/core/output_path.hpp"
#include "invjac/servo/registry.hpp"

namespace fs = std::filesystem;

namespace invjac {
namespace {

bool isViewName(const fs::path& name) {
  const std::string stem = name.stem().string();
  return name.extension() == ".png" && !stem.empty() && stem.find_first_not_of("0123456789") == std::string::npos;
}

// What invjac-servo writes in a method folder.
bool ours(const fs::path& entry) {
  const std::string name = entry.filename().string();
  std::error_code ec;
  if (name == "views" && fs::is_directory(entry, ec)) {
    for (const auto& v : fs::directory_iterator(entry, ec))
      if (!v.is_regular_file() || !isViewName(v.path().filename())) return false;
    return true;
  }
  return fs::is_regular_file(entry, ec) &&
         (name == "trajectory.csv" || name == "image_trajectories.png" || name == "errors.png");
}

}  // namespace

void checkServoOutputFolder(const std::string& dir) {
  checkOutputDirectory("--out", dir);
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return;
  for (const std::string& m : methodNames()) {
    const fs::path method = fs::path(dir) / m;
    if (!fs::exists(method, ec)) continue;
    if (!fs::is_directory(method, ec))
      throw std::invalid_argument("--out " + dir + ": " + method.string() + " is not a method folder");
    for (const auto& e : fs::directory_iterator(method, ec))
      if (!ours(e.path()))
        throw std::invalid_argument("--out " + dir + ": " + e.path().string() +
                                    " was not written by invjac-servo; give an empty or new folder");
  }
}

void clearServoOutputFolder(const std::string& dir) {
  checkServoOutputFolder(dir);
  std::error_code ec;
  fs::remove(fs::path(dir) / "summary.json", ec);
  for (const std::string& m : methodNames()) fs::remove_all(fs::path(dir) / m, ec);
}

}  // namespace invjac
