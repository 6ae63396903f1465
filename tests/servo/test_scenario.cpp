// Scenario files: defaults, and clear errors for bad input.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "invjac/core/angles.hpp"
#include "invjac/servo/scenario_io.hpp"
#include "invjac/servo/law.hpp"

namespace invjac {
namespace {

std::string errorOf(const std::string& json) {
  try {
    scenarioFromJson(json, ".", "test");
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

TEST(ScenarioFile, MissingFieldsTakeThePaperDefaults) {
  const Scenario s = scenarioFromJson(R"({"initial_displacement": {"rotation_thetau_deg": [0, 0, 30]}})", ".", "x");
  EXPECT_EQ(s.camera.width, 640);
  EXPECT_DOUBLE_EQ(s.camera.fx, 500);
  EXPECT_DOUBLE_EQ(s.desired_cMo.translation().z(), 3);
  EXPECT_DOUBLE_EQ(s.lambda, 0.2);
  EXPECT_FALSE(s.points.samples);  // the learning follows the scene unless told
  EXPECT_TRUE(s.intensity.stages.empty());
  EXPECT_NEAR(s.initial_displacement.thetaU().z(), 30 * kDegree, 1e-12);
  EXPECT_DOUBLE_EQ(s.target->widthMetres(), 1.0);
}

TEST(ScenarioFile, ReadsEveryField) {
  const Scenario s = scenarioFromJson(R"({
    "camera": {"fx": 400, "fy": 410, "cx": 160, "cy": 120, "width": 320, "height": 240},
    "target": {"texture": "builtin", "width_m": 0.5, "height_m": 0.4},
    "desired_cMo": {"translation_m": [0, 0, 2], "rotation_thetau_deg": [0, 0, 0]},
    "initial_displacement": {"translation_m": [0.1, 0, 0], "rotation_thetau_deg": [0, 0, 10]},
    "lambda": 0.3, "max_iterations": 50,
    "learning": {"samples": 200, "max_rotation_deg": 20, "max_translation_m": 0.2, "seed": 5}})",
                                      ".", "x");
  EXPECT_DOUBLE_EQ(s.camera.fy, 410);
  EXPECT_DOUBLE_EQ(s.target->heightMetres(), 0.4);
  EXPECT_DOUBLE_EQ(s.lambda, 0.3);
  EXPECT_EQ(s.max_iterations, 50);
  EXPECT_EQ(s.seed, 5u);
  EXPECT_EQ(s.points.samples, 200);
  EXPECT_DOUBLE_EQ(*s.points.max_translation_m, 0.2);
}

TEST(ScenarioFile, MissingFileNamesThePath) {
  try {
    loadScenarioFile("/nonexistent/dir/s.json");
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/dir/s.json"), std::string::npos) << e.what();
  }
}

TEST(ScenarioFile, MalformedJson) { EXPECT_NE(errorOf("{\"lambda\": 0.2,").find("malformed JSON"), std::string::npos); }

TEST(ScenarioFile, UnknownFieldsAreErrors) {
  EXPECT_NE(errorOf(R"({"lamda": 0.2})").find("unknown field 'lamda'"), std::string::npos);
  EXPECT_NE(errorOf(R"({"camera": {"f": 500}})").find("unknown field 'camera.f'"), std::string::npos);
  EXPECT_NE(errorOf(R"({"learning": {"sample": 5}})").find("learning.sample"), std::string::npos);
}

TEST(ScenarioFile, ImpossibleValuesAreErrors) {
  EXPECT_NE(errorOf(R"({"target": {"width_m": -1}})").find("target.width_m"), std::string::npos);
  EXPECT_NE(errorOf(R"({"camera": {"fx": 0}})").find("fx"), std::string::npos);
  EXPECT_NE(errorOf(R"({"desired_cMo": {"translation_m": [0, 0, -3]}})").find("behind the camera"), std::string::npos);
  EXPECT_NE(errorOf(R"({"initial_displacement": {"translation_m": [0, 0, 5]}})").find("initial pose"),
            std::string::npos);
  EXPECT_NE(errorOf(R"({"lambda": "fast"})").find("'lambda' must be a number"), std::string::npos);
  EXPECT_NE(errorOf(R"({"lambda": NaN})").find("malformed JSON"), std::string::npos);
  EXPECT_NE(errorOf(R"({"lambda": -0.1})").find("lambda"), std::string::npos);
  EXPECT_NE(errorOf(R"({"max_iterations": 0})").find("max_iterations"), std::string::npos);
  EXPECT_NE(errorOf(R"({"desired_cMo": {"translation_m": [0, 0]}})").find("3 numbers"), std::string::npos);
}

TEST(ScenarioFile, TexturePathIsRelativeToTheFile) {
  const auto dir = std::filesystem::path(INVJAC_BINARY_DIR) / "servo-scenario-test";
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "s.json") << R"({"target": {"texture": "missing.png"}})";
  try {
    loadScenarioFile((dir / "s.json").string());
    FAIL();
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("missing.png"), std::string::npos) << e.what();
  }
  std::filesystem::remove_all(dir);
}

TEST(Scenario, PaperNamesAndUnknownNames) {
  for (const auto& n : paperScenarioNames()) EXPECT_NO_THROW(loadScenario(n).validate()) << n;
  try {
    loadScenario("paper-rot90");
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("paper-rot180"), std::string::npos);
  }
  // The complex scenario keeps the target centred in view.
  const Scenario c = paperScenario("paper-complex");
  const Eigen::Vector3d centre = c.initialCMo().translation();
  EXPECT_NEAR(centre.x(), 0, 1e-9);
  EXPECT_NEAR(centre.y(), 0, 1e-9);
  EXPECT_NEAR(c.initial_displacement.thetaU().norm() / kDegree, 69.0, 2.0);
}

TEST(Methods, ParseListsAndRejectUnknownNames) {
  EXPECT_EQ(parseMethodList("all").size(), 6u);
  EXPECT_EQ(parseMethodList("jplus-points,ibvs-mean"), (std::vector<std::string>{"jplus-points", "ibvs-mean"}));
  EXPECT_THROW(parseMethodList("jplus-pts"), std::invalid_argument);
  EXPECT_THROW(parseMethodList("ibvs-mean,ibvs-mean"), std::invalid_argument);
  EXPECT_THROW(parseMethodList(""), std::invalid_argument);
}

}  // namespace
}  // namespace invjac
