// invjac-compare-visp: invjac against ViSP on the same frames and scenes, in
// one process so the timing ratios hold on a noisy machine.
//  - tracking: invjac's hyperplane tracker vs ViSP's template trackers (SSD
//    inverse compositional, SSD ESM, ZNCC inverse compositional) on every
//    sequence folder and on ViSP's real mire-2 sequence; the
//    convergence-frequency experiment;
//  - servoing: invjac's laws vs vpServo on points (current / desired / mean
//    interaction matrix) and ViSP's photometric servoing, on the paper's
//    scenarios and ViSP's photometric example scene; the convergence-domain study.
// Writes DIR/compare.json (the summary; also printed with --json), CSV tables,
// tracks and trajectories, and figures in DIR/img/.
#include <CLI/CLI.hpp>
#include "cli_checks.hpp"
#include <algorithm>
#include <cmath>
#include <ctime>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <thread>
#include <visp3/core/vpConfig.h>

#include "invjac/core/atomic_file.hpp"
#include "invjac/core/interrupt.hpp"
#include "invjac/core/output_path.hpp"
#include "invjac/core/stopwatch.hpp"
#include "invjac/core/progress.hpp"
#include "invjac/servo/matrix_cache.hpp"
#include "invjac/servo/scenario_io.hpp"
#include "servo_compare.hpp"
#include "tracking_compare.hpp"

namespace fs = std::filesystem;
using nlohmann::json;
using namespace invjac;

namespace {

std::vector<std::string> splitList(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ','))
    if (!item.empty()) out.push_back(item);
  return out;
}

std::vector<double> parseList(const std::string& text, const std::string& what) {
  std::vector<double> out;
  for (const std::string& s : splitList(text)) {
    std::size_t used = 0;
    double v = 0;
    try {
      v = std::stod(s, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != s.size() || !std::isfinite(v) || v <= 0)
      throw std::invalid_argument(what + ": '" + s + "' is not a positive number");
    out.push_back(v);
  }
  if (out.empty()) throw std::invalid_argument(what + ": empty list");
  return out;
}

std::string utcNow() {
  const std::time_t t = std::time(nullptr);
  char buf[64];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&t));
  return buf;
}

struct Args {
  std::string out, datasets_dir = "datasets", datasets_list, visp_images, sections = "track,converge,servo,study";
  std::string real_init = "70,170,235,165,240,265,75,272",
              scenarios = "paper-rot50,paper-rot160,paper-rot180,paper-complex,visp-klimt";
  std::string sigmas = "2,5,10,15,20,25,30,35,40", cache, study_levels, convergence_dataset = "slow";
  std::string study_scenario = "paper-rot50", study_methods;
  bool study_relative = false;
  int frames = 0, trials = 100, study_trials = 20, study_iterations = 300, study_threads = 0;
  bool json_out = false, quiet = false, no_cache = false, no_real = false;
};

void addOptions(CLI::App& app, Args& a) {
  app.add_option("--out", a.out, "output directory")->required();
  app.add_option("--datasets", a.datasets_dir, "folder of sequence folders (default: ./datasets)");
  app.add_option("--sequences", a.datasets_list, "comma-separated sequence names inside --datasets (default: all)");
  app.add_option("--visp-images", a.visp_images,
                 "ViSP-images folder (default: $VISP_INPUT_IMAGE_PATH/ViSP-images or /usr/share/visp-images-data/ViSP-images)");
  app.add_option("--sections", a.sections, "comma-separated subset of track,converge,servo,study");
  app.add_flag("--no-real", a.no_real, "tracking: leave out the real mire-2 sequence (e.g. for the held-out set)");
  app.add_option("--real-init", a.real_init, "corners of mire-2's first frame, x0,y0,...,x3,y3 (TL,TR,BR,BL)");
  app.add_option("--frames", a.frames, "at most this many frames per sequence (0: all)")->check(CLI::NonNegativeNumber);
  app.add_option("--trials", a.trials, "convergence frequency: trials per sigma")->check(CLI::Range(1, 100000));
  app.add_option("--sigmas", a.sigmas, "convergence frequency: corner noise sigmas in px");
  app.add_option("--convergence-sequence", a.convergence_dataset,
                 "convergence frequency: template = frame 0 of this sequence");
  app.add_option("--scenarios", a.scenarios, "servo scenarios (paper names and/or visp-klimt)");
  app.add_option("--study-trials", a.study_trials, "study: trials per level")->check(CLI::Range(1, 100000));
  app.add_option("--study-iterations", a.study_iterations, "study: iterations per trial")->check(CLI::Range(1, 100000));
  app.add_option("--study-levels", a.study_levels,
                 "study: levels as tilt|roll:DEG:METRES or tilt|roll:DEG:FRACTIONZ[,...] (default: invjac's)");
  app.add_option("--study-scenario", a.study_scenario, "study: paper scenario name, visp-klimt or a scenario .json");
  app.add_flag("--study-translation-rel", a.study_relative,
               "study: default levels with translations relative to the desired depth");
  app.add_option("--study-methods", a.study_methods, "study: comma-separated methods (default: all compared)");
  app.add_option("--study-threads", a.study_threads, "study: worker threads (0: all cores)")->check(CLI::Range(0, 1024));
  app.add_option("--cache", a.cache, "directory of learned J⊕ (default: invjac's cache directory)");
  app.add_flag("--no-cache", a.no_cache, "always learn");
  app.add_flag("--json", a.json_out, "print the summary as JSON, last on stdout");
  app.add_flag("--quiet", a.quiet, "no progress on stderr");
}

std::set<std::string> parseSections(const std::string& text) {
  std::set<std::string> todo;
  for (const std::string& s : splitList(text)) {
    if (s != "track" && s != "converge" && s != "servo" && s != "study")
      throw std::invalid_argument("--sections: unknown section '" + s + "' (track, converge, servo, study)");
    todo.insert(s);
  }
  return todo;
}

// Every sequence folder named by --sequences, or all of --datasets, sorted.
std::vector<std::string> sequenceFolders(const Args& a) {
  if (!fs::is_directory(a.datasets_dir)) throw std::runtime_error("--datasets: no folder '" + a.datasets_dir + "'");
  std::vector<std::string> names = splitList(a.datasets_list);
  if (names.empty())
    for (const auto& e : fs::directory_iterator(a.datasets_dir))
      if (fs::is_directory(e.path() / "frames")) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  std::vector<std::string> folders;
  for (const std::string& n : names) folders.push_back((fs::path(a.datasets_dir) / n).string());
  return folders;
}

TrackingCompareOptions trackingOptions(const Args& a, const std::set<std::string>& todo) {
  TrackingCompareOptions to;
  to.out_dir = a.out;
  to.max_frames = a.frames;
  if (todo.count("track")) {
    to.datasets = sequenceFolders(a);
    const std::string mire = a.visp_images + "/mire-2/image.%04d.pgm";
    if (a.no_real) {
      // only the sequence folders
    } else if (fs::exists(a.visp_images + "/mire-2/image.0001.pgm")) {
      to.real_pattern = mire;
      to.real_init = parseQuad(a.real_init);
    } else {
      std::cerr << "invjac-compare-visp: no mire-2 sequence under " << a.visp_images << ", skipping it\n";
    }
  }
  if (todo.count("converge")) {
    to.convergence_dataset = (fs::path(a.datasets_dir) / a.convergence_dataset).string();
    to.sigmas = parseList(a.sigmas, "--sigmas");
    to.trials = a.trials;
  }
  return to;
}

ServoCompareOptions servoOptions(const Args& a, const std::set<std::string>& todo) {
  ServoCompareOptions so;
  so.out_dir = a.out;
  so.cache_dir = a.cache;
  if (todo.count("servo")) so.scenarios = splitList(a.scenarios);
  so.klimt_texture = a.visp_images + "/Klimt/Klimt.pgm";
  so.study = todo.count("study") > 0;
  so.study_trials = a.study_trials;
  so.study_iterations = a.study_iterations;
  so.study_threads = a.study_threads;
  so.study_levels = a.study_levels;
  so.study_scenario = a.study_scenario;
  so.study_relative = a.study_relative;
  so.study_methods = splitList(a.study_methods);
  return so;
}

int run(Args& a) {
  const Stopwatch watch;
  const std::set<std::string> todo = parseSections(a.sections);
  if (a.visp_images.empty()) {
    const char* env = std::getenv("VISP_INPUT_IMAGE_PATH");
    a.visp_images = env && *env ? std::string(env) + "/ViSP-images" : "/usr/share/visp-images-data/ViSP-images";
  }
  if (a.no_cache)
    a.cache.clear();
  else if (a.cache.empty())
    a.cache = defaultCacheDirectory();
  checkOutputDirectory("--out", a.out);  // before any work
  OutputPlan plan;
  plan.inputFolder("--datasets folder", a.datasets_dir);
  plan.inputFolder("--visp-images folder", a.visp_images);
  for (const std::string& f : scenarioInputFiles(a.study_scenario)) plan.input("study scenario", f);
  plan.outputFolder("--out", a.out);
  plan.check();
  createDirectories(a.out + "/img");

  json summary = {{"tool", "invjac-compare-visp"},
                  {"visp_version", std::to_string(VISP_VERSION_MAJOR) + "." + std::to_string(VISP_VERSION_MINOR) + "." +
                                       std::to_string(VISP_VERSION_PATCH)},
                  {"date_utc", utcNow()},
                  {"hardware_threads", std::thread::hardware_concurrency()}};
  if (todo.count("track") || todo.count("converge")) summary["tracking"] = runTrackingComparison(trackingOptions(a, todo));
  if (todo.count("servo") || todo.count("study")) summary["servo"] = runServoComparison(servoOptions(a, todo));
  summary["seconds"] = watch.seconds();
  writeTextAtomic(a.out + "/compare.json", summary.dump(2) + "\n");
  if (a.json_out) std::cout << summary.dump(2) << std::endl;
  return finishStandardOutput("invjac-compare-visp", 0);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"invjac against ViSP (template trackers, vpServo, photometric servoing) on the same frames and scenes."};
  invjac::cli::standardOptions(app, "invjac-compare-visp");
  Args a;
  addOptions(app, a);
  CLI11_PARSE(app, argc, argv);
  ignoreFileSizeSignal();
  if (a.quiet) Progress::setEnabled(false);
  try {
    return run(a);
  } catch (const std::exception& e) {
    std::cerr << "invjac-compare-visp: error: " << e.what() << "\n";
    return 1;
  }
}
