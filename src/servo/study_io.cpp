#include "invjac/servo/study_io.hpp"

#include <algorithm>
#include <map>
#include <stdexcept>

#include "invjac/core/atomic_file.hpp"
#include "invjac/io/csv.hpp"
#include "invjac/io/json.hpp"

namespace invjac {
namespace {

const TrialOutcome kFailures[] = {TrialOutcome::StallNearGoal, TrialOutcome::TargetLost, TrialOutcome::BehindCamera,
                                  TrialOutcome::Diverged, TrialOutcome::StallFar};

std::string kindName(const StudyLevel& l) { return toString(l.kind); }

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
  for (const char* f : {"median_final_translation_error_m", "median_final_rotation_error_deg",
                        "max_final_translation_error_m", "max_final_rotation_error_deg"})
    t.header.push_back(f);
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
      for (double e : {c.median_translation_error_m, c.median_rotation_error_deg, c.max_translation_error_m,
                       c.max_rotation_error_deg})
        row.push_back(formatNumber(e));
      t.rows.push_back(row);
    }
  }
  writeCsv(path, t);
}

nlohmann::json studyToJson(const StudyResult& r, const std::string& scenario, int trials) {
  nlohmann::json j = {{"scenario", scenario},
                      {"trials", trials},
                      {"seconds", r.seconds},
                      {"depth_m", r.depth_m},
                      {"methods", r.methods},
                      {"seed", r.seed},
                      {"max_iterations", r.servo.max_iterations},
                      {"converged_translation_m", r.servo.converged_translation_m},
                      {"converged_rotation_deg", r.servo.converged_rotation_deg},
                      {"views", toString(r.servo.views)},
                      {"levels_spec", formatStudyLevels(r.levels)},
                      {"levels", nlohmann::json::array()}};
  if (!r.shard.whole()) j["shard"] = std::to_string(r.shard.index + 1) + "/" + std::to_string(r.shard.count);
  for (std::size_t l = 0; l < r.levels.size(); ++l) {
    const StudyLevel& lv = r.levels[l];
    nlohmann::json jl = {{"label", lv.label()},
                         {"kind", kindName(lv)},
                         {"rotation_deg", lv.rotation_deg},
                         {"translation_m", lv.translation(r.depth_m)},
                         {"translation_rel", lv.translation(r.depth_m) / r.depth_m},
                         {"success_rate", nlohmann::json::object()},
                         {"mean_iterations", nlohmann::json::object()},
                         {"final_error", nlohmann::json::object()},
                         {"outcomes", nlohmann::json::object()}};
    for (std::size_t m = 0; m < r.methods.size(); ++m) {
      jl["success_rate"][r.methods[m]] = r.cells[l][m].rate();
      const StudyCell& c = r.cells[l][m];
      jl["mean_iterations"][r.methods[m]] = c.successes > 0 ? nlohmann::json(c.mean_iterations) : nlohmann::json();
      jl["final_error"][r.methods[m]] = {{"median_translation_m", c.median_translation_error_m},
                                         {"median_rotation_deg", c.median_rotation_error_deg},
                                         {"max_translation_m", c.max_translation_error_m},
                                         {"max_rotation_deg", c.max_rotation_error_deg}};
      nlohmann::json counts = nlohmann::json::object();
      for (const auto& [o, n] : outcomeCounts(r, l, m)) counts[toString(o)] = n;
      jl["outcomes"][r.methods[m]] = counts;
    }
    j["levels"].push_back(jl);
  }
  return j;
}

namespace {

template <typename E, std::size_t N>
E byName(const std::string& name, const E (&values)[N], const std::string& what) {
  for (E v : values)
    if (toString(v) == name) return v;
  throw std::runtime_error(what + ": unknown value '" + name + "'");
}

const StopReason kStopReasons[] = {StopReason::Converged, StopReason::MaxIterations, StopReason::BehindCamera,
                                   StopReason::Diverged,  StopReason::TargetLost,    StopReason::Stalled,
                                   StopReason::Interrupted};
const TrialOutcome kOutcomes[] = {TrialOutcome::Converged,    TrialOutcome::StallNearGoal, TrialOutcome::TargetLost,
                                  TrialOutcome::BehindCamera, TrialOutcome::Diverged,      TrialOutcome::StallFar};

}  // namespace

StudyResult readStudyFolder(const std::string& dir, std::string* scenario, nlohmann::json* roll_symmetry_deg) {
  const std::string json_path = dir + "/study.json", csv_path = dir + "/study.csv";
  const nlohmann::json j = io::parseJsonObject(readText(json_path), json_path);
  StudyResult r;
  try {
    r.levels = parseStudyLevels(j.at("levels_spec").get<std::string>());
    r.methods = j.at("methods").get<std::vector<std::string>>();
    r.trials_per_level = j.at("trials").get<int>();
    r.seed = j.at("seed").get<std::uint64_t>();
    r.servo.max_iterations = j.at("max_iterations").get<int>();
    r.servo.converged_translation_m = j.at("converged_translation_m").get<double>();
    r.servo.converged_rotation_deg = j.at("converged_rotation_deg").get<double>();
    r.servo.views = parseServoViews(j.at("views").get<std::string>());
    r.depth_m = j.at("depth_m").get<double>();
    r.seconds = j.at("seconds").get<double>();
    if (j.contains("shard")) r.shard = parseStudyShard(j.at("shard").get<std::string>());
    if (scenario) *scenario = j.at("scenario").get<std::string>();
    if (roll_symmetry_deg) *roll_symmetry_deg = j.value("roll_symmetry_deg", nlohmann::json::array());
  } catch (const std::exception& e) {
    throw std::runtime_error(json_path + ": not a study written by invjac-servo --study (" + e.what() + ")");
  }
  if (r.trials_per_level < 1 || r.methods.empty())
    throw std::runtime_error(json_path + ": no trials or no methods");
  const CsvTable t = readCsv(csv_path);
  const std::size_t c_level = t.column("level"), c_trial = t.column("trial"), c_method = t.column("method"),
                    c_t0 = t.column("initial_translation_m"), c_r0 = t.column("initial_rotation_deg"),
                    c_it = t.column("iterations"), c_t = t.column("final_translation_error_m"),
                    c_r = t.column("final_rotation_error_deg"), c_stop = t.column("stop_reason"),
                    c_out = t.column("outcome");
  for (std::size_t i = 0; i < t.rows.size(); ++i) {
    const auto& row = t.rows[i];
    const std::string at = csv_path + ": row " + std::to_string(i + 2);
    StudyTrial tr;
    tr.level = static_cast<int>(parseInteger(row[c_level], at + ", level"));
    tr.trial = static_cast<int>(parseInteger(row[c_trial], at + ", trial"));
    const auto m = std::find(r.methods.begin(), r.methods.end(), row[c_method]);
    if (m == r.methods.end()) throw std::runtime_error(at + ": method '" + row[c_method] + "' is not in study.json");
    tr.method = static_cast<int>(m - r.methods.begin());
    if (tr.level < 0 || tr.level >= static_cast<int>(r.levels.size()) || tr.trial < 0 ||
        tr.trial >= r.trials_per_level)
      throw std::runtime_error(at + ": level or trial out of the study's range");
    tr.initial_translation_m = parseNumber(row[c_t0], at + ", initial_translation_m");
    tr.initial_rotation_deg = parseNumber(row[c_r0], at + ", initial_rotation_deg");
    tr.iterations = static_cast<int>(parseInteger(row[c_it], at + ", iterations"));
    tr.final_translation_error_m = parseNumber(row[c_t], at + ", final_translation_error_m");
    tr.final_rotation_error_deg = parseNumber(row[c_r], at + ", final_rotation_error_deg");
    tr.stop_reason = byName(row[c_stop], kStopReasons, at + ", stop_reason");
    tr.outcome = byName(row[c_out], kOutcomes, at + ", outcome");
    r.trials.push_back(tr);
  }
  tallyStudy(r);
  return r;
}

}  // namespace invjac
