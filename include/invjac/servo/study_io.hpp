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

// {"scenario", "trials", "seconds", "depth_m", "methods", "seed",
// "max_iterations", "converged_translation_m", "converged_rotation_deg", "views",
// "levels_spec" (formatStudyLevels), "shard" ("K/N", shards only), "levels":
// [{"label", "kind", "rotation_deg", "translation_m", "translation_rel",
// "success_rate": {M: rate}, "mean_iterations": {M: n}, "final_error": {M:
// {median_translation_m, median_rotation_deg, max_translation_m,
// max_rotation_deg}} (of the successes), "outcomes": {M: {outcome: count}}}]}.
nlohmann::json studyToJson(const StudyResult& result, const std::string& scenario, int trials);

// A study folder read back from its study.json and study.csv (a whole study
// or a shard): levels, methods, options and every trial, cells tallied.
// Throws std::runtime_error naming the file and what is wrong with it.
StudyResult readStudyFolder(const std::string& dir, std::string* scenario = nullptr,
                            nlohmann::json* roll_symmetry_deg = nullptr);

}  // namespace invjac
