// Regression on the held-out sequences (datasets/heldout/, ray cast, never
// tuned on): each one with an expected.json runs through the tracker on its
// first `frames` frames and must meet the thresholds recorded there against
// its ground truth, silent failures (ok while > 5 px off) included.
#include <gtest/gtest.h>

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

std::vector<std::string> heldoutWithExpectations() {
  std::vector<std::string> names;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(fs::path(INVJAC_SOURCE_DIR) / "datasets" / "heldout", ec))
    if (fs::exists(e.path() / "expected.json") && fs::exists(e.path() / "groundtruth.csv"))
      names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

class HeldoutRegression : public ::testing::TestWithParam<std::string> {};

TEST_P(HeldoutRegression, MeetsRecordedThresholds) {
  const fs::path dir = fs::path(INVJAC_SOURCE_DIR) / "datasets" / "heldout" / GetParam();
  const auto expected = nlohmann::json::parse(readText((dir / "expected.json").string()));
  const auto gt = readCornerTrack((dir / "groundtruth.csv").string());
  ASSERT_FALSE(gt.empty());
  const int frames = expected.at("frames").get<int>();
  // Learning is slow under the sanitizers: two sequences stand for the set there.
  if (testing::sanitized() && !expected.at("under_sanitizers").get<bool>()) GTEST_SKIP() << "not under the sanitizers";
  for (const auto& run : expected.at("runs")) {
    ASSERT_EQ(run.at("method").get<std::string>(), "invjac");
    LearnConfig learn;
    learn.threads = 2;
    HyperplaneTracker tracker(learn, TrackOptions{});
    FrameSource source(dir.string());
    TrackRunOptions ro;
    ro.progress = false;
    // Under the sanitizers a shorter prefix (same thresholds).
    ro.max_frames = testing::sanitized() ? std::min(frames, 25) : frames;
    const TrackSummary s = runTracking(source, tracker, gt.front().corners, &gt, ro);
    const std::string what = GetParam() + " (" + std::to_string(ro.max_frames) + " frames)";
    EXPECT_EQ(s.gt_frames, ro.max_frames) << what;
    EXPECT_LE(s.corner_error_mean_px, run.at("max_corner_error_mean_px").get<double>()) << what;
    EXPECT_LE(s.corner_error_median_px, run.at("max_corner_error_median_px").get<double>()) << what;
    EXPECT_LE(s.silent_failures, run.at("max_silent_failures").get<int>()) << what;
    EXPECT_LE(s.lost_frames, run.at("max_lost_frames").get<int>()) << what;
  }
}

INSTANTIATE_TEST_SUITE_P(Heldout, HeldoutRegression, ::testing::ValuesIn(heldoutWithExpectations()),
                         [](const ::testing::TestParamInfo<std::string>& param_info) {
                           std::string n = param_info.param;
                           for (char& c : n)
                             if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
                           return n;
                         });
GTEST_ALLOW_UNINSTANTIATED_PARAMETERIZED_TEST(HeldoutRegression);

TEST(HeldoutRegressionSetup, SequencesArePresent) { EXPECT_GE(heldoutWithExpectations().size(), 3u); }

}  // namespace
}  // namespace invjac
