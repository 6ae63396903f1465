#pragma once
// When runTracking rewrites its CSV (private: the policy behind
// TrackRunOptions::checkpoint_every, reached by the tests through src/).
#include <cstddef>

namespace invjac {

// Row count at which the next checkpoint is written after one at `rows`
// (0: never): every `every` rows at first, then every 10 % of the track,
// so the rewrites of a long track total a few times its size instead of
// growing with its square.
std::size_t nextCheckpoint(std::size_t rows, int every);

}  // namespace invjac
