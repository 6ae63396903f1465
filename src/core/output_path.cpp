#include "invjac/core/output_path.hpp"

#include <limits.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <iterator>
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

// The name of an atomic write's temporary file adds ".", ".tmp", the pid,
// "_" and a counter to the file's name (core/atomic_file).
constexpr std::size_t kTemporaryNameExtra = 1 + 4 + 7 + 1 + 10;

// Found now rather than when the first file is written, after the work.
void checkNameLengths(const std::string& option, const std::string& path, std::size_t extra_on_last) {
  const fs::path p(path);
  std::size_t i = 0;
  const std::size_t n = static_cast<std::size_t>(std::distance(p.begin(), p.end()));
  for (const auto& part : p) {
    const std::size_t limit = NAME_MAX - (++i == n ? extra_on_last : 0);
    if (part.string().size() > limit)
      refuse(option, path, "the name '" + part.string().substr(0, 24) + "...' is " + std::to_string(part.string().size()) +
                               " bytes long; at most " + std::to_string(limit) + " fit here");
  }
  if (path.size() + extra_on_last >= PATH_MAX) refuse(option, path, "the path is longer than the system allows");
}

// Paths end up in JSON summaries (meta.json's texture, summary.json's
// scenario), which must be UTF-8: a name that is not fails up front, not
// when the summary is written after the work.
bool validUtf8(const std::string& s) {
  for (std::size_t i = 0; i < s.size();) {
    const auto c = static_cast<unsigned char>(s[i]);
    const std::size_t n = c < 0x80 ? 1 : (c >> 5) == 0x6 ? 2 : (c >> 4) == 0xE ? 3 : (c >> 3) == 0x1E ? 4 : 0;
    if (n == 0 || i + n > s.size() || (n == 2 && c < 0xC2)) return false;
    for (std::size_t k = 1; k < n; ++k)
      if ((static_cast<unsigned char>(s[i + k]) >> 6) != 0x2) return false;
    i += n;
  }
  return true;
}

bool within(const std::string& inner, const std::string& outer) {
  const fs::path i(inner), o(outer);
  auto it = i.begin();
  for (auto ot = o.begin(); ot != o.end(); ++ot, ++it)
    if (it == i.end() || *it != *ot) return false;
  return true;
}

}  // namespace

void checkOutputFile(const std::string& option, const std::string& path, const std::vector<std::string>& extensions) {
  if (path.empty()) refuse(option, path, "empty path");
  if (writesThrough(path)) return;
  checkNameLengths(option, path, kTemporaryNameExtra);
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
  checkNameLengths(option, path, 0);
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

bool matchesImagePattern(const std::string& pattern_name, const std::string& name) {
  const std::size_t pc = pattern_name.find('%');
  if (pc == std::string::npos) return pattern_name == name;
  std::size_t end = pc + 1;
  const bool zero = end < pattern_name.size() && pattern_name[end] == '0';
  std::size_t width = 0;
  while (end < pattern_name.size() && std::isdigit(static_cast<unsigned char>(pattern_name[end])))
    width = width * 10 + static_cast<std::size_t>(pattern_name[end++] - '0');
  if (end >= pattern_name.size() || pattern_name[end] != 'd') return false;
  const std::string prefix = pattern_name.substr(0, pc), suffix = pattern_name.substr(end + 1);
  if (name.size() < prefix.size() + suffix.size() + 1 || name.compare(0, prefix.size(), prefix) != 0 ||
      name.compare(name.size() - suffix.size(), suffix.size(), suffix) != 0)
    return false;
  const std::string number = name.substr(prefix.size(), name.size() - prefix.size() - suffix.size());
  // The number as printf writes it: its digits without leading zeros,
  // padded to the width with zeros (%0Nd) or blanks (%Nd).
  const std::size_t first = number.find_first_not_of(zero ? "0" : " ");
  std::string digits = first == std::string::npos ? "0" : number.substr(first);
  if (digits.find_first_not_of("0123456789") != std::string::npos) return false;
  if (!zero && digits.size() > 1 && digits[0] == '0') return false;
  if (digits.size() < width) digits.insert(0, width - digits.size(), zero ? '0' : ' ');
  return digits == number;
}

namespace {

// `e` is `folder` or lies in it: by resolved path, or by the device and
// inode of an existing folder on the way up (a bind mount, a second name).
bool liesIn(const std::string& resolved, const std::string& folder_resolved, const std::optional<FileId>& folder_id) {
  if (within(resolved, folder_resolved)) return true;
  if (!folder_id) return false;
  for (fs::path p(resolved);; p = p.parent_path()) {
    if (const auto id = fileId(p.string()); id && *id == *folder_id) return true;
    if (p == p.parent_path()) return false;
  }
}

}  // namespace

OutputPlan::Entry OutputPlan::entry(const std::string& label, const std::string& path) {
  if (!validUtf8(path)) refuse(label, path, "the path is not valid UTF-8 (the run's JSON files could not name it)");
  Entry e{label, path, resolvedPath(path), fileId(path)};
  return e;
}

void OutputPlan::addFound(const std::string& label, const std::string& folder_resolved, const std::string& folder,
                          const std::string& name) {
  const std::string path = (fs::path(folder) / name).string();
  inputs_.push_back({label, path, (folder_resolved == "/" ? "" : folder_resolved) + "/" + name, fileId(path)});
}

void OutputPlan::input(const std::string& what, const std::string& path, bool device_ok) {
  if (path.empty()) return;
  inputs_.push_back(entry(what, path));
  inputs_.back().device_ok = device_ok;
}

void OutputPlan::inputFolder(const std::string& what, const std::string& dir) {
  if (!dir.empty()) folders_.push_back(entry(what, dir));
}

void OutputPlan::inputTree(const std::string& what, const std::string& dir) {
  std::error_code ec;
  if (dir.empty() || !fs::is_directory(dir, ec)) return;
  // Links to folders are not entered (no loops); links to files are inputs.
  const std::string root = resolvedPath(dir);
  for (auto it = fs::recursive_directory_iterator(dir, fs::directory_options::skip_permission_denied, ec);
       !ec && it != fs::recursive_directory_iterator(); it.increment(ec))
    if (!it->is_directory(ec)) {
      const std::string name = it->path().filename().string(), rel = it->path().lexically_relative(dir).string();
      addFound(what + " " + name, root, dir, rel);
    }
}

void OutputPlan::inputPattern(const std::string& what, const std::string& pattern) {
  const fs::path p(pattern);
  const std::string name = p.filename().string();
  if (name.find('%') == std::string::npos) return;
  const std::string dir = p.parent_path().empty() ? "." : p.parent_path().string();
  patterns_.push_back(entry(what, dir));
  patterns_.back().path = pattern;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, fs::directory_options::skip_permission_denied, ec))
    if (matchesImagePattern(name, e.path().filename().string()))
      addFound(what + " frame", patterns_.back().resolved, dir, e.path().filename().string());
}

void OutputPlan::output(const std::string& option, const std::string& path) {
  if (path.empty()) return;
  // Devices and FIFOs may take several outputs (e.g. a null device); the
  // standard output may not.
  const bool stdout_path = isStdoutPath(path);
  if (!stdout_path && writesThrough(path)) return;
  Entry e = stdout_path ? Entry{option, path, "<stdout>", std::nullopt} : entry(option, path);
  outputs_.push_back(e);
}

void OutputPlan::outputFolder(const std::string& option, const std::string& dir) {
  if (!dir.empty()) output_folders_.push_back(entry(option, dir));
}

void OutputPlan::check() const {
  const auto same = [](const Entry& a, const Entry& b) { return a.resolved == b.resolved || (a.id && b.id && *a.id == *b.id); };
  const auto in = [](const Entry& e, const Entry& folder) { return liesIn(e.resolved, folder.resolved, folder.id); };
  for (const Entry& i : inputs_) {
    const std::string kind = nonRegularKind(i.path);
    if (!kind.empty() && !(i.device_ok && kind == "a character device"))
      refuse(i.label, i.path, "is " + kind + ", not a regular file");
  }
  for (std::size_t k = 0; k < output_folders_.size(); ++k) {
    const Entry& f = output_folders_[k];
    for (const Entry& i : folders_)
      if (in(i, f) || in(f, i))
        refuse(f.label, f.path, (in(f, i) ? "lies in the " : "holds the ") + i.label + " " + i.path +
                                    "; an output never replaces an input");
    for (const Entry& i : inputs_)
      if (in(i, f))
        refuse(f.label, f.path, "holds the " + i.label + " " + i.path + ", which " + f.label +
                                    " would replace; an output never replaces an input");
    for (std::size_t j = 0; j < k; ++j)
      if (in(f, output_folders_[j]) || in(output_folders_[j], f))
        refuse(f.label, f.path, "overlaps the folder " + output_folders_[j].label + " fills (" +
                                    output_folders_[j].path + "); give each output its own place");
  }
  for (std::size_t k = 0; k < outputs_.size(); ++k) {
    const Entry& o = outputs_[k];
    for (const Entry& i : inputs_)
      if (same(o, i))
        refuse(o.label, o.path, "is the " + i.label + " (" + i.path + "); an output never replaces an input");
    for (const Entry& f : folders_)
      if (in(o, f))
        refuse(o.label, o.path, "lies in the " + f.label + " " + f.path + "; an output never replaces an input");
    for (const Entry& p : patterns_)
      if (fs::path(o.resolved).parent_path() == fs::path(p.resolved) &&
          matchesImagePattern(fs::path(p.path).filename().string(), fs::path(o.resolved).filename().string()))
        refuse(o.label, o.path, "would be read as a frame of the " + p.label + " " + p.path +
                                    "; an output never replaces an input");
    for (std::size_t j = 0; j < k; ++j)
      if (same(o, outputs_[j]))
        refuse(o.label, o.path,
               "is also given to " + outputs_[j].label + (o.path == outputs_[j].path ? "" : " (" + outputs_[j].path + ")") +
                   "; give each output its own path");
    for (const Entry& f : output_folders_)
      if (in(o, f))
        refuse(o.label, o.path, "lies in the folder " + f.label + " fills (" + f.path +
                                    "); give each output its own place");
  }
}

}  // namespace invjac
