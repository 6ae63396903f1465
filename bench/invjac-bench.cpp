// invjac-bench: the tracker against its baselines, measured in the
// same run.
//   --speed (default): on each sequence folder (and optionally real footage,
//     with ECC's track as the reference), per method: learning time,
//     per-frame tracking time with the ratios to invjac, mean / median / max
//     corner error, silent failures (frames reported ok while more than 5 px
//     off) and lost frames.
//   --convergence: Baker & Matthews' convergence frequency. The 4 corners of
//     a known template are perturbed by Gaussian noise of sigma px (each
//     coordinate), each method aligns from there on the unperturbed frame,
//     and a trial converges when it ends under 1 px of corner error.
//     Prints a table and writes it as CSV.
#include <CLI/CLI.hpp>

#include "cli_checks.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <nlohmann/json.hpp>
#include <numeric>
#include <sstream>

#include "invjac/core/atomic_file.hpp"
#include "invjac/core/output_path.hpp"
#include "invjac/core/progress.hpp"
#include "invjac/core/stopwatch.hpp"
#include "invjac/io/frame_source.hpp"
#include "invjac/track/track_file.hpp"
#include "invjac/track/baselines.hpp"
#include "invjac/track/convergence.hpp"
#include "invjac/track/run.hpp"
#include "invjac/track/summary_io.hpp"
#include "invjac/track/tracker.hpp"
#include "invjac/track/synthetic_frame.hpp"

using namespace invjac;

namespace {

std::unique_ptr<FrameTracker> makeTracker(const std::string& method) {
  if (method == "invjac") return std::make_unique<HyperplaneTracker>(LearnConfig{});
  if (method == "ecc") return std::make_unique<EccTracker>();
  if (method == "lk-ceres") return std::make_unique<LucasKanadeTracker>();
  throw std::invalid_argument("unknown method " + method);
}

// One sequence to measure on: a folder with ground truth, or real footage
// (an image pattern) whose reference is ECC's own track.
struct SpeedInput {
  std::string name, spec;
  Corners init{};
  std::vector<TrackRow> reference;  // ground truth, or filled by the ECC run
  bool real = false;
};

void printRow(const std::string& seq, const std::string& method, const TrackSummary& s, bool is_reference) {
  std::printf("%-18s %-9s learn %7.1f ms  track %8.4f ms/frame (median %8.4f)  error mean %7.3f median %7.3f max %8.2f px"
              "  %5.1f %% < 5 px  silent %3s  lost %3d\n",
              seq.c_str(), method.c_str(), s.learn_ms, s.ms_per_frame_mean, s.ms_per_frame_median,
              s.corner_error_mean_px, s.corner_error_median_px, s.corner_error_max_px, 100 * s.share_under_5px,
              is_reference ? "ref" : std::to_string(s.silent_failures).c_str(), s.lost_frames);
}

// Every method on every input; per frame and per method: corner error
// against the reference, silent failures (ok while > 5 px off), lost frames,
// learning and per-frame time; the time ratios against invjac in this run.
nlohmann::ordered_json speed(std::vector<SpeedInput> inputs, const std::vector<std::string>& methods, int max_frames,
                             bool quiet) {
  // Ordered: sequences and methods stay in the order they ran.
  nlohmann::ordered_json out = {{"silent_failure_px", kSilentFailurePx}, {"sequences", nlohmann::ordered_json::object()}};
  for (SpeedInput& in : inputs) {
    std::vector<std::string> order = methods;
    if (in.real) {  // the reference comes first
      order.erase(std::remove(order.begin(), order.end(), "ecc"), order.end());
      order.insert(order.begin(), "ecc");
    }
    nlohmann::ordered_json js = {{"reference", in.real ? "ecc" : "groundtruth"},
                                 {"methods", nlohmann::ordered_json::object()}};
    std::map<std::string, double> per_frame;
    for (const std::string& method : order) {
      std::unique_ptr<FrameTracker> t = makeTracker(method);
      FrameSource src(in.spec);
      TrackRunOptions ro;
      ro.progress = !quiet;
      ro.max_frames = max_frames;
      const bool is_reference = in.real && method == "ecc";
      std::vector<TrackRow> rows;
      TrackSummary s;
      try {
        s = runTracking(src, *t, in.init, is_reference ? nullptr : &in.reference, ro, &rows);
      } catch (const std::exception& e) {
        // A method that refuses the sequence (e.g. a template it cannot
        // learn) is a result, not the end of the comparison.
        if (is_reference) throw;
        js["methods"][method] = {{"method", method}, {"error", e.what()}};
        std::printf("%-18s %-9s refused: %s\n", in.name.c_str(), method.c_str(), e.what());
        std::fflush(stdout);
        continue;
      }
      if (is_reference) in.reference = rows;
      per_frame[method] = s.ms_per_frame_median;
      js["methods"][method] = nlohmann::ordered_json::parse(toJson(s).dump());
      printRow(in.name, method, s, is_reference);
      std::fflush(stdout);
    }
    if (per_frame.count("invjac") && per_frame["invjac"] > 0 && per_frame.size() > 1) {
      const double inv = per_frame["invjac"];
      for (const auto& [m, ms] : per_frame)
        if (m != "invjac") js["ratio_" + m + "_over_invjac"] = ms / inv;
      std::printf("%-18s per-frame median time ratios:", in.name.c_str());
      for (const auto& [m, ms] : per_frame)
        if (m != "invjac") std::printf(" %s / invjac = %.0fx", m.c_str(), ms / inv);
      std::printf("\n");
    }
    out["sequences"][in.name] = js;
  }
  return out;
}

SpeedInput folderInput(const std::string& dir) {
  SpeedInput in;
  in.spec = dir;
  std::string name = dir;
  while (!name.empty() && name.back() == '/') name.pop_back();
  in.name = name.substr(name.find_last_of('/') == std::string::npos ? 0 : name.find_last_of('/') + 1);
  in.reference = readCornerTrack(dir + "/groundtruth.csv");
  if (in.reference.empty()) throw std::runtime_error(dir + ": empty ground truth");
  in.init = in.reference.front().corners;
  return in;
}

nlohmann::json convergence(const std::vector<double>& sigmas, int trials, std::uint64_t seed, const std::string& csv,
                           const std::vector<std::string>& methods, const LearnConfig& learn, bool quiet) {
  const Corners q0 = exampleQuad();
  const cv::Mat frame = texturedFrame(q0);
  ConvergenceOptions options;
  options.sigmas_px = sigmas;
  options.trials = trials;
  options.seed = seed;
  Progress progress("convergence study", sigmas.size() * methods.size() * static_cast<std::size_t>(trials), !quiet);
  std::map<std::string, std::vector<ConvergencePoint>> points;
  for (const auto& m : methods) {
    const std::unique_ptr<FrameTracker> tracker =
        m == "invjac" ? std::make_unique<HyperplaneTracker>(learn) : makeTracker(m);
    tracker->initialize(frame, q0);
    points[m] = convergenceStudy(q0, alignmentOf(*tracker, frame), options, {[&] { progress.tick(); }, {}});
  }
  progress.finish();

  std::ostringstream table;
  table << "sigma_px";
  for (const auto& m : methods) table << ',' << m << "_converged," << m << "_ms_mean";
  table << '\n';
  std::printf("%8s", "sigma");
  for (const auto& m : methods) std::printf(" %14s", (m + " %").c_str());
  std::printf("   (of %d trials each; converged = under 1 px)\n", trials);
  nlohmann::json out = nlohmann::json::array();
  for (std::size_t i = 0; i < sigmas.size(); ++i) {
    table << sigmas[i];
    std::printf("%8.1f", sigmas[i]);
    nlohmann::json row = {{"sigma_px", sigmas[i]}};
    for (const auto& m : methods) {
      const ConvergencePoint& p = points[m][i];
      table << ',' << p.rate() << ',' << p.ms_mean;
      row[m] = {{"converged", p.rate()}, {"ms_mean", p.ms_mean}};
      std::printf(" %14.1f", 100 * p.rate());
    }
    table << '\n';
    std::printf("\n");
    out.push_back(row);
  }
  writeTextAtomic(csv, table.str());
  std::printf("convergence table written to %s\n", csv.c_str());
  return out;
}

int run(int argc, char** argv) {
  CLI::App app{"Tracker speed and convergence against ECC and LK-Ceres, measured in the same run."};
  invjac::cli::standardOptions(app, "invjac-bench");
  bool conv = false, json = false, quiet = false;
  std::vector<std::string> inputs;
  std::string csv = "convergence.csv", methods_text = "invjac,ecc,lk-ceres";
  std::vector<std::string> reals, real_inits, real_names;
  int max_frames = 0, trials = 100;
  std::uint64_t seed = 1, learn_seed = LearnConfig{}.seed;
  std::vector<double> sigmas = {2, 5, 10, 15, 20, 25, 30, 35, 40};
  app.add_flag("--convergence", conv, "convergence-frequency experiment instead of the speed comparison");
  app.add_option("--input", inputs, "sequence folder(s) for the speed comparison (repeat or comma-separate; "
                                    "default datasets/slow)")->delimiter(',');
  app.add_option("--real", reals,
                 "real footage (video or image pattern) without ground truth, ECC's track as the reference (repeatable)");
  app.add_option("--real-init", real_inits, "corners of each --real's first frame, x0,y0,...,x3,y3 (one per --real)");
  app.add_option("--real-name", real_names, "names of the --real footage in the table (default: their folders)");
  app.add_option("--max-frames", max_frames, "frames of the sequence to use (0: all)")->check(CLI::Range(0, 1000000000));
  app.add_option("--sigmas", sigmas, "corner noise sigmas in px")->delimiter(',')->check(invjac::cli::positiveFinite());
  app.add_option("--trials", trials, "trials per sigma")->check(CLI::Range(1, 1000000));
  app.add_option("--methods", methods_text, "comma-separated methods (invjac, ecc, lk-ceres)");
  app.add_option("--csv", csv, "CSV file for the convergence table");
  app.add_option("--seed", seed, "seed of the perturbations")->check(invjac::cli::nonNegativeInteger());
  app.add_option("--learn-seed", learn_seed, "seed of invjac's learning draws (how much the basin owes to one draw)")
      ->check(invjac::cli::nonNegativeInteger());
  std::vector<double> ranges;
  app.add_option("--ranges", ranges, "invjac cascade ranges (fractions of the template size), coarse to fine")
      ->delimiter(',')
      ->check(invjac::cli::positiveFinite());
  app.add_flag("--json", json, "JSON summary as the last thing on stdout");
  app.add_flag("--quiet", quiet, "no progress on stderr");
  CLI11_PARSE(app, argc, argv);
  if (conv) invjac::checkOutputFile("--csv", csv);  // before hours of trials
  std::vector<std::string> methods;
  std::stringstream ss(methods_text);
  for (std::string m; std::getline(ss, m, ',');) {
    if (m != "invjac" && m != "ecc" && m != "lk-ceres") throw std::invalid_argument("unknown method " + m);
    methods.push_back(m);
  }
  LearnConfig learn;
  learn.seed = learn_seed;
  if (!ranges.empty()) learn.ranges = ranges;
  std::vector<SpeedInput> speed_inputs;
  if (!conv) {
    if (inputs.empty() && reals.empty()) inputs.push_back("datasets/slow");
    for (const std::string& dir : inputs) speed_inputs.push_back(folderInput(dir));
    if (real_inits.size() != reals.size()) throw std::invalid_argument("give one --real-init per --real");
    if (!real_names.empty() && real_names.size() != reals.size())
      throw std::invalid_argument("give one --real-name per --real, or none");
    for (std::size_t i = 0; i < reals.size(); ++i) {
      SpeedInput in;
      in.spec = reals[i];
      in.init = parseQuad(real_inits[i]);
      in.real = true;
      const std::string& r = reals[i];
      const std::string parent = r.substr(0, r.find_last_of('/') == std::string::npos ? 0 : r.find_last_of('/'));
      in.name = !real_names.empty() ? real_names[i] : parent.substr(parent.find_last_of('/') + 1);
      speed_inputs.push_back(in);
    }
  }
  const std::string result = conv ? convergence(sigmas, trials, seed, csv, methods, learn, quiet).dump(2)
                                   : speed(speed_inputs, methods, max_frames, quiet).dump(2);
  if (json) std::printf("%s\n", result.c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "invjac-bench: error: %s\n", e.what());
    return 1;
  }
}
