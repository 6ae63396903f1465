// Micro-benchmarks of the hyperplane tracker: learning with default settings
// (goal < 2 s on 2 cores), one frame of tracking with a 400-point template
// (goal < 0.1 ms), and the same alignment by the baselines (ECC, LK-Ceres).
#include <benchmark/benchmark.h>

#include <string>

#include "invjac/track/baselines.hpp"
#include "invjac/track/redetect.hpp"
#include "invjac/track/tracker.hpp"
#include "invjac/track/synthetic_frame.hpp"

namespace invjac {
namespace {

const Corners& movedQuad() {
  static const Corners q = [] {
    Corners m = exampleQuad();
    const double d[8] = {3, 2, 4, 1, 2, 3, 3, 2};  // ~3 px: a typical frame-to-frame motion
    for (std::size_t i = 0; i < 4; ++i) m[i] += Eigen::Vector2d(d[2 * i], d[2 * i + 1]);
    return m;
  }();
  return q;
}

void BM_LearnDefault(benchmark::State& state) {
  const cv::Mat f = texturedFrame(exampleQuad());
  TrackerLearnOptions c;
  c.threads = static_cast<int>(state.range(0));
  for (auto _ : state) benchmark::DoNotOptimize(learnTrackerModel(f, exampleQuad(), c));
  state.SetLabel(std::to_string(c.points) + " points, " + std::to_string(c.ranges.size()) + " levels x " +
                 std::to_string(3 * c.points) + " samples");
}
BENCHMARK(BM_LearnDefault)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->Iterations(3);

void BM_TrackFrameInvjac(benchmark::State& state) {
  const cv::Mat f0 = texturedFrame(exampleQuad()), f1 = texturedFrame(movedQuad());
  TrackerLearnOptions c;
  c.points = static_cast<int>(state.range(0));
  HyperplaneTracker t(c);
  t.initialize(f0, exampleQuad());
  const WarpState start = t.warp().fromCorners(exampleQuad());
  for (auto _ : state) benchmark::DoNotOptimize(t.align(f1, start));
}
BENCHMARK(BM_TrackFrameInvjac)->Arg(100)->Arg(400)->Arg(1600)->Unit(benchmark::kMicrosecond);

// A frame without the target but with texture (the target's texture
// upside down, elsewhere), once it is lost: the first pass, the recovery
// from the last good estimate and its 8 shifts, and (first Arg 1) the
// global re-detection with the passes from its places. What a lost frame
// costs, on a 640 x 480 frame with a 200 px template or (second Arg 720)
// on a 1280 x 720 frame with the template at 1.5 times the size, the
// scale of hand-held HD video.
void BM_LostFrameInvjac(benchmark::State& state) {
  const bool hd = state.range(1) == 720;
  const int width = hd ? 1280 : 640, height = hd ? 720 : 480;
  const double scale = hd ? 1.5 : 1.0;
  Corners q = exampleQuad();
  for (Eigen::Vector2d& c : q) c *= scale;
  Corners away = q;
  for (Eigen::Vector2d& c : away) c += scale * Eigen::Vector2d(-150, 60);
  const cv::Mat f0 = texturedFrame(q, width, height, hd ? 384 : 256);
  cv::Mat blank;
  cv::flip(texturedFrame(away, width, height, hd ? 384 : 256), blank, 0);
  TrackOptions o;
  o.redetect = state.range(0) != 0;
  HyperplaneTracker t(TrackerLearnOptions{}, o);
  t.initialize(f0, q);
  for (auto _ : state) benchmark::DoNotOptimize(t.track(blank));
  state.SetLabel(std::string(o.redetect ? "with re-detection" : "shifts only") + (hd ? ", 1280 x 720" : ", 640 x 480"));
}
BENCHMARK(BM_LostFrameInvjac)
    ->Args({0, 480})
    ->Args({1, 480})
    ->Args({1, 720})
    ->Unit(benchmark::kMillisecond);

// The coarse global search alone, on a frame showing the target elsewhere.
void BM_RedetectSearch(benchmark::State& state) {
  const Redetector r(texturedFrame(exampleQuad()), exampleQuad());
  Corners away = exampleQuad();
  for (Eigen::Vector2d& c : away) c += Eigen::Vector2d(-180, 110);
  const cv::Mat f = texturedFrame(away);
  for (auto _ : state) benchmark::DoNotOptimize(r.search(f));
}
BENCHMARK(BM_RedetectSearch)->Unit(benchmark::kMicrosecond);

template <typename Tracker>
void BM_TrackFrameBaseline(benchmark::State& state) {
  const cv::Mat f0 = texturedFrame(exampleQuad()), f1 = texturedFrame(movedQuad());
  Tracker t;
  t.initialize(f0, exampleQuad());
  const Eigen::Matrix3d H = t.homographyFor(exampleQuad());
  for (auto _ : state) {
    int its = 0;
    benchmark::DoNotOptimize(t.align(f1, H, &its));
  }
}
BENCHMARK_TEMPLATE(BM_TrackFrameBaseline, EccTracker)->Unit(benchmark::kMillisecond);
BENCHMARK_TEMPLATE(BM_TrackFrameBaseline, LucasKanadeTracker)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace invjac

BENCHMARK_MAIN();
