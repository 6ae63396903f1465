#pragma once
// How a pass of the hyperplane tracker's cascade iterates (tracker.hpp).

namespace invjac {

struct CascadeOptions {
  int iterations = 4;           // per cascade level (at most)
  double min_update_px = 0.02;  // early exit of the last level
  // Early exit of the other levels: an update below this fraction of the
  // level's range (in corner px) leaves the estimate well inside the next
  // level's range.
  double level_exit = 0.2;

  void validate() const;  // throws std::invalid_argument naming the bad field
};

}  // namespace invjac
