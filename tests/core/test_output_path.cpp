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

TEST(OutputPath, PatternNamesMatchAsPrintfWritesThem) {
  EXPECT_TRUE(matchesImagePattern("%04d.png", "0000.png"));
  EXPECT_TRUE(matchesImagePattern("%04d.png", "12345.png"));
  EXPECT_FALSE(matchesImagePattern("%04d.png", "000.png"));
  EXPECT_FALSE(matchesImagePattern("%04d.png", "00001.png"));
  EXPECT_FALSE(matchesImagePattern("%04d.png", "0001.jpg"));
  EXPECT_TRUE(matchesImagePattern("img_%d.pgm", "img_0.pgm"));
  EXPECT_TRUE(matchesImagePattern("img_%d.pgm", "img_17.pgm"));
  EXPECT_FALSE(matchesImagePattern("img_%d.pgm", "img_017.pgm"));
  EXPECT_FALSE(matchesImagePattern("img_%d.pgm", "img_.pgm"));
  EXPECT_TRUE(matchesImagePattern("%3d.png", "  7.png"));
  EXPECT_FALSE(matchesImagePattern("%3d.png", " 7.png"));
}

TEST(OutputPath, EveryFrameOfAPatternIsAnInput) {
  const testing::TempDir d("outpath_pattern");
  fs::create_directories(d / "pv");
  for (const char* f : {"0000.png", "0001.png", "notes.txt"}) std::ofstream(d / ("pv/" + std::string(f))) << f;
  auto plan = [&](const std::string& output, bool folder = false) {
    OutputPlan p;
    p.inputPattern("input image pattern", d / "pv/%04d.png");
    if (folder) p.outputFolder("--overlay", output);
    else p.output("--output", output);
    return refusal([&] { p.check(); });
  };
  EXPECT_NE(plan(d / "pv/0001.png").find("is the input image pattern frame"), std::string::npos);
  EXPECT_NE(plan(d / "pv/0009.png").find("would be read as a frame of the input image pattern"), std::string::npos);
  EXPECT_NE(plan(d / "pv", true).find("holds the input image pattern frame"), std::string::npos);
  EXPECT_EQ(plan(d / "pv/track.csv"), "");
  EXPECT_EQ(plan(d / "pv/notes2.txt"), "");
}

TEST(OutputPath, LinksAreReadAsTheKernelReadsThemAndHardLinksByInode) {
  const testing::TempDir d("outpath_links");
  fs::create_directories(d / "real/sub");
  std::ofstream(d / "gt.csv") << "top\n";
  std::ofstream(d / "real/gt.csv") << "real\n";
  fs::create_directory_symlink("real/sub", d.path() / "ld");
  fs::create_symlink("../gt.csv", d.path() / "real/sub/out.csv");
  fs::create_hard_link(d / "gt.csv", d / "hard.csv");
  auto plan = [&](const std::string& input, const std::string& output) {
    OutputPlan p;
    p.input("ground truth", input);
    p.output("--output", output);
    return refusal([&] { p.check(); });
  };
  EXPECT_NE(plan(d / "real/gt.csv", d / "ld/out.csv").find("is the ground truth"), std::string::npos);
  EXPECT_EQ(plan(d / "gt.csv", d / "ld/out.csv"), "");  // ld/out.csv is real/gt.csv
  EXPECT_NE(plan(d / "gt.csv", d / "hard.csv").find("is the ground truth"), std::string::npos);
  // Two outputs, one of them a dangling link to the other.
  fs::create_symlink("dup.csv", d.path() / "link.csv");
  OutputPlan p;
  p.output("--output", d / "dup.csv");
  p.output("--save-model", d / "link.csv");
  EXPECT_NE(refusal([&] { p.check(); }).find("is also given to --output"), std::string::npos);
}

TEST(OutputPath, AFolderARunFillsHoldsNoInputAndNoOtherOutput) {
  const testing::TempDir d("outpath_folders");
  fs::create_directories(d / "seq/frames");
  std::ofstream(d / "seq/frames/0000.png") << "x";
  std::ofstream(d / "seq/groundtruth.csv") << "frame\n";
  {
    OutputPlan p;
    p.inputTree("input sequence's", d / "seq");
    p.outputFolder("--out", d / "seq");
    EXPECT_NE(refusal([&] { p.check(); }).find("holds the input sequence's"), std::string::npos);
  }
  {
    OutputPlan p;
    p.outputFolder("--overlay", d / "ovy");
    p.output("--save-model", d / "ovy/0001.png");
    EXPECT_NE(refusal([&] { p.check(); }).find("lies in the folder --overlay fills"), std::string::npos);
  }
  {
    OutputPlan p;  // a new file beside a sequence's files is no input
    p.inputTree("input sequence's", d / "seq");
    p.output("--output", d / "seq/track.csv");
    EXPECT_EQ(refusal([&] { p.check(); }), "");
  }
}

TEST(OutputPath, AnInputThatIsNotARegularFileIsRefused) {
  const testing::TempDir d("outpath_fifo");
  const std::string fifo = d / "gt.csv";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  OutputPlan p;
  p.input("ground truth (--gt)", fifo);
  EXPECT_EQ(refusal([&] { p.check(); }), "ground truth (--gt) " + fifo + ": is a FIFO (named pipe), not a regular file");
  OutputPlan q;
  q.input("model (--model)", d.str());
  EXPECT_NE(refusal([&] { q.check(); }).find("is a directory, not a regular file"), std::string::npos);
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
