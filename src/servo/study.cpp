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
#include "invjac/io/csv.hpp"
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

namespace {
// "0.2m" or "0.0667Z" (or both, "0.1m+0.0333Z").
std::string lengthLabel(double metres, double rel) {
  std::ostringstream s;
  s.precision(3);
  if (metres != 0 || rel == 0) s << metres << "m";
  if (metres != 0 && rel != 0) s << "+";
  if (rel != 0) s << rel << "Z";
  return s.str();
}
// "0.2" or "0.0667Z", read back exactly by parseStudyLevels.
std::string lengthSpec(double metres, double rel, const StudyLevel& l) {
  if (metres != 0 && rel != 0)
    throw std::invalid_argument("study level " + l.label() + ": metres and a share of Z* cannot be written as one level");
  return rel != 0 ? formatNumber(rel) + "Z" : formatNumber(metres);
}
}  // namespace

std::string toString(StudyLevel::Kind kind) {
  switch (kind) {
    case StudyLevel::Kind::Tilt: return "tilt";
    case StudyLevel::Kind::Roll: return "roll";
    case StudyLevel::Kind::Axial: return "axial";
    case StudyLevel::Kind::LookAt: return "lookat";
  }
  return "unknown";
}

std::string StudyLevel::label() const {
  std::ostringstream s;
  s.precision(3);
  if (kind == Kind::LookAt) return "lookat " + lengthLabel(translation_m, translation_rel) + " " + lengthLabel(axial_m, axial_rel);
  s << toString(kind) << " " << rotation_deg << "deg " << lengthLabel(translation_m, translation_rel);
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

TrialOutcome classifyTrial(const ServoResult& r, const PinholeCamera& camera, double goal_coverage, double depth,
                           double t0, double r0_deg) {
  if (r.converged()) return TrialOutcome::Converged;
  if (r.stop_reason == StopReason::BehindCamera) return TrialOutcome::BehindCamera;
  if (r.stop_reason == StopReason::TargetLost) return TrialOutcome::TargetLost;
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

namespace {
// A length of a level: metres, or a share of Z* with a trailing Z.
void parseLength(std::string text, double* metres, double* rel) {
  const bool relative = !text.empty() && (text.back() == 'Z' || text.back() == 'z');
  if (relative) text.pop_back();
  std::size_t n = 0;
  const double v = std::stod(text, &n);
  if (n != text.size()) throw std::invalid_argument("trailing characters");
  (relative ? *rel : *metres) = v;
}
}  // namespace

std::vector<StudyLevel> parseStudyLevels(const std::string& text) {
  if (text.empty()) throw std::invalid_argument("study levels: none given");
  if (text.front() == ',' || text.back() == ',' || text.find(",,") != std::string::npos)
    throw std::invalid_argument("study levels '" + text + "': an empty level");
  std::vector<StudyLevel> out;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    std::stringstream is(item);
    std::string kind, first, second;
    const char* usage = "expected tilt|roll|axial:DEG:METRES, the same with FRACTIONZ (times the desired depth), or "
                        "lookat:XY:Z (half-sides, METRES or FRACTIONZ)";
    if (!std::getline(is, kind, ':') || !std::getline(is, first, ':') || !std::getline(is, second) ||
        (kind != "tilt" && kind != "roll" && kind != "axial" && kind != "lookat"))
      throw std::invalid_argument("study level '" + item + "': " + usage);
    StudyLevel l;
    l.kind = kind == "tilt" ? StudyLevel::Kind::Tilt
             : kind == "roll" ? StudyLevel::Kind::Roll
             : kind == "axial" ? StudyLevel::Kind::Axial
                               : StudyLevel::Kind::LookAt;
    try {
      if (l.kind == StudyLevel::Kind::LookAt) {
        parseLength(first, &l.translation_m, &l.translation_rel);
        parseLength(second, &l.axial_m, &l.axial_rel);
      } else {
        std::size_t n = 0;
        l.rotation_deg = std::stod(first, &n);
        if (n != first.size()) throw std::invalid_argument("trailing characters");
        parseLength(second, &l.translation_m, &l.translation_rel);
      }
    } catch (const std::exception&) {
      throw std::invalid_argument("study level '" + item + "': angle and translation must be numbers");
    }
    const auto length_ok = [](double v) { return v >= 0 && std::isfinite(v); };
    if (!(l.rotation_deg >= 0 && l.rotation_deg <= 180) || !length_ok(l.translation_m) ||
        !length_ok(l.translation_rel) || !length_ok(l.axial_m) || !length_ok(l.axial_rel))
      throw std::invalid_argument("study level '" + item + "': angle must be in [0, 180], translation >= 0");
    out.push_back(l);
  }
  if (out.empty()) throw std::invalid_argument("no study levels given");
  return out;
}

std::string formatStudyLevels(const std::vector<StudyLevel>& levels) {
  std::string out;
  for (const StudyLevel& l : levels) {
    out += (out.empty() ? "" : ",") + toString(l.kind) + ":";
    if (l.kind == StudyLevel::Kind::LookAt)
      out += lengthSpec(l.translation_m, l.translation_rel, l) + ":" + lengthSpec(l.axial_m, l.axial_rel, l);
    else
      out += formatNumber(l.rotation_deg) + ":" + lengthSpec(l.translation_m, l.translation_rel, l);
  }
  return out;
}

StudyShard parseStudyShard(const std::string& text) {
  const auto slash = text.find('/');
  StudyShard s;
  try {
    if (slash == std::string::npos) throw std::invalid_argument("no slash");
    const long long k = parseInteger(text.substr(0, slash), "K"), n = parseInteger(text.substr(slash + 1), "N");
    if (n < 1 || n > 1000000 || k < 1 || k > n) throw std::invalid_argument("range");
    s.index = static_cast<int>(k - 1);
    s.count = static_cast<int>(n);
  } catch (const std::exception&) {
    throw std::invalid_argument("--shard '" + text + "': expected K/N with 1 <= K <= N (e.g. 3/8)");
  }
  return s;
}

Pose studyDisplacement(const StudyLevel& level, double depth, std::uint64_t seed, int level_index, int trial) {
  Rng rng = Rng::stream(Rng::deriveSeed(seed, static_cast<std::uint64_t>(level_index)), static_cast<std::uint64_t>(trial));
  if (level.kind == StudyLevel::Kind::LookAt) {
    const double xy = level.translation(depth), z = level.axial(depth);
    const Eigen::Vector3d centre(rng.uniform(-xy, xy), rng.uniform(-xy, xy), rng.uniform(-z, z));
    const Eigen::Vector3d axis = (Eigen::Vector3d(0, 0, depth) - centre).normalized();
    // The smallest rotation taking the optical axis (z) onto `axis`.
    const Eigen::Vector3d w = Eigen::Vector3d::UnitZ().cross(axis);
    const double angle = std::atan2(w.norm(), axis.z());
    const Eigen::Matrix3d R = w.norm() > 1e-15 ? rotationExp(angle * w.normalized()) : Eigen::Matrix3d::Identity();
    return Pose(R, centre);
  }
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();
  double angle = level.rotation_deg * kDegree;
  if (level.kind != StudyLevel::Kind::Roll) axis = randomUnit(rng);
  else if (rng.uniform() < 0.5) angle = -angle;
  const Eigen::Matrix3d R = rotationExp(angle * axis);
  if (level.kind == StudyLevel::Kind::Axial) {
    // Along the rotated camera's optical axis R z, towards or away from the target.
    const double sign = rng.uniform() < 0.5 ? -1.0 : 1.0;
    return orbitDisplacement(R, sign * level.translation(depth) * R.col(2), depth);
  }
  const Eigen::Vector3d t = level.translation(depth) * randomUnit(rng);
  return orbitDisplacement(R, t, depth);
}

void tallyStudy(StudyResult& result) {
  const std::size_t L = result.levels.size(), M = result.methods.size();
  result.cells.assign(L, std::vector<StudyCell>(M));
  std::vector<std::vector<std::vector<double>>> t_err(L, std::vector<std::vector<double>>(M)), r_err = t_err;
  for (const StudyTrial& tr : result.trials) {
    const auto l = static_cast<std::size_t>(tr.level), m = static_cast<std::size_t>(tr.method);
    StudyCell& c = result.cells[l][m];
    ++c.trials;
    if (tr.outcome != TrialOutcome::Converged) continue;
    ++c.successes;
    c.mean_iterations += tr.iterations;
    t_err[l][m].push_back(tr.final_translation_error_m);
    r_err[l][m].push_back(tr.final_rotation_error_deg);
  }
  // The lower median of an even count, so that it is one of the trials.
  const auto median = [](std::vector<double> v) {
    std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>((v.size() - 1) / 2), v.end());
    return v[(v.size() - 1) / 2];
  };
  for (std::size_t l = 0; l < L; ++l)
    for (std::size_t m = 0; m < M; ++m) {
      StudyCell& c = result.cells[l][m];
      if (c.successes == 0) continue;
      c.mean_iterations /= c.successes;
      c.median_translation_error_m = median(t_err[l][m]);
      c.median_rotation_error_deg = median(r_err[l][m]);
      c.max_translation_error_m = *std::max_element(t_err[l][m].begin(), t_err[l][m].end());
      c.max_rotation_error_deg = *std::max_element(r_err[l][m].begin(), r_err[l][m].end());
    }
}

StudyResult runStudy(const Scenario& scenario, const std::vector<const ServoLaw*>& laws, const StudyOptions& options) {
  if (options.trials < 1) throw std::invalid_argument("study: trials must be at least 1");
  if (laws.empty()) throw std::invalid_argument("study: no methods");
  if (options.shard.count < 1 || options.shard.index < 0 || options.shard.index >= options.shard.count)
    throw std::invalid_argument("study: bad shard");
  const Stopwatch watch;
  StudyResult result;
  result.levels = options.levels;
  for (const ServoLaw* l : laws) result.methods.push_back(l->name());
  result.trials_per_level = options.trials;
  result.seed = options.seed;
  result.servo = options.servo;
  result.shard = options.shard;
  const std::size_t L = options.levels.size(), M = laws.size(), T = static_cast<std::size_t>(options.trials);
  // The jobs (level * T + trial) this shard runs; trials[k * M + method] for its k-th job.
  std::vector<std::size_t> jobs;
  for (std::size_t job = 0; job < L * T; ++job)
    if (options.shard.holds(job)) jobs.push_back(job);
  result.trials.assign(jobs.size() * M, StudyTrial{});
  const double depth = planeDepth(scenario.desired_cMo, 0, 0);
  result.depth_m = depth;
  const double goal_coverage =
      imageCoverage(scenario.camera, projectCorners(scenario.camera, *scenario.target, scenario.desired_cMo));
  Progress progress("convergence study, trials", jobs.size(), options.progress);
  try {
    parallelFor(
        jobs.size(),
        [&](std::size_t k) {
          if (interrupted()) return;  // the study is abandoned below
          const std::size_t job = jobs[k], l = job / T, t = job % T;
          const Pose cdMc =
              studyDisplacement(options.levels[l], depth, options.seed, static_cast<int>(l), static_cast<int>(t));
          const Pose initial = cdMc.inverse() * scenario.desired_cMo;
          const PoseError e0 = poseError(scenario.desired_cMo, initial);
          for (std::size_t m = 0; m < M; ++m) {
            std::unique_ptr<ServoLaw> law = laws[m]->clone();
            const ServoResult r =
                runServo(*law, scenario.camera, *scenario.target, scenario.desired_cMo, initial, options.servo);
            StudyTrial& tr = result.trials[k * M + m];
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
  tallyStudy(result);
  result.seconds = watch.seconds();
  return result;
}

}  // namespace invjac
