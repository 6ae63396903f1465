#include "servo_compare.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <stdexcept>

#include "compare_plot.hpp"
#include "figures.hpp"
#include "invjac/core/angles.hpp"
#include "invjac/core/atomic_file.hpp"
#include "invjac/core/progress.hpp"
#include "invjac/io/csv.hpp"
#include "invjac/scene/view.hpp"
#include "invjac/servo/loop.hpp"
#include "invjac/servo/registry.hpp"
#include "invjac/servo/result_io.hpp"
#include "invjac/servo/scenario_io.hpp"
#include "invjac/servo/study.hpp"
#include "invjac/servo/study_io.hpp"
#include "invjac/servo/intensity_laws.hpp"
#include "invjac/servo/symmetry.hpp"
#include "visp_servo.hpp"

namespace fs = std::filesystem;
using nlohmann::json;

namespace invjac {

namespace {

const std::vector<VispServoKind> kVispKinds = {VispServoKind::Current, VispServoKind::Desired, VispServoKind::Mean,
                                               VispServoKind::Luminance};

std::unique_ptr<ServoLaw> makeAnyLaw(const std::string& m, const ServoContext& ctx) {
  for (VispServoKind k : kVispKinds)
    if (toString(k) == m) return makeVispLaw(k, ctx);
  return makeLaw(m, ctx);
}

// Error-versus-iteration curves of every method on one axis (log scale).
void saveErrorPlot(const std::string& path, const std::string& title, const std::vector<ServoResult>& results,
                   bool rotation) {
  LinePlot p = comparePlot(title, "iteration", rotation ? "rotation error (deg, log)" : "translation error (m, log)");
  p.log_y = true;
  const double floor = rotation ? 1e-4 : 1e-6;
  for (const ServoResult& r : results) {
    PlotSeries s = methodSeries(r.method, false);
    for (const ServoStep& step : r.steps) {
      const double v = rotation ? step.rotation_error_rad / kDegree : step.translation_error_m;
      // Below the floor the error is numerically zero (an exact goal): not drawn.
      if (v > floor && std::isfinite(v)) s.x.push_back(step.iteration), s.y.push_back(v);
    }
    if (!s.x.empty()) p.series.push_back(s);
  }
  if (!p.series.empty()) saveLinePlot(path, p);
}

// Grid cell of a method's trajectory panel: invjac's laws on the first row,
// each ViSP law under invjac's law of the same name.
Cell cellOf(const std::string& method, const std::vector<std::string>& invjac_methods, cv::Mat panel) {
  const bool visp = method.rfind("visp-", 0) == 0;
  const std::string base = visp ? method.substr(5) : method;
  const auto it = std::find(invjac_methods.begin(), invjac_methods.end(), base);
  const int column = it == invjac_methods.end() ? 0 : static_cast<int>(it - invjac_methods.begin());
  return {visp ? 1 : 0, column, std::move(panel)};
}

json runStudyComparison(const ServoCompareOptions& o, const std::vector<std::string>& methods) {
  const Scenario sc = o.study_scenario == "visp-klimt" ? vispKlimtScenario(o.klimt_texture) : loadScenario(o.study_scenario);
  const ServoContext ctx = sc.context(o.cache_dir, 0, Progress::enabled());
  std::vector<std::unique_ptr<ServoLaw>> owned;
  std::vector<const ServoLaw*> laws;
  for (const std::string& m : o.study_methods.empty() ? methods : o.study_methods)
    owned.push_back(makeAnyLaw(m, ctx)), laws.push_back(owned.back().get());
  StudyOptions so;
  so.trials = o.study_trials;
  if (o.study_relative) so.levels = defaultRelativeStudyLevels();
  if (!o.study_levels.empty()) so.levels = parseStudyLevels(o.study_levels);
  so.servo = sc.servoOptions();  // its convergence tolerances and stops, as invjac-servo --study
  so.servo.max_iterations = o.study_iterations;
  so.threads = o.study_threads;
  so.progress = Progress::enabled();
  const StudyResult res = runStudy(sc, laws, so);

  json j = studyToJson(res, sc.name, o.study_trials);
  j["max_iterations"] = o.study_iterations;
  const RollSymmetry sym = detectRollSymmetry(downscaledCamera(sc.camera, defaultIntensityOptions().downscale),
                                              *sc.target, sc.desired_cMo);
  j["roll_symmetry_deg"] = sym.rolls_deg;
  writeStudyTrialsCsv(o.out_dir + "/study.csv", res);
  writeStudyRatesCsv(o.out_dir + "/study_rates.csv", res);
  for (const auto kind : {StudyLevel::Kind::Tilt, StudyLevel::Kind::Roll}) {
    const bool tilt = kind == StudyLevel::Kind::Tilt;
    LinePlot p = comparePlot(
        sc.name + (tilt ? ": random-axis rotations with translation" : ": rotations about the optical axis") + " (" +
            std::to_string(o.study_trials) + " trials per level)",
        "initial rotation (deg)", "converged (%)");
    p.y_min = 0, p.y_max = 100;
    for (std::size_t m = 0; m < res.methods.size(); ++m) {
      PlotSeries s = methodSeries(res.methods[m]);
      for (std::size_t l = 0; l < res.levels.size(); ++l)
        if (res.levels[l].kind == kind) s.x.push_back(res.levels[l].rotation_deg), s.y.push_back(100 * res.cells[l][m].rate());
      if (!s.x.empty()) p.series.push_back(s);
    }
    if (!p.series.empty())
      saveLinePlot(o.out_dir + (tilt ? "/img/study_tilt.png" : "/img/study_roll.png"), p);
  }
  return j;
}

}  // namespace

Scenario vispKlimtScenario(const std::string& texture_path) {
  Scenario sc;
  sc.name = "visp-klimt";
  sc.camera = PinholeCamera(870, 870, 160, 120, 320, 240);
  sc.texture = texture_path;
  sc.target = std::make_shared<PlanarTarget>(PlanarTarget::fromImageFile(texture_path, 0.6, 0.43));
  sc.desired_cMo = Pose(Eigen::Matrix3d::Identity(), Eigen::Vector3d(0, 0, 1.0));
  const Pose initial = Pose::fromThetaU(Eigen::Vector3d(0, 0, 1.2), Eigen::Vector3d(15, -5, 20) * kDegree);
  sc.initial_displacement = sc.desired_cMo * initial.inverse();  // cdMc, so initialCMo() == initial
  sc.validate();
  return sc;
}

std::vector<std::string> servoMethodNames() {
  std::vector<std::string> names = methodNames();
  for (VispServoKind k : kVispKinds) names.push_back(toString(k));
  return names;
}

json runServoComparison(const ServoCompareOptions& o) {
  createDirectories(o.out_dir + "/img");
  const std::vector<std::string> methods = servoMethodNames();
  json j = {{"methods", methods}, {"scenarios", json::object()}};
  CsvTable table;
  table.header = {"scenario", "method", "converged", "iterations", "final_translation_error_m",
                  "final_rotation_error_deg", "points_left_image", "stop_reason", "learn_ms", "ms_per_iteration"};
  for (const std::string& name : o.scenarios) {
    const Scenario sc = name == "visp-klimt" ? vispKlimtScenario(o.klimt_texture) : paperScenario(name);
    const ServoContext ctx = sc.context(o.cache_dir, 0, Progress::enabled());
    const ServoOptions so = sc.servoOptions();
    std::vector<ServoResult> results;
    std::vector<Cell> cells;
    const auto goal = projectCorners(sc.camera, *sc.target, sc.desired_cMo);
    json js = json::object();
    for (const std::string& m : methods) {
      std::unique_ptr<ServoLaw> law = makeAnyLaw(m, ctx);
      ServoResult r = runServo(*law, sc.camera, *sc.target, sc.desired_cMo, sc.initialCMo(), so);
      r.method = m;
      const std::string dir = o.out_dir + "/servo/" + name + "/" + m;
      createDirectories(dir);
      writeTrajectoryCsv(dir + "/trajectory.csv", r);
      std::vector<Corners> corners;
      for (const ServoStep& s : r.steps) corners.push_back(s.corners_px);
      const std::string status = r.converged() ? "converged, " + std::to_string(r.iterations) + " it" : toString(r.stop_reason);
      cells.push_back(cellOf(m, methodNames(),
                             drawTrajectoryPanel(corners, goal, sc.camera.width, sc.camera.height,
                                                 m + " (" + status + ")", 330)));
      js[m] = toJson(r);
      table.rows.push_back({name, m, r.converged() ? "yes" : "no", std::to_string(r.iterations),
                            formatNumber(r.final_translation_error_m), formatNumber(r.final_rotation_error_deg),
                            r.points_left_image ? "yes" : "no", toString(r.stop_reason), formatNumber(r.learn_ms),
                            formatNumber(r.ms_per_iteration)});
      std::fprintf(stderr, "  %-14s %-18s %-3s %5d it  t %.3g m  r %.3g deg  %.3f ms/it\n", name.c_str(), m.c_str(),
                   r.converged() ? "yes" : "no", r.iterations, r.final_translation_error_m, r.final_rotation_error_deg,
                   r.ms_per_iteration);
      r.steps.shrink_to_fit();
      results.push_back(std::move(r));
    }
    j["scenarios"][name] = js;
    // ViSP's photometric scene fills the view: its corners stay outside the
    // image (522 x 374 px target in a 320 x 240 image at the goal), so there
    // are no image trajectories to draw.
    if (name != "visp-klimt")
      savePng(o.out_dir + "/img/servo_" + name + "_trajectories.png",
              placeCells(cells, name + ": image trajectories of the 4 corners (top: invjac's laws; below: ViSP's "
                                "law of the same kind; circle = start, cross = goal)"));
    saveErrorPlot(o.out_dir + "/img/servo_" + name + "_translation.png", name + ": translation error", results, false);
    saveErrorPlot(o.out_dir + "/img/servo_" + name + "_rotation.png", name + ": rotation error", results, true);
  }
  writeCsv(o.out_dir + "/servo.csv", table);
  if (o.study) j["study"] = runStudyComparison(o, methods);
  return j;
}

}  // namespace invjac
