// Scene throughput: full 640x480 views and the fast path at m = 400 points.
#include <benchmark/benchmark.h>

#include <cmath>
#include <vector>

#include "invjac/core/random.hpp"
#include "invjac/scene/perturb.hpp"
#include "invjac/scene/view.hpp"

namespace {

using namespace invjac;

// Near-frontal (magnified or mildly minified) and far (minified, filtered) poses.
Pose nearPose() { return Pose::fromThetaU({0.05, -0.02, 2.0}, {0.1, -0.15, 0.3}); }
Pose obliquePose() { return Pose::fromThetaU({0.0, 0.05, 1.9}, {0.2, 1.0, 0.3}); }
Pose farPose() { return Pose::fromThetaU({0.1, 0.1, 8.0}, {0.2, 0.2, 0.5}); }

const ViewRenderer& renderer() {
  static const ViewRenderer r(PinholeCamera(), PlanarTarget::builtin());
  return r;
}

// m points on a grid over the target's image in the given pose (what a
// tracker or servo samples).
std::vector<Eigen::Vector2d> gridPoints(const Pose& pose, int m) {
  const auto& r = renderer();
  const Eigen::Matrix3d H = homographyFromPose(r.camera(), r.target(), pose);
  const int side = static_cast<int>(std::ceil(std::sqrt(m)));
  std::vector<Eigen::Vector2d> pts;
  for (int i = 0; i < side && static_cast<int>(pts.size()) < m; ++i)
    for (int j = 0; j < side && static_cast<int>(pts.size()) < m; ++j) {
      const Eigen::Vector3d q = H * Eigen::Vector3d(40 + 430.0 * i / (side - 1), 40 + 430.0 * j / (side - 1), 1);
      pts.emplace_back(q.x() / q.z(), q.y() / q.z());
    }
  return pts;
}

void renderView(benchmark::State& state, Pose (*pose)()) {
  const Pose p = pose();
  for (auto _ : state) benchmark::DoNotOptimize(renderer().renderFloat(p).data);
  state.counters["views/s"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK_CAPTURE(renderView, near, nearPose)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(renderView, oblique, obliquePose)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(renderView, far, farPose)->Unit(benchmark::kMillisecond);

void samplePoints(benchmark::State& state, Pose (*pose)()) {
  const Pose p = pose();
  const std::vector<Eigen::Vector2d> pts = gridPoints(p, static_cast<int>(state.range(0)));
  Eigen::VectorXf out;
  // Perturb the pose a little every call, as a learner does.
  Rng rng(1);
  std::vector<Pose> poses;
  for (int i = 0; i < 64; ++i) {
    Vector6d xi;
    for (int k = 0; k < 6; ++k) xi[k] = rng.uniform(-0.02, 0.02);
    poses.push_back(applyTwist(p, xi));
  }
  std::size_t i = 0;
  for (auto _ : state) {
    renderer().sample(poses[i++ & 63], pts, out);
    benchmark::DoNotOptimize(out.data());
  }
  state.counters["views/s"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK_CAPTURE(samplePoints, near, nearPose)->Arg(400)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(samplePoints, oblique, obliquePose)->Arg(400)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(samplePoints, far, farPose)->Arg(400)->Unit(benchmark::kMicrosecond);

void motionBlurView(benchmark::State& state) {
  const cv::Mat view = renderer().renderFloat(nearPose());
  for (auto _ : state) benchmark::DoNotOptimize(motionBlur(view, 10.0, 0.3).data);
}
BENCHMARK(motionBlurView)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
