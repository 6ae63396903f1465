// camera.json: round trip and clear errors.
#include <gtest/gtest.h>

#include <string>

#include "invjac/geometry/camera_io.hpp"
#include "../common/errors.hpp"
#include "../common/temp_dir.hpp"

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

// nlohmann reports 1e999 as out_of_range, not parse_error: it must still
// become a malformed-JSON error (fuzz/regressions/camera_json/number-overflow.json).
TEST(CameraJson, HugeNumbersAreMalformedJsonNotACrash) {
  const std::string e = errorOf([] { parseCameraJson(R"({"fx": 10e2679})", "cam.json"); });
  EXPECT_TRUE(contains(e, "cam.json: malformed JSON")) << e;
}

}  // namespace
}  // namespace invjac
