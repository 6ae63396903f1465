#pragma once
// Scenario files (docs/scenario.md): JSON with optional blocks camera,
// target, desired_cMo, initial_displacement, lambda, max_iterations,
// learning. Missing fields take the defaults of invjac::Scenario (the
// paper's set-up). Errors name the field or the file: a missing or
// malformed file, unknown fields and wrong types are std::runtime_error,
// impossible values std::invalid_argument.
#include <string>
#include <vector>

#include "invjac/servo/scenario.hpp"

namespace invjac {

// base_dir resolves a relative texture path; name becomes Scenario::name.
Scenario scenarioFromJson(const std::string& text, const std::string& base_dir, const std::string& name);
// Its messages start "scenario PATH: ".
Scenario loadScenarioFile(const std::string& path);
// A paper scenario name, or else a path to a scenario file.
Scenario loadScenario(const std::string& name_or_path);
// The files loadScenario reads: none for a paper scenario, else the file
// and the texture image it names (for the output checks, before loading).
std::vector<std::string> scenarioInputFiles(const std::string& name_or_path);

}  // namespace invjac
