// target.json and the target itself: round trip, texture beside the file,
// clear errors.
#include <gtest/gtest.h>

#include <limits>
#include <opencv2/core.hpp>

#include "invjac/core/atomic_file.hpp"
#include "invjac/scene/target_io.hpp"
#include "../common/errors.hpp"
#include "../common/temp_dir.hpp"

namespace invjac {
namespace {

using testing::contains;
using testing::errorOf;
using testing::TempDir;

TEST(TargetJson, RoundTripAndTextureBesideIt) {
  TempDir dir("targetjson");
  cv::Mat tex(40, 60, CV_8U);
  cv::randu(tex, 0, 255);
  const PlanarTarget target(tex, 0.6, 0.4);
  saveTargetJson(dir.str(), target, "tex.png");
  EXPECT_EQ(readText(dir / "target.json"), "{\"texture\":\"tex.png\",\"width_m\":0.6,\"height_m\":0.4}\n");
  const PlanarTarget back = loadTargetJson(dir / "target.json");
  EXPECT_EQ(back.widthMetres(), 0.6);
  EXPECT_EQ(back.heightMetres(), 0.4);
  EXPECT_EQ(cv::norm(back.texture(), tex, cv::NORM_INF), 0.0);
  writeTextAtomic(dir / "b.json", R"({"texture": "builtin", "width_m": 2, "height_m": 1})");
  EXPECT_EQ(loadTargetJson(dir / "b.json").texture().cols, builtinTexture().cols);
}

TEST(TargetJson, ErrorsNameTheProblem) {
  TempDir dir("targetjson_err");
  writeTextAtomic(dir / "t.json", R"({"texture": "missing.png", "width_m": 1, "height_m": 1})");
  EXPECT_TRUE(contains(errorOf([&] { loadTargetJson(dir / "t.json"); }), "missing.png"));
  auto parse = [](const std::string& text) { return errorOf([&] { parseTargetJson(text, "t.json"); }); };
  EXPECT_TRUE(contains(parse(R"({"texture": "a.png", "width_m": 0, "height_m": 1})"), "positive"));
  EXPECT_TRUE(contains(parse(R"({"texture": "a.png", "width_m": -1, "height_m": 1})"), "positive"));
  EXPECT_TRUE(contains(parse(R"({"texture": 3, "width_m": 1, "height_m": 1})"), "'texture' must be a string"));
  EXPECT_TRUE(contains(parse(R"({"texture": "a.png", "width_m": 1, "height_m": 1, "depth": 2})"),
                       "unknown field 'depth'"));
  EXPECT_TRUE(contains(parse(R"({"texture": "a.png", "width_m": 1})"), "missing field 'height_m'"));
  // A file that is not an image.
  writeTextAtomic(dir / "junk.png", "not a png");
  writeTextAtomic(dir / "j.json", R"({"texture": "junk.png", "width_m": 1, "height_m": 1})");
  EXPECT_TRUE(contains(errorOf([&] { loadTargetJson(dir / "j.json"); }), "junk.png"));
}

TEST(Target, RejectsBadSizesAndTextures) {
  const cv::Mat tex(8, 8, CV_8U, cv::Scalar(1));
  EXPECT_THROW(PlanarTarget(tex, 0, 1), std::invalid_argument);
  EXPECT_THROW(PlanarTarget(tex, 1, -1), std::invalid_argument);
  EXPECT_THROW(PlanarTarget(tex, std::numeric_limits<double>::infinity(), 1), std::invalid_argument);
  EXPECT_THROW(PlanarTarget(cv::Mat(), 1, 1), std::invalid_argument);
  EXPECT_THROW(PlanarTarget(cv::Mat(8, 8, CV_16U), 1, 1), std::invalid_argument);
  EXPECT_THROW(PlanarTarget::fromImageFile("/nonexistent/texture.png", 1, 1), std::runtime_error);
  // Colour textures become gray.
  EXPECT_EQ(PlanarTarget(cv::Mat(8, 8, CV_8UC3, cv::Scalar(10, 20, 30)), 1, 1).texture().type(), CV_8UC1);
}

}  // namespace
}  // namespace invjac
