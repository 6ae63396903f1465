// Command lines that explain themselves: --version and --help on every app,
// invjac-track's ways of giving the corners (--init separators, --init-file),
// --select/--show without a display, and the overlay's frame rate and legend.
// (--select and --show with a display: tests/gui, under Xvfb.)
#include <gtest/gtest.h>

#include <cctype>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "../common/datasets.hpp"
#include "../common/temp_dir.hpp"
#include "child_process.hpp"
#include "invjac/io/frame_source.hpp"
#include "invjac/track/track_file.hpp"

namespace fs = std::filesystem;

namespace invjac {
namespace {

const std::string kSlow = testing::datasetDir("slow").string();

// Frame 0's ground truth of datasets/slow, as 8 numbers.
std::vector<std::string> firstCorners() {
  const auto gt = readCornerTrack(kSlow + "/groundtruth.csv");
  std::vector<std::string> v;
  for (const auto& c : gt.front().corners) v.push_back(std::to_string(c.x())), v.push_back(std::to_string(c.y()));
  return v;
}

std::string join(const std::vector<std::string>& v, const std::string& sep) {
  std::string s;
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? sep : "") + v[i];
  return s;
}

void writeText(const std::string& path, const std::string& text) { std::ofstream(path) << text; }

testing::AppResult track(const testing::TempDir& tmp, std::vector<std::string> args, const std::string& out = "t.csv") {
  // ECC: no learning, so each run costs milliseconds (the corner options do not depend on the method).
  std::vector<std::string> all = {"--input", kSlow, "--output", tmp / out, "--method", "ecc", "--max-frames", "3",
                                  "--quiet"};
  all.insert(all.end(), args.begin(), args.end());
  return testing::runApp("invjac-track", all, tmp.str(), 120);
}

// The entries of a CLI11 --help: "--name TYPE=default" and its description
// (on the same line or the wrapped ones below).
std::vector<std::string> helpEntries(const std::string& help) {
  std::vector<std::string> entries;
  std::istringstream in(help);
  std::string line;
  bool options = false;
  while (std::getline(in, line)) {
    if (line.rfind("Options:", 0) == 0 || line.rfind("OPTIONS:", 0) == 0) options = true;
    if (!options || line.empty()) continue;
    if (line.rfind("  -", 0) == 0) entries.push_back(line);
    else if (!entries.empty() && line.rfind("    ", 0) == 0) entries.back() += " " + line;
  }
  return entries;
}

// Every executable: --version prints "NAME VERSION", --help shows for every
// option that takes a value its default (=...), that it is required, or in
// words what happens without it ("default: ...", "(none: ...)").
TEST(AppOptions, EveryAppHasVersionAndHelpWithDefaults) {
  const testing::TempDir tmp("app_version");
  int checked = 0;
  for (const std::string app :
       {"invjac-track", "invjac-servo", "invjac-paper", "invjac-make-dataset", "invjac-make-heldout",
        "invjac-make-textures", "../bench/invjac-bench", "../bench/invjac-learn-servo", "../bench/invjac-profile",
        "../bench/invjac-soak", "../compare/invjac-compare-montage", "../compare/invjac-compare-visp"}) {
    if (app.rfind("../", 0) == 0 && !fs::exists(testing::appPath(app))) continue;  // not built (no ViSP, no bench)
    const std::string name = fs::path(app).filename().string();
    const auto v = testing::runApp(app, {"--version"}, tmp.str(), 30);
    EXPECT_EQ(v.exit_code, 0) << app << v.err;
    EXPECT_EQ(v.out.rfind(name + " ", 0), 0u) << v.out;
    EXPECT_NE(v.out.find_first_of("0123456789"), std::string::npos) << v.out;
    const auto h = testing::runApp(app, {"--help"}, tmp.str(), 30);
    EXPECT_EQ(h.exit_code, 0) << app;
    EXPECT_NE(h.out.find("--version"), std::string::npos) << app;
    const std::vector<std::string> entries = helpEntries(h.out);
    EXPECT_GE(entries.size(), 3u) << app << h.out;
    for (const std::string& e : entries) {
      // "--name TYPE" takes a value; a flag has none (or {false}).
      const std::size_t dashes = e.find("--");
      const std::size_t space = e.find(' ', dashes);
      const bool takes_value = space != std::string::npos && space + 1 < e.size() &&
                               std::isupper(static_cast<unsigned char>(e[space + 1])) &&
                               e.compare(space + 1, 9, "Excludes:") != 0 && e.compare(space + 1, 6, "Needs:") != 0;
      if (!takes_value) continue;
      const std::string head = e.substr(0, e.find("  ", space));
      const bool shown = head.find('=') != std::string::npos || e.find("REQUIRED") != std::string::npos ||
                         e.find("default") != std::string::npos || e.find("none") != std::string::npos;
      EXPECT_TRUE(shown) << app << ": no default in '" << e << "'";
      ++checked;
    }
  }
  // Every option that takes a value, over every executable built (the
  // sanitizer build has no bench/ tools).
  EXPECT_GE(checked, fs::exists(testing::appPath("../bench/invjac-bench")) ? 80 : 50);
  // --start-frame's default is within its own range (not the internal -1).
  const auto track_help = testing::runApp("invjac-track", {"--help"}, tmp.str(), 30).out;
  EXPECT_NE(track_help.find("--start-frame N:INT in [0 - 1000000000]=first"), std::string::npos) << track_help;
  EXPECT_EQ(track_help.find("=-1"), std::string::npos) << track_help;
  const auto h = testing::runApp("invjac-track", {"--help"}, tmp.str(), 30).out;
  for (const std::string s : {"--points N=400", "--min-correlation NCC=0.75", "--iterations N=4", "--seed SEED:UINT=1",
                              "[-0.5, W-0.5]", "--init CORNERS", "--select", "--show", "--init-file FILE"})
    EXPECT_NE(h.find(s), std::string::npos) << s;
  const auto s = testing::runApp("invjac-servo", {"--help"}, tmp.str(), 30).out;
  for (const std::string k : {"=paper-rot50", "=all", "=100", "--out DIR"}) EXPECT_NE(s.find(k), std::string::npos) << k;
}

TEST(AppOptions, CornersAcceptCommasSemicolonsAndBlanksAndFiles) {
  const testing::TempDir tmp("app_corners");
  const auto c = firstCorners();
  ASSERT_EQ(track(tmp, {"--init", join(c, ",")}, "commas.csv").exit_code, 0);
  const std::string expected = testing::slurp(tmp / "commas.csv");
  ASSERT_FALSE(expected.empty());
  const auto same = [&](const std::string& file) { EXPECT_EQ(testing::slurp(tmp / file), expected) << file; };

  EXPECT_EQ(track(tmp, {"--init", join(c, "; ")}, "semicolons.csv").exit_code, 0);
  same("semicolons.csv");
  EXPECT_EQ(track(tmp, {"--init", "  " + join(c, "  ") + " "}, "blanks.csv").exit_code, 0);
  same("blanks.csv");

  writeText(tmp / "line.txt", "\n  \n" + join(c, " ") + "\n");
  EXPECT_EQ(track(tmp, {"--init-file", tmp / "line.txt"}, "line.csv").exit_code, 0);
  same("line.csv");
  writeText(tmp / "row.txt", "0," + join(c, ",") + ",ok\n");
  EXPECT_EQ(track(tmp, {"--init-file", tmp / "row.txt"}, "row.csv").exit_code, 0);
  same("row.csv");
  // A track file: its frame-0 row (here the run's own output).
  EXPECT_EQ(track(tmp, {"--init-file", tmp / "commas.csv"}, "trackfile.csv").exit_code, 0);
  same("trackfile.csv");

  writeText(tmp / "short.txt", "1 2 3\n");
  auto r = track(tmp, {"--init-file", tmp / "short.txt"}, "bad.csv");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("--init-file " + (tmp / "short.txt")), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("got 3"), std::string::npos) << r.err;
  r = track(tmp, {"--init-file", tmp / "none.txt"}, "bad.csv");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("--init-file " + (tmp / "none.txt") + ": file not found"), std::string::npos) << r.err;
  r = track(tmp, {"--init", join(c, ","), "--init-file", tmp / "line.txt"}, "bad.csv");
  EXPECT_EQ(r.exit_code, 108) << r.err;  // CLI11: options that exclude each other
  EXPECT_FALSE(fs::exists(tmp / "bad.csv"));
}

TEST(AppOptions, SelectAndShowNeedADisplay) {
  const testing::TempDir tmp("app_display");
  // The children inherit this environment: no display at all.
  ::unsetenv("DISPLAY");
  ::unsetenv("WAYLAND_DISPLAY");
  for (const std::string flag : {"--select", "--show"}) {
    const auto r = track(tmp, {flag}, "none.csv");
    EXPECT_EQ(r.exit_code, 1) << flag;
    EXPECT_NE(r.err.find(flag + " needs a display"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(tmp / "none.csv"));
  }
}

TEST(AppOptions, OverlayKeepsTheFrameRateAndDrawsALegend) {
  const testing::TempDir tmp("app_overlay");
  // A 12 fps video of the first frames of datasets/slow.
  FrameSource src(kSlow);
  cv::VideoWriter w(tmp / "in.avi", cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 12.0, cv::Size(640, 480), false);
  ASSERT_TRUE(w.isOpened());
  cv::Mat f;
  for (int k = 0; k < 4 && src.read(f); ++k) w.write(f);
  w.release();
  const auto c = firstCorners();
  auto r = testing::runApp("invjac-track",
                           {"--input", tmp / "in.avi", "--init", join(c, ","), "--output", tmp / "t.csv", "--overlay",
                            tmp / "out.avi", "--method", "ecc", "--quiet"},
                           tmp.str(), 120);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  cv::VideoCapture in(tmp / "out.avi");
  ASSERT_TRUE(in.isOpened());
  EXPECT_NEAR(in.get(cv::CAP_PROP_FPS), 12.0, 0.01);

  // The legend: a darkened box at the top left with the status in green.
  r = track(tmp, {"--init", join(c, ","), "--overlay", tmp / "png"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const cv::Mat shown = cv::imread(tmp / "png/0000.png", cv::IMREAD_COLOR);
  const cv::Mat frame = cv::imread(kSlow + "/frames/0000.png", cv::IMREAD_GRAYSCALE);
  ASSERT_FALSE(shown.empty());
  EXPECT_LT(shown.at<cv::Vec3b>(30, 145)[0], frame.at<std::uint8_t>(30, 145) * 0.5);
  int green = 0;
  for (int y = 0; y < 24; ++y)
    for (int x = 0; x < 140; ++x) {
      const cv::Vec3b p = shown.at<cv::Vec3b>(y, x);
      green += p[1] > 150 && p[0] < 100 && p[2] < 100;
    }
  EXPECT_GT(green, 20);
}

// The sequence's camera.json in each calibration format: the same poses.
TEST(AppOptions, CameraFilesOfEveryFormatGiveTheSamePoses) {
  const testing::TempDir tmp("app_camera_formats");
  writeText(tmp / "opencv.yml",
            "%YAML:1.0\n---\nimage_width: 640\nimage_height: 480\ncamera_matrix: !!opencv-matrix\n   rows: 3\n"
            "   cols: 3\n   dt: d\n   data: [ 500., 0., 319.5, 0., 500., 239.5, 0., 0., 1. ]\n"
            "distortion_coefficients: !!opencv-matrix\n   rows: 1\n   cols: 5\n   dt: d\n   data: [ 0., 0., 0., 0., 0. ]\n");
  writeText(tmp / "ros.yaml",
            "image_width: 640\nimage_height: 480\ncamera_name: cam\ncamera_matrix:\n  rows: 3\n  cols: 3\n"
            "  data: [500, 0, 319.5, 0, 500, 239.5, 0, 0, 1]\ndistortion_model: plumb_bob\n"
            "distortion_coefficients:\n  rows: 1\n  cols: 5\n  data: [0, 0, 0, 0, 0]\n");
  writeText(tmp / "visp.xml",
            "<?xml version=\"1.0\"?>\n<root>\n  <camera>\n    <name>small</name>\n    <image_width>320</image_width>\n"
            "    <image_height>240</image_height>\n    <model>\n      <type>perspectiveProjWithoutDistortion</type>\n"
            "      <px>250</px>\n      <py>250</py>\n      <u0>159.5</u0>\n      <v0>119.5</v0>\n    </model>\n"
            "  </camera>\n  <camera>\n    <name>slow</name>\n    <image_width>640</image_width>\n"
            "    <image_height>480</image_height>\n    <model>\n      <type>perspectiveProjWithoutDistortion</type>\n"
            "      <px>500</px>\n      <py>500</py>\n      <u0>319.5</u0>\n      <v0>239.5</v0>\n    </model>\n"
            "  </camera>\n</root>\n");
  const auto c = join(firstCorners(), ",");
  ASSERT_EQ(track(tmp, {"--init", c, "--camera", kSlow + "/camera.json"}, "json.csv").exit_code, 0);
  const std::string expected = testing::slurp(tmp / "json.csv");
  ASSERT_NE(expected.find("reprojection_px"), std::string::npos);
  for (const std::string file : {"opencv.yml", "ros.yaml", "visp.xml"}) {
    const auto r = track(tmp, {"--init", c, "--camera", tmp / file}, file + ".csv");
    ASSERT_EQ(r.exit_code, 0) << file << r.err;
    EXPECT_EQ(testing::slurp(tmp / (file + ".csv")), expected) << file;
  }
  auto r = track(tmp, {"--init", c, "--camera", tmp / "visp.xml", "--camera-name", "small"});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("no camera 'small' of about 640x480 px"), std::string::npos) << r.err;
  writeText(tmp / "camera.txt", "fx 500\n");
  r = track(tmp, {"--init", c, "--camera", tmp / "camera.txt"});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("ROS camera_info YAML"), std::string::npos) << r.err;
  r = track(tmp, {"--init", c, "--camera-name", "slow"});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("--camera-name chooses a camera of --camera"), std::string::npos) << r.err;
}

// A source OpenCV cannot open: the app's error is all stderr says (no
// GStreamer, V4L or FFmpeg warning before it). (A camera index is not
// tried: it would probe the machine's own video devices.)
TEST(AppOptions, OpenCVsWarningsDoNotPrecedeTheError) {
  const testing::TempDir tmp("app_quiet_open");
  writeText(tmp / "broken.mp4", "not a video\n");
  const std::vector<std::string> args = {"--input", tmp / "broken.mp4", "--init", "1,1,100,1,100,100,1,100",
                                         "--output", tmp / "t.csv", "--quiet"};
  const auto r = testing::runApp("invjac-track", args, tmp.str(), 60);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.err, "invjac-track: error: frame source: cannot open " + tmp / "broken.mp4" + "\n");
}

// invjac-servo --video: one view per pose of the trajectory, the final
// pose's included (it used to stop one short).
TEST(AppOptions, ServoVideoHasOneViewPerPose) {
  const testing::TempDir tmp("app_servo_video");
  const auto r = testing::runApp("invjac-servo", {"--scenario", "paper-rot50", "--method", "ibvs-mean", "--out",
                                                  tmp / "out", "--video", "--no-cache", "--quiet"},
                                 tmp.str(), 120);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const fs::path method = fs::path(tmp / "out") / "ibvs-mean";
  std::ifstream trajectory(method / "trajectory.csv");
  int rows = -1;  // the header
  for (std::string line; std::getline(trajectory, line);) rows += line.empty() ? 0 : 1;
  int views = 0;
  for (const auto& e : fs::directory_iterator(method / "views")) views += e.path().extension() == ".png";
  EXPECT_GT(rows, 1);
  EXPECT_EQ(views, rows);
  char last[32];
  std::snprintf(last, sizeof last, "%04d.png", rows - 1);
  EXPECT_TRUE(fs::exists(method / "views" / last)) << last;
}

}  // namespace
}  // namespace invjac
