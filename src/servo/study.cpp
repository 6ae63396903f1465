#include "invjac/servo/study.hpp"

#include <algorithm>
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
#include "invjac/scene/view.hpp"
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
  s.precision(3);
  s << (kind == Kind::Tilt ? "tilt " : "roll ") << rotation_deg << "deg ";
  if (translation_m != 0 || translation_rel == 0) s << translation_m << "m";
  if (translation_m != 0 && translation_rel != 0) s << "+";
  if (translation_rel != 0) s << translation_rel << "Z";
  return s.str();
}

std::string toString(TrialOutcome o) {
  switch (o) {
    case TrialOutcome::Converged: return "converged";
    case TrialOutcome::StallNearGoal: return "stall_near_goal";
    case TrialOutcome::TargetLost: return "target_lost";
    case TrialOutcome::BehindCamera: return "behind_camera";
    case TrialOutcome::Diverged: return "diverged";
    case TrialOutcome::StallFar: return "stall_far";
  }
  return "unknown";
}

double imageCoverage(const PinholeCamera& camera, const Corners& corners) {
  // Sutherland-Hodgman: clip the quadrilateral against the image's four edges.
  std::vector<Eigen::Vector2d> poly(corners.begin(), corners.end());
  const double lo_x = -0.5, lo_y = -0.5, hi_x = camera.width - 0.5, hi_y = camera.height - 0.5;
  for (int edge = 0; edge < 4 && !poly.empty(); ++edge) {
    auto inside = [&](const Eigen::Vector2d& p) {
      switch (edge) {
        case 0: return p.x() >= lo_x;
        case 1: return p.x() <= hi_x;
        case 2: return p.y() >= lo_y;
        default: return p.y() <= hi_y;
      }
    };
    auto cut = [&](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
      const double t = edge == 0   ? (lo_x - a.x()) / (b.x() - a.x())
                       : edge == 1 ? (hi_x - a.x()) / (b.x() - a.x())
                       : edge == 2 ? (lo_y - a.y()) / (b.y() - a.y())
                                   : (hi_y - a.y()) / (b.y() - a.y());
      return Eigen::Vector2d(a + t * (b - a));
    };
    std::vector<Eigen::Vector2d> out;
    for (std::size_t i = 0; i < poly.size(); ++i) {
      const Eigen::Vector2d& a = poly[i];
      const Eigen::Vector2d& b = poly[(i + 1) % poly.size()];
      if (inside(b)) {
        if (!inside(a)) out.push_back(cut(a, b));
        out.push_back(b);
      } else if (inside(a)) {
        out.push_back(cut(a, b));
      }
    }
    poly = std::move(out);
  }
  double area = 0;
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const Eigen::Vector2d& a = poly[i];
    const Eigen::Vector2d& b = poly[(i + 1) % poly.size()];
    area += a.x() * b.y() - a.y() * b.x();
  }
  const double share = 0.5 * std::abs(area) / (static_cast<double>(camera.width) * camera.height);
  return std::isfinite(share) ? std::min(share, 1.0) : 0.0;
}

TrialOutcome classifyTrial(const ServoResult& r, const PinholeCamera& camera, double goal_coverage, double depth,
                           double t0, double r0_deg) {
  if (r.converged()) return TrialOutcome::Converged;
  if (r.stop_reason == StopReason::BehindCamera) return TrialOutcome::BehindCamera;
  if (!r.steps.empty() && imageCoverage(camera, r.steps.back().corners_px) < 0.25 * goal_coverage)
    return TrialOutcome::TargetLost;
  if (r.stop_reason == StopReason::Diverged) return TrialOutcome::Diverged;
  const double t = r.final_translation_error_m, rd = r.final_rotation_error_deg;
  if (t < 0.05 * depth && rd < 5.0) return TrialOutcome::StallNearGoal;
  // Farther than it started, in the same units (depth-relative translation and radians).
  if (t / depth + rd * kDegree > t0 / depth + r0_deg * kDegree) return TrialOutcome::Diverged;
  return TrialOutcome::StallFar;
}

std::vector<StudyLevel> defaultStudyLevels() {
  using K = StudyLevel::Kind;
  return {{K::Tilt, 10, 0.05}, {K::Tilt, 20, 0.1},  {K::Tilt, 30, 0.2},  {K::Tilt, 45, 0.3},  {K::Tilt, 60, 0.4},
          {K::Tilt, 90, 0.5},  {K::Roll, 45, 0.1},  {K::Roll, 90, 0.1},  {K::Roll, 135, 0.1}, {K::Roll, 180, 0.1}};
}

std::vector<StudyLevel> defaultRelativeStudyLevels() {
  std::vector<StudyLevel> levels = defaultStudyLevels();
  for (StudyLevel& l : levels) l.translation_rel = l.translation_m / 3.0, l.translation_m = 0;
  return levels;
}

std::vector<StudyLevel> parseStudyLevels(const std::string& text) {
  if (text.empty()) throw std::invalid_argument("study levels: none given");
  if (text.front() == ',' || text.back() == ',' || text.find(",,") != std::string::npos)
    throw std::invalid_argument("study levels '" + text + "': an empty level");
  std::vector<StudyLevel> out;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    std::stringstream is(item);
    std::string kind, rot, trans;
    if (!std::getline(is, kind, ':') || !std::getline(is, rot, ':') || !std::getline(is, trans) ||
        (kind != "tilt" && kind != "roll"))
      throw std::invalid_argument("study level '" + item + "': expected tilt|roll:DEG:METRES or tilt|roll:DEG:FRACTIONZ");
    StudyLevel l;
    l.kind = kind == "tilt" ? StudyLevel::Kind::Tilt : StudyLevel::Kind::Roll;
    try {
      std::size_t n1 = 0, n2 = 0;
      // A trailing Z: the translation is that fraction of the desired depth.
      const bool relative = !trans.empty() && (trans.back() == 'Z' || trans.back() == 'z');
      if (relative) trans.pop_back();
      l.rotation_deg = std::stod(rot, &n1);
      const double t = std::stod(trans, &n2);
      if (n1 != rot.size() || n2 != trans.size()) throw std::invalid_argument("trailing characters");
      (relative ? l.translation_rel : l.translation_m) = t;
    } catch (const std::exception&) {
      throw std::invalid_argument("study level '" + item + "': angle and translation must be numbers");
    }
    if (!(l.rotation_deg >= 0 && l.rotation_deg <= 180) || !(l.translation_m >= 0) || !std::isfinite(l.translation_m) ||
        !(l.translation_rel >= 0) || !std::isfinite(l.translation_rel))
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
  const Eigen::Vector3d t = level.translation(depth) * randomUnit(rng);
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
  // trials[(level * T + trial) * M + method]
  result.trials.assign(L * T * M, StudyTrial{});
  const double depth = planeDepth(scenario.desired_cMo, 0, 0);
  result.depth_m = depth;
  const double goal_coverage =
      imageCoverage(scenario.camera, projectCorners(scenario.camera, *scenario.target, scenario.desired_cMo));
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
          const PoseError e0 = poseError(scenario.desired_cMo, initial);
          for (std::size_t m = 0; m < M; ++m) {
            std::unique_ptr<ServoLaw> law = laws[m]->clone();
            const ServoResult r =
                runServo(*law, scenario.camera, *scenario.target, scenario.desired_cMo, initial, options.servo);
            StudyTrial& tr = result.trials[job * M + m];
            tr.level = static_cast<int>(l), tr.trial = static_cast<int>(t), tr.method = static_cast<int>(m);
            tr.initial_translation_m = e0.translation_m;
            tr.initial_rotation_deg = e0.rotation_rad / kDegree;
            tr.iterations = r.iterations;
            tr.final_translation_error_m = r.final_translation_error_m;
            tr.final_rotation_error_deg = r.final_rotation_error_deg;
            tr.stop_reason = r.stop_reason;
            tr.outcome = classifyTrial(r, scenario.camera, goal_coverage, depth, e0.translation_m,
                                       e0.rotation_rad / kDegree);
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
        const StudyTrial& tr = result.trials[(l * T + t) * M + m];
        ++c.trials;
        if (tr.outcome == TrialOutcome::Converged) ++c.successes, iters += tr.iterations;
      }
      c.mean_iterations = c.successes > 0 ? iters / c.successes : 0.0;
    }
  result.seconds = watch.seconds();
  return result;
}

}  // namespace invjac
