#pragma once
// The --out folder of invjac-servo (docs/design.md): summary.json and one
// folder per method (trajectory.csv, image_trajectories.png, errors.png,
// views/NNNN.png). A folder reused from another run must end with a summary
// that matches its method folders, so the previous run's are cleared first,
// and a folder holding files invjac-servo did not write is refused.
#include <string>
#include <vector>

namespace invjac {

// Throws std::invalid_argument "--out DIR: ..." when DIR cannot be an output
// folder (empty path, not a directory, not writable) or a method folder in
// it holds a file invjac-servo does not write. Changes nothing.
void checkServoOutputFolder(const std::string& dir);

// checkServoOutputFolder, then the files and folders a run writes in DIR
// (summary.json, the study's files, every method folder) against the files
// it reads (the scenario file and its texture: scenarioInputFiles), with
// core/output_path's OutputPlan: none may be another, lie in another or
// hold an input.
void checkServoOutputs(const std::string& dir, const std::vector<std::string>& scenario_files);

// Removes what a previous run left in DIR: summary.json and every method
// folder (after checkServoOutputFolder). Files that are not ours stay; a
// method folder that is a symbolic link stays a link (its content goes).
void clearServoOutputFolder(const std::string& dir);

// One method folder: removed, or emptied when it is a symbolic link.
void clearServoMethodFolder(const std::string& method_dir);

}  // namespace invjac
