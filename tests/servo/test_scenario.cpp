// Scenario files: defaults, and clear errors for bad input.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "invjac/core/angles.hpp"
#include "invjac/servo/scenario_io.hpp"
#include "invjac/servo/intensity_laws.hpp"
#include "invjac/servo/registry.hpp"
#include "invjac/servo/point_laws.hpp"

namespace invjac {
namespace {

namespace fs = std::filesystem;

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

TEST(ScenarioFile, LearningBlockReachesEveryStageOfBothLaws) {
  const Scenario s = scenarioFromJson(R"({"learning": {
      "samples": 300, "max_rotation_deg": 40, "max_translation_m": 0.3, "roll_fraction": 0.2, "ridge": 1e-6,
      "intensity": {"downscale": 1, "roll_hypotheses": 12, "far_refinements": 3,
                    "stages": [{"samples": 100, "grid": 8, "blur_px": 6, "max_rotation_deg": 30,
                                "max_translation_m": 0.2, "max_roll_deg": 10, "ridge": 0.01}, {"grid": 10}]}}})",
                                      ".", "x");
  EXPECT_EQ(*s.points.samples, 300);
  EXPECT_DOUBLE_EQ(*s.points.roll_fraction, 0.2);
  EXPECT_DOUBLE_EQ(*s.points.ridge, 1e-6);
  const ServoContext ctx = s.context();
  const PointsLearning pl = defaultPointsLearning(ctx);
  EXPECT_EQ(pl.samples, 300);
  EXPECT_DOUBLE_EQ(pl.distribution.max_rotation_rad, 40 * kDegree);
  EXPECT_DOUBLE_EQ(pl.distribution.max_translation_m, 0.3);
  EXPECT_DOUBLE_EQ(pl.distribution.roll_fraction, 0.2);
  EXPECT_DOUBLE_EQ(pl.ridge, 1e-6);

  const IntensityLawOptions o = intensityOptionsFor(ctx);
  EXPECT_EQ(o.downscale, 1);
  EXPECT_EQ(o.roll_hypotheses, 12);
  EXPECT_EQ(o.far_refinements, 3);
  EXPECT_EQ(intensityOptionsFor(paperScenario("paper-rot50").context()).far_refinements, 4);  // on by default
  ASSERT_EQ(o.stages.size(), 2u);  // the list replaces the cascade
  EXPECT_EQ(o.stages[0].samples, 100);
  EXPECT_EQ(o.stages[0].layout.grid, 8);
  EXPECT_DOUBLE_EQ(o.stages[0].layout.blur_sigma_px, 6);
  EXPECT_DOUBLE_EQ(o.stages[0].max_rotation_deg, 30);
  EXPECT_DOUBLE_EQ(o.stages[0].max_translation_m, 0.2);
  EXPECT_DOUBLE_EQ(o.stages[0].max_roll_deg, 10);
  EXPECT_DOUBLE_EQ(o.stages[0].ridge, 0.01);
  EXPECT_TRUE(o.stages[0].layout.roll_disc);
  // Unset fields of stage 2 keep the default middle stage's (paper scene,
  // working view at full resolution: twice the pixels, twice the blur).
  const IntensityLawOptions d = defaultIntensityOptions();
  EXPECT_EQ(o.stages[1].layout.grid, 10);
  EXPECT_EQ(o.stages[1].samples, d.stages[1].samples);
  EXPECT_DOUBLE_EQ(o.stages[1].max_translation_m, d.stages[1].max_translation_m);
  EXPECT_NEAR(o.stages[1].layout.blur_sigma_px, 2 * d.stages[1].layout.blur_sigma_px, 1e-9);
  EXPECT_FALSE(o.stages[1].layout.roll_disc);
}

TEST(ScenarioFile, LearningValuesOutOfRangeNameTheField) {
  EXPECT_NE(errorOf(R"({"learning": {"samples": 3}})").find("learning.samples must be in [7, 100000]"), std::string::npos);
  EXPECT_NE(errorOf(R"({"learning": {"roll_fraction": 1.5}})").find("learning.roll_fraction"), std::string::npos);
  EXPECT_NE(errorOf(R"({"learning": {"ridge": -1}})").find("learning.ridge"), std::string::npos);
  EXPECT_NE(errorOf(R"({"learning": {"intensity": {"downscale": 0}}})").find("learning.intensity.downscale"),
            std::string::npos);
  EXPECT_NE(errorOf(R"({"learning": {"intensity": {"far_refinements": 21}}})")
                .find("learning.intensity.far_refinements must be in [0, 20]"),
            std::string::npos);
  EXPECT_NE(errorOf(R"({"learning": {"intensity": {"stages": [{}, {"grid": 1}]}}})")
                .find("learning.intensity.stages[1].grid must be in [2, 64]"),
            std::string::npos);
  EXPECT_NE(errorOf(R"({"learning": {"intensity": {"stages": [{"max_rotation_deg": 0, "max_translation_m": 0}]}}})")
                .find("learning.intensity.stages[0]: all ranges are zero"),
            std::string::npos);
  EXPECT_NE(errorOf(R"({"learning": {"intensity": {"stages": []}}})").find("must not be empty"), std::string::npos);
  EXPECT_NE(errorOf(R"({"learning": {"intensity": {"stages": {}}}})").find("must be an array"), std::string::npos);
  EXPECT_NE(errorOf(R"({"learning": {"intensity": {"stages": [{"blur": 2}]}}})")
                .find("unknown field 'learning.intensity.stages[0].blur'"),
            std::string::npos);
  EXPECT_NE(errorOf(R"({"learning": {"intensity": {"grid": 2}}})").find("unknown field 'learning.intensity.grid'"),
            std::string::npos);
  EXPECT_NE(errorOf(R"({"learning": {"intensity": {"stages": [{"samples": 1.5}]}}})")
                .find("'learning.intensity.stages[0].samples' must be an integer"),
            std::string::npos);
}

TEST(ScenarioFile, MissingFileNamesThePath) {
  try {
    loadScenarioFile("/nonexistent/dir/s.json");
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/dir/s.json"), std::string::npos) << e.what();
  }
}

// Every error of a file names it, with the kind of error kept (the
// library's contract: content errors runtime_error, impossible values
// invalid_argument).
TEST(ScenarioFile, ErrorsNameTheFile) {
  const fs::path dir = fs::temp_directory_path() / "invjac_scenario_errors";
  fs::create_directories(dir);
  const auto write = [&](const std::string& name, const std::string& text) {
    std::ofstream(dir / name) << text;
    return (dir / name).string();
  };
  const std::string unknown = write("unknown.json", R"({"gain": 0.3})");
  const std::string malformed = write("malformed.json", "{\"lambda\": 0.2,");
  const std::string negative = write("negative.json", R"({"lambda": -1})");
  try {
    loadScenarioFile(unknown);
    ADD_FAILURE() << "accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()), "scenario " + unknown + ": unknown field 'gain'");
  }
  try {
    loadScenarioFile(malformed);
    ADD_FAILURE() << "accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()).rfind("scenario " + malformed + ": malformed JSON", 0), 0u) << e.what();
  }
  try {
    loadScenarioFile(negative);
    ADD_FAILURE() << "accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()), "scenario " + negative + ": lambda must be positive and finite");
  }
  fs::remove_all(dir);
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
