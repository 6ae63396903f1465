#include "invjac/core/resolved_path.hpp"

#include <limits.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <deque>
#include <stdexcept>
#include <vector>

namespace invjac {
namespace {

constexpr int kMaxLinks = 40;  // the kernel's MAXSYMLINKS

// Pushes the components of `path` in front of `todo`, in order.
void prepend(std::deque<std::string>& todo, const std::string& path) {
  std::vector<std::string> parts;
  std::size_t start = 0;
  while (start <= path.size()) {
    const std::size_t slash = path.find('/', start);
    const std::size_t end = slash == std::string::npos ? path.size() : slash;
    if (end > start) parts.push_back(path.substr(start, end - start));
    if (slash == std::string::npos) break;
    start = slash + 1;
  }
  todo.insert(todo.begin(), parts.begin(), parts.end());
}

std::string parentOf(const std::string& dir) {
  const std::size_t slash = dir.find_last_of('/');
  return slash == 0 || slash == std::string::npos ? "/" : dir.substr(0, slash);
}

std::string currentDirectory() {
  std::vector<char> buf(PATH_MAX);
  while (::getcwd(buf.data(), buf.size()) == nullptr) {
    if (errno != ERANGE) throw std::runtime_error("cannot read the current directory");
    buf.resize(buf.size() * 2);
  }
  return buf.data();  // getcwd(3) returns a path without links
}

}  // namespace

std::string resolvedPath(const std::string& path) {
  std::string dir = !path.empty() && path[0] == '/' ? "/" : currentDirectory();
  std::deque<std::string> todo;
  prepend(todo, path);
  int links = 0;
  bool missing = false;  // past a component that does not exist: the rest is kept as written
  while (!todo.empty()) {
    const std::string part = todo.front();
    todo.pop_front();
    if (part == ".") continue;
    if (part == "..") {
      dir = parentOf(dir);  // `dir` holds no link, so its parent is the real one
      continue;
    }
    const std::string next = (dir == "/" ? "" : dir) + "/" + part;
    struct stat st {};
    if (!missing && ::lstat(next.c_str(), &st) != 0) missing = true;
    if (!missing && S_ISLNK(st.st_mode)) {
      if (++links > kMaxLinks) throw std::runtime_error(path + ": too many levels of symbolic links");
      std::vector<char> target(static_cast<std::size_t>(st.st_size > 0 ? st.st_size : PATH_MAX) + 1);
      const ssize_t n = ::readlink(next.c_str(), target.data(), target.size());
      if (n >= 0 && static_cast<std::size_t>(n) < target.size()) {
        const std::string to(target.data(), static_cast<std::size_t>(n));
        if (!to.empty() && to[0] == '/') dir = "/";
        prepend(todo, to);  // relative to the link's own folder, `dir`
        continue;
      }
      missing = true;  // changed under us: keep the name
    }
    dir = next;
  }
  return dir;
}

std::optional<FileId> fileId(const std::string& path) {
  struct stat st {};
  if (path.empty() || ::stat(path.c_str(), &st) != 0) return std::nullopt;
  return FileId{st.st_dev, st.st_ino};
}

std::string nonRegularKind(const std::string& path) {
  struct stat st {};
  if (path.empty() || ::stat(path.c_str(), &st) != 0 || S_ISREG(st.st_mode)) return "";
  if (S_ISDIR(st.st_mode)) return "a directory";
  if (S_ISFIFO(st.st_mode)) return "a FIFO (named pipe)";
  if (S_ISCHR(st.st_mode)) return "a character device";
  if (S_ISBLK(st.st_mode)) return "a block device";
  if (S_ISSOCK(st.st_mode)) return "a socket";
  return "not a regular file";
}

}  // namespace invjac
