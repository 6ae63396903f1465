#pragma once
// Initial corners as people write them and keep them in files.
#include <string>

#include "invjac/geometry/corners.hpp"

namespace invjac {

// Eight numbers x0,y0,...,x3,y3 (TL, TR, BR, BL) with commas, semicolons or
// blanks between them. Throws std::invalid_argument saying what is wrong.
Corners parseCorners(const std::string& text);

// A corner file: its first non-blank line holding the 8 numbers (or a
// headerless track row `frame,8 numbers[,status]`), or a track or
// ground-truth CSV (track_file.hpp), whose frame-0 row it takes, else its
// first row. Throws std::runtime_error naming the file when it cannot be
// read, std::invalid_argument when its corners cannot be parsed; `what`
// names the file in the messages.
Corners readCornerFile(const std::string& path, const std::string& what = "corner file");

}  // namespace invjac
