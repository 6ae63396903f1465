// Calibration files as the tools write them (cv::FileStorage, calibrateCamera
// on OpenCV's chessboards, vpXmlParserCamera, ROS's camera_calibration),
// recognised by content.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <opencv2/core.hpp>

#include "../common/errors.hpp"
#include "../common/temp_dir.hpp"
#include "invjac/geometry/calibration_io.hpp"
#include "invjac/geometry/camera_io.hpp"

namespace invjac {
namespace {

using testing::contains;
using testing::errorOf;
using testing::TempDir;

const std::string kData = std::string(INVJAC_SOURCE_DIR) + "/tests/geometry/data/";

void write(const std::string& path, const std::string& text) { std::ofstream(path) << text; }

std::string read(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

CameraQuery frames(int w, int h, const std::string& name = "") {
  CameraQuery q;
  q.name = name;
  q.width = w;
  q.height = h;
  return q;
}

TEST(CalibrationFiles, WrittenByFileStorageInEachOfItsFormats) {
  const TempDir dir("calib_filestorage");
  const cv::Matx33d K(512.5, 0, 330.25, 0, 511.75, 242.5, 0, 0, 1);
  const cv::Mat D = (cv::Mat_<double>(1, 5) << -0.25, 0.07, 0.001, -0.002, 0.03);
  for (const char* name : {"cam.yml", "cam.yaml", "cam.xml", "cam.json"}) {
    {
      cv::FileStorage fs(dir / name, cv::FileStorage::WRITE);
      fs << "image_width" << 640 << "image_height" << 480 << "camera_matrix" << cv::Mat(K)
         << "distortion_coefficients" << D;
    }
    const CalibratedCamera c = loadCalibration(dir / name);
    EXPECT_EQ(c.pinhole.fx, 512.5) << name;
    EXPECT_EQ(c.pinhole.fy, 511.75) << name;
    EXPECT_EQ(c.pinhole.cx, 330.25) << name;
    EXPECT_EQ(c.pinhole.cy, 242.5) << name;
    EXPECT_EQ(c.pinhole.width, 640) << name;
    EXPECT_EQ(c.pinhole.height, 480) << name;
    ASSERT_EQ(c.lens.model, LensDistortion::Model::Brown) << name;
    EXPECT_EQ(c.lens.brown, (std::vector<double>{-0.25, 0.07, 0.001, -0.002, 0.03})) << name;
  }
}

TEST(CalibrationFiles, TheCalibrationOfOpenCVsChessboardImages) {
  for (const char* name : {"left_calibration.yml", "left_calibration.xml"}) {
    const CalibratedCamera c = loadCalibration(kData + name);
    // What OpenCV itself reads from the file.
    cv::FileStorage fs(kData + name, cv::FileStorage::READ);
    cv::Mat K, D;
    fs["camera_matrix"] >> K;
    fs["distortion_coefficients"] >> D;
    EXPECT_EQ(c.pinhole.fx, K.at<double>(0, 0)) << name;
    EXPECT_EQ(c.pinhole.fy, K.at<double>(1, 1)) << name;
    EXPECT_EQ(c.pinhole.cx, K.at<double>(0, 2)) << name;
    EXPECT_EQ(c.pinhole.cy, K.at<double>(1, 2)) << name;
    EXPECT_EQ(c.pinhole.width, static_cast<int>(fs["image_width"]));
    ASSERT_EQ(c.lens.brown.size(), 5u) << name;
    for (int i = 0; i < 5; ++i) EXPECT_EQ(c.lens.brown[static_cast<std::size_t>(i)], D.at<double>(i)) << name;
    EXPECT_TRUE(c.distorted());
  }
}

TEST(CalibrationFiles, RosCameraInfo) {
  const TempDir dir("calib_ros");
  // As camera_calibration writes ost.yaml (no %YAML directive).
  const std::string ost = R"(image_width: 640
image_height: 480
camera_name: narrow_stereo
camera_matrix:
  rows: 3
  cols: 3
  data: [501.5, 0, 322.25, 0, 502.5, 238.75, 0, 0, 1]
distortion_model: plumb_bob
distortion_coefficients:
  rows: 1
  cols: 5
  data: [-0.21, 0.04, 0.0012, -0.0007, 0]
rectification_matrix:
  rows: 3
  cols: 3
  data: [1, 0, 0, 0, 1, 0, 0, 0, 1]
projection_matrix:
  rows: 3
  cols: 4
  data: [480, 0, 320, 0, 0, 480, 240, 0, 0, 0, 1, 0]
)";
  write(dir / "ost.yaml", ost);
  const CalibratedCamera c = loadCalibration(dir / "ost.yaml");
  EXPECT_EQ(c.pinhole.fx, 501.5);
  EXPECT_EQ(c.pinhole.cy, 238.75);
  EXPECT_EQ(c.lens.brown, (std::vector<double>{-0.21, 0.04, 0.0012, -0.0007, 0}));

  std::string fisheye = ost;
  fisheye.replace(fisheye.find("plumb_bob"), 9, "equidistant");
  write(dir / "fisheye.yaml", fisheye);
  const std::string e = errorOf([&] { loadCalibration(dir / "fisheye.yaml"); });
  EXPECT_TRUE(contains(e, "equidistant")) << e;
  EXPECT_TRUE(contains(e, dir / "fisheye.yaml")) << e;

  std::string four = ost;
  four.replace(four.find("-0.21, 0.04, 0.0012, -0.0007, 0]"), 32, "-0.21, 0.04, 0.0012, -0.0007]");
  four.replace(four.find("cols: 5"), 7, "cols: 4");
  write(dir / "four.yaml", four);
  EXPECT_TRUE(contains(errorOf([&] { loadCalibration(dir / "four.yaml"); }), "plumb_bob has 5"));
}

TEST(CalibrationFiles, VispCamerasAreChosenAsVpXmlParserCameraChoosesThem) {
  const std::string file = kData + "visp_cameras.xml";
  const CalibratedCamera with = loadCalibration(file, frames(640, 480, "Camera"));
  EXPECT_EQ(with.pinhole.fx, 598.5);
  EXPECT_EQ(with.pinhole.cx, 320.5);
  ASSERT_EQ(with.lens.model, LensDistortion::Model::Visp);
  EXPECT_DOUBLE_EQ(with.lens.kud, -0.21);
  EXPECT_DOUBLE_EQ(with.lens.kdu, 0.24);

  CameraQuery pinhole = frames(640, 480, "Camera");
  pinhole.distortion = false;  // the other model, with its own intrinsics
  const CalibratedCamera without = loadCalibration(file, pinhole);
  EXPECT_EQ(without.pinhole.fx, 600);
  EXPECT_EQ(without.pinhole.fy, 601);
  EXPECT_FALSE(without.distorted());

  EXPECT_EQ(loadCalibration(file, frames(320, 240, "Camera")).pinhole.fx, 300);
  // Within 15 px of the calibrated size, as ViSP allows; the camera takes the frames' size.
  const CalibratedCamera near = loadCalibration(file, frames(630, 470, "Camera"));
  EXPECT_EQ(near.pinhole.fx, 598.5);
  EXPECT_EQ(near.pinhole.width, 630);
  EXPECT_EQ(loadCalibration(file, frames(640, 480, "Other")).pinhole.fx, 800);

  const std::string two = errorOf([&] { loadCalibration(file, frames(640, 480)); });
  EXPECT_TRUE(contains(two, "2 cameras match")) << two;
  EXPECT_TRUE(contains(two, "'Other' 640x480")) << two;
  const std::string none = errorOf([&] { loadCalibration(file, frames(1280, 960, "Camera")); });
  EXPECT_TRUE(contains(none, "no camera 'Camera' of about 1280x960 px")) << none;
  EXPECT_TRUE(contains(none, "'Camera' 320x240 (perspectiveProjWithDistortion)")) << none;
  // The only camera of that size needs no name.
  EXPECT_EQ(loadCalibration(file, frames(320, 240)).pinhole.fx, 300);
}

TEST(CalibrationFiles, HandWrittenVispFiles) {
  const TempDir dir("calib_visp");
  auto camera = [](const std::string& model) {
    return "<?xml version=\"1.0\"?>\n<root>\n  <camera>\n    <name>cam</name>\n    <image_width>320</image_width>\n"
           "    <image_height>240</image_height>\n    <model>\n" + model + "    </model>\n  </camera>\n</root>\n";
  };
  write(dir / "ok.xml", camera("<type>perspectiveProjWithDistortion</type><px>250</px><py>251</py><u0>160</u0>"
                               "<v0>120</v0><kud>-0.1</kud><kdu>0.1</kdu>\n"));
  const CalibratedCamera c = loadCalibration(dir / "ok.xml", frames(320, 240));
  EXPECT_EQ(c.pinhole.fy, 251);
  EXPECT_DOUBLE_EQ(c.lens.kdu, 0.1);

  write(dir / "no_kdu.xml", camera("<type>perspectiveProjWithDistortion</type><px>250</px><py>251</py>"
                                   "<u0>160</u0><v0>120</v0><kud>-0.1</kud>\n"));
  EXPECT_TRUE(contains(errorOf([&] { loadCalibration(dir / "no_kdu.xml", frames(320, 240)); }),
                       "needs px, py, u0, v0, kud and kdu"));
  write(dir / "bad_number.xml", camera("<type>perspectiveProjWithoutDistortion</type><px>2x50</px><py>251</py>"
                                       "<u0>160</u0><v0>120</v0>\n"));
  EXPECT_TRUE(contains(errorOf([&] { loadCalibration(dir / "bad_number.xml", frames(320, 240)); }),
                       "<px> must be a number, got '2x50'"));
  write(dir / "kb.xml", camera("<type>ProjWithKannalaBrandtDistortion</type><px>250</px><py>251</py><u0>160</u0>"
                               "<v0>120</v0><k1>0</k1><k2>0</k2><k3>0</k3><k4>0</k4><k5>0</k5>\n"));
  EXPECT_TRUE(contains(errorOf([&] { loadCalibration(dir / "kb.xml", frames(320, 240)); }),
                       "'cam' 320x240 (ProjWithKannalaBrandtDistortion)"));
  write(dir / "unclosed.xml", "<root>\n<camera>\n<name>cam</name>\n</root>\n");
  EXPECT_TRUE(contains(errorOf([&] { loadCalibration(dir / "unclosed.xml"); }), "malformed XML at line 4"));
}

TEST(CalibrationFiles, InvjacCameraJsonStillReads) {
  const TempDir dir("calib_json");
  saveCameraJson(dir / "camera.json", PinholeCamera(250, 250, 159.5, 119.5, 320, 240));
  const CalibratedCamera c = loadCalibration(dir / "camera.json");
  EXPECT_EQ(c.pinhole.fx, 250);
  EXPECT_FALSE(c.distorted());
}

TEST(CalibrationFiles, AnUnknownFormatNamesTheKnownOnes) {
  const TempDir dir("calib_unknown");
  for (const std::string& text : {std::string("fx = 500\nfy = 500\n"), std::string("<?xml version=\"1.0\"?><cam/>")}) {
    write(dir / "cam.txt", text);
    const std::string e = errorOf([&] { loadCalibration(dir / "cam.txt"); });
    EXPECT_TRUE(contains(e, dir / "cam.txt")) << e;
    EXPECT_TRUE(contains(e, "OpenCV FileStorage")) << e;
    EXPECT_TRUE(contains(e, "ViSP XML")) << e;
    EXPECT_TRUE(contains(e, "ROS camera_info")) << e;
  }
}

TEST(CalibrationFiles, BadContentNamesTheField) {
  const TempDir dir("calib_bad");
  auto fileStorage = [&](const cv::Mat& K, const cv::Mat& D, bool size) {
    cv::FileStorage fs(dir / "c.yml", cv::FileStorage::WRITE);
    if (size) fs << "image_width" << 640 << "image_height" << 480;
    fs << "camera_matrix" << K << "distortion_coefficients" << D;
  };
  const cv::Mat D5 = cv::Mat::zeros(1, 5, CV_64F);
  fileStorage((cv::Mat_<double>(3, 3) << 500, 2, 320, 0, 500, 240, 0, 0, 1), D5, true);
  EXPECT_TRUE(contains(errorOf([&] { loadCalibration(dir / "c.yml"); }), "no skew"));
  fileStorage((cv::Mat_<double>(3, 3) << 500, 0, 320, 0, 500, 240, 0, 0, 1), cv::Mat::zeros(1, 14, CV_64F), true);
  EXPECT_TRUE(contains(errorOf([&] { loadCalibration(dir / "c.yml"); }), "tilted-sensor"));
  fileStorage((cv::Mat_<double>(2, 2) << 500, 0, 0, 500), D5, true);
  EXPECT_TRUE(contains(errorOf([&] { loadCalibration(dir / "c.yml"); }), "'camera_matrix' must be 3x3"));
  // No size in the file: the frames' size, when known.
  fileStorage((cv::Mat_<double>(3, 3) << 500, 0, 320, 0, 500, 240, 0, 0, 1), D5, false);
  EXPECT_TRUE(contains(errorOf([&] { loadCalibration(dir / "c.yml"); }), "no image size"));
  EXPECT_EQ(loadCalibration(dir / "c.yml", frames(640, 480)).pinhole.width, 640);
  write(dir / "broken.yml", "%YAML:1.0\ncamera_matrix: [1, 2\n");
  EXPECT_TRUE(contains(errorOf([&] { loadCalibration(dir / "broken.yml"); }), "malformed YAML at line 2"));
  // Truncated copies (cv::FileStorage itself crashes on this XML one).
  for (const char* name : {"left_calibration.yml", "left_calibration.xml"}) {
    const std::string whole = read(kData + name);
    for (std::size_t cut : {whole.size() / 3, whole.find("type_id=") + 8, whole.size() - 30}) {
      write(dir / "cut", whole.substr(0, cut));
      const std::string e = errorOf([&] { loadCalibration(dir / "cut"); });
      EXPECT_TRUE(contains(e, dir / "cut")) << name << " cut at " << cut << ": " << e;
    }
  }
}

}  // namespace
}  // namespace invjac
