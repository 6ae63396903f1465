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
//   --pot DIR / --mtf FILE: sequences of the public planar-tracking
//     benchmarks in their own formats (track/benchmark.hpp), scored as they
//     score (P@5, P@15, mean e_AL, lost and silent frames) for every method
//     in one run, with the benchmarks' precision plot as PNG.
#include <CLI/CLI.hpp>

#include "cli_checks.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <numeric>
#include <sstream>

#include "invjac/core/atomic_file.hpp"
#include "invjac/core/interrupt.hpp"
#include "invjac/core/output_path.hpp"
#include "invjac/core/progress.hpp"
#include "invjac/core/stopwatch.hpp"
#include "invjac/io/frame_source.hpp"
#include "invjac/track/track_file.hpp"
#include "invjac/track/baselines.hpp"
#include "invjac/track/benchmark.hpp"
#include "invjac/track/convergence.hpp"
#include "invjac/track/run.hpp"
#include "invjac/track/summary_io.hpp"
#include "invjac/track/tracker.hpp"
#include "invjac/track/synthetic_frame.hpp"
#ifdef INVJAC_BENCH_VISP
#include "visp_tracker.hpp"
#endif

using namespace invjac;

namespace {

// The methods this build can run: ViSP's template trackers only when it
// was built with ViSP (the comparison library).
std::vector<std::string> availableMethods() {
  std::vector<std::string> m = {"invjac", "ecc", "lk-ceres"};
#ifdef INVJAC_BENCH_VISP
  for (VispTrackerKind k : allVispTrackerKinds()) m.push_back(toString(k));
#endif
  return m;
}

std::unique_ptr<FrameTracker> makeTracker(const std::string& method, const TrackerLearnOptions& learn) {
  if (method == "invjac") return std::make_unique<HyperplaneTracker>(learn);
  if (method == "ecc") return std::make_unique<EccTracker>();
  if (method == "lk-ceres") return std::make_unique<LucasKanadeTracker>();
#ifdef INVJAC_BENCH_VISP
  for (VispTrackerKind k : allVispTrackerKinds())
    if (method == toString(k)) return std::make_unique<VispTemplateTracker>(k);
#endif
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
nlohmann::ordered_json speed(std::vector<SpeedInput> inputs, const std::vector<std::string>& methods,
                             const TrackerLearnOptions& learn, int max_frames, bool quiet) {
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
      std::unique_ptr<FrameTracker> t = makeTracker(method, learn);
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
                           const std::vector<std::string>& methods, const TrackerLearnOptions& learn, bool quiet) {
  const Corners q0 = exampleQuad();
  const cv::Mat frame = texturedFrame(q0);
  ConvergenceOptions options;
  options.sigmas_px = sigmas;
  options.trials = trials;
  options.seed = seed;
  Progress progress("convergence study", sigmas.size() * methods.size() * static_cast<std::size_t>(trials), !quiet);
  std::map<std::string, std::vector<ConvergencePoint>> points;
  for (const auto& m : methods) {
    const std::unique_ptr<FrameTracker> tracker = makeTracker(m, learn);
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

// A number with 3 decimals, or "-" for none (NaN).
std::string orDash(double v) {
  if (!std::isfinite(v)) return "-";
  char text[32];
  std::snprintf(text, sizeof text, "%.3f", v);
  return text;
}

void printScore(const std::string& seq, const std::string& method, const BenchmarkScore& b, double median_ms) {
  std::printf("%-16s %-13s %6d %6.3f %6.3f %9s %5d %6d %10s\n", seq.c_str(), method.c_str(), b.scored, b.p5, b.p15,
              orDash(b.mean_px).c_str(), b.lost, b.silent, orDash(median_ms).c_str());
}

nlohmann::ordered_json scoreJson(const BenchmarkScore& b) {
  // The precision curve at whole pixels, 0..20 (the plot draws it finer).
  nlohmann::ordered_json curve = nlohmann::ordered_json::array();
  for (int t = 0; t <= 20; ++t) curve.push_back(precisionAt(b.errors, t));
  return {{"scored", b.scored}, {"p5", b.p5},         {"p15", b.p15},
          {"mean_px", std::isfinite(b.mean_px) ? nlohmann::ordered_json(b.mean_px) : nlohmann::ordered_json()},
          {"lost", b.lost},     {"silent", b.silent}, {"precision_0_to_20px", curve}};
}

// Every method on every benchmark sequence from its first frame's
// annotation, scored against it; the table on stdout, the precision plot
// over the scored frames of all sequences pooled.
nlohmann::ordered_json benchmark(const std::vector<BenchmarkSequence>& sequences,
                                 const std::vector<std::string>& methods, const TrackerLearnOptions& learn, int max_frames,
                                 const std::string& plot_path, bool quiet) {
  nlohmann::ordered_json out = {{"silent_failure_px", kSilentFailurePx}, {"sequences", nlohmann::ordered_json::object()}};
  std::map<std::string, std::vector<double>> pooled;
  std::map<std::string, BenchmarkScore> totals;  // lost and silent over all the sequences
  std::printf("%-16s %-13s %6s %6s %6s %9s %5s %6s %10s\n", "sequence", "method", "scored", "P@5", "P@15",
              "mean e_AL", "lost", "silent", "median ms");
  for (const BenchmarkSequence& seq : sequences) {
    // Two sequences of one name (folders of different data sets) keep both.
    std::string key = seq.name;
    for (int k = 2; out["sequences"].contains(key); ++k) key = seq.name + "#" + std::to_string(k);
    nlohmann::ordered_json js = {{"format", seq.format}, {"frames", seq.frames}, {"methods", nlohmann::ordered_json::object()}};
    for (const std::string& method : methods) {
      const std::unique_ptr<FrameTracker> t = makeTracker(method, learn);
      FrameSource src(seq.frames, seq.first_frame);
      TrackRunOptions ro;
      ro.progress = !quiet;
      ro.max_frames = max_frames;
      std::vector<TrackRow> rows;
      TrackSummary s;
      try {
        s = runTracking(src, *t, seq.init, nullptr, ro, &rows);
      } catch (const Interrupted&) {
        throw;
      } catch (const std::exception& e) {
        // A method that refuses the template (or fails on it) is a result,
        // not the end of the comparison.
        js["methods"][method] = {{"error", e.what()}};
        std::printf("%-16s %-13s refused: %s\n", key.c_str(), method.c_str(), e.what());
        continue;
      }
      // --max-frames scores the frames it keeps; otherwise a track cut short
      // fails the frames it misses.
      std::vector<TrackRow> reference = seq.reference;
      if (max_frames > 0 && !rows.empty())
        reference.erase(std::remove_if(reference.begin(), reference.end(),
                                       [&](const TrackRow& r) { return r.frame > rows.back().frame; }),
                        reference.end());
      const BenchmarkScore b = scoreTrack(rows, reference);
      printScore(key, method, b, s.ms_per_frame_median);
      std::fflush(stdout);
      nlohmann::ordered_json m = scoreJson(b);
      m["frames"] = s.frames;
      m["learn_ms"] = s.learn_ms;
      m["ms_per_frame_median"] = s.ms_per_frame_median;
      js["methods"][method] = m;
      pooled[method].insert(pooled[method].end(), b.errors.begin(), b.errors.end());
      totals[method].lost += b.lost;
      totals[method].silent += b.silent;
    }
    out["sequences"][key] = js;
  }
  std::vector<std::pair<std::string, std::vector<double>>> curves;
  nlohmann::ordered_json overall = nlohmann::ordered_json::object();
  for (const std::string& method : methods) {
    if (!pooled.count(method)) continue;
    curves.emplace_back(method, pooled[method]);
    BenchmarkScore& all = totals[method];
    all.errors = pooled[method];
    all.scored = static_cast<int>(all.errors.size());
    all.p5 = precisionAt(all.errors, 5);
    all.p15 = precisionAt(all.errors, 15);
    all.mean_px = std::numeric_limits<double>::quiet_NaN();  // a mean over sequences of other sizes says little
    overall[method] = {{"scored", all.scored}, {"p5", all.p5}, {"p15", all.p15}, {"lost", all.lost},
                       {"silent", all.silent}};
    if (sequences.size() > 1) printScore("all", method, all, std::numeric_limits<double>::quiet_NaN());
  }
  out["all_sequences"] = overall;
  if (!curves.empty()) {
    const std::string title = sequences.size() == 1 ? "precision on " + sequences.front().name
                                                    : "precision on " + std::to_string(sequences.size()) + " sequences";
    saveLinePlot(plot_path, precisionPlot(curves, title));
    out["precision_plot"] = plot_path;
    std::printf("precision plot written to %s\n", plot_path.c_str());
  }
  return out;
}

// Every input and output, before any work: an output never replaces an
// input. csv, plot: "" when not written.
void checkOutputs(const std::vector<std::string>& folders, const std::vector<std::string>& reals,
                  const std::vector<BenchmarkSequence>& sequences, const std::string& csv, const std::string& plot) {
  OutputPlan plan;
  for (const std::string& dir : folders) FrameSource::addInputs(plan, "--input", dir);
  for (const std::string& r : reals) FrameSource::addInputs(plan, "--real", r);
  for (const BenchmarkSequence& seq : sequences) {
    plan.inputFolder(seq.name + "'s frames folder", seq.frames_folder);
    for (const std::string& f : seq.annotation_files) plan.input(seq.name + "'s annotation", f);
  }
  if (!csv.empty()) {
    invjac::checkOutputFile("--csv", csv);
    plan.output("--csv", csv);
  }
  if (!plot.empty()) {
    invjac::checkOutputFile("--plot", plot, {".png"});
    plan.output("--plot", plot);
  }
  plan.check();
}

// --methods: each a method of this build, none empty.
std::vector<std::string> parseMethods(const std::string& text) {
  const std::vector<std::string> available = availableMethods();
  std::string known;
  for (const std::string& m : available) known += (known.empty() ? "" : ", ") + m;
  std::vector<std::string> methods;
  std::stringstream ss(text);
  for (std::string m; std::getline(ss, m, ',');) {
    if (std::find(available.begin(), available.end(), m) == available.end())
      throw std::invalid_argument("--methods: unknown method '" + m + "' (this build has " + known + ")");
    methods.push_back(m);
  }
  if (methods.empty() || text.back() == ',') throw std::invalid_argument("--methods \"" + text + "\": an empty method");
  return methods;
}

// The speed comparison's inputs: sequence folders (default datasets/slow)
// and real footage with its first corners and names.
std::vector<SpeedInput> speedInputs(std::vector<std::string> folders, const std::vector<std::string>& reals,
                                    const std::vector<std::string>& inits, const std::vector<std::string>& names) {
  if (folders.empty() && reals.empty()) folders.push_back("datasets/slow");
  std::vector<SpeedInput> out;
  for (const std::string& dir : folders) out.push_back(folderInput(dir));
  if (inits.size() != reals.size()) throw std::invalid_argument("give one --real-init per --real");
  if (!names.empty() && names.size() != reals.size()) throw std::invalid_argument("give one --real-name per --real, or none");
  for (std::size_t i = 0; i < reals.size(); ++i) {
    SpeedInput in;
    in.spec = reals[i];
    in.init = parseQuad(inits[i]);
    in.real = true;
    const std::string& r = reals[i];
    const std::string parent = r.substr(0, r.find_last_of('/') == std::string::npos ? 0 : r.find_last_of('/'));
    in.name = !names.empty() ? names[i] : parent.substr(parent.find_last_of('/') + 1);
    out.push_back(in);
  }
  return out;
}

int run(int argc, char** argv) {
  CLI::App app{"Tracker speed, convergence and benchmark scores against ECC and LK-Ceres (and ViSP's trackers when "
               "built with ViSP), measured in the same run."};
  invjac::cli::standardOptions(app, "invjac-bench");
  bool conv = false, json = false, quiet = false;
  std::vector<std::string> inputs;
  std::string csv = "convergence.csv", methods_text = "invjac,ecc,lk-ceres", plot = "precision.png";
  std::vector<std::string> reals, real_inits, real_names, pots, mtfs;
  int max_frames = 0, trials = 100;
  std::uint64_t seed = 1, learn_seed = TrackerLearnOptions{}.seed;
  std::vector<double> sigmas = {2, 5, 10, 15, 20, 25, 30, 35, 40};
  app.add_flag("--convergence", conv, "convergence-frequency experiment instead of the speed comparison");
  app.add_option("--input", inputs, "sequence folder(s) for the speed comparison (repeat or comma-separate; "
                                    "default datasets/slow)")->delimiter(',');
  app.add_option("--real", reals,
                 "real footage (video or image pattern) without ground truth, ECC's track as the reference (repeatable)");
  app.add_option("--real-init", real_inits, "corners of each --real's first frame, x0,y0,...,x3,y3 (one per --real)");
  app.add_option("--real-name", real_names, "names of the --real footage in the table (default: their folders)");
  app.add_option("--pot", pots,
                 "POT-210 sequence folder(s): frames (or frames/) with *gt_points.txt and *flag.txt; scored as the "
                 "benchmark does (repeatable)");
  app.add_option("--mtf", mtfs,
                 "MTF/UCSB/TMT annotation file(s) (header 'frame ulx uly urx ury lrx lry llx lly'), frames in the "
                 "folder of the same name beside it (repeatable)");
  app.add_option("--plot", plot, "precision plot (PNG) of the --pot/--mtf scores");
  app.add_option("--max-frames", max_frames, "frames of the sequence to use (0: all)")->check(CLI::Range(0, 1000000000));
  app.add_option("--sigmas", sigmas, "corner noise sigmas in px")->delimiter(',')->check(invjac::cli::positiveFinite());
  app.add_option("--trials", trials, "trials per sigma")->check(CLI::Range(1, 1000000));
  std::string known;
  for (const std::string& m : availableMethods()) known += (known.empty() ? "" : ", ") + m;
  app.add_option("--methods", methods_text,
                 "comma-separated methods among " + known + " (default for --pot/--mtf: all of them)");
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
  if (quiet) Progress::setEnabled(false);
  invjac::ignoreFileSizeSignal();
  const bool bench = !pots.empty() || !mtfs.empty();
  if (bench && (conv || !inputs.empty() || !reals.empty()))
    throw std::invalid_argument("--pot/--mtf make a run of their own: without --convergence, --input or --real");
  if (bench && app.count("--methods") == 0) {
    methods_text.clear();
    for (const std::string& m : availableMethods()) methods_text += (methods_text.empty() ? "" : ",") + m;
  }
  // The benchmarks' annotations are read (cheap) so that every input and
  // output is checked before hours of trials.
  std::vector<BenchmarkSequence> sequences;
  for (const std::string& p : pots) sequences.push_back(readPotSequence(p));
  for (const std::string& m : mtfs) sequences.push_back(readMtfSequence(m));
  checkOutputs(inputs, reals, sequences, conv || app.count("--csv") ? csv : "", bench ? plot : "");
  const std::vector<std::string> methods = parseMethods(methods_text);
  TrackerLearnOptions learn;
  learn.seed = learn_seed;
  learn.progress = !quiet;
  if (!ranges.empty()) learn.ranges = ranges;
  learn.validate();  // --ranges 2,3: refused now, not after the speed runs
  std::vector<SpeedInput> speed_inputs;
  if (!conv && !bench) speed_inputs = speedInputs(inputs, reals, real_inits, real_names);
  const std::string result = bench  ? benchmark(sequences, methods, learn, max_frames, plot, quiet).dump(2)
                             : conv ? convergence(sigmas, trials, seed, csv, methods, learn, quiet).dump(2)
                                    : speed(speed_inputs, methods, learn, max_frames, quiet).dump(2);
  if (json) std::printf("%s\n", result.c_str());
  return finishStandardOutput("invjac-bench", 0);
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
