#include "invjac/core/atomic_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <stdexcept>

namespace fs = std::filesystem;

namespace invjac {
namespace {

std::string errnoText(int e) { return std::strerror(e); }

[[noreturn]] void fail(const std::string& path, const std::string& why) {
  throw std::runtime_error("cannot write '" + path + "': " + why);
}

bool startsWith(const std::string& s, const char* prefix) { return s.rfind(prefix, 0) == 0; }

// write(2) until every byte is out; EINTR is retried, anything else names the file.
void writeAll(int fd, const std::string& data, const std::string& path) {
  const char* p = data.data();
  std::size_t left = data.size();
  while (left > 0) {
    const ssize_t n = ::write(fd, p, left);
    if (n < 0) {
      if (errno == EINTR) continue;
      fail(path, errnoText(errno));
    }
    if (n == 0) fail(path, "short write (0 of " + std::to_string(left) + " bytes)");
    p += n;
    left -= static_cast<std::size_t>(n);
  }
}

// fsync and close, both checked. Devices, pipes and terminals cannot be
// synced (EINVAL, ENOTSUP, EROFS): not an error for a write-through target.
void syncAndClose(int fd, const std::string& path, bool regular) {
  if (::fsync(fd) != 0) {
    const int e = errno;
    if (regular || (e != EINVAL && e != ENOTSUP && e != EROFS)) {
      ::close(fd);
      fail(path, "fsync: " + errnoText(e));
    }
  }
  if (::close(fd) != 0 && errno != EINTR) fail(path, "close: " + errnoText(errno));
}

void syncFile(const std::string& file, const std::string& path) {
  const int fd = ::open(file.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) fail(path, errnoText(errno));
  syncAndClose(fd, path, true);
}

// Makes the rename itself durable; a directory that cannot be synced is no error.
void syncDirectory(const fs::path& dir) {
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return;
  ::fsync(fd);
  ::close(fd);
}

}  // namespace

bool isStdoutPath(const std::string& path) {
  return path == "-" || path == "/dev/stdout" || path == "/proc/self/fd/1" || path == "/dev/fd/1";
}

std::string followSymlinks(const std::string& path) {
  fs::path p(path);
  for (int hops = 0; hops < 40; ++hops) {
    std::error_code ec;
    if (!fs::is_symlink(fs::symlink_status(p, ec))) return p.string();
    const fs::path to = fs::read_symlink(p, ec);
    if (ec) return p.string();
    p = to.is_absolute() ? to : (p.parent_path() / to).lexically_normal();
  }
  throw std::runtime_error("cannot write '" + path + "': too many levels of symbolic links");
}

bool writesThrough(const std::string& path) {
  if (isStdoutPath(path) || startsWith(path, "/proc/self/fd/") || startsWith(path, "/dev/fd/")) return true;
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return false;  // a new file (or a dangling link): atomic
  return !S_ISREG(st.st_mode) && !S_ISDIR(st.st_mode);
}

AtomicFile::AtomicFile(const std::string& path) : path_(path) {
  static std::atomic<unsigned> counter{0};
  if (path.empty()) throw std::runtime_error("cannot write an empty path");
  if (invjac::writesThrough(path)) {
    through_ = true;
    target_ = tmp_ = path == "-" ? std::string("/dev/stdout") : path;
    return;
  }
  target_ = followSymlinks(path);
  const fs::path target(target_);
  fs::path dir = target.parent_path();
  if (dir.empty()) dir = ".";
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) fail(path, "directory '" + dir.string() + "' does not exist");
  if (fs::is_directory(target, ec)) fail(path, "it is a directory");
  tmp_ = (dir / ("." + target.stem().string() + ".tmp" + std::to_string(::getpid()) + "_" +
                 std::to_string(counter++) + target.extension().string()))
             .string();
}

AtomicFile::~AtomicFile() {
  if (!done_) discard();
}

void AtomicFile::discard() {
  if (through_ || done_) return;
  ::unlink(tmp_.c_str());
  done_ = true;
}

void AtomicFile::commit(bool sync) {
  if (done_) throw std::logic_error("AtomicFile::commit: already committed or discarded");
  if (through_) {
    done_ = true;
    return;
  }
  struct stat st {};
  if (::lstat(tmp_.c_str(), &st) != 0 || !S_ISREG(st.st_mode)) {
    discard();
    fail(path_, "nothing was written");
  }
  if (sync) try {
      syncFile(tmp_, path_);
    } catch (...) {
      discard();
      throw;
    }
  // A replaced file keeps its permissions.
  struct stat old {};
  if (::stat(target_.c_str(), &old) == 0) ::chmod(tmp_.c_str(), old.st_mode & 07777);
  if (::rename(tmp_.c_str(), target_.c_str()) != 0) {
    const int e = errno;
    discard();
    fail(path_, "rename failed: " + errnoText(e));
  }
  done_ = true;
  if (!sync) return;
  fs::path dir = fs::path(target_).parent_path();
  syncDirectory(dir.empty() ? fs::path(".") : dir);
}

void writeAtomic(const std::string& path, const std::function<void(const std::string&)>& writer) {
  AtomicFile file(path);
  writer(file.tempPath());  // on an exception ~AtomicFile removes the temporary file
  file.commit();
}

void writeTextAtomic(const std::string& path, const std::string& content, bool sync) {
  if (isStdoutPath(path)) {
    // Keep the order with what the app printed before.
    std::cout.flush();
    std::fflush(stdout);
    writeAll(STDOUT_FILENO, content, path);
    return;
  }
  AtomicFile file(path);
  const bool through = file.writesThrough();
  // A FIFO blocks here until a reader opens it, as a shell redirection would.
  const int fd = through ? ::open(file.tempPath().c_str(), O_WRONLY | O_CLOEXEC)
                         : ::open(file.tempPath().c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
  if (fd < 0) fail(path, errnoText(errno));
  try {
    writeAll(fd, content, path);
  } catch (...) {
    ::close(fd);
    throw;
  }
  if (sync || through) {
    syncAndClose(fd, path, !through);
  } else if (::close(fd) != 0 && errno != EINTR) {
    fail(path, "close: " + errnoText(errno));
  }
  file.commit(sync);
}

void createDirectories(const std::string& dir, const std::string& what) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir))
    throw std::runtime_error("cannot create " + what + " '" + dir + "'" + (ec ? ": " + ec.message() : ""));
}

std::string readText(const std::string& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw std::runtime_error("file not found: '" + path + "'");
  if (fs::is_directory(path, ec)) throw std::runtime_error("'" + path + "' is a directory, expected a file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read '" + path + "'");
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace invjac
