#pragma once
// Atomic output: write to a temporary file beside the target, then rename, so
// an interrupted or failed write never leaves a half-written file behind and
// never destroys the previous version.
#include <functional>
#include <string>

namespace invjac {

// Calls `writer(tmp_path)`; tmp_path lives in the target's directory and keeps
// its extension (so cv::imwrite picks the format). On success renames it over
// `path`; on any exception removes it and rethrows. Throws std::runtime_error
// naming the path when the rename or the write fails.
void writeAtomic(const std::string& path, const std::function<void(const std::string& tmp_path)>& writer);

void writeTextAtomic(const std::string& path, const std::string& content);

// Creates `dir` and its parents when missing. Throws std::runtime_error
// "cannot create <what> '<dir>': <reason>" when it is not a directory after.
void createDirectories(const std::string& dir, const std::string& what = "directory");

// Reads a whole text file; throws std::runtime_error naming the path.
std::string readText(const std::string& path);

}  // namespace invjac
