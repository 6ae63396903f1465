#include "invjac/core/atomic_file.hpp"

#include <fcntl.h>
#include <poll.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <stdexcept>
#include <utility>

#include "invjac/core/interrupt.hpp"
#include "invjac/core/resolved_path.hpp"

namespace fs = std::filesystem;

namespace invjac {
namespace {

std::string errnoText(int e) { return std::strerror(e); }

[[noreturn]] void fail(const std::string& path, const std::string& why) {
  throw std::runtime_error("cannot write '" + path + "': " + why);
}

bool startsWith(const std::string& s, const char* prefix) { return s.rfind(prefix, 0) == 0; }

// write(2) until every byte is out; EINTR is retried, anything else names
// the file. A FIFO opened non-blocking that is full (EAGAIN) is waited on
// with the interrupt flag polled, so Ctrl-C still stops the run.
void writeAll(int fd, const std::string& data, const std::string& path) {
  const char* p = data.data();
  std::size_t left = data.size();
  while (left > 0) {
    const ssize_t n = ::write(fd, p, left);
    if (n < 0) {
      if (errno == EINTR) continue;
      if (errno == EAGAIN || errno == EWOULDBLOCK) {
        if (interrupted()) throw Interrupted("interrupted while writing " + path);
        struct pollfd pfd {fd, POLLOUT, 0};
        ::poll(&pfd, 1, 20);
        continue;
      }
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

// How long a FIFO output waits for a process to open it for reading.
constexpr int kFifoReaderWaitMs = 2000;

// Opens a write-through target. A FIFO is opened without blocking: with no
// reader yet, it waits for one (the interrupt flag polled) for
// kFifoReaderWaitMs, then fails: never a hang in open(2).
int openThrough(const std::string& target, const std::string& path) {
  struct stat st {};
  if (::stat(target.c_str(), &st) != 0 || !S_ISFIFO(st.st_mode)) return ::open(target.c_str(), O_WRONLY | O_CLOEXEC);
  for (int waited = 0;; waited += 20) {
    const int fd = ::open(target.c_str(), O_WRONLY | O_NONBLOCK | O_CLOEXEC);
    if (fd >= 0 || errno != ENXIO) return fd;
    if (waited == 0)
      std::fprintf(stderr, "invjac: waiting up to %d s for a process to open the FIFO %s for reading\n",
                   kFifoReaderWaitMs / 1000, path.c_str());
    if (interrupted()) throw Interrupted("interrupted while waiting for a reader of " + path);
    if (waited >= kFifoReaderWaitMs)
      fail(path, "no process opened the FIFO for reading (waited " + std::to_string(kFifoReaderWaitMs / 1000) + " s)");
    ::usleep(20000);
  }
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
  struct stat st {};
  if (::lstat(path.c_str(), &st) != 0 || !S_ISLNK(st.st_mode)) return path;
  try {
    return resolvedPath(path);  // each link relative to its own folder, as the kernel reads it
  } catch (const std::runtime_error&) {
    fail(path, "too many levels of symbolic links");
  }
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
  const int fd = through ? openThrough(file.tempPath(), path)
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

int finishStandardOutput(const char* app, int status) {
  std::cout.flush();
  errno = 0;
  const bool flushed = std::fflush(stdout) == 0;
  const int e = errno;
  if (flushed && !std::ferror(stdout) && !std::cout.bad()) return status;
  // An earlier flush failed (stdio keeps no errno of it): say what it can mean.
  std::fprintf(stderr, "%s: error: cannot write the standard output: %s; what it printed is incomplete\n", app,
               !flushed && e != 0 ? errnoText(e).c_str() : "a write failed (a full disk?)");
  return status == 0 ? 1 : status;
}

NewFolder::NewFolder(std::string dir) : dir_(std::move(dir)) {
  std::error_code ec;
  existed_ = dir_.empty() || fs::exists(fs::symlink_status(dir_, ec));
}

void NewFolder::removeIfNew() const {
  if (existed_) return;
  std::error_code ec;
  fs::remove_all(dir_, ec);
}

void createDirectories(const std::string& dir, const std::string& what) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir))
    throw std::runtime_error("cannot create " + what + " '" + dir + "'" + (ec ? ": " + ec.message() : ""));
}

InputFile::InputFile(const std::string& path) : path_(path) {
  // Non-blocking: opening a FIFO for reading would wait for a writer forever
  // (and the first Ctrl-C with it); fstat then refuses anything but a file.
  fd_ = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd_ < 0) {
    const int e = errno;
    if (e == ENOENT || e == ENOTDIR) throw std::runtime_error("file not found: '" + path + "'");
    throw std::runtime_error("cannot read '" + path + "': " + errnoText(e));
  }
  struct stat st {};
  if (::fstat(fd_, &st) != 0 || !S_ISREG(st.st_mode)) {
    ::close(fd_);
    if (S_ISDIR(st.st_mode)) throw std::runtime_error("'" + path + "' is a directory, expected a file");
    throw std::runtime_error("'" + path + "' is " + nonRegularKind(path) + ", not a regular file");
  }
  size_ = static_cast<std::size_t>(st.st_size);
}

InputFile::~InputFile() { ::close(fd_); }

std::size_t InputFile::read(char* buffer, std::size_t capacity) {
  for (;;) {
    const ssize_t n = ::read(fd_, buffer, capacity);
    if (n >= 0) return static_cast<std::size_t>(n);
    if (errno != EINTR && errno != EAGAIN) throw std::runtime_error("cannot read '" + path_ + "': " + errnoText(errno));
  }
}

std::string readText(const std::string& path) {
  InputFile file(path);
  std::string data;
  data.reserve(file.size());
  char buf[1 << 16];
  while (const std::size_t n = file.read(buf, sizeof buf)) data.append(buf, n);
  return data;
}

}  // namespace invjac
