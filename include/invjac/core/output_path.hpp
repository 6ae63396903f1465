#pragma once
// Output paths checked before any work (docs/design.md, "Outputs"): an app
// refuses an empty path, a missing or unwritable directory, an unknown
// extension, an output that resolves to one of the run's inputs or lies in
// an input folder, and one path given to two outputs, before it learns or
// renders anything. Paths are compared resolved (symbolic links followed,
// "." and ".." removed), not as strings.
#include <string>
#include <vector>

namespace invjac {

// Absolute, symbolic links followed, "." and ".." removed; a missing tail is
// kept as written (std::filesystem::weakly_canonical).
std::string resolvedPath(const std::string& path);

// An output file. Throws std::invalid_argument "<option> <path>: <reason>"
// for an empty path, a directory, a directory that is missing, not a
// directory or not writable, or (when `extensions` is not empty, e.g.
// {".mp4", ".avi"}) an extension not in the list, compared ignoring case.
// Write-through targets (writesThrough(): stdout, devices, FIFOs) pass.
void checkOutputFile(const std::string& option, const std::string& path,
                     const std::vector<std::string>& extensions = {});

// An output directory: empty refused; when it exists it must be a writable
// directory, otherwise its nearest existing parent must be one (it is
// created later).
void checkOutputDirectory(const std::string& option, const std::string& path);

// The inputs and outputs of one run, compared resolved.
class OutputPlan {
 public:
  void input(const std::string& what, const std::string& path);        // a file the run reads
  void inputFolder(const std::string& what, const std::string& dir);   // no output may lie in it
  void output(const std::string& option, const std::string& path);     // "" ignored (not asked for)
  // Throws std::invalid_argument naming both paths when an output is an
  // input, lies in an input folder, or is also another
  // output; two outputs on the standard output are refused too.
  void check() const;

 private:
  struct Entry {
    std::string label, path, resolved;
  };
  std::vector<Entry> inputs_, folders_, outputs_;
};

}  // namespace invjac
