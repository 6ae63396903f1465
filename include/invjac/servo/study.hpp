#pragma once
// Monte-Carlo convergence-domain study: random initial displacements of
// growing size, the same poses for every method, success rates per level.
#include <cstdint>
#include <string>
#include <vector>

#include "invjac/servo/image_coverage.hpp"
#include "invjac/servo/law.hpp"
#include "invjac/servo/loop.hpp"
#include "invjac/servo/scenario.hpp"

namespace invjac {

struct StudyLevel {
  enum class Kind {
    Tilt,    // rotation of the given angle about a random axis, orbiting the target centre
    Roll,    // rotation of the given angle (random sign) about the optical axis
    // A tilt, then a move of the given length along the camera's optical
    // axis, towards or away from the target (random sign): starts closer
    // and farther than the goal.
    Axial,
    // The camera centre uniform in a box about the desired one (half-sides
    // `translation` in x and y, `axial` in z), the optical axis aimed at the
    // target centre by the smallest rotation from the desired orientation
    // (the "look-at" protocol of learned servoing; rotation_deg unused).
    LookAt,
  };
  Kind kind = Kind::Tilt;
  double rotation_deg = 0;
  double translation_m = 0;  // translation of this length in a random direction...
  // ...plus this fraction of the desired depth Z* (so that a level means the
  // same on a postcard at 20 cm and a poster at 5 m).
  double translation_rel = 0;
  double axial_m = 0, axial_rel = 0;  // LookAt: half-side along the optical axis, metres + share of Z*
  double translation(double depth_m) const { return translation_m + translation_rel * depth_m; }
  double axial(double depth_m) const { return axial_m + axial_rel * depth_m; }
  std::string label() const;  // e.g. "tilt 30deg 0.2m", "tilt 30deg 0.0667Z", "lookat 1Z 0.25Z"
};
// "tilt", "roll", "axial", "lookat".
std::string toString(StudyLevel::Kind kind);

// Parses "tilt:30:0.2,roll:180:0.1" (metres), "tilt:30:0.0667Z" (times
// the desired depth), "axial:30:0.2Z" and "lookat:1Z:0.25Z" (x-y and z
// half-sides); throws std::invalid_argument on bad input.
std::vector<StudyLevel> parseStudyLevels(const std::string& text);
// The text parseStudyLevels reads back to the same levels, number for number.
std::string formatStudyLevels(const std::vector<StudyLevel>& levels);
// Tilts 10°/5 cm ... 90°/50 cm and rolls 45° ... 180° with 10 cm.
std::vector<StudyLevel> defaultStudyLevels();
// The same levels with translations relative to the desired depth, equal to
// the default ones at the paper's 3 m (0.2 m -> 0.0667 Z*).
std::vector<StudyLevel> defaultRelativeStudyLevels();

// The initial displacement (cdMc) of trial `trial` at level `level`: a pure
// function of (seed, level, trial).
Pose studyDisplacement(const StudyLevel& level, double target_depth_m, std::uint64_t seed, int level_index, int trial);

// Part `index` (0-based) of `count`: the shard runs the trials whose job
// number (level * trials + trial) is index modulo count, so every shard
// gets a share of every level.
struct StudyShard {
  int index = 0;
  int count = 1;
  bool whole() const { return count == 1; }
  bool holds(std::size_t job) const { return static_cast<int>(job % static_cast<std::size_t>(count)) == index; }
};
// Parses "K/N" (1 <= K <= N, as on the command line) into {K - 1, N};
// throws std::invalid_argument otherwise.
StudyShard parseStudyShard(const std::string& text);

struct StudyOptions {
  int trials = 100;
  std::vector<StudyLevel> levels = defaultRelativeStudyLevels();
  std::uint64_t seed = 7;
  ServoOptions servo;  // max_iterations, convergence etc. for every trial
  StudyShard shard;
  int threads = 0;
  bool progress = true;
};

struct StudyCell {
  int successes = 0;
  int trials = 0;
  double mean_iterations = 0;  // over successful trials
  // Final pose errors of the successful trials: median and largest.
  double median_translation_error_m = 0, median_rotation_error_deg = 0;
  double max_translation_error_m = 0, max_rotation_error_deg = 0;
  double rate() const { return trials > 0 ? static_cast<double>(successes) / trials : 0.0; }
};

// How a trial ended, telling failures apart (docs/servo.md, "Study outputs").
enum class TrialOutcome {
  Converged,      // within the convergence tolerances
  StallNearGoal,  // stopped within 5 % of Z* and 5° of the goal without converging
  TargetLost,     // the target covers under a quarter of the image share it covers at the goal
  BehindCamera,   // a corner came behind (or too close to) the camera
  Diverged,       // error beyond the study's limit, non-finite twist, or ended farther than it started
  StallFar,       // stopped (iteration budget or no motion) between the start and the goal
};
// "converged", "stall_near_goal", "target_lost", "behind_camera", "diverged", "stall_far".
std::string toString(TrialOutcome outcome);

struct StudyTrial {
  int level = 0, trial = 0, method = 0;  // indices into StudyResult's levels and methods
  double initial_translation_m = 0, initial_rotation_deg = 0;  // pose error at the start
  int iterations = 0;
  double final_translation_error_m = 0, final_rotation_error_deg = 0;
  StopReason stop_reason = StopReason::MaxIterations;
  TrialOutcome outcome = TrialOutcome::StallFar;
};

struct StudyResult {
  std::vector<StudyLevel> levels;
  std::vector<std::string> methods;
  int trials_per_level = 0;
  std::uint64_t seed = 0;
  ServoOptions servo;                         // the loop's options of every trial
  StudyShard shard;                           // which part of the study this is
  std::vector<std::vector<StudyCell>> cells;  // [level][method], over the trials held
  // One per (level, trial, method) held, in that order: all of them, or a
  // shard's.
  std::vector<StudyTrial> trials;
  double depth_m = 0;                         // desired depth Z* the relative levels refer to
  double seconds = 0;
};

// Fills result.cells from result.trials.
void tallyStudy(StudyResult& result);

// The outcome of one run that started with the given pose error; goal_coverage
// is imageCoverage at the desired pose, depth_m the desired depth Z*.
TrialOutcome classifyTrial(const ServoResult& r, const PinholeCamera& camera, double goal_coverage, double depth_m,
                           double initial_translation_m, double initial_rotation_deg);

// Runs every prepared law (cloned per trial) from the same initial poses.
StudyResult runStudy(const Scenario& scenario, const std::vector<const ServoLaw*>& laws, const StudyOptions& options);

}  // namespace invjac
