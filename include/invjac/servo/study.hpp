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
  double translation_m = 0;  // translation of this length in a random direction
  std::string label() const;  // e.g. "tilt 30deg 0.2m"
};

// Parses "tilt:30:0.2,roll:180:0.1"; throws std::invalid_argument on bad input.
std::vector<StudyLevel> parseStudyLevels(const std::string& text);
// Tilts 10°/5 cm ... 90°/50 cm and rolls 45° ... 180° with 10 cm.
std::vector<StudyLevel> defaultStudyLevels();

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

struct StudyResult {
  std::vector<StudyLevel> levels;
  std::vector<std::string> methods;
  std::vector<std::vector<StudyCell>> cells;  // [level][method]
  double seconds = 0;
};

// Runs every prepared law (cloned per trial) from the same initial poses.
StudyResult runStudy(const Scenario& scenario, const std::vector<const ServoLaw*>& laws, const StudyOptions& options);

}  // namespace invjac
