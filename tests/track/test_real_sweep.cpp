// Real footage: the robustness sweep of datasets/real/sweep.json (each
// entry's initial quadrilateral with every learning seed, the tracker with
// its defaults set up as invjac-track sets it up) must report no frame ok
// while more than 5 px from the reference; and on the bundled POT sequence
// the default track must hold as precisely as ECC's.
//
// References: POT's annotation (a part of the target: the annotation's
// homography applied to the part), or for ViSP's footage (visp-images-data;
// the entries skip without it) ECC's track where ECC and LK-Ceres agree
// within 1 px (datasets/real/visp/<name>/reference.csv, status ok; made by
// scripts/make-real-references.sh).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>

#include "invjac/core/atomic_file.hpp"
#include "invjac/core/parallel.hpp"
#include "invjac/io/frame_source.hpp"
#include "invjac/track/benchmark.hpp"
#include "invjac/track/run.hpp"
#include "invjac/track/track_setup.hpp"
#include "synthetic.hpp"

namespace fs = std::filesystem;

namespace invjac {
namespace {

const fs::path kSource(INVJAC_SOURCE_DIR);

const nlohmann::json& manifest() {
  static const nlohmann::json m = nlohmann::json::parse(readText((kSource / "datasets/real/sweep.json").string()));
  return m;
}

// ViSP's images: $VISP_IMAGES (as scripts/make-*.sh), else as ViSP's own
// tools find them, else the Debian package's.
fs::path vispImages() {
  if (const char* env = std::getenv("VISP_IMAGES"); env && *env) return env;
  if (const char* env = std::getenv("VISP_INPUT_IMAGE_PATH"); env && *env) return fs::path(env) / "ViSP-images";
  return "/usr/share/visp-images-data/ViSP-images";
}

Corners cornersFrom(const nlohmann::json& v) {
  Eigen::Matrix<double, 8, 1> q;
  for (int i = 0; i < 8; ++i) q[i] = v.at(static_cast<std::size_t>(i)).get<double>();
  return quadFromVector(q);
}

// One entry resolved: its frames in memory, initial corners and reference.
struct RealSequence {
  std::string name;
  std::vector<cv::Mat> frames;
  std::vector<int> numbers;  // the frames' numbers
  Corners init{};
  std::vector<TrackRow> reference;  // ok: scored
  std::string skip;                 // why it cannot run here ("" : it can)
};

// Under the sanitizers the first 25 frames (same assertions).
int maxFrames() { return testing::sanitized() ? 25 : 0; }

// The frames up to the reference's last scored one (no frame after it can
// fail), at most maxFrames() of them; the reference is cut there too.
void loadFrames(const std::string& spec, int first, RealSequence& seq) {
  int last_scored = -1;
  for (const TrackRow& r : seq.reference)
    if (r.ok) last_scored = r.frame;
  FrameSource src(spec, first);
  cv::Mat f;
  while ((maxFrames() <= 0 || static_cast<int>(seq.frames.size()) < maxFrames()) && src.read(f)) {
    seq.frames.push_back(f.clone());
    seq.numbers.push_back(src.index());
    if (src.index() >= last_scored) break;
  }
  const int last = seq.numbers.empty() ? -1 : seq.numbers.back();
  seq.reference.erase(std::remove_if(seq.reference.begin(), seq.reference.end(),
                                     [&](const TrackRow& r) { return r.frame > last; }),
                      seq.reference.end());
}

RealSequence loadEntry(const nlohmann::json& e) {
  RealSequence seq;
  seq.name = e.at("name").get<std::string>();
  if (e.contains("pot")) {
    const BenchmarkSequence pot = readPotSequence((kSource / e.at("pot").get<std::string>()).string());
    seq.reference = e.contains("part") ? partOfReference(pot.reference, cornersFrom(e.at("part"))) : pot.reference;
    seq.init = seq.reference.front().corners;  // frame 1 is annotated (the reader checks)
    loadFrames(pot.frames, pot.first_frame, seq);
    return seq;
  }
  const fs::path frames = vispImages() / e.at("visp").get<std::string>();
  if (!fs::is_directory(frames.parent_path())) {
    seq.skip = "ViSP's images are not installed (" + frames.parent_path().string() +
               "): install visp-images-data (scripts/install-deps.sh does) or set VISP_IMAGES to its ViSP-images folder";
    return seq;
  }
  seq.init = cornersFrom(e.at("init"));
  seq.reference = readCornerTrack((kSource / "datasets/real/visp" / seq.name / "reference.csv").string());
  loadFrames(frames.string(), -1, seq);
  return seq;
}

TrackRow trackRow(int frame, const Corners& corners, bool ok) {
  TrackRow r;
  r.frame = frame;
  r.corners = corners;
  r.ok = ok;
  return r;
}

struct SweepRun {
  int seed = 0;
  BenchmarkScore score;
  std::vector<int> silent_frames;
  double worst_px = 0;
};

// The default tracker, set up as invjac-track sets it up (TrackSetup), one
// learning seed, over the frames in memory.
SweepRun track(const RealSequence& seq, int seed) {
  TrackRequest request;
  request.corners = seq.init;
  request.learn.seed = static_cast<std::uint64_t>(seed);
  request.given.seed = true;
  request.learn.threads = 1;  // the runs go in parallel
  request.learn.progress = false;
  const TrackSetup setup(request, "", seq.frames.front().size(), seq.numbers.front());
  TrackSession session(setup);
  session.initialize(seq.frames.front(), setup.initialCorners());
  std::vector<TrackRow> rows = {trackRow(seq.numbers.front(), setup.initialCorners(), true)};
  for (std::size_t i = 1; i < seq.frames.size(); ++i) {
    const TrackSession::Step step = session.track(seq.frames[i]);
    rows.push_back(trackRow(seq.numbers[i], step.track.corners, step.track.ok()));
  }
  SweepRun run;
  run.seed = seed;
  run.score = scoreTrack(rows, seq.reference);
  // The frames behind the silent count, for the message.
  std::map<int, const TrackRow*> ref;
  for (const TrackRow& r : seq.reference)
    if (r.ok) ref[r.frame] = &r;
  for (std::size_t i = 1; i < rows.size(); ++i) {
    const auto it = ref.find(rows[i].frame);
    if (it == ref.end() || !rows[i].ok) continue;
    const double e = cornerError(rows[i].corners, it->second->corners);
    if (!(e <= kSilentFailurePx)) {
      run.silent_frames.push_back(rows[i].frame);
      run.worst_px = std::max(run.worst_px, std::isfinite(e) ? e : 1e9);
    }
  }
  return run;
}

std::vector<int> seeds() {
  std::vector<int> s = manifest().at("seeds").get<std::vector<int>>();
  if (testing::sanitized()) s.resize(1);
  return s;
}

std::string framesText(const std::vector<int>& frames) {
  std::string t;
  for (std::size_t i = 0; i < frames.size() && i < 10; ++i) t += (i ? " " : "") + std::to_string(frames[i]);
  return frames.size() > 10 ? t + " ..." : t;
}

class RealSweep : public ::testing::TestWithParam<std::string> {};

TEST_P(RealSweep, NoFrameOkWhileOff) {
  nlohmann::json entry;
  for (const auto& e : manifest().at("entries"))
    if (e.at("name") == GetParam()) entry = e;
  const RealSequence seq = loadEntry(entry);
  if (!seq.skip.empty()) GTEST_SKIP() << seq.skip;
  ASSERT_GE(seq.frames.size(), 2u);
  const std::vector<int> s = seeds();
  std::vector<SweepRun> runs(s.size());
  // Each run writes only its own slot: the same results at any thread count.
  parallelFor(s.size(), [&](std::size_t i) { runs[i] = track(seq, s[i]); });
  for (const SweepRun& r : runs) {
    const BenchmarkScore& b = r.score;
    std::printf("real sweep %-12s seed %d: %3zu frames, scored %3d, P@5 %.2f, mean %.2f px, lost %3d, silent %2d%s%s\n",
                seq.name.c_str(), r.seed, seq.frames.size(), b.scored, b.p5, b.mean_px, b.lost, b.silent,
                b.silent ? " at frames " : "", framesText(r.silent_frames).c_str());
    // A sweep entry that scores almost nothing tests nothing.
    EXPECT_GE(b.scored, testing::sanitized() ? 1 : 20) << seq.name << ": too few frames scored";
    EXPECT_EQ(b.silent, 0) << seq.name << " seed " << r.seed << ": " << b.silent
                           << " frames reported ok while more than 5 px from the reference (worst "
                           << std::round(r.worst_px * 10) / 10 << " px), frames " << framesText(r.silent_frames);
  }
  std::fflush(stdout);
}

std::vector<std::string> entryNames() {
  std::vector<std::string> names;
  for (const auto& e : manifest().at("entries")) names.push_back(e.at("name").get<std::string>());
  return names;
}

std::string entryTestName(const ::testing::TestParamInfo<std::string>& p) {
  std::string n = p.param;
  for (char& c : n)
    if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
  return n;
}

INSTANTIATE_TEST_SUITE_P(Entries, RealSweep, ::testing::ValuesIn(entryNames()), entryTestName);

TEST(RealSweepSetup, ManifestIsCompleteAndReferencesMatchIt) {
  // The sweep of the docs: 4 POT quadrilaterals, ViSP's three sequences, 5 seeds.
  EXPECT_EQ(manifest().at("seeds").size(), 5u);
  EXPECT_GE(entryNames().size(), 14u);
  for (const auto& e : manifest().at("entries")) {
    if (e.contains("pot")) continue;
    const std::string name = e.at("name").get<std::string>();
    // The committed reference starts at the entry's initial corners, and
    // its ok rows are the frames ECC and LK-Ceres agreed on.
    const auto ref = readCornerTrack((kSource / "datasets/real/visp" / name / "reference.csv").string());
    ASSERT_FALSE(ref.empty()) << name;
    EXPECT_LT(cornerError(ref.front().corners, cornersFrom(e.at("init"))), 1e-9) << name;
    const auto ok = std::count_if(ref.begin(), ref.end(), [](const TrackRow& r) { return r.ok; });
    EXPECT_GE(ok, 20) << name << ": the reference scores almost nothing";
  }
}

// The bundled POT excerpt: the default tracker holds every scored frame
// within 5 px but a few (P@5 >= min_p5) and is as precise as ECC (mean e_AL
// within max_mean_ratio_to_ecc of ECC's). ECC's track is stored (ECC takes
// 80 ms a frame at 720p); it is scored here against the annotation.
TEST(RealFootage, PotV25_2AsPreciseAsEcc) {
  const nlohmann::json& check = manifest().at("precision_check");
  const nlohmann::json entry = {{"name", "pot-doc"}, {"pot", check.at("pot")}};
  const RealSequence seq = loadEntry(entry);
  const SweepRun invjac = track(seq, static_cast<int>(TrackerLearnOptions{}.seed));
  std::vector<TrackRow> ecc = readCornerTrack((kSource / check.at("ecc_track").get<std::string>()).string());
  ASSERT_LT(cornerError(ecc.front().corners, seq.init), 1e-9) << "ECC's track starts elsewhere";
  const BenchmarkScore e = scoreTrack(ecc, seq.reference);
  std::printf("pot-V25_2: invjac P@5 %.2f mean %.3f px (lost %d, silent %d); ECC P@5 %.2f mean %.3f px\n",
              invjac.score.p5, invjac.score.mean_px, invjac.score.lost, invjac.score.silent, e.p5, e.mean_px);
  ASSERT_EQ(e.scored, invjac.score.scored);
  ASSERT_EQ(e.p5, 1.0) << "ECC's track does not hold the sequence: the comparison says nothing";
  EXPECT_GE(invjac.score.p5, check.at("min_p5").get<double>());
  EXPECT_LE(invjac.score.mean_px, check.at("max_mean_ratio_to_ecc").get<double>() * e.mean_px);
}

}  // namespace
}  // namespace invjac
