#pragma once
// Servoing side of the ViSP comparison: invjac's laws and ViSP's (vpServo on
// points with the three interaction matrices, photometric servoing on
// vpFeatureLuminance) through the same servo loop, on the paper's scenarios
// and on ViSP's own photometric example scene, plus the Monte-Carlo
// convergence-domain study with every method from the same initial poses.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "invjac/servo/scenario.hpp"

namespace invjac {

// ViSP's photometricVisualServoing scene: the Klimt texture on a 0.6 m x
// 0.43 m plane, 320x240 image, fx = fy = 870, principal point (160, 120),
// desired pose 1 m in front, initial cMo = (0, 0, 1.2 m, theta-u 15°, -5°, 20°).
// invjac's learning ranges are set to cover that start (30°, 0.3 m).
Scenario vispKlimtScenario(const std::string& texture_path);

struct ServoCompareOptions {
  std::vector<std::string> scenarios;  // paper names; "visp-klimt" for the scene above
  std::string klimt_texture;           // needed for visp-klimt
  std::string cache_dir;               // learned J⊕ cache ("" : learn every time)
  bool study = true;
  std::string study_scenario = "paper-rot50";  // a paper name, visp-klimt or a scenario .json
  std::string study_levels;            // "" : invjac's default levels
  bool study_relative = false;         // default levels relative to the desired depth
  std::vector<std::string> study_methods;  // empty: every compared method
  int study_trials = 20;
  int study_iterations = 300;
  int study_threads = 0;               // 0: all cores
  std::string out_dir;
};

// Names of the compared servo methods (invjac's first, then ViSP's).
std::vector<std::string> servoMethodNames();

// Returns {"scenarios": {name: {method: summary}}, "study": {...}}.
nlohmann::json runServoComparison(const ServoCompareOptions& options);

}  // namespace invjac
