#pragma once
// Scenario files (DESIGN.md "scenario file"): JSON with optional blocks
// camera, target, desired_cMo, initial_displacement, lambda, max_iterations,
// learning. Missing fields take the defaults of invjac::Scenario (the
// paper's set-up); unknown fields, wrong types and impossible values are
// errors (std::invalid_argument naming the field), a missing or malformed
// file a std::runtime_error naming the path.
#include <string>

#include "invjac/servo/scenario.hpp"

namespace invjac {

// base_dir resolves a relative texture path; name becomes Scenario::name.
Scenario scenarioFromJson(const std::string& text, const std::string& base_dir, const std::string& name);
Scenario loadScenarioFile(const std::string& path);
// A paper scenario name, or else a path to a scenario file.
Scenario loadScenario(const std::string& name_or_path);

}  // namespace invjac
