// Regression: every committed dataset with an expected.json runs through the
// tracker and must meet the thresholds recorded there, against its ground truth.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "invjac/core/atomic_file.hpp"
#include "invjac/io/frame_source.hpp"
#include "invjac/track/track_file.hpp"
#include "invjac/track/run.hpp"
#include "invjac/track/tracker.hpp"
#include "synthetic.hpp"

namespace fs = std::filesystem;

namespace invjac {
namespace {

std::vector<std::string> datasetsWithExpectations() {
  std::vector<std::string> names;
  const fs::path root = fs::path(INVJAC_SOURCE_DIR) / "datasets";
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(root, ec))
    if (fs::exists(e.path() / "expected.json") && fs::exists(e.path() / "groundtruth.csv"))
      names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

class DatasetRegression : public ::testing::TestWithParam<std::string> {};

TEST_P(DatasetRegression, MeetsRecordedThresholds) {
  const fs::path dir = fs::path(INVJAC_SOURCE_DIR) / "datasets" / GetParam();
  const auto expected = nlohmann::json::parse(readText((dir / "expected.json").string()));
  const auto gt = readCornerTrack((dir / "groundtruth.csv").string());
  ASSERT_FALSE(gt.empty());
  for (const auto& run : expected.at("runs")) {
    ASSERT_EQ(run.at("method").get<std::string>(), "invjac");
    const bool refine = run.contains("refine") && run.at("refine").is_boolean() && run.at("refine") == true;
    LearnConfig learn;
    learn.threads = 2;
    TrackOptions opts;
    opts.refine = refine;
    HyperplaneTracker tracker(learn, opts);
    FrameSource source(dir.string());
    TrackRunOptions ro;
    ro.progress = false;
    // Under the sanitizers the first frames only (same thresholds).
    if (testing::sanitized()) ro.max_frames = 25;
    const TrackSummary s = runTracking(source, tracker, gt.front().corners, &gt, ro);
    const std::string what = GetParam() + (refine ? " --refine" : "");
    EXPECT_EQ(s.gt_frames, s.frames) << what;
    EXPECT_LE(s.corner_error_mean_px, run.at("max_corner_error_mean_px").get<double>()) << what;
    EXPECT_LE(s.corner_error_median_px, run.at("max_corner_error_median_px").get<double>()) << what;
    EXPECT_GE(s.share_under_5px, run.at("min_share_under_5px").get<double>()) << what;
    EXPECT_LE(s.lost_frames, run.at("max_lost_frames").get<int>()) << what;
  }
}

INSTANTIATE_TEST_SUITE_P(Datasets, DatasetRegression, ::testing::ValuesIn(datasetsWithExpectations()),
                         [](const ::testing::TestParamInfo<std::string>& param_info) {
                           std::string n = param_info.param;
                           for (char& c : n)
                             if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
                           return n;
                         });
GTEST_ALLOW_UNINSTANTIATED_PARAMETERIZED_TEST(DatasetRegression);

TEST(DatasetRegressionSetup, DatasetsArePresent) {
  // The five committed sequences all carry thresholds.
  EXPECT_GE(datasetsWithExpectations().size(), 5u);
}

}  // namespace
}  // namespace invjac
