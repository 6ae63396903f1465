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
    if (!fs::exists(method, ec)) {
      if (fs::is_symlink(fs::symlink_status(method, ec)))
        throw std::invalid_argument("--out " + dir + ": " + method.string() + " is a link to nothing");
      continue;
    }
    if (!fs::is_directory(method, ec))
      throw std::invalid_argument("--out " + dir + ": " + method.string() + " is not a method folder");
    for (const auto& e : fs::directory_iterator(method, ec))
      if (!ours(e.path()))
        throw std::invalid_argument("--out " + dir + ": " + e.path().string() +
                                    " was not written by invjac-servo; give an empty or new folder");
  }
}

void checkServoOutputs(const std::string& dir, const std::vector<std::string>& scenario_files) {
  checkServoOutputFolder(dir);
  OutputPlan plan;
  for (std::size_t i = 0; i < scenario_files.size(); ++i)
    plan.input(i == 0 ? "scenario (--scenario)" : "scenario's texture", scenario_files[i]);
  for (const char* f : {"summary.json", "study.csv", "study_rates.csv", "study.json", "success_tilt.png",
                        "success_roll.png"})
    plan.output("--out", (fs::path(dir) / f).string());
  for (const std::string& m : methodNames()) plan.outputFolder("--out", (fs::path(dir) / m).string());
  plan.check();
}

void clearServoMethodFolder(const std::string& method_dir) {
  std::error_code ec;
  if (!fs::is_symlink(fs::symlink_status(method_dir, ec))) {
    fs::remove_all(method_dir, ec);
    return;
  }
  // A link the user made (to a folder elsewhere) stays; what it holds of ours goes.
  for (const auto& e : fs::directory_iterator(method_dir, ec)) fs::remove_all(e.path(), ec);
}

void clearServoOutputFolder(const std::string& dir) {
  checkServoOutputFolder(dir);
  std::error_code ec;
  fs::remove(fs::path(dir) / "summary.json", ec);
  for (const std::string& m : methodNames()) clearServoMethodFolder((fs::path(dir) / m).string());
}

}  // namespace invjac
