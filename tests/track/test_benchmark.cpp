// Benchmark readers (POT-210, MTF) and their scoring: hand-made files in a
// temporary folder, a POT sequence of synthetic frames tracked end to end,
// and clear errors naming the file and the row for malformed inputs.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>

#include "invjac/core/atomic_file.hpp"
#include "invjac/io/frame_source.hpp"
#include "invjac/track/baselines.hpp"
#include "invjac/track/benchmark.hpp"
#include "invjac/track/run.hpp"
#include "invjac/track/synthetic_frame.hpp"
#include "../common/errors.hpp"
#include "../common/temp_dir.hpp"

namespace fs = std::filesystem;

namespace invjac {
namespace {

using testing::contains;
using testing::errorOf;

// The target of frame `i` (from 1) of the synthetic sequences: a 120 px
// square drifting right and down by 2 px a frame.
Corners cornersAt(int i) {
  Corners c = rectangleQuad(120, 120);
  for (auto& p : c) p += Eigen::Vector2d(100 + 2.0 * i, 60 + 1.0 * i);
  return c;
}

std::string potRow(const Corners& c) {
  std::string row;
  for (const auto& p : c) row += std::to_string(p.x()) + " " + std::to_string(p.y()) + " ";
  return row;
}

// `frames` synthetic frames 320 x 240 as dir/<sub>/NNNNNNNN.png (from 1).
void writeFrames(const fs::path& dir, int frames) {
  fs::create_directories(dir);
  for (int i = 1; i <= frames; ++i) {
    char name[32];
    std::snprintf(name, sizeof name, "%08d.png", i);
    cv::imwrite((dir / name).string(), texturedFrame(cornersAt(i), 320, 240, 128));
  }
}

// A POT folder: 6 frames in frames/, an annotation of 8 rows (an excerpt's:
// rows 7, 8 have no image), frame 3 not annotated, frame 5 flagged; CRLF
// line ends as in POT's own files.
void writePotSequence(const fs::path& dir, const std::string& prefix = "") {
  writeFrames(dir / "frames", 6);
  std::string points, flags;
  for (int i = 1; i <= 8; ++i) {
    points += (i == 3 ? std::string("0 0 0 0 0 0 0 0") : potRow(cornersAt(i))) + "\r\n";
    flags += (i == 5 ? "1" : "0") + std::string("\r\n");
  }
  writeTextAtomic((dir / (prefix + "gt_points.txt")).string(), points);
  writeTextAtomic((dir / (prefix + "flag.txt")).string(), flags);
}

TEST(PotReader, ReadsFramesAnnotationAndFlags) {
  const testing::TempDir tmp("pot_reader");
  writePotSequence(tmp.path() / "V25_2", "V25_2_");
  const BenchmarkSequence seq = readPotSequence(tmp / "V25_2");
  EXPECT_EQ(seq.name, "V25_2");
  EXPECT_EQ(seq.format, "pot");
  EXPECT_EQ(seq.first_frame, 1);
  EXPECT_EQ(seq.annotation_files.size(), 2u);
  // Frames 1, 2, 4, 5, 6: 3 has no annotation, 7 and 8 no image; 5 flagged.
  ASSERT_EQ(seq.reference.size(), 5u);
  const std::vector<int> frames = {1, 2, 4, 5, 6};
  for (std::size_t i = 0; i < frames.size(); ++i) {
    EXPECT_EQ(seq.reference[i].frame, frames[i]);
    EXPECT_EQ(seq.reference[i].ok, frames[i] != 5);
    EXPECT_LT(cornerError(seq.reference[i].corners, cornersAt(frames[i])), 1e-5);
  }
  EXPECT_LT(cornerError(seq.init, cornersAt(1)), 1e-5);
  // The frames play back numbered as the annotation's rows.
  FrameSource src(seq.frames, seq.first_frame);
  cv::Mat f;
  int n = 0;
  while (src.read(f)) EXPECT_EQ(src.index(), ++n);
  EXPECT_EQ(n, 6);
}

TEST(PotReader, FramesBesideTheAnnotationAndNoFlags) {
  const testing::TempDir tmp("pot_flat");
  writeFrames(tmp.path(), 3);
  writeTextAtomic(tmp / "gt_points.txt", potRow(cornersAt(1)) + "\n" + potRow(cornersAt(2)) + "\n\n");
  const BenchmarkSequence seq = readPotSequence(tmp.str());
  EXPECT_EQ(fs::path(seq.frames).parent_path(), tmp.path());
  ASSERT_EQ(seq.reference.size(), 2u);
  EXPECT_TRUE(seq.reference[1].ok);  // without flag.txt every annotated frame is scored
}

TEST(PotReader, MalformedInputsNameTheFileAndRow) {
  const testing::TempDir tmp("pot_bad");
  const fs::path d = tmp.path() / "seq";
  writeFrames(d / "frames", 3);
  const std::string good = potRow(cornersAt(1)) + "\n" + potRow(cornersAt(2)) + "\n";
  auto error = [&] { return errorOf([&] { readPotSequence(d.string()); }); };
  EXPECT_TRUE(contains(error(), "no annotation file")) << error();
  writeTextAtomic((d / "gt_points.txt").string(), good + "1 2 3 4 5 6 7\n");
  EXPECT_TRUE(contains(error(), "gt_points.txt row 3: 8 numbers expected")) << error();
  writeTextAtomic((d / "gt_points.txt").string(), good + "1 2 3 4 5 6 7 x\n");
  EXPECT_TRUE(contains(error(), "gt_points.txt row 3")) << error();
  writeTextAtomic((d / "gt_points.txt").string(), "0 0 0 0 0 0 0 0\n" + good);
  EXPECT_TRUE(contains(error(), "frame 1 is not annotated")) << error();
  writeTextAtomic((d / "gt_points.txt").string(), good);
  writeTextAtomic((d / "flag.txt").string(), "0\nyes\n");
  EXPECT_TRUE(contains(error(), "flag.txt row 2")) << error();
  writeTextAtomic((d / "flag.txt").string(), "0\n");
  EXPECT_TRUE(contains(error(), "flag.txt: 1 rows")) << error();
  writeTextAtomic((d / "flag.txt").string(), "0\n0\n");
  EXPECT_EQ(error(), "");
  writeTextAtomic((d / "V1_gt_points.txt").string(), good);
  EXPECT_TRUE(contains(error(), "several files end in gt_points.txt")) << error();
  fs::remove(d / "V1_gt_points.txt");
  fs::rename(d / "frames" / "00000001.png", d / "frames" / "00000000.png");
  EXPECT_TRUE(contains(error(), "its frames start at 0")) << error();
  fs::remove_all(d / "frames");
  EXPECT_TRUE(contains(error(), "no numbered images")) << error();
  EXPECT_TRUE(contains(errorOf([&] { readPotSequence(tmp / "missing"); }), "not a directory"));
}

// An MTF sequence: annotation file `name`.txt beside the folder `name`/.
void writeMtf(const fs::path& file, const std::string& header, const std::string& sep, bool named, int rows) {
  std::string text = header + "\r\n";
  for (int i = 1; i <= rows; ++i) {
    char name[32];
    std::snprintf(name, sizeof name, "%08d.png", i);
    text += named ? std::string(name) : std::to_string(i);
    for (const auto& p : cornersAt(i)) text += sep + std::to_string(p.x()) + sep + std::to_string(p.y());
    text += "\r\n";
  }
  writeTextAtomic(file.string(), text);
}

TEST(MtfReader, HeaderVariantsNamedAndNumberedFrames) {
  const testing::TempDir tmp("mtf_reader");
  writeFrames(tmp.path() / "nl_book", 4);
  // Tabs, named frames, rows past the last image (dropped).
  writeMtf(tmp.path() / "nl_book.txt", "frame\tulx\tuly\turx\tury\tlrx\tlry\tllx\tlly", "\t", true, 6);
  BenchmarkSequence seq = readBenchmarkSequence(tmp / "nl_book.txt");
  EXPECT_EQ(seq.format, "mtf");
  EXPECT_EQ(seq.name, "nl_book");
  EXPECT_EQ(seq.first_frame, 1);
  ASSERT_EQ(seq.reference.size(), 4u);
  EXPECT_EQ(seq.reference.back().frame, 4);
  EXPECT_LT(cornerError(seq.reference[2].corners, cornersAt(3)), 1e-5);
  EXPECT_TRUE(seq.reference[2].ok);
  FrameSource src(seq.frames, seq.first_frame);
  EXPECT_EQ(src.firstIndex(), 1);
  // Spaces, upper case, numbered frames in the file's own folder (frames/).
  writeFrames(tmp.path() / "other" / "frames", 3);
  writeMtf(tmp.path() / "other" / "gt.txt", "Frame  ULX ULY URX URY LRX LRY LLX LLY", "  ", false, 3);
  seq = readMtfSequence(tmp.path() / "other" / "gt.txt");
  ASSERT_EQ(seq.reference.size(), 3u);
  EXPECT_EQ(fs::path(seq.frames).parent_path(), tmp.path() / "other" / "frames");
  EXPECT_LT(cornerError(seq.init, cornersAt(1)), 1e-5);
}

TEST(MtfReader, MalformedInputsNameTheFileAndRow) {
  const testing::TempDir tmp("mtf_bad");
  writeFrames(tmp.path() / "seq", 3);
  const fs::path f = tmp.path() / "seq.txt";
  const std::string header = "frame ulx uly urx ury lrx lry llx lly";
  auto error = [&] { return errorOf([&] { readMtfSequence(f.string()); }); };
  writeMtf(f, "frame ulx uly urx ury lrx lry llx", " ", true, 3);
  EXPECT_TRUE(contains(error(), "seq.txt row 1: the header")) << error();
  writeTextAtomic(f.string(), header + "\n00000001.png 1 2 3 4 5 6 7 8\n00000002.png 1 2 3 4 5 6 7\n");
  EXPECT_TRUE(contains(error(), "seq.txt row 3: 9 fields expected")) << error();
  writeTextAtomic(f.string(), header + "\n00000002.png 1 2 3 4 5 6 7 8\n00000001.png 1 2 3 4 5 6 7 8\n");
  EXPECT_TRUE(contains(error(), "seq.txt row 3: frame 1 does not come after")) << error();
  writeTextAtomic(f.string(), header + "\n00000001.png 1 2 3 4 5 6 7 8\nimg00000002.png 1 2 3 4 5 6 7 8\n");
  EXPECT_TRUE(contains(error(), "does not follow the first row's")) << error();
  writeTextAtomic(f.string(), header + "\n00000001.png 1 2 3 4 5 6 7 nan\n");
  EXPECT_TRUE(contains(error(), "seq.txt row 2")) << error();
  writeTextAtomic(f.string(), header + "\nframe00001.jpg 1 2 3 4 5 6 7 8\n");
  EXPECT_TRUE(contains(error(), "no frames found (frame00001.jpg")) << error();
  writeTextAtomic(f.string(), header + "\n");
  EXPECT_TRUE(contains(error(), "no frame after the header")) << error();
  EXPECT_TRUE(contains(errorOf([&] { readBenchmarkSequence(tmp / "nothing"); }), "neither a POT folder"));
}

TrackRow row(int frame, const Corners& c, bool ok = true) {
  TrackRow r;
  r.frame = frame;
  r.corners = c;
  r.ok = ok;
  return r;
}

Corners shifted(const Corners& c, double dx) {
  Corners out = c;
  for (auto& p : out) p.x() += dx;
  return out;
}

TEST(BenchmarkScore, ScoresAsTheBenchmarksDo) {
  const Corners q = exampleQuad();
  // Reference: frames 0..6; frame 5 flagged (not scored).
  std::vector<TrackRow> ref;
  for (int i = 0; i <= 6; ++i) ref.push_back(row(i, q, i != 5));
  // Track: 0 init (not scored), 1 at 1 px, 2 at 10 px reported ok (silent),
  // 3 lost on the spot (a failure, not silent), 4 missing, 5 far (not
  // scored), 6 at 12 px ok.
  const std::vector<TrackRow> track = {row(0, q), row(1, shifted(q, 1)), row(2, shifted(q, 10)), row(3, q, false),
                                       row(5, shifted(q, 50)), row(6, shifted(q, 12))};
  const BenchmarkScore s = scoreTrack(track, ref);
  EXPECT_EQ(s.scored, 5);
  EXPECT_EQ(s.lost, 2);
  EXPECT_EQ(s.silent, 2);
  EXPECT_DOUBLE_EQ(s.p5, 1.0 / 5);
  EXPECT_DOUBLE_EQ(s.p15, 3.0 / 5);
  EXPECT_NEAR(s.mean_px, (1.0 + 10 + 12) / 3, 1e-12);
  ASSERT_EQ(s.errors.size(), 5u);
  EXPECT_TRUE(std::isinf(s.errors[2]) && std::isinf(s.errors[3]));
  EXPECT_DOUBLE_EQ(precisionAt(s.errors, 11), 2.0 / 5);
  // Nothing scored: zero precision, no mean.
  const BenchmarkScore none = scoreTrack({row(0, q)}, {row(0, q)});
  EXPECT_EQ(none.scored, 0);
  EXPECT_EQ(none.p5, 0);
  EXPECT_TRUE(std::isnan(none.mean_px));
}

TEST(BenchmarkScore, PotSequenceTrackedEndToEnd) {
  const testing::TempDir tmp("pot_track");
  writePotSequence(tmp.path() / "seq");
  const BenchmarkSequence seq = readPotSequence(tmp / "seq");
  FrameSource src(seq.frames, seq.first_frame);
  EccTracker ecc;
  TrackRunOptions ro;
  ro.progress = false;
  std::vector<TrackRow> rows;
  runTracking(src, ecc, seq.init, nullptr, ro, &rows);
  ASSERT_EQ(rows.size(), 6u);
  const BenchmarkScore s = scoreTrack(rows, seq.reference);
  EXPECT_EQ(s.scored, 3);  // frames 2, 4, 6
  EXPECT_EQ(s.lost, 0);
  EXPECT_EQ(s.silent, 0);
  EXPECT_EQ(s.p5, 1.0);
  EXPECT_LT(s.mean_px, 0.5);
  // A track that starts elsewhere is scored as lost where it is far.
  std::vector<TrackRow> off = rows;
  for (std::size_t i = 1; i < off.size(); ++i) off[i].corners = shifted(off[i].corners, 20);
  const BenchmarkScore bad = scoreTrack(off, seq.reference);
  EXPECT_EQ(bad.silent, 3);
  EXPECT_EQ(bad.p15, 0);
}

TEST(BenchmarkReference, PartOfTheTargetFollowsTheAnnotation) {
  // Annotation: a 200 x 100 rectangle at (10, 20); its unit square's
  // (0.25..0.75) x (0.5..1) part is the rectangle's matching part.
  Corners rect = rectangleQuad(200, 100);
  for (auto& p : rect) p += Eigen::Vector2d(10, 20);
  Corners unit = rectangleQuad(0.5, 0.5);
  for (auto& p : unit) p += Eigen::Vector2d(0.25, 0.5);
  Corners degenerate;
  degenerate.fill(Eigen::Vector2d(1, 1));
  const auto part = partOfReference({row(1, rect), row(2, degenerate, false)}, unit);
  ASSERT_EQ(part.size(), 2u);
  Corners expected = rectangleQuad(100, 50);
  for (auto& p : expected) p += Eigen::Vector2d(60, 70);
  EXPECT_LT(cornerError(part[0].corners, expected), 1e-9);
  EXPECT_TRUE(std::isnan(part[1].corners[0].x()));
  EXPECT_FALSE(errorOf([&] { partOfReference({row(1, degenerate)}, unit); }).empty());
}

TEST(BenchmarkPlot, PrecisionCurvesRiseToTheShareTracked) {
  const std::vector<double> errors = {0.5, 2, 4, 30, std::numeric_limits<double>::infinity()};
  const LinePlot plot = precisionPlot({{"a", errors}, {"b", {1, 1}}}, "precision");
  ASSERT_EQ(plot.series.size(), 2u);
  const PlotSeries& a = plot.series[0];
  EXPECT_EQ(a.x.front(), 0);
  EXPECT_EQ(a.x.back(), 20);
  for (std::size_t i = 1; i < a.y.size(); ++i) EXPECT_GE(a.y[i], a.y[i - 1]);
  EXPECT_DOUBLE_EQ(a.y.back(), 3.0 / 5);  // the 30 px and the lost frame never count
  EXPECT_DOUBLE_EQ(plot.series[1].y.back(), 1.0);
  const cv::Mat img = drawLinePlot(plot);
  EXPECT_FALSE(img.empty());
}

}  // namespace
}  // namespace invjac
