#pragma once
// Paths resolved as the kernel resolves them, so that two spellings of one
// file compare equal: every symbolic link is read and its target taken
// relative to the link's own folder (realpath(3)), not spliced into the
// text and normalised ("ld/../x" with ld -> real/sub is real/x, not ./x).
// Unlike realpath(3), a path whose tail does not exist yet (an output about
// to be created) resolves too: the existing part is resolved, the rest kept.
#include <sys/types.h>

#include <optional>
#include <string>

namespace invjac {

// Absolute, every symbolic link followed (a dangling one too: to the file
// it would create), "." and ".." removed, no trailing '/'. Throws
// std::runtime_error "<path>: too many levels of symbolic links" past 40
// links, as the kernel does (ELOOP).
std::string resolvedPath(const std::string& path);

// Device and inode: one file seen through hard links or bind mounts too.
struct FileId {
  dev_t device = 0;
  ino_t inode = 0;
  bool operator==(const FileId& o) const { return device == o.device && inode == o.inode; }
};

// stat(2) of an existing path (links followed); nullopt when it does not exist.
std::optional<FileId> fileId(const std::string& path);

// "a directory", "a FIFO (named pipe)", "a character device", ... for an
// existing path that is not a regular file ("" for a regular file or a
// missing path); links followed.
std::string nonRegularKind(const std::string& path);

}  // namespace invjac
