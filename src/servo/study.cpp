#include "invjac/servo/study.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include "invjac/core/angles.hpp"
#include "invjac/core/interrupt.hpp"
#include "invjac/core/parallel.hpp"
#include "invjac/core/progress.hpp"
#include "invjac/core/random.hpp"
#include "invjac/core/stopwatch.hpp"
#include "invjac/servo/displacement.hpp"
#include "invjac/servo/interaction.hpp"

namespace invjac {
namespace {

Eigen::Vector3d randomUnit(Rng& rng) {
  for (;;) {
    const Eigen::Vector3d g(rng.normal(), rng.normal(), rng.normal());
    if (g.norm() > 1e-9) return g.normalized();
  }
}
}  // namespace

std::string StudyLevel::label() const {
  std::ostringstream s;
  s << (kind == Kind::Tilt ? "tilt " : "roll ") << rotation_deg << "deg " << translation_m << "m";
  return s.str();
}

std::vector<StudyLevel> defaultStudyLevels() {
  using K = StudyLevel::Kind;
  return {{K::Tilt, 10, 0.05}, {K::Tilt, 20, 0.1},  {K::Tilt, 30, 0.2},  {K::Tilt, 45, 0.3},  {K::Tilt, 60, 0.4},
          {K::Tilt, 90, 0.5},  {K::Roll, 45, 0.1},  {K::Roll, 90, 0.1},  {K::Roll, 135, 0.1}, {K::Roll, 180, 0.1}};
}

std::vector<StudyLevel> parseStudyLevels(const std::string& text) {
  std::vector<StudyLevel> out;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    std::stringstream is(item);
    std::string kind, rot, trans;
    if (!std::getline(is, kind, ':') || !std::getline(is, rot, ':') || !std::getline(is, trans) ||
        (kind != "tilt" && kind != "roll"))
      throw std::invalid_argument("study level '" + item + "': expected tilt|roll:DEG:METRES");
    StudyLevel l;
    l.kind = kind == "tilt" ? StudyLevel::Kind::Tilt : StudyLevel::Kind::Roll;
    try {
      std::size_t n1 = 0, n2 = 0;
      l.rotation_deg = std::stod(rot, &n1);
      l.translation_m = std::stod(trans, &n2);
      if (n1 != rot.size() || n2 != trans.size()) throw std::invalid_argument("trailing characters");
    } catch (const std::exception&) {
      throw std::invalid_argument("study level '" + item + "': angle and translation must be numbers");
    }
    if (!(l.rotation_deg >= 0 && l.rotation_deg <= 180) || !(l.translation_m >= 0) || !std::isfinite(l.translation_m))
      throw std::invalid_argument("study level '" + item + "': angle must be in [0, 180], translation >= 0");
    out.push_back(l);
  }
  if (out.empty()) throw std::invalid_argument("no study levels given");
  return out;
}

Pose studyDisplacement(const StudyLevel& level, double depth, std::uint64_t seed, int level_index, int trial) {
  Rng rng = Rng::stream(Rng::deriveSeed(seed, static_cast<std::uint64_t>(level_index)), static_cast<std::uint64_t>(trial));
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();
  double angle = level.rotation_deg * kDegree;
  if (level.kind == StudyLevel::Kind::Tilt) axis = randomUnit(rng);
  else if (rng.uniform() < 0.5) angle = -angle;
  const Eigen::Vector3d t = level.translation_m * randomUnit(rng);
  return orbitDisplacement(rotationExp(angle * axis), t, depth);
}

StudyResult runStudy(const Scenario& scenario, const std::vector<const ServoLaw*>& laws, const StudyOptions& options) {
  if (options.trials < 1) throw std::invalid_argument("study: trials must be at least 1");
  if (laws.empty()) throw std::invalid_argument("study: no methods");
  const Stopwatch watch;
  StudyResult result;
  result.levels = options.levels;
  for (const ServoLaw* l : laws) result.methods.push_back(l->name());
  const std::size_t L = options.levels.size(), M = laws.size(), T = static_cast<std::size_t>(options.trials);
  // outcome[(level * T + trial) * M + method] = iterations if converged, else -1
  std::vector<int> outcome(L * T * M, -1);
  const double depth = planeDepth(scenario.desired_cMo, 0, 0);
  Progress progress("convergence study", L * T, options.progress);
  try {
    parallelFor(
        L * T,
        [&](std::size_t job) {
          if (interrupted()) return;  // the study is abandoned below
          const std::size_t l = job / T, t = job % T;
          const Pose cdMc =
              studyDisplacement(options.levels[l], depth, options.seed, static_cast<int>(l), static_cast<int>(t));
          const Pose initial = cdMc.inverse() * scenario.desired_cMo;
          for (std::size_t m = 0; m < M; ++m) {
            std::unique_ptr<ServoLaw> law = laws[m]->clone();
            const ServoResult r =
                runServo(*law, scenario.camera, *scenario.target, scenario.desired_cMo, initial, options.servo);
            outcome[job * M + m] = r.converged() ? r.iterations : -1;
          }
          progress.tick();
        },
        options.threads);
  } catch (const Interrupted&) {
    // reported below
  }
  progress.finish();
  // Rates over a partial set of trials would be biased: no result at all.
  if (interrupted()) throw Interrupted("convergence study interrupted; nothing written");
  result.cells.assign(L, std::vector<StudyCell>(M));
  for (std::size_t l = 0; l < L; ++l)
    for (std::size_t m = 0; m < M; ++m) {
      StudyCell& c = result.cells[l][m];
      double iters = 0;
      for (std::size_t t = 0; t < T; ++t) {
        const int it = outcome[(l * T + t) * M + m];
        ++c.trials;
        if (it >= 0) ++c.successes, iters += it;
      }
      c.mean_iterations = c.successes > 0 ? iters / c.successes : 0.0;
    }
  result.seconds = watch.seconds();
  return result;
}

}  // namespace invjac
