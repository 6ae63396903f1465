// invjac-servo: 6-DOF visual servoing of a simulated free-flying camera on the
// paper's scenarios (or a scenario file) with learned inverse Jacobians J⊕ on
// intensities and points, classic IBVS and photometric servoing; and a
// Monte-Carlo convergence-domain study (--study).
#include <CLI/CLI.hpp>
#include "cli_checks.hpp"
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

#include "invjac/core/angles.hpp"
#include "invjac/core/atomic_file.hpp"
#include "invjac/core/interrupt.hpp"
#include "invjac/core/progress.hpp"
#include "invjac/io/csv.hpp"
#include "invjac/io/plot.hpp"
#include "invjac/servo/scenario_io.hpp"
#include "invjac/scene/view.hpp"
#include "invjac/servo/registry.hpp"
#include "invjac/servo/loop.hpp"
#include "invjac/servo/matrix_cache.hpp"
#include "invjac/servo/output_folder.hpp"
#include "invjac/servo/result_io.hpp"
#include "invjac/servo/study.hpp"
#include "invjac/servo/study_io.hpp"
#include "invjac/servo/intensity_laws.hpp"
#include "invjac/servo/symmetry.hpp"

namespace fs = std::filesystem;
using nlohmann::json;
using namespace invjac;

namespace {

void writeFigures(const std::string& dir, const ServoResult& r, const Scenario& sc) {
  std::vector<Corners> corners;
  for (const auto& s : r.steps) corners.push_back(s.corners_px);
  const auto goal = projectCorners(sc.camera, *sc.target, sc.desired_cMo);
  saveImage(dir + "/image_trajectories.png",
            drawImageTrajectories(corners, goal, sc.camera.width, sc.camera.height, sc.name + ": " + r.method));
  LinePlot p;
  p.title = sc.name + ": " + r.method + " pose error";
  p.x_label = "iteration";
  p.y_label = "error (log scale)";
  p.log_y = true;
  PlotSeries t{"translation (m)", {}, {}}, rot{"rotation (deg)", {}, {}};
  for (const auto& s : r.steps) {
    t.x.push_back(s.iteration), t.y.push_back(s.translation_error_m);
    rot.x.push_back(s.iteration), rot.y.push_back(s.rotation_error_rad / kDegree);
  }
  p.series = {t, rot};
  try {
    saveLinePlot(dir + "/errors.png", p);
  } catch (const std::invalid_argument&) {
    // Zero error from the first iteration: nothing to draw on a log axis.
    p.log_y = false;
    saveLinePlot(dir + "/errors.png", p);
  }
}

void writeViews(const std::string& dir, const ServoResult& r) {
  const std::string vdir = dir + "/views";
  createDirectories(vdir, "output directory");
  for (std::size_t i = 0; i < r.views.size(); ++i) {
    cv::Mat bgr;
    cv::cvtColor(r.views[i], bgr, cv::COLOR_GRAY2BGR);
    const auto& c = r.steps[i].corners_px;
    for (int k = 0; k < 4; ++k) {
      const auto a = c[static_cast<std::size_t>(k)], b = c[static_cast<std::size_t>((k + 1) % 4)];
      cv::line(bgr, cv::Point2d(a.x(), a.y()), cv::Point2d(b.x(), b.y()), cv::Scalar(0, 200, 0), 1, cv::LINE_AA);
    }
    char name[32];
    std::snprintf(name, sizeof name, "/%04zu.png", i);
    saveImage(vdir + name, bgr, {}, false);  // per frame: checked writes, no fsync
  }
}

// Rolls the intensity laws cannot tell from the goal (a symmetric texture):
// a warning on stderr and the list for the summary (empty: none, or no
// intensity law asked for).
json rollSymmetry(const Scenario& sc, const std::vector<std::string>& methods) {
  json rolls = json::array();
  const bool intensity = std::any_of(methods.begin(), methods.end(), [](const std::string& m) {
    return m == "jplus-intensity" || m == "photometric";
  });
  if (!intensity) return rolls;
  const RollSymmetry s =
      detectRollSymmetry(downscaledCamera(sc.camera, defaultIntensityOptions().downscale), *sc.target, sc.desired_cMo);
  if (!s.symmetric()) return rolls;
  std::string list;
  for (double r : s.rolls_deg) list += (list.empty() ? "" : ", ") + formatNumber(r) + "°", rolls.push_back(r);
  std::cerr << "invjac-servo: warning: the goal view looks the same after a roll of " << list
            << " about the optical axis; the intensity laws cannot tell these rolls from the goal\n";
  return rolls;
}

int runScenario(const Scenario& sc, const std::vector<std::string>& methods, const std::string& out,
                const std::string& cache, bool video, bool json_out) {
  clearServoOutputFolder(out);  // the summary must match the method folders
  createDirectories(out, "output directory");
  const ServoContext ctx = sc.context(cache, 0, Progress::enabled());
  json summary = {{"scenario", sc.name}, {"methods", json::object()}, {"roll_symmetry_deg", rollSymmetry(sc, methods)}};
  std::printf("%-16s %9s %6s %12s %12s %7s %10s %10s %11s\n", "method", "converged", "iters", "final_t_m",
              "final_r_deg", "left", "learn_ms", "ms/iter", "control_us");
  std::size_t done = 0;
  for (const std::string& m : methods) {
    if (interrupted()) break;
    ++done;
    // Which method of how many, on stderr (learning shows its own progress).
    if (Progress::enabled())
      std::fprintf(stderr, "invjac-servo: method %zu/%zu: %s (up to %d iterations)\n", done, methods.size(), m.c_str(),
                   sc.max_iterations);
    std::unique_ptr<ServoLaw> law;
    try {
      law = makeLaw(m, ctx);  // learning stops at Ctrl-C
    } catch (const Interrupted&) {
      break;
    }
    ServoOptions so;
    so.max_iterations = sc.max_iterations;
    so.keep_views = video;
    const ServoResult r = runServo(*law, sc.camera, *sc.target, sc.desired_cMo, sc.initialCMo(), so);
    const std::string dir = out + "/" + m;
    createDirectories(dir, "output directory");
    writeTrajectoryCsv(dir + "/trajectory.csv", r);
    writeFigures(dir, r, sc);
    if (video) writeViews(dir, r);
    summary["methods"][m] = toJson(r);
    std::printf("%-16s %9s %6d %12.4g %12.4g %7s %10.1f %10.4f %11.2f\n", m.c_str(), r.converged() ? "yes" : "no",
                r.iterations, r.final_translation_error_m, r.final_rotation_error_deg,
                r.points_left_image ? "yes" : "no", r.learn_ms, r.ms_per_iteration, 1000.0 * r.control_ms);
    std::fflush(stdout);
  }
  // Interrupted: the summary lists the methods run so far (the last one with
  // stop_reason "interrupted"), every file written is complete.
  if (interrupted()) summary["interrupted"] = true;
  writeTextAtomic(out + "/summary.json", summary.dump(2) + "\n");
  if (json_out) std::cout << summary.dump(2) << std::endl;
  if (interrupted()) {
    std::cerr << "invjac-servo: interrupted; " << out << "/summary.json lists the methods run so far\n";
    return interruptExitCode();
  }
  return 0;
}

// One success-rate plot per level kind, rate against rotation.
void saveSuccessPlots(const Scenario& sc, const StudyResult& res, const std::string& out) {
  for (const auto kind : {StudyLevel::Kind::Tilt, StudyLevel::Kind::Roll}) {
    LinePlot p;
    const bool tilt = kind == StudyLevel::Kind::Tilt;
    p.title = sc.name + (tilt ? ": random-axis rotations (with translation)" : ": rotations about the optical axis");
    p.x_label = "initial rotation (deg)";
    p.y_label = "success rate (%)";
    p.y_min = 0, p.y_max = 100;
    // Rates near 100 % run along the top of the axes, where an inside
    // legend would cover them: the legend goes in a column to the right.
    p.legend = Legend::Right;
    for (std::size_t m = 0; m < res.methods.size(); ++m) {
      PlotSeries s{res.methods[m], {}, {}};
      s.marker = Marker::Circle;
      for (std::size_t l = 0; l < res.levels.size(); ++l)
        if (res.levels[l].kind == kind) s.x.push_back(res.levels[l].rotation_deg), s.y.push_back(100 * res.cells[l][m].rate());
      if (!s.x.empty()) p.series.push_back(s);
    }
    if (!p.series.empty()) saveLinePlot(out + (tilt ? "/success_tilt.png" : "/success_roll.png"), p);
  }
}

int runStudyCommand(const Scenario& sc, const std::vector<std::string>& methods, const std::string& out,
                    const std::string& cache, int trials, const std::string& levels, bool relative, int max_iterations,
                    bool json_out) {
  StudyOptions so;
  if (relative) so.levels = defaultRelativeStudyLevels();
  if (!levels.empty()) so.levels = parseStudyLevels(levels);  // before creating anything
  createDirectories(out, "output directory");
  const json symmetry = rollSymmetry(sc, methods);
  const ServoContext ctx = sc.context(cache, 0, Progress::enabled());
  std::vector<std::unique_ptr<ServoLaw>> owned;
  std::vector<const ServoLaw*> laws;
  for (std::size_t k = 0; k < methods.size(); ++k) {
    if (Progress::enabled())
      std::fprintf(stderr, "invjac-servo: preparing method %zu/%zu: %s\n", k + 1, methods.size(), methods[k].c_str());
    owned.push_back(makeLaw(methods[k], ctx)), laws.push_back(owned.back().get());
  }
  so.trials = trials;
  so.servo.max_iterations = max_iterations;
  so.servo.max_translation_error_m = 3.0;
  so.progress = Progress::enabled();
  const StudyResult res = runStudy(sc, laws, so);

  json j = studyToJson(res, sc.name, trials);
  j["roll_symmetry_deg"] = symmetry;
  std::printf("%-22s", "level");
  for (const auto& m : res.methods) std::printf(" %16s", m.c_str());
  std::printf("\n");
  for (std::size_t l = 0; l < res.levels.size(); ++l) {
    std::printf("%-22s", res.levels[l].label().c_str());
    for (std::size_t m = 0; m < res.methods.size(); ++m) std::printf(" %15.0f%%", 100.0 * res.cells[l][m].rate());
    std::printf("\n");
  }
  std::printf("study: %zu levels x %d trials x %zu methods in %.1f s (Z* = %.3g m)\n", res.levels.size(), trials,
              res.methods.size(), res.seconds, res.depth_m);
  writeStudyTrialsCsv(out + "/study.csv", res);
  writeStudyRatesCsv(out + "/study_rates.csv", res);
  saveSuccessPlots(sc, res, out);
  writeTextAtomic(out + "/study.json", j.dump(2) + "\n");
  if (json_out) std::cout << j.dump(2) << std::endl;
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  installInterruptHandler();
  CLI::App app{"6-DOF visual servoing of a simulated eye-in-hand camera with learned inverse Jacobians (J⊕ on "
               "intensities and on points) against classic IBVS and photometric servoing."};
  invjac::cli::standardOptions(app, "invjac-servo");
  std::string scenario = "paper-rot50", methods = "all", out, cache, levels;
  bool json_out = false, video = false, study = false, no_cache = false, quiet = false, relative = false;
  int trials = 100, study_iterations = 1000;
  app.add_option("--scenario", scenario, "paper-rot50|paper-rot160|paper-rot180|paper-complex or a scenario .json")
      ->type_name("NAME|FILE");
  app.add_option("--method", methods,
                 "comma-separated list of jplus-intensity, jplus-points, ibvs-current, ibvs-desired, ibvs-mean, "
                 "photometric, or all")
      ->type_name("METHODS");
  app.add_option("--out", out, "output directory")->required()->type_name("DIR");
  app.add_flag("--json", json_out, "print the summary as JSON, last on stdout");
  app.add_flag("--video", video, "also write the rendered views with corners as DIR/M/views/NNNN.png");
  app.add_option("--cache", cache, "directory of learned J⊕ (default $XDG_CACHE_HOME/invjac or ~/.cache/invjac)")
      ->type_name("DIR");
  app.add_flag("--no-cache", no_cache, "always learn, never read or write the cache");
  app.add_flag("--study", study, "run the Monte-Carlo convergence-domain study instead");
  app.add_option("--trials", trials, "study: trials per level")->check(CLI::Range(1, 100000))->type_name("N");
  app.add_option("--levels", levels,
                 "study: levels as tilt|roll:DEG:METRES or tilt|roll:DEG:FRACTIONZ (times the desired depth)[,...], "
                 "DEG in [0, 180], METRES >= 0 (default: 10 levels)")
      ->type_name("LEVELS");
  app.add_flag("--translation-rel", relative,
               "study: default levels with translations relative to the desired depth (equal to the default at 3 m)");
  app.add_option("--study-iterations", study_iterations, "study: iterations per trial")
      ->check(CLI::Range(1, 100000))
      ->type_name("N");
  app.add_flag("--quiet", quiet, "no progress on stderr");
  CLI11_PARSE(app, argc, argv);
  if (quiet) Progress::setEnabled(false);
  try {
    checkServoOutputFolder(out);  // before learning anything
    const Scenario sc = loadScenario(scenario);
    const std::vector<std::string> list = parseMethodList(methods);
    if (no_cache) {
      cache.clear();
    } else if (cache.empty()) {
      cache = defaultCacheDirectory();
      if (cache.empty())
        std::cerr << "invjac-servo: warning: neither XDG_CACHE_HOME nor HOME is set; no cache, every J⊕ is learned\n";
    }
    if (study) return runStudyCommand(sc, list, out, cache, trials, levels, relative, study_iterations, json_out);
    return runScenario(sc, list, out, cache, video, json_out);
  } catch (const Interrupted& e) {
    std::cerr << "invjac-servo: " << e.what() << "\n";
    return interruptExitCode();
  } catch (const std::exception& e) {
    std::cerr << "invjac-servo: error: " << e.what() << "\n";
    return 1;
  }
}
