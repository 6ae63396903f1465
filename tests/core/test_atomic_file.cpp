// The output writers (core/atomic_file): a regular file is
// replaced atomically, a device, FIFO or the standard output is written
// through and never replaced, a symbolic link is followed and kept, and every
// failure names the file with the errno text. Device nodes are made here
// (mknod in a TempDir: 1,3 behaves as a null device, 1,7 as a full one);
// the machine's own /dev nodes are never named.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "../common/errors.hpp"
#include "../common/temp_dir.hpp"
#include "invjac/core/atomic_file.hpp"

namespace fs = std::filesystem;

namespace invjac {
namespace {

std::string slurp(const std::string& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void put(const std::string& p, const std::string& text) { std::ofstream(p, std::ios::binary) << text; }

// Nothing but `keep` in `dir`: no temporary file left behind.
void expectOnly(const std::string& dir, std::size_t count) {
  std::size_t n = 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << e.path();
    ++n;
  }
  EXPECT_EQ(n, count);
}

using testing::errorOf;

// A character device node in the temp folder; false when this user may not make one.
bool makeDevice(const std::string& path, unsigned major_number, unsigned minor_number) {
  return ::mknod(path.c_str(), S_IFCHR | 0666, makedev(major_number, minor_number)) == 0;
}

bool isCharDevice(const std::string& p) {
  struct stat st {};
  return ::lstat(p.c_str(), &st) == 0 && S_ISCHR(st.st_mode);
}

TEST(AtomicFile, ReplacesARegularFileKeepingItsPermissions) {
  const testing::TempDir d("atomic_regular");
  const std::string p = d / "out.csv";
  put(p, "old\n");
  ::chmod(p.c_str(), 0640);
  writeTextAtomic(p, "new\n");
  EXPECT_EQ(slurp(p), "new\n");
  struct stat st {};
  ASSERT_EQ(::stat(p.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0640u);
  expectOnly(d.str(), 1);
}

TEST(AtomicFile, AFailedWriterLeavesThePreviousFileAndNoTemporary) {
  const testing::TempDir d("atomic_failed");
  const std::string p = d / "model.bin";
  put(p, "previous");
  EXPECT_THROW(writeAtomic(p,
                           [](const std::string& tmp) {
                             put(tmp, "half");
                             throw std::runtime_error("writer failed");
                           }),
               std::runtime_error);
  EXPECT_EQ(slurp(p), "previous");
  EXPECT_NE(errorOf([&] { writeAtomic(p, [](const std::string&) {}); }).find("nothing was written"), std::string::npos);
  EXPECT_EQ(slurp(p), "previous");
  {
    AtomicFile f(p);
    put(f.tempPath(), "never committed");
  }
  EXPECT_EQ(slurp(p), "previous");
  expectOnly(d.str(), 1);
}

TEST(AtomicFile, RefusesAMissingDirectoryAndADirectoryTarget) {
  const testing::TempDir d("atomic_dirs");
  EXPECT_NE(errorOf([&] { writeTextAtomic(d / "nodir/x.csv", "x"); }).find("directory '" + d / "nodir" + "' does not exist"),
            std::string::npos);
  fs::create_directories(d / "sub");
  EXPECT_NE(errorOf([&] { writeTextAtomic(d / "sub", "x"); }).find("is a directory"), std::string::npos);
  EXPECT_TRUE(fs::is_directory(d / "sub"));
  EXPECT_NE(errorOf([&] { writeTextAtomic("", "x"); }).find("empty path"), std::string::npos);
}

TEST(AtomicFile, FollowsASymlinkAndKeepsIt) {
  const testing::TempDir d("atomic_symlink");
  fs::create_directories(d / "real");
  put(d / "real/track.csv", "old");
  fs::create_symlink("real/track.csv", d / "link.csv");
  writeTextAtomic(d / "link.csv", "new");
  EXPECT_TRUE(fs::is_symlink(fs::symlink_status(d / "link.csv")));
  EXPECT_EQ(slurp(d / "real/track.csv"), "new");
  expectOnly(d / "real", 1);
  // A dangling link: its target is created, the link kept.
  fs::create_symlink("real/new.csv", d / "dangling.csv");
  writeTextAtomic(d / "dangling.csv", "made");
  EXPECT_TRUE(fs::is_symlink(fs::symlink_status(d / "dangling.csv")));
  EXPECT_EQ(slurp(d / "real/new.csv"), "made");
}

TEST(AtomicFile, ANullDeviceIsWrittenThroughNotReplaced) {
  const testing::TempDir d("atomic_null");
  const std::string dev = d / "null";
  if (!makeDevice(dev, 1, 3)) GTEST_SKIP() << "mknod needs root";
  EXPECT_TRUE(writesThrough(dev));
  writeTextAtomic(dev, "frame,x0\n");
  writeAtomic(dev, [](const std::string& p) { put(p, "bytes"); });
  EXPECT_TRUE(isCharDevice(dev)) << "the device node was replaced";
  expectOnly(d.str(), 1);
}

TEST(AtomicFile, AFullDeviceFailsWithTheErrnoText) {
  const testing::TempDir d("atomic_full");
  const std::string dev = d / "full";
  if (!makeDevice(dev, 1, 7)) GTEST_SKIP() << "mknod needs root";
  const std::string e = errorOf([&] { writeTextAtomic(dev, std::string(100000, 'x')); });
  EXPECT_NE(e.find("cannot write '" + dev + "'"), std::string::npos) << e;
  EXPECT_NE(e.find("No space left on device"), std::string::npos) << e;
  EXPECT_EQ(e.find("Success"), std::string::npos) << e;
  EXPECT_TRUE(isCharDevice(dev));
  expectOnly(d.str(), 1);
}

TEST(AtomicFile, AFifoIsWrittenThrough) {
  const testing::TempDir d("atomic_fifo");
  const std::string fifo = d / "pipe";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  std::string got;
  std::thread reader([&] { got = slurp(fifo); });
  const std::string content(200000, 'y');  // more than a pipe buffer: several writes
  writeTextAtomic(fifo, content);
  reader.join();
  EXPECT_EQ(got, content);
  struct stat st {};
  ASSERT_EQ(::lstat(fifo.c_str(), &st), 0);
  EXPECT_TRUE(S_ISFIFO(st.st_mode));
  expectOnly(d.str(), 1);
}

TEST(AtomicFile, DashStreamsToTheStandardOutput) {
  const testing::TempDir d("atomic_stdout");
  EXPECT_TRUE(isStdoutPath("-"));
  EXPECT_TRUE(isStdoutPath("/dev/stdout"));
  EXPECT_TRUE(isStdoutPath("/proc/self/fd/1"));
  EXPECT_FALSE(isStdoutPath("./-x"));
  // fd 1 pointed at a file of ours for the duration.
  std::fflush(stdout);
  const int saved = ::dup(STDOUT_FILENO);
  const int fd = ::open((d / "captured").c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
  ASSERT_GE(fd, 0);
  ::dup2(fd, STDOUT_FILENO);
  ::close(fd);
  writeTextAtomic("-", "frame,x0\n0,1\n");
  std::fflush(stdout);
  ::dup2(saved, STDOUT_FILENO);
  ::close(saved);
  EXPECT_EQ(slurp(d / "captured"), "frame,x0\n0,1\n");
  EXPECT_FALSE(fs::exists(d / "-"));
}

}  // namespace
}  // namespace invjac
