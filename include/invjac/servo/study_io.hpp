#pragma once
// A convergence study's outputs as invjac-servo --study and the comparison
// tool write them (docs/servo.md, "Study outputs"):
//   study.csv        one row per trial: level, trial, method, initial pose
//                    error, iterations, final errors, stop reason, outcome;
//   study_rates.csv  one row per level and method: successes, rate, mean
//                    iterations of the successes, and the failures by outcome;
//   study.json       the rates, mean iterations and outcome counts per level.
#include <nlohmann/json.hpp>
#include <string>

#include "invjac/servo/study.hpp"

namespace invjac {

// Written atomically; throw std::runtime_error naming the file.
void writeStudyTrialsCsv(const std::string& path, const StudyResult& result);
void writeStudyRatesCsv(const std::string& path, const StudyResult& result);

// {"scenario", "trials", "seconds", "depth_m", "methods", "levels": [{"label",
// "kind", "rotation_deg", "translation_m", "translation_rel", "success_rate":
// {M: rate}, "mean_iterations": {M: n}, "outcomes": {M: {outcome: count}}}]}.
nlohmann::json studyToJson(const StudyResult& result, const std::string& scenario, int trials);

}  // namespace invjac
