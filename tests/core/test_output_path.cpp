// Output paths checked before any work (core/output_path): empty,
// missing or unwritable directories, unknown extensions, outputs that are
// inputs (compared resolved: symlinks, ".", ".."), one path for two outputs.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <stdexcept>

#include "../common/errors.hpp"
#include "../common/temp_dir.hpp"
#include "invjac/core/output_path.hpp"

namespace fs = std::filesystem;

namespace invjac {
namespace {

// The message of the std::invalid_argument a check throws ("" when none).
template <typename F>
std::string refusal(F f) {
  return testing::errorOf<std::invalid_argument>(f);
}

TEST(OutputPath, RefusesEmptyMissingDirectoryAndDirectoryPaths) {
  const testing::TempDir d("outpath_file");
  EXPECT_EQ(refusal([] { checkOutputFile("--output", ""); }), "--output \"\": empty path");
  EXPECT_EQ(refusal([&] { checkOutputFile("--output", d / "nodir/t.csv"); }),
            "--output " + d / "nodir/t.csv" + ": directory '" + d / "nodir" + "' does not exist");
  EXPECT_EQ(refusal([&] { checkOutputFile("--output", d.str()); }), "--output " + d.str() + ": is a directory");
  std::ofstream(d / "afile") << "x";
  EXPECT_NE(refusal([&] { checkOutputFile("--save-model", d / "afile/m.bin"); }).find("is not a directory"),
            std::string::npos);
  EXPECT_EQ(refusal([&] { checkOutputFile("--output", d / "t.csv"); }), "");
}

TEST(OutputPath, RefusesAnUnknownExtensionIgnoringCase) {
  const testing::TempDir d("outpath_ext");
  const std::vector<std::string> video = {".mp4", ".avi"};
  EXPECT_EQ(refusal([&] { checkOutputFile("--overlay", d / "o.MP4", video); }), "");
  EXPECT_EQ(refusal([&] { checkOutputFile("--overlay", d / "o.webm", video); }),
            "--overlay " + d / "o.webm" + ": unknown extension '.webm' (expected .mp4, .avi)");
}

TEST(OutputPath, AnUnwritableDirectoryIsRefused) {
  if (::geteuid() == 0) GTEST_SKIP() << "permissions do not stop root";
  const testing::TempDir d("outpath_ro");
  fs::create_directories(d / "ro");
  ::chmod((d / "ro").c_str(), 0500);
  EXPECT_NE(refusal([&] { checkOutputFile("--output", d / "ro/t.csv"); }).find("is not writable"), std::string::npos);
  EXPECT_NE(refusal([&] { checkOutputDirectory("--out", d / "ro/servo"); }).find("is not writable"), std::string::npos);
  ::chmod((d / "ro").c_str(), 0700);
}

TEST(OutputPath, DirectoriesAreCheckedAtTheirNearestExistingParent) {
  const testing::TempDir d("outpath_dir");
  EXPECT_EQ(refusal([&] { checkOutputDirectory("--out", d / "a/b/c"); }), "");
  std::ofstream(d / "afile") << "x";
  EXPECT_NE(refusal([&] { checkOutputDirectory("--out", d / "afile"); }).find("exists and is not a directory"),
            std::string::npos);
  EXPECT_NE(refusal([&] { checkOutputDirectory("--out", d / "afile/sub"); }).find("is not a directory"),
            std::string::npos);
  EXPECT_EQ(refusal([] { checkOutputDirectory("--out", ""); }), "--out \"\": empty path");
}

TEST(OutputPath, AnOutputResolvingToAnInputIsRefused) {
  const testing::TempDir d("outpath_plan");
  fs::create_directories(d / "seq/frames");
  std::ofstream(d / "seq/groundtruth.csv") << "frame\n";
  fs::create_symlink(d / "seq", d / "alias");
  {
    OutputPlan plan;
    plan.input("ground truth", d / "seq/groundtruth.csv");
    plan.output("--output", d / "alias/./frames/../groundtruth.csv");  // the same file, spelled otherwise
    const std::string e = refusal([&] { plan.check(); });
    EXPECT_NE(e.find("is the ground truth"), std::string::npos) << e;
  }
  {
    OutputPlan plan;
    plan.inputFolder("input frames folder", d / "seq/frames");
    plan.output("--overlay", d / "alias/frames");
    EXPECT_NE(refusal([&] { plan.check(); }).find("lies in the input frames folder"), std::string::npos);
  }
  {
    OutputPlan plan;
    plan.output("--output", d / "t.csv");
    plan.output("--save-model", d / "./t.csv");
    EXPECT_NE(refusal([&] { plan.check(); }).find("--save-model " + d / "./t.csv" + ": is also given to --output"),
              std::string::npos);
  }
  {
    OutputPlan plan;
    plan.output("--output", "-");
    plan.output("--overlay", "/dev/stdout");
    EXPECT_NE(refusal([&] { plan.check(); }).find("is also given to --output"), std::string::npos);
  }
  {
    OutputPlan plan;  // distinct outputs beside the inputs are fine
    plan.input("ground truth", d / "seq/groundtruth.csv");
    plan.inputFolder("input frames folder", d / "seq/frames");
    plan.output("--output", d / "seq/track.csv");
    plan.output("--overlay", d / "overlay");
    EXPECT_EQ(refusal([&] { plan.check(); }), "");
  }
}

TEST(OutputPath, ADeviceMayTakeSeveralOutputs) {
  const testing::TempDir d("outpath_device");
  const std::string dev = d / "null";
  if (::mknod(dev.c_str(), S_IFCHR | 0666, makedev(1, 3)) != 0) GTEST_SKIP() << "mknod needs root";
  EXPECT_EQ(refusal([&] { checkOutputFile("--output", dev); }), "");
  OutputPlan plan;
  plan.output("--output", dev);
  plan.output("--save-model", dev);
  EXPECT_EQ(refusal([&] { plan.check(); }), "");
}

TEST(OutputPath, ResolvedPathsDropDotsAndFollowLinks) {
  const testing::TempDir d("outpath_resolve");
  fs::create_directories(d / "a");
  fs::create_symlink(d / "a", d / "l");
  EXPECT_EQ(resolvedPath(d / "l/x.csv"), resolvedPath(d / "a/../a/./x.csv"));
  EXPECT_EQ(resolvedPath(d / "a/"), resolvedPath(d / "a"));
}

}  // namespace
}  // namespace invjac
