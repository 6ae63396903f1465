#pragma once
// Monte-Carlo convergence-domain study: random initial displacements of
// growing size, the same poses for every method, success rates per level.
#include <cstdint>
#include <string>
#include <vector>

#include "invjac/servo/law.hpp"
#include "invjac/servo/loop.hpp"
#include "invjac/servo/scenario.hpp"

namespace invjac {

struct StudyLevel {
  enum class Kind {
    Tilt,  // rotation of the given angle about a random axis, orbiting the target centre
    Roll,  // rotation of the given angle (random sign) about the optical axis
  };
  Kind kind = Kind::Tilt;
  double rotation_deg = 0;
  double translation_m = 0;  // translation of this length in a random direction...
  // ...plus this fraction of the desired depth Z* (so that a level means the
  // same on a postcard at 20 cm and a poster at 5 m).
  double translation_rel = 0;
  double translation(double depth_m) const { return translation_m + translation_rel * depth_m; }
  std::string label() const;  // e.g. "tilt 30deg 0.2m", "tilt 30deg 0.0667Z"
};

// Parses "tilt:30:0.2,roll:180:0.1" (metres) and "tilt:30:0.0667Z" (times
// the desired depth); throws std::invalid_argument on bad input.
std::vector<StudyLevel> parseStudyLevels(const std::string& text);
// Tilts 10°/5 cm ... 90°/50 cm and rolls 45° ... 180° with 10 cm.
std::vector<StudyLevel> defaultStudyLevels();
// The same levels with translations relative to the desired depth, equal to
// the default ones at the paper's 3 m (0.2 m -> 0.0667 Z*).
std::vector<StudyLevel> defaultRelativeStudyLevels();

// The initial displacement (cdMc) of trial `trial` at level `level`: a pure
// function of (seed, level, trial).
Pose studyDisplacement(const StudyLevel& level, double target_depth_m, std::uint64_t seed, int level_index, int trial);

struct StudyOptions {
  int trials = 100;
  std::vector<StudyLevel> levels = defaultStudyLevels();
  std::uint64_t seed = 7;
  ServoOptions servo;  // max_iterations etc. for every trial
  int threads = 0;
  bool progress = true;
};

struct StudyCell {
  int successes = 0;
  int trials = 0;
  double mean_iterations = 0;  // over successful trials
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
  std::vector<std::vector<StudyCell>> cells;  // [level][method]
  std::vector<StudyTrial> trials;             // one per (level, trial, method), in that order
  double depth_m = 0;                         // desired depth Z* the relative levels refer to
  double seconds = 0;
};

// Share of the image covered by the quadrilateral of the corners (all in
// front of the camera), in [0, 1].
double imageCoverage(const PinholeCamera& camera, const Corners& corners_px);

// The outcome of one run that started with the given pose error; goal_coverage
// is imageCoverage at the desired pose, depth_m the desired depth Z*.
TrialOutcome classifyTrial(const ServoResult& r, const PinholeCamera& camera, double goal_coverage, double depth_m,
                           double initial_translation_m, double initial_rotation_deg);

// Runs every prepared law (cloned per trial) from the same initial poses.
StudyResult runStudy(const Scenario& scenario, const std::vector<const ServoLaw*>& laws, const StudyOptions& options);

}  // namespace invjac
