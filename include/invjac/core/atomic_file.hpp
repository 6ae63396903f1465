#pragma once
// Atomic output: write to a temporary file beside the target, check every
// write to the end (fsync and close included), then rename, so an
// interrupted or failed write never leaves a half-written file behind and
// never destroys the previous version.
//
// What the target is decides how it is written (docs/design.md, "Outputs"):
// - a regular file or a new path: temporary file, fsync, rename;
// - a symbolic link: followed; its final target is replaced atomically and
//   the link is kept;
// - "-" or /dev/stdout: streamed to the standard output;
// - anything else that exists and is not a regular file (a device, a FIFO,
//   /proc/self/fd/N, /dev/fd/N): written through, never replaced.
#include <functional>
#include <string>

namespace invjac {

// "-", /dev/stdout, /proc/self/fd/1 or /dev/fd/1: the process's standard output.
bool isStdoutPath(const std::string& path);

// True when `path` is written in place rather than replaced: the standard
// output, a /proc/self/fd/N or /dev/fd/N path, or an existing non-regular
// file (device, FIFO, socket), symbolic links followed.
bool writesThrough(const std::string& path);

// `path` with its symbolic links followed (also a dangling link's target, so
// the file it names is created); the path itself when it is not a link.
std::string followSymlinks(const std::string& path);

// One atomic output. tempPath() lives in the final target's directory and
// keeps its extension (so cv::imwrite and cv::VideoWriter pick the format);
// for a write-through target it is the target itself. commit() fsyncs the
// temporary file and renames it over the target; the destructor removes an
// uncommitted temporary file.
class AtomicFile {
 public:
  explicit AtomicFile(const std::string& path);
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  const std::string& path() const { return path_; }
  const std::string& tempPath() const { return tmp_; }
  bool writesThrough() const { return through_; }
  // Throws std::runtime_error "cannot write '<path>': <errno text>".
  // `sync` false skips the fsyncs (file and directory) for bulk per-frame
  // files, where they cost 3-19 ms a file (docs/hardening.md).
  void commit(bool sync = true);
  void discard();  // removes the temporary file now

 private:
  std::string path_, target_, tmp_;
  bool through_ = false, done_ = false;
};

// Calls `writer(tmp_path)` and commits it (AtomicFile). On any exception
// removes the temporary file and rethrows. Throws std::runtime_error naming
// the path when the write, the fsync or the rename fails.
void writeAtomic(const std::string& path, const std::function<void(const std::string& tmp_path)>& writer);

// Writes `content` (text or bytes) with checked write(2) calls, fsync and
// close: a short write or a full disk throws "cannot write '<path>': No space
// left on device". "-" and /dev/stdout stream it to the standard output.
void writeTextAtomic(const std::string& path, const std::string& content, bool sync = true);

// The last step of an app's main: flushes the standard output (printf and
// std::cout) and checks that everything printed reached it, so that
// `--json > file` on a full disk is an error, not a lost result. Returns
// `status` when it did; otherwise prints "<app>: error: cannot write the
// standard output: <errno text, or 'a write failed' when an earlier flush
// lost it>; what it printed is incomplete" on stderr and returns 1 (or
// `status` when that already says failure).
int finishStandardOutput(const char* app, int status);

// A folder a run is about to fill: remembers whether it exists now, so that
// a run that fails (a full disk, `ulimit -f`, a bad texture found late)
// can remove the folder it created instead of leaving a partial one. An
// interrupted run keeps what it wrote and says so instead.
class NewFolder {
 public:
  explicit NewFolder(std::string dir);
  // Removes the folder and everything in it when it did not exist at
  // construction; nothing otherwise.
  void removeIfNew() const;

 private:
  std::string dir_;
  bool existed_;
};

// Creates `dir` and its parents when missing. Throws std::runtime_error
// "cannot create <what> '<dir>': <reason>" when it is not a directory after.
void createDirectories(const std::string& dir, const std::string& what = "directory");

// A regular file open for reading. Never blocks: a FIFO (which would wait
// for a writer), a device, a socket or a folder is refused at once. Throws
// std::runtime_error "file not found: '<path>'", "'<path>' is a directory,
// expected a file", "'<path>' is a FIFO (named pipe), not a regular file"
// or "cannot read '<path>': <errno text>".
class InputFile {
 public:
  explicit InputFile(const std::string& path);
  ~InputFile();
  InputFile(const InputFile&) = delete;
  InputFile& operator=(const InputFile&) = delete;
  std::size_t size() const { return size_; }  // when opened
  // Up to `capacity` bytes; 0 at the end.
  std::size_t read(char* buffer, std::size_t capacity);

 private:
  std::string path_;
  int fd_ = -1;
  std::size_t size_ = 0;
};

// Reads a whole file (text or bytes) through InputFile.
std::string readText(const std::string& path);

}  // namespace invjac
