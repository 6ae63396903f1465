// camera.json, target.json and CSV: round trips and clear errors.
#include <gtest/gtest.h>

#include <filesystem>
#include <limits>
#include <opencv2/imgcodecs.hpp>

#include "invjac/core/atomic_file.hpp"
#include "invjac/geometry/camera_io.hpp"
#include "invjac/io/csv.hpp"
#include "invjac/scene/target_io.hpp"
#include "temp_dir.hpp"
#include "../common/errors.hpp"

namespace invjac {
namespace {

using testing::contains;
using testing::errorOf;
using testing::TempDir;

TEST(CameraJson, RoundTrip) {
  TempDir dir("camjson");
  const PinholeCamera cam(512.25, 498.5, 321.75, 233.125, 800, 600);
  saveCameraJson(dir / "camera.json", cam);
  const PinholeCamera back = loadCameraJson(dir / "camera.json");
  EXPECT_EQ(back.fx, cam.fx);
  EXPECT_EQ(back.fy, cam.fy);
  EXPECT_EQ(back.cx, cam.cx);
  EXPECT_EQ(back.cy, cam.cy);
  EXPECT_EQ(back.width, 800);
  EXPECT_EQ(back.height, 600);
  // The example of docs/design.md parses.
  const PinholeCamera d =
      parseCameraJson(R"({"fx": 500, "fy": 500, "cx": 320, "cy": 240, "width": 640, "height": 480})");
  EXPECT_EQ(d.cx, 320.0);
  EXPECT_EQ(d.width, 640);
}

TEST(CameraJson, ErrorsNameTheProblem) {
  auto parse = [](const std::string& text) { return errorOf([&] { parseCameraJson(text, "cam.json"); }); };
  EXPECT_TRUE(contains(parse(R"({"fx": 500, "fy": 500, "cx": 320)"), "malformed JSON"));
  EXPECT_TRUE(contains(parse("[1, 2]"), "object"));
  EXPECT_TRUE(contains(parse(R"({"fx": 500, "fy": 500, "cx": 320, "cy": 240, "width": 640})"), "'height'"));
  EXPECT_TRUE(contains(parse(R"({"fx": 500, "fy": 500, "cx": 320, "cy": 240, "width": 640, "height": 480, "k1": 0})"),
                       "unknown field 'k1'"));
  EXPECT_TRUE(contains(parse(R"({"fx": "500", "fy": 500, "cx": 320, "cy": 240, "width": 640, "height": 480})"),
                       "'fx' must be a number"));
  EXPECT_TRUE(contains(parse(R"({"fx": 500, "fy": 500, "cx": 320, "cy": 240, "width": 640.5, "height": 480})"),
                       "'width' must be an integer"));
  EXPECT_TRUE(contains(parse(R"({"fx": 0, "fy": 500, "cx": 320, "cy": 240, "width": 640, "height": 480})"), "fx"));
  EXPECT_TRUE(contains(parse(R"({"fx": 500, "fy": 500, "cx": 320, "cy": 240, "width": 0, "height": 480})"),
                       "width and height must be positive"));
  EXPECT_TRUE(contains(parse(R"({"fx": 500, "fy": 500, "cx": 320, "cy": 240, "width": 640, "height": -480})"),
                       "width and height must be positive"));
  // Every message names its origin.
  EXPECT_TRUE(contains(parse("{}"), "cam.json"));
  EXPECT_TRUE(contains(errorOf([] { loadCameraJson("/nonexistent/camera.json"); }), "/nonexistent/camera.json"));
}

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

TEST(Csv, NumbersRoundTripExactly) {
  for (double v : {0.0, 0.1, -1.5e-7, 1.0 / 3.0, 123456789.123456789, 5e-324, 1.7976931348623157e308}) {
    EXPECT_EQ(parseNumber(formatNumber(v), "v"), v);
  }
  EXPECT_EQ(formatNumber(3.0), "3");
  EXPECT_EQ(formatNumber(0.1), "0.1");
  EXPECT_THROW(parseNumber("1.5x", "v"), std::runtime_error);
  EXPECT_THROW(parseNumber("", "v"), std::runtime_error);
  EXPECT_THROW(parseNumber("nan", "v"), std::runtime_error);
  EXPECT_THROW(parseInteger("3.0", "v"), std::runtime_error);
  EXPECT_THROW(formatNumber(std::numeric_limits<double>::quiet_NaN()), std::invalid_argument);
}

TEST(Csv, ParsesAndRejectsRaggedRows) {
  const CsvTable t = parseCsv("a,b\r\n1,2\n\n3,4\n");
  ASSERT_EQ(t.header, (std::vector<std::string>{"a", "b"}));
  ASSERT_EQ(t.rows.size(), 2u);
  EXPECT_EQ(t.rows[1][1], "4");
  EXPECT_EQ(t.column("b"), 1u);
  EXPECT_THROW(t.column("c"), std::runtime_error);
  EXPECT_EQ(formatCsv(t), "a,b\n1,2\n3,4\n");
  EXPECT_TRUE(contains(errorOf([] { parseCsv("a,b\n1,2,3\n", "x.csv"); }), "x.csv: line 2"));
  EXPECT_THROW(parseCsv(""), std::runtime_error);
}

// The CSV dialect has no quoting, so what could not be read back unchanged
// (a stray CR, a comma inside a field) is refused, not passed through
// (fuzz/regressions/csv/stray-cr.csv).
TEST(Csv, WhatCannotRoundTripIsAnError) {
  EXPECT_TRUE(contains(errorOf([] { parseCsv("a,b\n1\r\r,2\n", "x.csv"); }), "x.csv: line 2 holds a control character"));
  EXPECT_THROW(formatCsv(CsvTable{{"a", "b"}, {{"1,5", "2"}}}), std::invalid_argument);
  EXPECT_THROW(formatCsv(CsvTable{{"a"}, {{""}}}), std::invalid_argument);
  const CsvTable tabs = parseCsv("a\tb,c\n");
  EXPECT_EQ(parseCsv(formatCsv(tabs)).header, tabs.header);
}

// nlohmann reports 1e999 as out_of_range, not parse_error: it must still
// become a malformed-JSON error (fuzz/regressions/camera_json/number-overflow.json).
TEST(CameraJson, HugeNumbersAreMalformedJsonNotACrash) {
  const std::string e = errorOf([] { parseCameraJson(R"({"fx": 10e2679})", "cam.json"); });
  EXPECT_TRUE(contains(e, "cam.json: malformed JSON")) << e;
}

}  // namespace
}  // namespace invjac
