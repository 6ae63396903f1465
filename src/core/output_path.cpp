#include "invjac/core/output_path.hpp"

#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <stdexcept>

#include "invjac/core/atomic_file.hpp"

namespace fs = std::filesystem;

namespace invjac {
namespace {

[[noreturn]] void refuse(const std::string& option, const std::string& path, const std::string& why) {
  throw std::invalid_argument(option + " " + (path.empty() ? "\"\"" : path) + ": " + why);
}

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

// access(2) rather than the mode bits: it knows about read-only file systems and ACLs.
void checkWritableDirectory(const std::string& option, const std::string& path, const fs::path& dir) {
  std::error_code ec;
  if (!fs::exists(dir, ec)) refuse(option, path, "directory '" + dir.string() + "' does not exist");
  if (!fs::is_directory(dir, ec)) refuse(option, path, "'" + dir.string() + "' is not a directory");
  if (::access(dir.c_str(), W_OK | X_OK) != 0)
    refuse(option, path, "directory '" + dir.string() + "' is not writable (" + std::strerror(errno) + ")");
}

bool within(const std::string& inner, const std::string& outer) {
  const fs::path i(inner), o(outer);
  auto it = i.begin();
  for (auto ot = o.begin(); ot != o.end(); ++ot, ++it)
    if (it == i.end() || *it != *ot) return false;
  return true;
}

}  // namespace

std::string resolvedPath(const std::string& path) {
  std::error_code ec;
  fs::path p = fs::weakly_canonical(fs::absolute(path, ec), ec);
  if (ec) p = fs::absolute(path).lexically_normal();
  std::string s = p.string();
  while (s.size() > 1 && s.back() == '/') s.pop_back();
  return s;
}

void checkOutputFile(const std::string& option, const std::string& path, const std::vector<std::string>& extensions) {
  if (path.empty()) refuse(option, path, "empty path");
  if (writesThrough(path)) return;
  std::error_code ec;
  const std::string target = followSymlinks(path);
  if (fs::is_directory(target, ec)) refuse(option, path, "is a directory");
  if (!target.empty() && target.back() == '/') refuse(option, path, "names a directory, expected a file");
  if (!extensions.empty()) {
    const std::string e = lower(fs::path(target).extension().string());
    if (std::find(extensions.begin(), extensions.end(), e) == extensions.end()) {
      std::string known;
      for (const auto& x : extensions) known += (known.empty() ? "" : ", ") + x;
      refuse(option, path, (e.empty() ? std::string("no extension") : "unknown extension '" + e + "'") +
                               " (expected " + known + ")");
    }
  }
  fs::path dir = fs::path(target).parent_path();
  checkWritableDirectory(option, path, dir.empty() ? fs::path(".") : dir);
}

void checkOutputDirectory(const std::string& option, const std::string& path) {
  if (path.empty()) refuse(option, path, "empty path");
  std::error_code ec;
  fs::path p(path);
  if (fs::exists(p, ec)) {
    if (!fs::is_directory(p, ec)) refuse(option, path, "exists and is not a directory");
    checkWritableDirectory(option, path, p);
    return;
  }
  // Created later with its parents: the nearest existing one must take it.
  p = fs::absolute(p, ec).lexically_normal();
  while (p.has_parent_path() && p != p.parent_path() && !fs::exists(p, ec)) p = p.parent_path();
  checkWritableDirectory(option, path, p);
}

void OutputPlan::input(const std::string& what, const std::string& path) {
  if (!path.empty()) inputs_.push_back({what, path, resolvedPath(path)});
}

void OutputPlan::inputFolder(const std::string& what, const std::string& dir) {
  if (!dir.empty()) folders_.push_back({what, dir, resolvedPath(dir)});
}

void OutputPlan::output(const std::string& option, const std::string& path) {
  if (path.empty()) return;
  // Devices and FIFOs may take several outputs (e.g. a null device); the
  // standard output may not.
  const bool stdout_path = isStdoutPath(path);
  if (!stdout_path && writesThrough(path)) return;
  outputs_.push_back({option, path, stdout_path ? std::string("<stdout>") : resolvedPath(path)});
}

void OutputPlan::check() const {
  for (std::size_t i = 0; i < outputs_.size(); ++i) {
    const Entry& o = outputs_[i];
    for (const Entry& in : inputs_)
      if (o.resolved == in.resolved)
        refuse(o.label, o.path, "is the " + in.label + " (" + in.path + "); an output never replaces an input");
    for (const Entry& f : folders_)
      if (within(o.resolved, f.resolved))
        refuse(o.label, o.path, "lies in the " + f.label + " " + f.path + "; an output never replaces an input");
    for (std::size_t j = 0; j < i; ++j)
      if (o.resolved == outputs_[j].resolved)
        refuse(o.label, o.path,
               "is also given to " + outputs_[j].label + (o.path == outputs_[j].path ? "" : " (" + outputs_[j].path + ")") +
                   "; give each output its own path");
  }
}

}  // namespace invjac
