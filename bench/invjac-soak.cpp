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
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>

#include "invjac/core/interrupt.hpp"
#include "invjac/core/progress.hpp"
#include "invjac/scene/motion.hpp"
#include "invjac/scene/view.hpp"
#include "invjac/servo/law.hpp"
#include "invjac/servo/loop.hpp"
#include "invjac/servo/scenario.hpp"
#include "invjac/track/tracker.hpp"

using namespace invjac;
using nlohmann::json;

namespace {

using Clock = std::chrono::steady_clock;
double msSince(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }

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
  LearnConfig learn;
  learn.progress = !quiet;
  HyperplaneTracker tracker(learn);
  tracker.initialize(renderer.render(poseAt(0)), projectCorners(camera, target, poseAt(0)));
  std::printf("tracking %d frames rendered on the fly (learning %.0f ms)\n", frames, tracker.initializeMs());
  std::printf("%14s %12s %12s %10s %8s %12s\n", "frames", "ms/frame", "max ms", "RSS MB", "lost", "error px");
  std::vector<Window> out;
  Window w;
  w.begin = 1;
  double sum = 0, err = 0;
  int n = 0;
  for (long k = 1; k < frames && !interrupted(); ++k) {
    const Pose cMo = poseAt(k);
    const cv::Mat frame = renderer.render(cMo);
    const auto t0 = Clock::now();
    const TrackStep step = tracker.track(frame);
    const double ms = msSince(t0);
    sum += ms, w.max_ms = std::max(w.max_ms, ms), ++n;
    w.lost += step.ok ? 0 : 1;
    err += cornerError(step.corners, projectCorners(camera, target, cMo));
    if (n == window || k + 1 == frames) {
      w.end = k + 1;
      w.mean_ms = sum / n;
      w.error = err / n;
      w.rss_mb = residentMB();
      std::printf("%6ld-%-7ld %12.4f %12.3f %10.1f %8d %12.3f\n", w.begin, w.end, w.mean_ms, w.max_ms, w.rss_mb, w.lost,
                  w.error);
      std::fflush(stdout);
      out.push_back(w);
      w = Window{};
      w.begin = k + 1;
      sum = err = 0, n = 0;
    }
  }
  return out;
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
  std::vector<Window> out;
  Window w;
  double sum = 0, iters = 0;
  int n = 0;
  for (int r = 0; r < runs && !interrupted(); ++r) {
    const auto t0 = Clock::now();
    const ServoResult res = runServo(*law, sc.camera, *sc.target, sc.desired_cMo, sc.initialCMo(), so);
    // Wall time of the whole run per iteration: the loop's own bookkeeping included.
    const double ms = msSince(t0) / std::max(1, res.iterations);
    sum += ms, w.max_ms = std::max(w.max_ms, ms), ++n;
    iters += res.iterations;
    w.lost += res.converged ? 0 : 1;
    if (n == window || r + 1 == runs) {
      w.end = r + 1;
      w.mean_ms = sum / n;
      w.error = iters / n;
      w.rss_mb = residentMB();
      std::printf("%6ld-%-7ld %12.4f %12.4f %10.1f %8d %12.1f\n", w.begin, w.end, w.mean_ms, w.max_ms, w.rss_mb, w.lost,
                  w.error);
      std::fflush(stdout);
      out.push_back(w);
      w = Window{};
      w.begin = r + 1;
      sum = iters = 0, n = 0;
    }
  }
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  installInterruptHandler();
  CLI::App app{"Soak benchmark: a long tracked sequence rendered on the fly and servo loops back to back; "
               "per-window time and resident memory."};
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
    const auto t0 = Clock::now();
    const std::vector<Window> track = soakTracking(frames, window, loop_frames, quiet);
    const std::vector<Window> points = point_runs > 0 ? soakServo("jplus-points", point_runs, servo_window, quiet)
                                                      : std::vector<Window>{};
    const std::vector<Window> intensity =
        intensity_runs > 0 ? soakServo("jplus-intensity", intensity_runs, std::min(servo_window, 5), quiet)
                           : std::vector<Window>{};
    const double seconds = msSince(t0) / 1000.0;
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
    return interrupted() ? interruptExitCode() : 0;
  } catch (const Interrupted&) {
    std::cerr << "invjac-soak: interrupted\n";
    return interruptExitCode();
  } catch (const std::exception& e) {
    std::cerr << "invjac-soak: error: " << e.what() << "\n";
    return 1;
  }
}
