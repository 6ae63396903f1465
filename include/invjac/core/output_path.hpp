#pragma once
// Output paths checked before any work (docs/design.md, "Outputs"): an app
// refuses an empty path, a missing or unwritable directory, an unknown
// extension, an output that resolves to one of the run's inputs or lies in
// an input folder, and one path given to two outputs, before it learns or
// renders anything. Paths are compared resolved (core/resolved_path.hpp),
// not as strings.
#include <optional>
#include <string>
#include <vector>

#include "invjac/core/resolved_path.hpp"

namespace invjac {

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

// The inputs and outputs of one run, compared before any work. Paths are
// compared resolved (resolvedPath: links read relative to their own folder,
// as the kernel does) and, for files that exist, by device and inode (hard
// links, bind mounts). check() throws std::invalid_argument naming both
// paths when
// - an input that exists is not a regular file (a FIFO would block the
//   read, a directory or device is not what the run reads);
// - an output is an input, lies in an input folder, or would be read as a
//   frame of an input image pattern;
// - a folder the run fills holds an input or an input folder;
// - two outputs are one file, or one lies in a folder another fills;
// - two outputs are the standard output;
// - a path given is not valid UTF-8 (JSON summaries name paths; this one
//   is thrown by the call that adds the path).
// Write-through outputs (devices, FIFOs: writesThrough()) may be shared.
class OutputPlan {
 public:
  // A file the run reads. `device_ok`: a character device is fine too (a
  // camera such as /dev/video0).
  void input(const std::string& what, const std::string& path, bool device_ok = false);
  void inputFolder(const std::string& what, const std::string& dir);  // no output may lie in it
  // Every file in `dir` and its subfolders is an input (a sequence folder);
  // new files beside them are fine.
  void inputTree(const std::string& what, const std::string& dir);
  // Every file an image pattern (one %d or %0Nd in the file name) names, those
  // that exist now and those the run would go on to read.
  void inputPattern(const std::string& what, const std::string& pattern);
  void output(const std::string& option, const std::string& path);         // "" ignored (not asked for)
  void outputFolder(const std::string& option, const std::string& dir);    // a folder the run fills
  void check() const;

 private:
  struct Entry {
    std::string label, path, resolved;
    std::optional<FileId> id;
    bool device_ok = false;
  };
  // A path the command line gave (checked to be UTF-8).
  static Entry entry(const std::string& label, const std::string& path);
  // A file found in a folder already resolved (thousands of frames: one
  // stat each, not one per path component).
  void addFound(const std::string& label, const std::string& folder_resolved, const std::string& folder,
                const std::string& name);
  std::vector<Entry> inputs_, folders_, patterns_, outputs_, output_folders_;
};

// True when `name` (a file name, no folder) is one `pattern_name` (a file
// name with one %d or %0Nd) names.
bool matchesImagePattern(const std::string& pattern_name, const std::string& name);

}  // namespace invjac
