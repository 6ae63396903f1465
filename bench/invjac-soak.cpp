// invjac-soak: long runs, to see that memory stays constant and time stable.
//   1. Tracks a long synthetic sequence rendered on the fly (nothing on
//      disk): a smooth slow trajectory of the scene module played forwards
//      and backwards, so it loops without a jump.
//   2. Runs servo loops back to back: paper-rot50 with J⊕ on points, then
//      with J⊕ on intensities (laws learned once, reset for every run).
// Every window (frames or runs) reports the mean time per frame or per
// iteration and the resident memory (/proc/self/statm), as a table on
// stdout and, with --json, as JSON last on stdout.
#include <CLI/CLI.hpp>
#include "cli_checks.hpp"
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>

#include "invjac/core/atomic_file.hpp"
#include "invjac/core/interrupt.hpp"
#include "invjac/core/progress.hpp"
#include "invjac/core/stopwatch.hpp"
#include "invjac/scene/motion.hpp"
#include "invjac/scene/view.hpp"
#include "invjac/servo/registry.hpp"
#include "invjac/servo/loop.hpp"
#include "invjac/servo/scenario.hpp"
#include "invjac/track/tracker.hpp"

using namespace invjac;
using nlohmann::json;

namespace {

// Resident set size in MB (second field of /proc/self/statm, in pages).
double residentMB() {
  std::ifstream in("/proc/self/statm");
  long size = 0, resident = 0;
  in >> size >> resident;
  return static_cast<double>(resident) * static_cast<double>(::sysconf(_SC_PAGESIZE)) / (1024.0 * 1024.0);
}

struct Window {
  long begin = 0, end = 0;  // frames or runs [begin, end)
  double mean_ms = 0, max_ms = 0;
  double rss_mb = 0;
  int lost = 0;             // tracking: lost frames; servo: runs not converged
  double error = 0;         // tracking: mean corner error (px); servo: mean iterations
};

// Accumulates one sample per frame or run and closes a window every
// `size` samples (and at the end), printing its table row.
class WindowMeter {
 public:
  // max_digits, value_digits: decimals printed for the max time and the value.
  WindowMeter(int size, long first, int max_digits, int value_digits)
      : size_(size), max_digits_(max_digits), value_digits_(value_digits) {
    w_.begin = first;
  }

  // ms: time of the sample; failed: lost frame / unconverged run; value: its error or iteration count.
  void add(double ms, bool failed, double value, bool last) {
    sum_ms_ += ms, sum_value_ += value, ++n_;
    w_.max_ms = std::max(w_.max_ms, ms);
    w_.lost += failed ? 1 : 0;
    if (n_ < size_ && !last) return;
    w_.end = w_.begin + n_;
    w_.mean_ms = sum_ms_ / n_;
    w_.error = sum_value_ / n_;
    w_.rss_mb = residentMB();
    std::printf("%6ld-%-7ld %12.4f %12.*f %10.1f %8d %12.*f\n", w_.begin, w_.end, w_.mean_ms, max_digits_, w_.max_ms,
                w_.rss_mb, w_.lost, value_digits_, w_.error);
    std::fflush(stdout);
    windows_.push_back(w_);
    const long next = w_.end;
    w_ = Window{};
    w_.begin = next;
    sum_ms_ = sum_value_ = 0, n_ = 0;
  }
  const std::vector<Window>& windows() const { return windows_; }

 private:
  int size_;
  int max_digits_, value_digits_;
  Window w_;
  double sum_ms_ = 0, sum_value_ = 0;
  int n_ = 0;
  std::vector<Window> windows_;
};

json toJson(const std::vector<Window>& ws) {
  json a = json::array();
  for (const Window& w : ws)
    a.push_back({{"begin", w.begin}, {"end", w.end}, {"mean_ms", w.mean_ms}, {"max_ms", w.max_ms},
                 {"rss_mb", w.rss_mb}, {"lost", w.lost}, {"error", w.error}});
  return a;
}

// Drift of a window series: last window's mean time over the first's, and
// the RSS growth from the first window to the last.
json drift(const std::vector<Window>& ws) {
  if (ws.empty()) return json::object();
  return {{"time_ratio_last_first", ws.back().mean_ms / ws.front().mean_ms},
          {"rss_growth_mb", ws.back().rss_mb - ws.front().rss_mb},
          {"rss_max_mb", std::max_element(ws.begin(), ws.end(), [](const Window& a, const Window& b) {
                           return a.rss_mb < b.rss_mb;
                         })->rss_mb}};
}

std::vector<Window> soakTracking(int frames, int window, int loop_frames, bool quiet) {
  const PinholeCamera camera;  // 640 x 480, f = 500
  const PlanarTarget target = PlanarTarget::builtin(1.0, 1.0);
  const std::vector<Pose> loop = generateTrajectory(camera, target, MotionModel::Slow, loop_frames, 7);
  const auto poseAt = [&](long k) {  // forwards then backwards: a smooth loop
    const long period = 2L * (loop_frames - 1);
    const long i = k % period;
    return loop[static_cast<std::size_t>(i < loop_frames ? i : period - i)];
  };
  const ViewRenderer renderer(camera, target);
  TrackerLearnOptions learn;
  learn.progress = !quiet;
  HyperplaneTracker tracker(learn);
  tracker.initialize(renderer.render(poseAt(0)), projectCorners(camera, target, poseAt(0)));
  std::printf("tracking %d frames rendered on the fly (learning %.0f ms)\n", frames, tracker.initializeMs());
  std::printf("%14s %12s %12s %10s %8s %12s\n", "frames", "ms/frame", "max ms", "RSS MB", "lost", "error px");
  WindowMeter meter(window, 1, 3, 3);
  for (long k = 1; k < frames && !interrupted(); ++k) {
    const Pose cMo = poseAt(k);
    const cv::Mat frame = renderer.render(cMo);
    const Stopwatch watch;
    const TrackStep step = tracker.track(frame);
    const double ms = watch.ms();
    meter.add(ms, !step.ok(), cornerError(step.corners, projectCorners(camera, target, cMo)), k + 1 == frames);
  }
  return meter.windows();
}

std::vector<Window> soakServo(const std::string& method, int runs, int window, bool quiet) {
  const Scenario sc = paperScenario("paper-rot50");
  const ServoContext ctx = sc.context("", 0, !quiet);  // no cache: learn once here
  std::unique_ptr<ServoLaw> law = makeLaw(method, ctx);
  std::printf("servo %s on %s: %d runs back to back (learning %.0f ms)\n", method.c_str(), sc.name.c_str(), runs,
              law->learnMilliseconds());
  std::printf("%14s %12s %12s %10s %8s %12s\n", "runs", "ms/iter", "max ms/iter", "RSS MB", "failed", "iterations");
  ServoOptions so;
  so.max_iterations = sc.max_iterations;
  WindowMeter meter(window, 0, 4, 1);
  for (int r = 0; r < runs && !interrupted(); ++r) {
    const Stopwatch watch;
    const ServoResult res = runServo(*law, sc.camera, *sc.target, sc.desired_cMo, sc.initialCMo(), so);
    // Wall time of the whole run per iteration: the loop's own bookkeeping included.
    const double ms = watch.ms() / std::max(1, res.iterations);
    meter.add(ms, !res.converged(), res.iterations, r + 1 == runs);
  }
  return meter.windows();
}

}  // namespace

int main(int argc, char** argv) {
  installInterruptHandler();
  CLI::App app{"Soak benchmark: a long tracked sequence rendered on the fly and servo loops back to back; "
               "per-window time and resident memory."};
  invjac::cli::standardOptions(app, "invjac-soak");
  int frames = 20000, window = 2000, loop_frames = 1000, point_runs = 200, intensity_runs = 20, servo_window = 20;
  bool json_out = false, quiet = false;
  app.add_option("--frames", frames, "tracked frames")->check(CLI::Range(2, 10000000));
  app.add_option("--window", window, "frames per reported window")->check(CLI::Range(1, 10000000));
  app.add_option("--loop-frames", loop_frames, "length of the trajectory played back and forth")
      ->check(CLI::Range(2, 100000));
  app.add_option("--point-runs", point_runs, "servo runs with jplus-points")->check(CLI::Range(0, 1000000));
  app.add_option("--intensity-runs", intensity_runs, "servo runs with jplus-intensity")->check(CLI::Range(0, 1000000));
  app.add_option("--servo-window", servo_window, "servo runs per reported window")->check(CLI::Range(1, 1000000));
  app.add_flag("--json", json_out, "print a JSON summary as the last thing on stdout");
  app.add_flag("--quiet", quiet, "no progress on stderr");
  CLI11_PARSE(app, argc, argv);
  if (quiet) Progress::setEnabled(false);
  try {
    const double rss0 = residentMB();
    const Stopwatch watch;
    const std::vector<Window> track = soakTracking(frames, window, loop_frames, quiet);
    const std::vector<Window> points = point_runs > 0 ? soakServo("jplus-points", point_runs, servo_window, quiet)
                                                      : std::vector<Window>{};
    const std::vector<Window> intensity =
        intensity_runs > 0 ? soakServo("jplus-intensity", intensity_runs, std::min(servo_window, 5), quiet)
                           : std::vector<Window>{};
    const double seconds = watch.seconds();
    std::printf("soak: %.1f s, RSS %.1f MB at start, %.1f MB at the end%s\n", seconds, rss0, residentMB(),
                interrupted() ? " (interrupted)" : "");
    if (json_out) {
      const json j = {{"seconds", seconds},
                      {"rss_start_mb", rss0},
                      {"rss_end_mb", residentMB()},
                      {"interrupted", interrupted()},
                      {"tracking", {{"frames", frames}, {"windows", toJson(track)}, {"drift", drift(track)}}},
                      {"servo_jplus_points",
                       {{"runs", point_runs}, {"windows", toJson(points)}, {"drift", drift(points)}}},
                      {"servo_jplus_intensity",
                       {{"runs", intensity_runs}, {"windows", toJson(intensity)}, {"drift", drift(intensity)}}}};
      std::cout << j.dump(2) << std::endl;
    }
    return finishStandardOutput("invjac-soak", interrupted() ? interruptExitCode() : 0);
  } catch (const Interrupted&) {
    std::cerr << "invjac-soak: interrupted\n";
    return interruptExitCode();
  } catch (const std::exception& e) {
    std::cerr << "invjac-soak: error: " << e.what() << "\n";
    return 1;
  }
}
