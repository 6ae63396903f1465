// invjac-bench: the tracker against its baselines, measured in the
// same run.
//   --speed (default): learning time and per-frame tracking time of invjac,
//     ECC and LK-Ceres on a sequence folder, with their ratios.
//   --convergence: Baker & Matthews' convergence frequency. The 4 corners of
//     a known template are perturbed by Gaussian noise of sigma px (each
//     coordinate), each method aligns from there on the unperturbed frame,
//     and a trial converges when it ends under 1 px of corner error.
//     Prints a table and writes it as CSV.
#include <CLI/CLI.hpp>

#include "../apps/cli_checks.hpp"

#include <cmath>
#include <cstdio>
#include <map>
#include <nlohmann/json.hpp>
#include <numeric>
#include <sstream>

#include "invjac/core/atomic_file.hpp"
#include "invjac/core/output_path.hpp"
#include "invjac/core/parallel.hpp"
#include "invjac/core/progress.hpp"
#include "invjac/core/random.hpp"
#include "invjac/core/stopwatch.hpp"
#include "invjac/io/frame_source.hpp"
#include "invjac/track/track_file.hpp"
#include "invjac/track/baselines.hpp"
#include "invjac/track/run.hpp"
#include "invjac/track/summary_io.hpp"
#include "invjac/track/tracker.hpp"
#include "track_scene.hpp"

using namespace invjac;

namespace {

nlohmann::json speed(const std::string& input, int max_frames, bool quiet) {
  const auto gt = readCornerTrack(input + "/groundtruth.csv");
  nlohmann::json out;
  std::map<std::string, double> per_frame;
  for (const std::string method : {"invjac", "ecc", "lk-ceres"}) {
    std::unique_ptr<FrameTracker> t;
    if (method == "invjac") t = std::make_unique<HyperplaneTracker>(LearnConfig{});
    if (method == "ecc") t = std::make_unique<EccTracker>();
    if (method == "lk-ceres") t = std::make_unique<LucasKanadeTracker>();
    FrameSource src(input);
    TrackRunOptions ro;
    ro.progress = !quiet;
    ro.max_frames = max_frames;
    const TrackSummary s = runTracking(src, *t, gt.front().corners, &gt, ro);
    per_frame[method] = s.ms_per_frame_median;
    out[method] = toJson(s);
    std::printf("%-9s learn %8.1f ms  track %9.4f ms/frame (median %.4f)  error %.3f px  %5.1f %% < 5 px  %d lost\n",
                method.c_str(), s.learn_ms, s.ms_per_frame_mean, s.ms_per_frame_median, s.corner_error_mean_px,
                100 * s.share_under_5px, s.lost_frames);
  }
  const double inv = per_frame["invjac"];
  out["ratio_ecc_over_invjac"] = per_frame["ecc"] / inv;
  out["ratio_lk_over_invjac"] = per_frame["lk-ceres"] / inv;
  std::printf("per-frame median time ratios: ECC / invjac = %.0fx, LK-Ceres / invjac = %.0fx\n",
              per_frame["ecc"] / inv, per_frame["lk-ceres"] / inv);
  return out;
}

nlohmann::json convergence(const std::vector<double>& sigmas, int trials, std::uint64_t seed, const std::string& csv,
                           const std::vector<std::string>& methods, const LearnConfig& learn, bool quiet) {
  const Corners q0 = bench::benchQuad();
  const cv::Mat frame = bench::benchFrame(q0);
  HyperplaneTracker inv{learn};
  inv.initialize(frame, q0);
  EccTracker ecc;
  ecc.initialize(frame, q0);
  LucasKanadeTracker lk;
  lk.initialize(frame, q0);

  std::ostringstream table;
  table << "sigma_px";
  for (const auto& m : methods) table << ',' << m << "_converged," << m << "_ms_mean";
  table << '\n';
  std::printf("%8s", "sigma");
  for (const auto& m : methods) std::printf(" %14s", (m + " %").c_str());
  std::printf("   (of %d trials each; converged = under 1 px)\n", trials);
  nlohmann::json out = nlohmann::json::array();
  Progress progress("convergence study", sigmas.size() * methods.size() * static_cast<std::size_t>(trials), !quiet);
  for (double sigma : sigmas) {
    table << sigma;
    std::printf("%8.1f", sigma);
    nlohmann::json row = {{"sigma_px", sigma}};
    for (const auto& m : methods) {
      std::vector<char> ok(static_cast<std::size_t>(trials), 0);
      std::vector<double> ms(static_cast<std::size_t>(trials), 0.0);
      parallelFor(static_cast<std::size_t>(trials), [&](std::size_t k) {
        // Same perturbation for every method: stream (seed, trial) at this sigma.
        Rng rng = Rng::stream(Rng::deriveSeed(seed, static_cast<std::uint64_t>(std::lround(sigma * 1000))), k);
        Corners start = q0;
        for (auto& p : start) p += Eigen::Vector2d(rng.normal(0, sigma), rng.normal(0, sigma));
        if (!isValidQuad(start, 25.0)) return;  // a folded start cannot be aligned by any method: counts as failure
        Corners result = start;
        const Stopwatch watch;
        try {
          if (m == "invjac") {
            result = inv.warp().imageCorners(inv.align(frame, inv.warp().fromCorners(start)).state);
          } else {
            const TemplateBaseline& b = m == "ecc" ? static_cast<const TemplateBaseline&>(ecc) : lk;
            int its = 0;
            result = b.corners(b.align(frame, b.homographyFor(start), &its));
          }
        } catch (const std::exception&) {
          // did not converge
        }
        ms[k] = watch.ms();
        ok[k] = cornerError(result, q0) < 1.0;
        progress.tick();
      });
      const double share = static_cast<double>(std::accumulate(ok.begin(), ok.end(), 0)) / trials;
      const double mean_ms = std::accumulate(ms.begin(), ms.end(), 0.0) / trials;
      table << ',' << share << ',' << mean_ms;
      row[m] = {{"converged", share}, {"ms_mean", mean_ms}};
      std::printf(" %14.1f", 100 * share);
      std::fflush(stdout);
    }
    table << '\n';
    std::printf("\n");
    out.push_back(row);
  }
  progress.finish();
  writeTextAtomic(csv, table.str());
  std::printf("convergence table written to %s\n", csv.c_str());
  return out;
}

int run(int argc, char** argv) {
  CLI::App app{"Tracker speed and convergence against ECC and LK-Ceres, measured in the same run."};
  bool conv = false, json = false, quiet = false;
  std::string input = "datasets/slow", csv = "convergence.csv", methods_text = "invjac,ecc,lk-ceres";
  int max_frames = 0, trials = 100;
  std::uint64_t seed = 1, learn_seed = LearnConfig{}.seed;
  std::vector<double> sigmas = {2, 5, 10, 15, 20, 25, 30, 35, 40};
  app.add_flag("--convergence", conv, "convergence-frequency experiment instead of the speed comparison");
  app.add_option("--input", input, "sequence folder for the speed comparison");
  app.add_option("--max-frames", max_frames, "frames of the sequence to use (0: all)")->check(CLI::Range(0, 1000000000));
  app.add_option("--sigmas", sigmas, "corner noise sigmas in px")->delimiter(',')->check(invjac::cli::positiveFinite());
  app.add_option("--trials", trials, "trials per sigma")->check(CLI::Range(1, 1000000));
  app.add_option("--methods", methods_text, "comma-separated methods for --convergence");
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
  const nlohmann::json result =
      conv ? convergence(sigmas, trials, seed, csv, methods, learn, quiet) : speed(input, max_frames, quiet);
  if (json) std::printf("%s\n", result.dump(2).c_str());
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
