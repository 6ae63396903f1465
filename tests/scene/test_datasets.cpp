// The committed datasets under datasets/: they play back through the reader,
// their ground truth matches the frames, and regenerating them with the
// recorded parameters reproduces them exactly. Also the leave-view model end
// to end (generated here, not committed).
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "invjac/core/atomic_file.hpp"
#include "invjac/scene/sequence.hpp"
#include "invjac/scene/dataset.hpp"
#include "../common/temp_dir.hpp"

namespace fs = std::filesystem;

namespace invjac {
namespace {

const char* kDatasets[] = {"slow", "fast", "very-fast", "photometric", "blur-occlusion"};

std::string datasetDir(const std::string& name) { return std::string(INVJAC_SOURCE_DIR) + "/datasets/" + name; }

// Pixels at least 3 px inside the target's image quadrilateral.
cv::Mat targetMask(const PinholeCamera& cam, const Corners& c) {
  cv::Mat mask = cv::Mat::zeros(cam.height, cam.width, CV_8U);
  std::vector<cv::Point> poly;
  for (const auto& p : c) poly.emplace_back(cvRound(p.x()), cvRound(p.y()));
  cv::fillConvexPoly(mask, poly, cv::Scalar(255));
  cv::erode(mask, mask, cv::Mat::ones(7, 7, CV_8U));
  return mask;
}

double correlation(const cv::Mat& a8, const cv::Mat& b8, const cv::Mat& mask) {
  cv::Mat a, b;
  a8.convertTo(a, CV_64F);
  b8.convertTo(b, CV_64F);
  cv::Scalar ma, sa, mb, sb;
  cv::meanStdDev(a, ma, sa, mask);
  cv::meanStdDev(b, mb, sb, mask);
  cv::Mat prod = (a - ma[0]).mul(b - mb[0]);
  return cv::mean(prod, mask)[0] / (sa[0] * sb[0]);
}

nlohmann::json meta(const SequenceReader& r) { return nlohmann::json::parse(r.metaJson()); }

bool clean(const nlohmann::json& m) {
  const auto& p = m.at("perturbations");
  return p.at("photometric") == false && p.at("motion_blur") == false && p.at("occluder") == false &&
         p.at("noise_sigma") == 0.0;
}

TEST(Datasets, PlayBackWithConsistentGroundTruth) {
  for (const char* name : kDatasets) {
    SCOPED_TRACE(name);
    const SequenceReader r(datasetDir(name));
    ASSERT_GE(r.size(), 100u);
    ASSERT_TRUE(r.hasPoses());
    ASSERT_TRUE(r.hasTarget());
    const nlohmann::json m = meta(r);
    EXPECT_EQ(m.at("frames").get<std::size_t>(), r.size());
    // Ground-truth corners are the projections of the target corners.
    double mean = 0, max = 0;
    for (std::size_t k = 0; k < r.size(); ++k) {
      const Corners c = projectCorners(r.camera(), r.target(), r.poses()[k]);
      for (std::size_t i = 0; i < 4; ++i) EXPECT_LT((c[i] - r.groundTruth()[k][i]).norm(), 1e-9) << "frame " << k;
      if (k > 0) {
        const double d = cornerDistance(r.groundTruth()[k - 1], r.groundTruth()[k]);
        mean += d / static_cast<double>(r.size() - 1);
        max = std::max(max, d);
      }
    }
    // meta.json records the measured motion.
    EXPECT_NEAR(m.at("corner_motion_px").at("mean").get<double>(), mean, 1e-6);
    EXPECT_NEAR(m.at("corner_motion_px").at("max").get<double>(), max, 1e-6);
  }
}

TEST(Datasets, FramesMatchReRenderedPoses) {
  for (const char* name : kDatasets) {
    SCOPED_TRACE(name);
    const SequenceReader r(datasetDir(name));
    const ViewRenderer renderer(r.camera(), r.target());
    const bool exact = clean(meta(r));
    for (std::size_t k : {std::size_t{0}, r.size() / 2, r.size() - 3}) {
      const cv::Mat frame = r.frame(k);
      const cv::Mat mask = targetMask(r.camera(), r.groundTruth()[k]);
      const cv::Mat view = renderer.render(r.poses()[k]);
      if (exact) {
        // poses.csv stores theta-u, so the rotation differs in the last bits:
        // a few pixels may round the other way.
        cv::Mat diff;
        cv::absdiff(frame, view, diff);
        EXPECT_LE(cv::norm(diff, cv::NORM_INF), 1.0) << "frame " << k;
        EXPECT_LT(cv::countNonZero(diff), static_cast<int>(diff.total() / 1000)) << "frame " << k;
      }
      // Perturbed or not, the frame is the view of its own pose, not of a
      // neighbour's (gain, bias, noise, blur and the occluder lower the
      // correlation but keep it highest at the right frame).
      const double own = correlation(frame, view, mask);
      EXPECT_GT(own, exact ? 0.999 : 0.6) << "frame " << k;
      for (std::size_t j : {k + 2, k >= 2 ? k - 2 : k + 1})
        EXPECT_GT(own, correlation(frame, renderer.render(r.poses()[j]), mask)) << "frame " << k << " vs " << j;
    }
  }
}

TEST(Datasets, RegenerationReproducesTheCommittedFiles) {
  const int frames = std::getenv("INVJAC_SANITIZED") ? 1 : 3;
  for (const char* name : kDatasets) {
    SCOPED_TRACE(name);
    const SequenceReader r(datasetDir(name));
    const nlohmann::json m = meta(r);
    const testing::TempDir tmp(std::string("ds_") + name);
    DatasetOptions opt;
    opt.out_dir = tmp.str();
    opt.motion = parseMotionModel(m.at("motion").get<std::string>());
    opt.frames = m.at("frames").get<int>();
    opt.seed = m.at("seed").get<std::uint64_t>();
    const auto& p = m.at("perturbations");
    opt.photometric = p.at("photometric") != false;
    opt.blur = p.at("motion_blur") != false;
    opt.occluder = p.at("occluder").get<bool>();
    opt.noise_sigma = p.at("noise_sigma").get<double>();
    opt.write_frames = frames;
    opt.progress = false;
    ASSERT_EQ(m.at("texture"), "builtin");
    generateDataset(opt);

    const std::string dir = datasetDir(name);
    for (const char* f : {"meta.json", "camera.json", "target.json"})
      EXPECT_EQ(readText(opt.out_dir + "/" + f), readText(dir + "/" + f)) << f;
    // The CSVs are the committed ones' first rows, byte for byte.
    for (const char* f : {"groundtruth.csv", "poses.csv"}) {
      const std::string mine = readText(opt.out_dir + "/" + f), theirs = readText(dir + "/" + f);
      EXPECT_EQ(mine, theirs.substr(0, mine.size())) << f;
      EXPECT_EQ(std::count(mine.begin(), mine.end(), '\n'), frames + 1) << f;
    }
    auto samePixels = [](const std::string& a, const std::string& b) {
      const cv::Mat x = cv::imread(a, cv::IMREAD_UNCHANGED), y = cv::imread(b, cv::IMREAD_UNCHANGED);
      return !x.empty() && x.size() == y.size() && x.type() == y.type() && cv::norm(x, y, cv::NORM_INF) == 0;
    };
    EXPECT_TRUE(samePixels(opt.out_dir + "/texture.png", dir + "/texture.png"));
    for (int k = 0; k < frames; ++k) {
      const std::string f = "/frames/" + frameFileName(static_cast<std::size_t>(k));
      EXPECT_TRUE(samePixels(opt.out_dir + f, dir + f)) << f;
    }
  }
}

TEST(Datasets, LeaveViewSequenceLosesAndRegainsTheTarget) {
  const testing::TempDir tmp("ds_leave_view");
  DatasetOptions opt;
  opt.out_dir = tmp.str();
  opt.motion = MotionModel::LeaveView;
  opt.frames = std::getenv("INVJAC_SANITIZED") ? 24 : 40;
  opt.seed = 11;
  opt.progress = false;
  const DatasetSummary s = generateDataset(opt);
  EXPECT_GE(s.frames_outside, 3);
  EXPECT_GE(s.frames_inside, opt.frames / 2);
  const SequenceReader r(opt.out_dir);
  ASSERT_EQ(r.size(), static_cast<std::size_t>(opt.frames));
  const nlohmann::json m = meta(r);
  const int first = m.at("target_outside_frames")[0], last = m.at("target_outside_frames")[1];
  EXPECT_GT(first, 0);
  EXPECT_LT(last, opt.frames - 1);
  // While the target is away, the frame is pure background.
  double lo, hi;
  cv::minMaxLoc(r.frame(static_cast<std::size_t>((first + last) / 2)), &lo, &hi);
  EXPECT_EQ(lo, 128.0);
  EXPECT_EQ(hi, 128.0);
  // Before and after, the whole target is in view and textured.
  for (std::size_t k : {std::size_t{0}, r.size() - 1}) {
    for (const auto& p : r.groundTruth()[k]) EXPECT_TRUE(r.camera().contains(p)) << "frame " << k;
    cv::Scalar mean, sd;
    cv::meanStdDev(r.frame(k), mean, sd, targetMask(r.camera(), r.groundTruth()[k]));
    EXPECT_GT(sd[0], 20.0);
  }
}

TEST(Datasets, OutputDoesNotDependOnThreadCount) {
  const testing::TempDir a("ds_threads1"), b("ds_threads2");
  DatasetOptions opt;
  opt.motion = MotionModel::Fast;
  opt.frames = 6;
  opt.seed = 21;
  opt.photometric = opt.blur = opt.occluder = true;
  opt.noise_sigma = 2;
  opt.progress = false;
  opt.out_dir = a.str();
  opt.threads = 1;
  const DatasetSummary s1 = generateDataset(opt);
  opt.out_dir = b.str();
  opt.threads = 3;
  const DatasetSummary s2 = generateDataset(opt);
  EXPECT_EQ(s1.meta_json, s2.meta_json);
  for (const char* f : {"groundtruth.csv", "poses.csv"})
    EXPECT_EQ(readText((a.path() / f).string()), readText((b.path() / f).string()));
  for (std::size_t k = 0; k < 6; ++k) {
    const std::string f = "frames/" + frameFileName(k);
    const cv::Mat x = cv::imread((a.path() / f).string(), cv::IMREAD_UNCHANGED);
    const cv::Mat y = cv::imread((b.path() / f).string(), cv::IMREAD_UNCHANGED);
    ASSERT_FALSE(x.empty());
    EXPECT_EQ(cv::norm(x, y, cv::NORM_INF), 0.0) << f;
  }
}

TEST(Datasets, BadOptionsAreRejected) {
  const testing::TempDir tmp("ds_bad");
  DatasetOptions opt;
  opt.out_dir = tmp / "out";
  opt.frames = 1;
  EXPECT_THROW(generateDataset(opt), std::invalid_argument);
  opt.frames = 10;
  opt.noise_sigma = -1;
  EXPECT_THROW(generateDataset(opt), std::invalid_argument);
  opt.noise_sigma = 0;
  opt.texture_path = "/nonexistent/texture.png";
  EXPECT_THROW(generateDataset(opt), std::runtime_error);
  EXPECT_FALSE(fs::exists(opt.out_dir));
}

}  // namespace
}  // namespace invjac
