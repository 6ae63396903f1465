// Regression: every committed sequence folder with an expected.json (the
// bundled datasets/*, the held-out datasets/heldout/*: ray cast, never tuned
// on) runs through the tracker and must meet the thresholds recorded there,
// against its ground truth.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "invjac/core/atomic_file.hpp"
#include "invjac/io/frame_source.hpp"
#include "invjac/track/run.hpp"
#include "invjac/track/track_file.hpp"
#include "invjac/track/tracker.hpp"
#include "synthetic.hpp"

namespace fs = std::filesystem;

namespace invjac {
namespace {

// The sequence folders of `root` (below datasets/) that carry thresholds.
std::vector<std::string> withExpectations(const std::string& root) {
  std::vector<std::string> names;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(fs::path(INVJAC_SOURCE_DIR) / "datasets" / root, ec))
    if (fs::exists(e.path() / "expected.json") && fs::exists(e.path() / "groundtruth.csv"))
      names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

// Every run of dir/expected.json: the tracker with the defaults (and the
// run's `refine`) over the file's `frames` (all when it has none), each
// threshold the run gives. Under the sanitizers 25 frames, and only the
// sequences marked `under_sanitizers` when the file says.
void meetsRecordedThresholds(const fs::path& dir) {
  const auto expected = nlohmann::json::parse(readText((dir / "expected.json").string()));
  const auto gt = readCornerTrack((dir / "groundtruth.csv").string());
  ASSERT_FALSE(gt.empty());
  const int frames = expected.contains("frames") ? expected.at("frames").get<int>() : 0;
  const bool under_sanitizers = !expected.contains("under_sanitizers") || expected.at("under_sanitizers").get<bool>();
  if (testing::sanitized() && !under_sanitizers) GTEST_SKIP() << "not under the sanitizers";
  for (const auto& run : expected.at("runs")) {
    ASSERT_EQ(run.at("method").get<std::string>(), "invjac");
    TrackerLearnOptions learn;
    learn.threads = 2;
    TrackOptions opts;
    opts.refine = run.contains("refine") && run.at("refine").get<bool>();
    HyperplaneTracker tracker(learn, opts);
    FrameSource source(dir.string());
    TrackRunOptions ro;
    ro.progress = false;
    ro.max_frames = testing::sanitized() ? (frames > 0 ? std::min(frames, 25) : 25) : frames;
    const TrackSummary s = runTracking(source, tracker, gt.front().corners, &gt, ro);
    const std::string what = dir.filename().string() + (opts.refine ? " --refine" : "") + " (" +
                             std::to_string(s.frames) + " frames)";
    EXPECT_EQ(s.gt_frames, s.frames) << what;
    if (ro.max_frames > 0) {
      EXPECT_EQ(s.frames, ro.max_frames) << what;
    }
    EXPECT_LE(s.corner_error_mean_px, run.at("max_corner_error_mean_px").get<double>()) << what;
    EXPECT_LE(s.corner_error_median_px, run.at("max_corner_error_median_px").get<double>()) << what;
    EXPECT_LE(s.lost_frames, run.at("max_lost_frames").get<int>()) << what;
    if (run.contains("min_share_under_5px")) {
      EXPECT_GE(s.share_under_5px, run.at("min_share_under_5px").get<double>()) << what;
    }
    if (run.contains("max_silent_failures")) {
      EXPECT_LE(s.silent_failures, run.at("max_silent_failures").get<int>()) << what;
    }
  }
}

std::string testName(const ::testing::TestParamInfo<std::string>& param_info) {
  std::string n = param_info.param;
  for (char& c : n)
    if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
  return n;
}

class DatasetRegression : public ::testing::TestWithParam<std::string> {};

TEST_P(DatasetRegression, MeetsRecordedThresholds) {
  meetsRecordedThresholds(fs::path(INVJAC_SOURCE_DIR) / "datasets" / GetParam());
}

INSTANTIATE_TEST_SUITE_P(Datasets, DatasetRegression, ::testing::ValuesIn(withExpectations("")), testName);
GTEST_ALLOW_UNINSTANTIATED_PARAMETERIZED_TEST(DatasetRegression);

class HeldoutRegression : public ::testing::TestWithParam<std::string> {};

TEST_P(HeldoutRegression, MeetsRecordedThresholds) {
  meetsRecordedThresholds(fs::path(INVJAC_SOURCE_DIR) / "datasets" / "heldout" / GetParam());
}

INSTANTIATE_TEST_SUITE_P(Heldout, HeldoutRegression, ::testing::ValuesIn(withExpectations("heldout")), testName);
GTEST_ALLOW_UNINSTANTIATED_PARAMETERIZED_TEST(HeldoutRegression);

TEST(DatasetRegressionSetup, DatasetsArePresent) {
  // The five committed sequences all carry thresholds, and so do the held-out ones.
  EXPECT_GE(withExpectations("").size(), 5u);
  EXPECT_GE(withExpectations("heldout").size(), 3u);
}

}  // namespace
}  // namespace invjac
