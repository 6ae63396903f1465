#pragma once
// A study run as a job array (--shard K/N on N machines or processes) put
// back together: the merged result is the one the whole study would give,
// trial for trial (the trials are pure functions of the seed, level and
// trial index).
#include <vector>

#include "invjac/servo/study.hpp"

namespace invjac {

// Merges the N shards of one study (any order). Throws std::invalid_argument
// when they are not the parts of one study (different levels, methods,
// trials, seed, loop options or desired depth), when a shard is missing or
// given twice, or when a trial is missing or repeated.
StudyResult mergeStudyShards(const std::vector<StudyResult>& shards);

}  // namespace invjac
