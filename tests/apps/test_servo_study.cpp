// invjac-servo --study as a job array: the shards of a study, merged by
// --merge-study, give the files of the whole study, byte for byte (but the
// run time in study.json), whatever the thread counts.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "../common/temp_dir.hpp"
#include "child_process.hpp"

namespace fs = std::filesystem;

namespace invjac {
namespace {

const std::vector<std::string> kStudy = {"--study", "--scenario", "paper-rot50", "--method", "ibvs-mean,jplus-points",
                                         "--levels", "tilt:20:0.0333Z,roll:170:0.0333Z", "--trials", "5",
                                         "--study-iterations", "300", "--no-cache", "--quiet"};

testing::AppResult servo(std::vector<std::string> args, const std::string& dir) {
  return testing::runApp("invjac-servo", args, dir, 300);
}

std::vector<std::string> with(std::vector<std::string> a, const std::vector<std::string>& more) {
  a.insert(a.end(), more.begin(), more.end());
  return a;
}

nlohmann::json withoutTiming(const std::string& path) {
  nlohmann::json j = nlohmann::json::parse(testing::slurp(path));
  j.erase("seconds");
  return j;
}

TEST(ServoStudyApp, MergedShardsEqualTheWholeStudy) {
  const testing::TempDir tmp("servo_shards");
  const std::string d = tmp.str();
  const auto whole = servo(with(kStudy, {"--threads", "2", "--out", d + "/whole"}), d);
  ASSERT_EQ(whole.exit_code, 0) << whole.err;
  std::vector<std::string> merge = {"--merge-study"};
  for (int k = 1; k <= 3; ++k) {
    const std::string out = d + "/shard" + std::to_string(k);
    const auto r = servo(with(kStudy, {"--threads", "1", "--shard", std::to_string(k) + "/3", "--out", out}), d);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.out.find("shard " + std::to_string(k) + "/3"), std::string::npos) << r.out;
    merge.insert(merge.begin() + 1, out);  // any order
  }
  const auto merged = servo(with(merge, {"--out", d + "/merged", "--quiet"}), d);
  ASSERT_EQ(merged.exit_code, 0) << merged.err;
  for (const char* f : {"study.csv", "study_rates.csv", "success_tilt.png", "success_roll.png"})
    EXPECT_EQ(testing::slurp(d + "/merged/" + f), testing::slurp(d + "/whole/" + f)) << f;
  EXPECT_EQ(withoutTiming(d + "/merged/study.json"), withoutTiming(d + "/whole/study.json"));
  EXPECT_FALSE(withoutTiming(d + "/merged/study.json").contains("shard"));
  EXPECT_EQ(withoutTiming(d + "/shard2/study.json").at("shard"), "2/3");
  // The rates table on stdout is the whole study's too.
  EXPECT_EQ(merged.out.substr(0, merged.out.find("study:")), whole.out.substr(0, whole.out.find("study:")));

  // A missing shard is refused, and the output may not be one of the inputs.
  const auto missing = servo({"--merge-study", d + "/shard1", d + "/shard3", "--out", d + "/m2", "--quiet"}, d);
  EXPECT_EQ(missing.exit_code, 1);
  EXPECT_NE(missing.err.find("shard 2/3 is missing"), std::string::npos) << missing.err;
  const auto onto = servo({"--merge-study", d + "/shard1", d + "/shard2", d + "/shard3", "--out", d + "/shard1"}, d);
  EXPECT_EQ(onto.exit_code, 1);
  EXPECT_NE(onto.err.find("is one of the shards"), std::string::npos) << onto.err;
  const auto bad = servo(with(kStudy, {"--shard", "4/3", "--out", d + "/bad"}), d);
  EXPECT_EQ(bad.exit_code, 1);
  EXPECT_NE(bad.err.find("expected K/N"), std::string::npos) << bad.err;
}

}  // namespace
}  // namespace invjac
