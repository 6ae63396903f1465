#include "invjac/servo/study_merge.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace invjac {
namespace {

std::string shardName(const StudyShard& s) { return std::to_string(s.index + 1) + "/" + std::to_string(s.count); }

// What must be equal for two shards to be parts of one study.
void checkSameStudy(const StudyResult& a, const StudyResult& b) {
  const auto differ = [&](const std::string& what) {
    throw std::invalid_argument("shards " + shardName(a.shard) + " and " + shardName(b.shard) +
                                " are not parts of one study: their " + what + " differ");
  };
  if (formatStudyLevels(a.levels) != formatStudyLevels(b.levels)) differ("levels");
  if (a.methods != b.methods) differ("methods");
  if (a.trials_per_level != b.trials_per_level) differ("trials per level");
  if (a.seed != b.seed) differ("seeds");
  if (a.servo.max_iterations != b.servo.max_iterations) differ("iteration limits");
  if (a.servo.converged_translation_m != b.servo.converged_translation_m ||
      a.servo.converged_rotation_deg != b.servo.converged_rotation_deg)
    differ("convergence tolerances");
  if (a.servo.views != b.servo.views) differ("view sources");
  if (a.depth_m != b.depth_m) differ("desired depths");
  if (a.shard.count != b.shard.count) differ("shard counts");
}

}  // namespace

StudyResult mergeStudyShards(const std::vector<StudyResult>& shards) {
  if (shards.empty()) throw std::invalid_argument("merge: no study given");
  const StudyResult& first = shards.front();
  const int n = first.shard.count;
  std::vector<bool> seen(static_cast<std::size_t>(n), false);
  for (const StudyResult& s : shards) {
    checkSameStudy(first, s);
    if (seen[static_cast<std::size_t>(s.shard.index)])
      throw std::invalid_argument("merge: shard " + shardName(s.shard) + " is given twice");
    seen[static_cast<std::size_t>(s.shard.index)] = true;
  }
  for (int k = 0; k < n; ++k)
    if (!seen[static_cast<std::size_t>(k)])
      throw std::invalid_argument("merge: shard " + std::to_string(k + 1) + "/" + std::to_string(n) + " is missing");
  StudyResult merged = first;
  merged.shard = StudyShard{};
  merged.trials.clear();
  merged.seconds = 0;
  const std::size_t T = static_cast<std::size_t>(first.trials_per_level), M = first.methods.size();
  const std::size_t total = first.levels.size() * T * M;
  // trials[(level * T + trial) * M + method], as the whole study orders them.
  std::vector<StudyTrial> trials(total);
  std::vector<bool> filled(total, false);
  for (const StudyResult& s : shards) {
    merged.seconds += s.seconds;
    for (const StudyTrial& t : s.trials) {
      const std::size_t job = static_cast<std::size_t>(t.level) * T + static_cast<std::size_t>(t.trial);
      const std::size_t k = job * M + static_cast<std::size_t>(t.method);
      if (k >= total || !s.shard.holds(job))
        throw std::invalid_argument("merge: shard " + shardName(s.shard) + " holds a trial of another shard");
      if (filled[k]) throw std::invalid_argument("merge: a trial appears twice in shard " + shardName(s.shard));
      trials[k] = t;
      filled[k] = true;
    }
  }
  if (std::find(filled.begin(), filled.end(), false) != filled.end())
    throw std::invalid_argument("merge: the shards miss some trials (a shard folder is incomplete)");
  merged.trials = std::move(trials);
  tallyStudy(merged);
  return merged;
}

}  // namespace invjac
