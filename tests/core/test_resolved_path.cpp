// Paths resolved as the kernel resolves them (core/resolved_path): every
// existing path against realpath(3), links taken relative to their own
// folder, a missing tail kept, loops refused, files told apart by device and
// inode.
#include <gtest/gtest.h>
#include <limits.h>
#include <sys/stat.h>
#include <stdlib.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <stdexcept>

#include "../common/temp_dir.hpp"
#include "invjac/core/resolved_path.hpp"

namespace fs = std::filesystem;

namespace invjac {
namespace {

std::string realpathOf(const std::string& p) {
  char buf[PATH_MAX];
  if (::realpath(p.c_str(), buf) == nullptr) return "realpath failed: " + p;
  return buf;
}

// A tree with links of every kind: relative and absolute, chained, to
// folders, to files, a link inside a linked folder pointing upwards.
class ResolvedPathTree : public ::testing::Test {
 protected:
  void SetUp() override {
    fs::create_directories(d.path() / "real/sub/deep");
    std::ofstream(d / "gt.csv") << "top\n";
    std::ofstream(d / "real/gt.csv") << "real\n";
    std::ofstream(d / "real/sub/deep/f.txt") << "f\n";
    fs::create_directory_symlink("real/sub", d.path() / "ld");
    fs::create_symlink("../gt.csv", d.path() / "real/sub/out.csv");  // read in real/sub: real/gt.csv
    fs::create_directory_symlink(d / "real", d.path() / "abs");      // absolute
    fs::create_directory_symlink("ld/deep", d.path() / "chain");     // through another link
    fs::create_symlink("deep/../../gt.csv", d.path() / "real/sub/up.csv");
    fs::create_symlink("missing.csv", d.path() / "real/dangling.csv");
    fs::create_symlink("loop2", d.path() / "loop1");
    fs::create_symlink("loop1", d.path() / "loop2");
  }
  const testing::TempDir d{"resolved_path"};
};

TEST_F(ResolvedPathTree, ExistingPathsResolveAsRealpath) {
  for (const char* rel : {"gt.csv", "ld", "ld/out.csv", "ld/../gt.csv", "ld/deep/../out.csv", "abs/sub/out.csv",
                          "chain/f.txt", "chain/../../gt.csv", "real/./sub//deep/", "ld/up.csv", "abs/../ld/out.csv"}) {
    SCOPED_TRACE(rel);
    EXPECT_EQ(resolvedPath(d / rel), realpathOf(d / rel));
  }
  // The case lexical normalisation gets wrong: ld/out.csv is real/gt.csv, not ./gt.csv.
  EXPECT_EQ(resolvedPath(d / "ld/out.csv"), realpathOf(d / "real/gt.csv"));
  EXPECT_NE(resolvedPath(d / "ld/out.csv"), realpathOf(d / "gt.csv"));
}

TEST_F(ResolvedPathTree, RelativePathsStartAtTheWorkingDirectory) {
  const fs::path before = fs::current_path();
  fs::current_path(d.path() / "ld");
  EXPECT_EQ(resolvedPath("out.csv"), realpathOf("out.csv"));
  EXPECT_EQ(resolvedPath("../gt.csv"), realpathOf("../gt.csv"));  // .. of the real folder, real/
  EXPECT_EQ(resolvedPath("."), realpathOf("."));
  fs::current_path(before);
}

TEST_F(ResolvedPathTree, AMissingTailIsKeptAfterTheResolvedPart) {
  EXPECT_EQ(resolvedPath(d / "ld/new.csv"), realpathOf(d / "real/sub") + "/new.csv");
  EXPECT_EQ(resolvedPath(d / "chain/a/b/../c.csv"), realpathOf(d / "real/sub/deep") + "/a/c.csv");
  // A dangling link resolves to the file it would create.
  EXPECT_EQ(resolvedPath(d / "real/dangling.csv"), realpathOf(d / "real") + "/missing.csv");
  EXPECT_EQ(resolvedPath("/"), "/");
}

TEST_F(ResolvedPathTree, ALinkLoopIsRefusedAsTheKernelDoes) {
  EXPECT_THROW(resolvedPath(d / "loop1"), std::runtime_error);
  EXPECT_THROW(resolvedPath(d / "loop1/x.csv"), std::runtime_error);
}

TEST_F(ResolvedPathTree, HardLinksShareTheirDeviceAndInode) {
  fs::create_hard_link(d / "gt.csv", d / "hard.csv");
  ASSERT_TRUE(fileId(d / "hard.csv").has_value());
  EXPECT_EQ(*fileId(d / "hard.csv"), *fileId(d / "gt.csv"));
  EXPECT_FALSE(*fileId(d / "hard.csv") == *fileId(d / "real/gt.csv"));
  EXPECT_EQ(*fileId(d / "ld/out.csv"), *fileId(d / "real/gt.csv"));  // links followed
  EXPECT_FALSE(fileId(d / "nope").has_value());
}

TEST_F(ResolvedPathTree, NonRegularFilesAreNamed) {
  const std::string fifo = d / "fifo";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  EXPECT_EQ(nonRegularKind(fifo), "a FIFO (named pipe)");
  EXPECT_EQ(nonRegularKind(d / "real"), "a directory");
  EXPECT_EQ(nonRegularKind(d / "gt.csv"), "");
  EXPECT_EQ(nonRegularKind(d / "nope"), "");
}

}  // namespace
}  // namespace invjac
