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
#include <CLI/CLI.hpp>

#include <algorithm>
#include <cstdio>
#include <ctime>
#include <numeric>

#include "invjac/core/atomic_file.hpp"
#include "invjac/core/interrupt.hpp"
#include "invjac/core/output_path.hpp"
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

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

int run(int argc, char** argv) {
  CLI::App app{"Learning and per-frame time of invjac's tracker on one sequence, frames decoded beforehand."};
  std::string input, init;
  int repeat = 5, learn_repeat = 3, max_frames = 0, threads = 0;
  std::uint64_t seed = LearnConfig{}.seed;
  bool no_align = false;
  app.add_option("--input", input, "sequence folder or image pattern")->required();
  app.add_option("--init", init, "first corners x0,y0,...,x3,y3 (default: the folder's ground truth)");
  std::string reference;
  app.add_option("--reference", reference, "corner track to measure the error against (default: the folder's ground truth)");
  app.add_option("--repeat", repeat, "runs over the sequence")->check(CLI::Range(1, 100000));
  app.add_option("--learn-repeat", learn_repeat, "learnings timed (0: learn once, untimed)")->check(CLI::Range(0, 1000));
  app.add_option("--max-frames", max_frames, "frames to use (0: all)")->check(CLI::Range(0, 1000000));
  app.add_option("--threads", threads, "learning threads (0: all)")->check(CLI::Range(0, 256));
  app.add_option("--seed", seed, "learning seed");
  app.add_flag("--no-align", no_align, "without the final alignment");
  AlignmentOptions align;
  app.add_option("--align-points", align.points, "final alignment points")->check(CLI::Range(9, 1000000));
  app.add_option("--align-candidates", align.candidates, "grid candidates per alignment point")->check(CLI::Range(1, 64));
  app.add_option("--align-stop", align.min_update_px, "alignment stop rule, px")->check(CLI::Range(0.0, 10.0));
  app.set_version_flag("--version", std::string("invjac-profile ") + INVJAC_VERSION);
  CLI11_PARSE(app, argc, argv);
  ignoreFileSizeSignal();
  OutputPlan plan;  // no outputs: the inputs must be files that can be read (no FIFO)
  FrameSource::addInputs(plan, "--input", input);
  plan.input("corner track (--reference)", reference);
  plan.check();

  FrameSource src(input);
  std::vector<cv::Mat> frames;
  for (cv::Mat f; src.read(f);) {
    frames.push_back(f.clone());
    if (max_frames > 0 && static_cast<int>(frames.size()) >= max_frames) break;
  }
  if (frames.size() < 2) throw std::runtime_error(input + ": fewer than 2 frames");
  std::vector<TrackRow> truth;
  if (!reference.empty()) {
    truth = readCornerTrack(reference);
  } else if (init.empty()) {
    truth = readCornerTrack(input + "/groundtruth.csv");
    if (truth.empty()) throw std::runtime_error(input + ": no ground truth; give --init");
  }
  const Corners first = init.empty() ? truth.front().corners : parseQuad(init);

  LearnConfig learn;
  learn.seed = seed;
  learn.threads = threads;
  std::vector<double> learn_ms, learn_cpu;
  TrackerModel model = learnTrackerModel(frames[0], first, learn);
  for (int r = 0; r < learn_repeat; ++r) {
    const Stopwatch w;
    const double c0 = cpuMs();
    model = learnTrackerModel(frames[0], first, learn);
    learn_ms.push_back(w.ms());
    learn_cpu.push_back(cpuMs() - c0);
  }
  std::printf("ranks of dX per level:");
  for (const CascadeLevel& l : model.levels) std::printf(" %d", l.rank);
  std::printf(" (of %zu points)\n", model.points.size());
  TrackOptions options;
  options.align = !no_align;
  options.alignment = align;

  double best_median = 1e300, best_mean = 0, best_cpu = 0, best_iterations = 0, best_init = 0, error = 0;
  int lost = 0, silent = 0;
  for (int r = 0; r < repeat; ++r) {
    HyperplaneTracker t(model, options);
    const Stopwatch wi;
    t.initialize(frames[0], first);
    const double init_ms = wi.ms();
    std::vector<double> ms;
    const double c0 = cpuMs();
    double err = 0;
    int n_err = 0, n_lost = 0;
    long iterations = 0;
    int n_silent = 0;
    for (std::size_t i = 1; i < frames.size(); ++i) {
      const Stopwatch w;
      const TrackStep s = t.track(frames[i]);
      ms.push_back(w.ms());
      n_lost += !s.ok;
      iterations += s.iterations;
      if (i < truth.size()) {
        const double e = cornerError(s.corners, truth[i].corners);
        err += e;
        ++n_err;
        n_silent += s.ok && e > 5.0;
      }
    }
    const double med = median(ms), cpu = (cpuMs() - c0) / static_cast<double>(ms.size());
    if (med < best_median) {
      best_cpu = cpu;
      best_iterations = static_cast<double>(iterations) / static_cast<double>(ms.size());
      best_median = med;
      best_mean = std::accumulate(ms.begin(), ms.end(), 0.0) / static_cast<double>(ms.size());
      best_init = init_ms;
      error = n_err ? err / n_err : -1;
      lost = n_lost;
      silent = n_silent;
    }
  }
  std::printf("%s: %zu frames; learn %.1f ms wall, %.1f ms CPU (medians of %d); placing the model %.2f ms; track "
              "%.4f ms/frame median, %.4f mean, %.4f CPU (best of %d runs); %.1f iterations per frame; corner error mean %.4f px; lost %d; silent %d\n",
              input.c_str(), frames.size(), median(learn_ms), median(learn_cpu), learn_repeat, best_init, best_median,
              best_mean, best_cpu, repeat, best_iterations, error, lost, silent);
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
