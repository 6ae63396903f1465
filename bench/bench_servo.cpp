// Per-iteration costs of the servo laws: the control step (for J⊕ one
// matrix-vector product per cascade stage) against IBVS with the current
// interaction matrix (a pseudo-inverse every iteration), feature extraction
// and rendering of the working view.
#include <benchmark/benchmark.h>

#include "invjac/core/progress.hpp"
#include "invjac/scene/view.hpp"
#include "invjac/servo/intensity_laws.hpp"
#include "invjac/servo/loop.hpp"
#include "invjac/servo/matrix_cache.hpp"
#include "invjac/servo/point_laws.hpp"
#include "invjac/servo/registry.hpp"
#include "invjac/servo/scenario.hpp"

namespace {
using namespace invjac;

const Scenario& scenario() {
  static const Scenario sc = paperScenario("paper-rot50");
  return sc;
}

// Learned J⊕ come from the usual cache (learning once takes ~10 s).
std::string cacheDirectory() { return defaultCacheDirectory(); }

Observation pointObservation(const Pose& cMo) {
  Observation obs;
  const auto c = scenario().target->corners();
  for (std::size_t k = 0; k < 4; ++k) {
    const Eigen::Vector3d X = cMo * c[k];
    obs.corners_px[k] = scenario().camera.project(X);
    obs.depths[k] = X.z();
  }
  return obs;
}

void controlLoop(benchmark::State& state, const std::string& method) {
  Progress::setEnabled(false);
  auto law = makeLaw(method, scenario().context(cacheDirectory()));
  Observation obs = pointObservation(scenario().initialCMo());
  if (const PinholeCamera* cam = law->viewCamera())
    obs.view = ViewRenderer(*cam, *scenario().target, servoRenderOptions()).renderFloat(scenario().initialCMo());
  const Eigen::VectorXd x = law->features(obs);
  for (auto _ : state) benchmark::DoNotOptimize(law->control(x, obs));
}

void BM_Control_JPlusPoints(benchmark::State& s) { controlLoop(s, "jplus-points"); }
void BM_Control_IbvsCurrent(benchmark::State& s) { controlLoop(s, "ibvs-current"); }
void BM_Control_IbvsDesired(benchmark::State& s) { controlLoop(s, "ibvs-desired"); }
void BM_Control_JPlusIntensity(benchmark::State& s) { controlLoop(s, "jplus-intensity"); }
void BM_Control_Photometric(benchmark::State& s) { controlLoop(s, "photometric"); }

void BM_Features_JPlusIntensity(benchmark::State& state) {
  Progress::setEnabled(false);
  auto law = makeLaw("jplus-intensity", scenario().context(cacheDirectory()));
  Observation obs;
  obs.view = ViewRenderer(*law->viewCamera(), *scenario().target, servoRenderOptions()).renderFloat(scenario().initialCMo());
  for (auto _ : state) benchmark::DoNotOptimize(law->features(obs));
}

void BM_Render_WorkingView(benchmark::State& state) {
  const ViewRenderer r(downscaledCamera(scenario().camera, 2), *scenario().target, servoRenderOptions());
  for (auto _ : state) benchmark::DoNotOptimize(r.renderFloat(scenario().initialCMo()));
}

void BM_Render_FullView(benchmark::State& state) {
  const ViewRenderer r(scenario().camera, *scenario().target, servoRenderOptions());
  for (auto _ : state) benchmark::DoNotOptimize(r.renderFloat(scenario().initialCMo()));
}

BENCHMARK(BM_Control_JPlusPoints);
BENCHMARK(BM_Control_IbvsCurrent);
BENCHMARK(BM_Control_IbvsDesired);
BENCHMARK(BM_Control_JPlusIntensity);
BENCHMARK(BM_Control_Photometric);
BENCHMARK(BM_Features_JPlusIntensity)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Render_WorkingView)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Render_FullView)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
