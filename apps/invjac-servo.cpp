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
#include "invjac/core/output_path.hpp"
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
#include "invjac/servo/study_merge.hpp"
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
                const std::string& cache, int threads, ServoViews views, bool video, bool json_out) {
  clearServoOutputFolder(out);  // the summary must match the method folders
  createDirectories(out, "output directory");
  const ServoContext ctx = sc.context(cache, threads, Progress::enabled());
  json summary = {{"scenario", sc.name}, {"methods", json::object()}, {"roll_symmetry_deg", rollSymmetry(sc, methods)}};
  std::printf("%-16s %9s %-14s %6s %11s %11s %17s %10s %10s %11s\n", "method", "converged", "stop_reason", "iters",
              "final_t_mm", "final_r_deg", "points_left_image", "learn_ms", "ms/iter", "control_us");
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
    ServoOptions so = sc.servoOptions();
    so.views = views;
    so.keep_views = video;
    const ServoResult r = runServo(*law, sc.camera, *sc.target, sc.desired_cMo, sc.initialCMo(), so);
    const std::string dir = out + "/" + m;
    createDirectories(dir, "output directory");
    try {
      writeTrajectoryCsv(dir + "/trajectory.csv", r);
      writeFigures(dir, r, sc);
      if (video) writeViews(dir, r);
    } catch (...) {
      clearServoMethodFolder(dir);  // no partial method folder (a full disk)
      throw;
    }
    summary["methods"][m] = toJson(r);
    std::printf("%-16s %9s %-14s %6d %11.4g %11.4g %17s %10.1f %10.4f %11.2f\n", m.c_str(),
                r.converged() ? "yes" : "no", toString(r.stop_reason).c_str(), r.iterations,
                1000.0 * r.final_translation_error_m, r.final_rotation_error_deg, r.points_left_image ? "yes" : "no",
                r.learn_ms, r.ms_per_iteration, 1000.0 * r.control_ms);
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
void saveSuccessPlots(const std::string& name, const StudyResult& res, const std::string& out) {
  for (const auto kind : {StudyLevel::Kind::Tilt, StudyLevel::Kind::Roll}) {
    LinePlot p;
    const bool tilt = kind == StudyLevel::Kind::Tilt;
    p.title = name + (tilt ? ": random-axis rotations (with translation)" : ": rotations about the optical axis");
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

// The rates table on stdout and the study's files in `out`.
int writeStudy(const StudyResult& res, const std::string& name, const json& symmetry, const std::string& out,
               bool json_out) {
  json j = studyToJson(res, name, res.trials_per_level);
  j["roll_symmetry_deg"] = symmetry;
  std::printf("%-22s", "level");
  for (const auto& m : res.methods) std::printf(" %16s", m.c_str());
  std::printf("\n");
  for (std::size_t l = 0; l < res.levels.size(); ++l) {
    std::printf("%-22s", res.levels[l].label().c_str());
    for (std::size_t m = 0; m < res.methods.size(); ++m) std::printf(" %15.0f%%", 100.0 * res.cells[l][m].rate());
    std::printf("\n");
  }
  std::printf("study%s: %zu levels x %d trials x %zu methods (%zu runs) in %.1f s (Z* = %.3g m, converged: < %.3g mm "
              "and < %.3g deg)\n",
              res.shard.whole() ? "" : (" shard " + std::to_string(res.shard.index + 1) + "/" + std::to_string(res.shard.count)).c_str(),
              res.levels.size(), res.trials_per_level, res.methods.size(), res.trials.size(), res.seconds, res.depth_m,
              1000.0 * res.servo.converged_translation_m, res.servo.converged_rotation_deg);
  createDirectories(out, "output directory");
  writeStudyTrialsCsv(out + "/study.csv", res);
  writeStudyRatesCsv(out + "/study_rates.csv", res);
  saveSuccessPlots(name, res, out);
  writeTextAtomic(out + "/study.json", j.dump(2) + "\n");
  if (json_out) std::cout << j.dump(2) << std::endl;
  return 0;
}

struct StudyCommand {
  ServoViews views = ServoViews::Render;
  int trials = 100;
  std::string levels;
  bool levels_given = false;  // --levels "" is refused, not the default
  bool metres = false;  // the default levels in metres instead of shares of Z*
  int max_iterations = 1000;
  int threads = 0;
  StudyShard shard;
};

int runStudyCommand(const Scenario& sc, const std::vector<std::string>& methods, const std::string& out,
                    const std::string& cache, const StudyCommand& cmd, bool json_out) {
  StudyOptions so;
  so.levels = cmd.metres ? defaultStudyLevels() : defaultRelativeStudyLevels();
  if (cmd.levels_given) so.levels = parseStudyLevels(cmd.levels);  // before creating anything
  createDirectories(out, "output directory");
  const json symmetry = rollSymmetry(sc, methods);
  const ServoContext ctx = sc.context(cache, cmd.threads, Progress::enabled());
  std::vector<std::unique_ptr<ServoLaw>> owned;
  std::vector<const ServoLaw*> laws;
  for (std::size_t k = 0; k < methods.size(); ++k) {
    if (Progress::enabled())
      std::fprintf(stderr, "invjac-servo: preparing method %zu/%zu: %s\n", k + 1, methods.size(), methods[k].c_str());
    owned.push_back(makeLaw(methods[k], ctx)), laws.push_back(owned.back().get());
  }
  so.trials = cmd.trials;
  so.servo = sc.servoOptions();
  so.servo.max_iterations = cmd.max_iterations;
  so.servo.views = cmd.views;
  so.shard = cmd.shard;
  so.threads = cmd.threads;
  so.progress = Progress::enabled();
  return writeStudy(runStudy(sc, laws, so), sc.name, symmetry, out, json_out);
}

// --merge-study DIR...: the shards' study folders as one study in `out`.
int runMergeCommand(const std::vector<std::string>& dirs, const std::string& out, bool json_out) {
  std::vector<StudyResult> shards;
  std::string name;
  json symmetry;
  for (const std::string& d : dirs) {
    if (resolvedPath(d) == resolvedPath(out))
      throw std::invalid_argument("--out " + out + " is one of the shards to merge; give another folder");
    std::string n;
    json sym;
    shards.push_back(readStudyFolder(d, &n, &sym));
    if (shards.size() == 1) name = n, symmetry = sym;
    else if (n != name) throw std::invalid_argument("--merge-study: " + d + " is a study of '" + n + "', not '" + name + "'");
  }
  return writeStudy(mergeStudyShards(shards), name, symmetry, out, json_out);
}

// The study's options (--study and what only a study reads).
void addStudyOptions(CLI::App& app, bool& study, StudyCommand& cmd, bool& relative, std::string& shard,
                     std::vector<std::string>& merge) {
  app.add_flag("--study", study, "run the Monte-Carlo convergence-domain study instead");
  app.add_option("--trials", cmd.trials, "study: trials per level")->check(CLI::Range(1, 100000))->type_name("N");
  app.add_option("--levels", cmd.levels,
                 "study: levels as tilt|roll|axial:DEG:METRES or tilt|roll|axial:DEG:FRACTIONZ (times the desired "
                 "depth; axial: along the optical axis, random sign), or lookat:XY:Z (camera centre uniform in +-XY, "
                 "+-Z about the desired one, aimed at the target; METRES or FRACTIONZ)[,...], DEG in [0, 180], "
                 "METRES >= 0 (default: 10 levels, translations in shares of the desired depth)")
      ->type_name("LEVELS");
  auto* rel = app.add_flag("--translation-rel", relative,
                           "study: the default levels' translations in shares of the desired depth (the default)");
  app.add_flag("--translation-m", cmd.metres,
               "study: the default levels' translations in metres (the paper's, made for a target at 3 m)")
      ->excludes(rel);
  app.add_option("--study-iterations", cmd.max_iterations, "study: iterations per trial")
      ->check(CLI::Range(1, 100000))
      ->type_name("N");
  app.add_option("--threads", cmd.threads, "study and learning: worker threads (0: all cores); results do not depend on it")
      ->check(CLI::Range(0, 1024))
      ->type_name("N");
  app.add_option("--shard", shard,
                 "study: run part K of N (trials whose number is K-1 modulo N), for a job array; "
                 "merge the N folders with --merge-study (none: the whole study)")
      ->type_name("K/N");
  app.add_option("--merge-study", merge, "merge the study folders of the N shards of one study into --out")
      ->type_name("DIR...")
      ->expected(1, -1);
}

}  // namespace

int main(int argc, char** argv) {
  installInterruptHandler();
  CLI::App app{"6-DOF visual servoing of a simulated eye-in-hand camera with learned inverse Jacobians (J⊕ on "
               "intensities and on points) against classic IBVS and photometric servoing."};
  invjac::cli::standardOptions(app, "invjac-servo");  // --version, and --help shows every default
  std::string scenario = "paper-rot50", methods = "all", out, cache, shard, views = "render";
  std::vector<std::string> merge;
  bool json_out = false, video = false, study = false, no_cache = false, quiet = false, relative = false;
  StudyCommand cmd;
  double converge_mm = 0, converge_deg = 0;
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
  addStudyOptions(app, study, cmd, relative, shard, merge);
  app.add_option("--converge-mm", converge_mm,
                 "converged below this translation error in mm (default: the scenario's, 1 mm)")
      ->check(CLI::PositiveNumber)
      ->type_name("MM");
  app.add_option("--converge-deg", converge_deg,
                 "converged below this rotation error in degrees (default: the scenario's, 0.1°)")
      ->check(CLI::PositiveNumber)
      ->type_name("DEG");
  app.add_option("--views", views,
                 "where the intensity laws' views come from: render (the renderer they learn from) or raycast (the "
                 "independent ray caster)")
      ->check(CLI::IsMember({"render", "raycast"}))
      ->type_name("SOURCE");
  app.add_flag("--quiet", quiet, "no progress on stderr");
  CLI11_PARSE(app, argc, argv);
  cmd.levels_given = app.count("--levels") > 0;
  if (quiet) Progress::setEnabled(false);
  const NewFolder created(out);
  try {
    checkServoOutputs(out, scenarioInputFiles(scenario));  // before learning anything
    cmd.views = parseServoViews(views);
    if (!merge.empty()) {
      if (study) throw std::invalid_argument("--merge-study merges finished studies; it does not run one (drop --study)");
      return finishStandardOutput("invjac-servo", runMergeCommand(merge, out, json_out));
    }
    if (!shard.empty()) {
      if (!study) throw std::invalid_argument("--shard is an option of --study");
      cmd.shard = parseStudyShard(shard);
    }
    Scenario sc = loadScenario(scenario);
    if (converge_mm > 0) sc.converged_translation_m = 1e-3 * converge_mm;
    if (converge_deg > 0) sc.converged_rotation_deg = converge_deg;
    const std::vector<std::string> list = parseMethodList(methods);
    if (no_cache) {
      cache.clear();
    } else if (cache.empty()) {
      cache = defaultCacheDirectory();
      if (cache.empty())
        std::cerr << "invjac-servo: warning: neither XDG_CACHE_HOME nor HOME is set; no cache, every J⊕ is learned\n";
    }
    if (study) return finishStandardOutput("invjac-servo", runStudyCommand(sc, list, out, cache, cmd, json_out));
    return finishStandardOutput("invjac-servo", runScenario(sc, list, out, cache, cmd.threads, cmd.views, video, json_out));
  } catch (const Interrupted& e) {
    std::cerr << "invjac-servo: " << e.what() << "\n";
    return interruptExitCode();
  } catch (const std::exception& e) {
    created.removeIfNew();  // no partial folder
    std::cerr << "invjac-servo: error: " << e.what() << "\n";
    return 1;
  }
}
