#include "invjac/servo/study_io.hpp"

#include <map>

#include "invjac/io/csv.hpp"

namespace invjac {
namespace {

const TrialOutcome kFailures[] = {TrialOutcome::StallNearGoal, TrialOutcome::TargetLost, TrialOutcome::BehindCamera,
                                  TrialOutcome::Diverged, TrialOutcome::StallFar};

const char* kindName(const StudyLevel& l) { return l.kind == StudyLevel::Kind::Tilt ? "tilt" : "roll"; }

// Outcome counts of one level and method.
std::map<TrialOutcome, int> outcomeCounts(const StudyResult& r, std::size_t level, std::size_t method) {
  std::map<TrialOutcome, int> n;
  for (const StudyTrial& t : r.trials)
    if (t.level == static_cast<int>(level) && t.method == static_cast<int>(method)) ++n[t.outcome];
  return n;
}

}  // namespace

void writeStudyTrialsCsv(const std::string& path, const StudyResult& r) {
  CsvTable t;
  t.header = {"level", "label", "kind", "rotation_deg", "translation_m", "translation_rel", "trial", "method",
              "initial_translation_m", "initial_rotation_deg", "iterations", "final_translation_error_m",
              "final_rotation_error_deg", "stop_reason", "outcome"};
  for (const StudyTrial& tr : r.trials) {
    const StudyLevel& l = r.levels[static_cast<std::size_t>(tr.level)];
    t.rows.push_back({std::to_string(tr.level), l.label(), kindName(l), formatNumber(l.rotation_deg),
                      formatNumber(l.translation(r.depth_m)), formatNumber(l.translation(r.depth_m) / r.depth_m),
                      std::to_string(tr.trial), r.methods[static_cast<std::size_t>(tr.method)],
                      formatNumber(tr.initial_translation_m), formatNumber(tr.initial_rotation_deg),
                      std::to_string(tr.iterations), formatNumber(tr.final_translation_error_m),
                      formatNumber(tr.final_rotation_error_deg), toString(tr.stop_reason), toString(tr.outcome)});
  }
  writeCsv(path, t);
}

void writeStudyRatesCsv(const std::string& path, const StudyResult& r) {
  CsvTable t;
  t.header = {"level", "label", "kind", "rotation_deg", "translation_m", "translation_rel", "method", "successes",
              "trials", "rate", "mean_iterations"};
  for (TrialOutcome o : kFailures) t.header.push_back(toString(o));
  for (std::size_t l = 0; l < r.levels.size(); ++l) {
    const StudyLevel& lv = r.levels[l];
    for (std::size_t m = 0; m < r.methods.size(); ++m) {
      const StudyCell& c = r.cells[l][m];
      std::vector<std::string> row = {std::to_string(l), lv.label(), kindName(lv), formatNumber(lv.rotation_deg),
                                      formatNumber(lv.translation(r.depth_m)),
                                      formatNumber(lv.translation(r.depth_m) / r.depth_m), r.methods[m],
                                      std::to_string(c.successes), std::to_string(c.trials), formatNumber(c.rate()),
                                      // of the successes: none, no mean (not 0 iterations)
                                      c.successes > 0 ? formatNumber(c.mean_iterations) : ""};
      const auto n = outcomeCounts(r, l, m);
      for (TrialOutcome o : kFailures) row.push_back(std::to_string(n.count(o) ? n.at(o) : 0));
      t.rows.push_back(row);
    }
  }
  writeCsv(path, t);
}

nlohmann::json studyToJson(const StudyResult& r, const std::string& scenario, int trials) {
  nlohmann::json j = {{"scenario", scenario}, {"trials", trials},        {"seconds", r.seconds},
                      {"depth_m", r.depth_m}, {"methods", r.methods},   {"levels", nlohmann::json::array()}};
  for (std::size_t l = 0; l < r.levels.size(); ++l) {
    const StudyLevel& lv = r.levels[l];
    nlohmann::json jl = {{"label", lv.label()},
                         {"kind", kindName(lv)},
                         {"rotation_deg", lv.rotation_deg},
                         {"translation_m", lv.translation(r.depth_m)},
                         {"translation_rel", lv.translation(r.depth_m) / r.depth_m},
                         {"success_rate", nlohmann::json::object()},
                         {"mean_iterations", nlohmann::json::object()},
                         {"outcomes", nlohmann::json::object()}};
    for (std::size_t m = 0; m < r.methods.size(); ++m) {
      jl["success_rate"][r.methods[m]] = r.cells[l][m].rate();
      const StudyCell& c = r.cells[l][m];
      jl["mean_iterations"][r.methods[m]] = c.successes > 0 ? nlohmann::json(c.mean_iterations) : nlohmann::json();
      nlohmann::json counts = nlohmann::json::object();
      for (const auto& [o, n] : outcomeCounts(r, l, m)) counts[toString(o)] = n;
      jl["outcomes"][r.methods[m]] = counts;
    }
    j["levels"].push_back(jl);
  }
  return j;
}

}  // namespace invjac
