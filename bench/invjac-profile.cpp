// invjac-profile: the hyperplane tracker's learning and per-frame time on
// one sequence, with nothing else in the process (the frames are decoded
// before the clock starts), so that a profiler sees the tracker alone:
//
//   perf record --call-graph dwarf build/bench/invjac-profile --input datasets/very-fast --repeat 20
//
// Prints the learning time (median over --learn-repeat learnings) and the
// per-frame median / mean over --repeat runs of the whole sequence with
// the model learned once (the run with the lowest median is reported, the
// least disturbed by other load), plus the mean corner error against the
// ground truth when the folder has one.
//
// Each frame is first copied into one buffer, off the clock: in an
// application the decoder has just written the frame, so it is in the
// caches. --cold tracks the frames where they lie, all of them decoded
// beforehand and evicted from the caches by the others: the cost of
// fetching the template's neighbourhood from memory comes on top.
#include <CLI/CLI.hpp>
#include "cli_checks.hpp"

#include <algorithm>
#include <cstdio>
#include <ctime>
#include <numeric>

#include "invjac/core/atomic_file.hpp"
#include "invjac/core/interrupt.hpp"
#include "invjac/core/output_path.hpp"
#include "invjac/core/statistics.hpp"
#include "invjac/core/stopwatch.hpp"
#include "invjac/io/frame_source.hpp"
#include "invjac/track/track_file.hpp"
#include "invjac/track/tracker.hpp"

using namespace invjac;

namespace {

// CPU time of the whole process (all threads), ms: on a machine shared
// with other jobs it moves far less than the wall clock.
double cpuMs() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return 1e3 * static_cast<double>(t.tv_sec) + 1e-6 * static_cast<double>(t.tv_nsec);
}

// The frames decoded once, the reference track and the first corners.
struct Inputs {
  std::vector<cv::Mat> frames;
  std::vector<TrackRow> truth;
  Corners first{};
};

Inputs readInputs(const std::string& input, const std::string& init, const std::string& reference, int max_frames) {
  Inputs in;
  FrameSource src(input);
  for (cv::Mat f; src.read(f);) {
    in.frames.push_back(f.clone());
    if (max_frames > 0 && static_cast<int>(in.frames.size()) >= max_frames) break;
  }
  if (in.frames.size() < 2) throw std::runtime_error(input + ": fewer than 2 frames");
  if (!reference.empty()) {
    in.truth = readCornerTrack(reference);
  } else if (init.empty()) {
    in.truth = readCornerTrack(input + "/groundtruth.csv");
    if (in.truth.empty()) throw std::runtime_error(input + ": no ground truth; give --init");
  }
  in.first = init.empty() ? in.truth.front().corners : parseQuad(init);
  return in;
}

// One run over the frames: per-frame times, iterations and errors.
struct Run {
  double init_ms = 0, median_ms = 0, mean_ms = 0, cpu_ms = 0, iterations = 0, error = -1;
  int lost = 0, silent = 0;
};

Run trackOnce(const TrackerModel& model, const TrackOptions& options, const Inputs& in, bool cold) {
  HyperplaneTracker t(model, options);
  Run run;
  const Stopwatch wi;
  t.initialize(in.frames[0], in.first);
  run.init_ms = wi.ms();
  std::vector<double> ms;
  double cpu = 0;
  double err = 0;
  int n_err = 0;
  long iterations = 0;
  cv::Mat fresh;
  for (std::size_t i = 1; i < in.frames.size(); ++i) {
    if (!cold) in.frames[i].copyTo(fresh);
    const double c0 = cpuMs();
    const Stopwatch w;
    const TrackStep s = t.track(cold ? in.frames[i] : fresh);
    ms.push_back(w.ms());
    cpu += cpuMs() - c0;
    run.lost += !s.ok();
    iterations += s.iterations;
    if (i < in.truth.size()) {
      const double e = cornerError(s.corners, in.truth[i].corners);
      err += e;
      ++n_err;
      run.silent += s.ok() && e > 5.0;
    }
  }
  const auto n = static_cast<double>(ms.size());
  run.median_ms = median(ms);
  run.cpu_ms = cpu / n;
  run.iterations = static_cast<double>(iterations) / n;
  run.mean_ms = std::accumulate(ms.begin(), ms.end(), 0.0) / n;
  run.error = n_err ? err / n_err : -1;
  return run;
}

int run(int argc, char** argv) {
  CLI::App app{"Learning and per-frame time of invjac's tracker on one sequence, frames decoded beforehand."};
  invjac::cli::standardOptions(app, "invjac-profile");
  std::string input, init;
  int repeat = 5, learn_repeat = 3, max_frames = 0;
  TrackerLearnOptions learn;
  bool no_align = false;
  app.add_option("--input", input, "sequence folder or image pattern")->required();
  app.add_option("--init", init, "first corners x0,y0,...,x3,y3 (default: the folder's ground truth)");
  std::string reference;
  app.add_option("--reference", reference, "corner track to measure the error against (default: the folder's ground truth)");
  app.add_option("--repeat", repeat, "runs over the sequence")->check(CLI::Range(1, 100000));
  app.add_option("--learn-repeat", learn_repeat, "learnings timed (0: learn once, untimed)")->check(CLI::Range(0, 1000));
  app.add_option("--max-frames", max_frames, "frames to use (0: all)")->check(CLI::Range(0, 1000000));
  app.add_option("--threads", learn.threads, "learning threads (0: all)")->check(CLI::Range(0, 256));
  app.add_option("--seed", learn.seed, "learning seed");
  app.add_flag("--no-align", no_align, "without the final alignment");
  bool cold = false;
  app.add_flag("--cold", cold,
               "track each frame where it was decoded, out of the caches (default: copied first into one buffer, "
               "in the caches as a decoder leaves it)");
  TrackOptions options;
  AlignmentOptions& align = options.alignment;
  app.add_option("--align-points", align.points, "final alignment points")->check(CLI::Range(9, 1000000));
  app.add_option("--align-candidates", align.candidates, "grid candidates per alignment point")->check(CLI::Range(1, 64));
  app.add_option("--align-stop", align.min_update_px, "alignment stop rule, px")->check(CLI::Range(0.0, 10.0));
  CLI11_PARSE(app, argc, argv);
  ignoreFileSizeSignal();
  OutputPlan plan;  // no outputs: the inputs must be files that can be read (no FIFO)
  FrameSource::addInputs(plan, "--input", input);
  plan.input("corner track (--reference)", reference);
  plan.check();
  options.align = !no_align;
  const Inputs in = readInputs(input, init, reference, max_frames);

  std::vector<double> learn_ms, learn_cpu;
  TrackerModel model = learnTrackerModel(in.frames[0], in.first, learn);
  for (int r = 0; r < learn_repeat; ++r) {
    const Stopwatch w;
    const double c0 = cpuMs();
    model = learnTrackerModel(in.frames[0], in.first, learn);
    learn_ms.push_back(w.ms());
    learn_cpu.push_back(cpuMs() - c0);
  }
  std::printf("ranks of dX per level:");
  for (const CascadeLevel& l : model.levels) std::printf(" %d", l.rank);
  std::printf(" (of %zu points)\n", model.points.size());

  Run best;
  best.median_ms = 1e300;
  for (int r = 0; r < repeat; ++r) {
    const Run run = trackOnce(model, options, in, cold);
    if (run.median_ms < best.median_ms) best = run;
  }
  std::printf("%s: %zu frames; learn %.1f ms wall, %.1f ms CPU (medians of %d); placing the model %.2f ms; track "
              "%.4f ms/frame median, %.4f mean, %.4f CPU (best of %d runs, frames %s); %.1f iterations per frame; corner error mean %.4f px; lost %d; silent %d\n",
              input.c_str(), in.frames.size(), median(learn_ms), median(learn_cpu), learn_repeat, best.init_ms,
              best.median_ms, best.mean_ms, best.cpu_ms, repeat, cold ? "cold" : "fresh", best.iterations, best.error, best.lost, best.silent);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return finishStandardOutput("invjac-profile", run(argc, argv));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "invjac-profile: error: %s\n", e.what());
    return 1;
  }
}
