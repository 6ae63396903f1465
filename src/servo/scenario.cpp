#include "invjac/servo/scenario.hpp"

#include <cmath>
#include <optional>
#include <sstream>
#include <stdexcept>

#include "invjac/core/angles.hpp"
#include "invjac/servo/displacement.hpp"

namespace invjac {
namespace {

void checkPositive(double v, const std::string& what) {
  if (!std::isfinite(v) || !(v > 0)) throw std::invalid_argument("scenario: " + what + " must be positive and finite");
}
void checkNonNegative(double v, const std::string& what) {
  if (!std::isfinite(v) || v < 0) throw std::invalid_argument("scenario: " + what + " must be non-negative and finite");
}
// Beyond these the scene's numbers overflow (a 1e300 m target makes the
// learning's ridge NaN): refused before any work, naming the field.
constexpr double kMaxTranslationM = 1e4, kMinTargetM = 1e-4, kMaxTargetM = 1e3, kMaxLambda = 10;

void checkPose(const Pose& p, const std::string& what) {
  if (!p.rotation().allFinite() || !p.translation().allFinite())
    throw std::invalid_argument("scenario: " + what + " is not finite");
  if (p.translation().cwiseAbs().maxCoeff() > kMaxTranslationM) {
    std::ostringstream os;
    os << "scenario: " << what << ".translation_m must lie within " << kMaxTranslationM << " m";
    throw std::invalid_argument(os.str());
  }
}
template <typename T>
void checkRange(const std::optional<T>& v, T lo, T hi, const std::string& what) {
  if (!v) return;
  if (!std::isfinite(static_cast<double>(*v)) || *v < lo || *v > hi) {
    std::ostringstream s;
    s << "scenario: " << what << " must be in [" << lo << ", " << hi << "]";
    throw std::invalid_argument(s.str());
  }
}
void checkNonNegative(const std::optional<double>& v, const std::string& what) {
  if (v) checkNonNegative(*v, what);
}

// Upper bounds catch absurd values that would run for hours or exhaust
// memory (each learning sample renders a view and stores its features).
void validateLearning(const PointsLearningOptions& p, const IntensityLearningOptions& in) {
  checkRange(p.samples, 7, 100000, "learning.samples");
  checkNonNegative(p.max_rotation_deg, "learning.max_rotation_deg");
  checkRange(p.max_rotation_deg, 0.0, 360.0, "learning.max_rotation_deg");
  checkNonNegative(p.max_translation_m, "learning.max_translation_m");
  checkRange(p.roll_fraction, 0.0, 1.0, "learning.roll_fraction");
  checkNonNegative(p.ridge, "learning.ridge");
  checkRange(in.downscale, 1, 16, "learning.intensity.downscale");
  checkRange(in.roll_hypotheses, 0, 360, "learning.intensity.roll_hypotheses");
  checkRange(in.far_refinements, 0, 20, "learning.intensity.far_refinements");
  if (in.stages.size() > 8) throw std::invalid_argument("scenario: learning.intensity.stages: at most 8 stages");
  for (std::size_t k = 0; k < in.stages.size(); ++k) {
    const IntensityStageOptions& st = in.stages[k];
    const std::string at = "learning.intensity.stages[" + std::to_string(k) + "].";
    checkRange(st.samples, 7, 100000, at + "samples");
    checkRange(st.grid, 2, 64, at + "grid");
    checkRange(st.blur_px, 0.0, 100.0, at + "blur_px");
    checkNonNegative(st.max_rotation_deg, at + "max_rotation_deg");
    checkRange(st.max_rotation_deg, 0.0, 360.0, at + "max_rotation_deg");
    checkNonNegative(st.max_translation_m, at + "max_translation_m");
    checkRange(st.max_roll_deg, 0.0, 180.0, at + "max_roll_deg");
    checkNonNegative(st.ridge, at + "ridge");
    if (st.max_rotation_deg.value_or(1) == 0 && st.max_translation_m.value_or(1) == 0 && st.max_roll_deg.value_or(0) == 0)
      throw std::invalid_argument("scenario: " + at.substr(0, at.size() - 1) + ": all ranges are zero");
  }
}

}  // namespace

void Scenario::validate() const {
  camera.validate();
  // Every iteration renders and blurs the whole view: refused before the
  // first one rather than after minutes of it.
  const double pixels = static_cast<double>(camera.width) * camera.height;
  if (pixels > kMaxServoViewPixels)
    throw std::invalid_argument("scenario: camera: " + std::to_string(camera.width) + "x" +
                                std::to_string(camera.height) + " is " + std::to_string(std::lround(pixels / 1e6)) +
                                " Mpx; a servo view may have at most " +
                                std::to_string(std::lround(kMaxServoViewPixels / 1e6)) + " Mpx");
  if (!target) throw std::invalid_argument("scenario: no target");
  checkPositive(lambda, "lambda");
  if (lambda > kMaxLambda) {
    std::ostringstream os;
    os << "scenario: lambda must be at most " << kMaxLambda << " (a gain per iteration), got " << lambda;
    throw std::invalid_argument(os.str());
  }
  for (const double side : {target->widthMetres(), target->heightMetres()})
    if (!(side >= kMinTargetM && side <= kMaxTargetM)) {
      std::ostringstream os;
      os << "scenario: target.width_m and target.height_m must lie in [" << kMinTargetM << ", " << kMaxTargetM
         << "] m, got " << target->widthMetres() << " x " << target->heightMetres();
      throw std::invalid_argument(os.str());
    }
  if (max_iterations < 1 || max_iterations > 1000000)
    throw std::invalid_argument("scenario: max_iterations must be in [1, 1000000]");
  checkPositive(converged_translation_m, "convergence.translation_mm");
  checkPositive(converged_rotation_deg, "convergence.rotation_deg");
  validateLearning(points, intensity);
  checkPose(desired_cMo, "desired_cMo");
  checkPose(initial_displacement, "initial_displacement");
  const Pose initial = initialCMo();
  for (const auto& X : target->corners()) {
    if (!((desired_cMo * X).z() > 0))
      throw std::invalid_argument("scenario: the target is behind the camera at the desired pose");
    if (!((initial * X).z() > 0))
      throw std::invalid_argument("scenario: the target is behind the camera at the initial pose");
  }
}

ServoContext Scenario::context(const std::string& cache_dir, int threads, bool progress) const {
  ServoContext c;
  c.camera = camera;
  c.target = target;
  c.desired_cMo = desired_cMo;
  c.lambda = lambda;
  c.points = points;
  c.intensity = intensity;
  c.seed = seed;
  c.cache_dir = cache_dir;
  c.threads = threads;
  c.progress = progress;
  return c;
}

ServoOptions Scenario::servoOptions() const {
  ServoOptions o;
  o.max_iterations = max_iterations;
  o.converged_translation_m = converged_translation_m;
  o.converged_rotation_deg = converged_rotation_deg;
  return o;
}

const std::vector<std::string>& paperScenarioNames() {
  static const std::vector<std::string> names = {"paper-rot50", "paper-rot160", "paper-rot180", "paper-complex"};
  return names;
}

Scenario paperScenario(const std::string& name) {
  Scenario s;
  s.name = name;
  s.target = std::make_shared<const PlanarTarget>(PlanarTarget::builtin(1.0, 1.0));
  const auto roll = [](double deg) { return Pose(rotationExp(Eigen::Vector3d(0, 0, deg * kDegree)), Eigen::Vector3d::Zero()); };
  if (name == "paper-rot50") s.initial_displacement = roll(50);
  else if (name == "paper-rot160") s.initial_displacement = roll(160);
  else if (name == "paper-rot180") s.initial_displacement = roll(180);
  else if (name == "paper-complex") {
    const Eigen::Matrix3d R = rotationExp(Eigen::Vector3d(50 * kDegree, 0, 0)) * rotationExp(Eigen::Vector3d(0, 0, 50 * kDegree));
    s.initial_displacement = orbitDisplacement(R, Eigen::Vector3d::Zero(), s.desired_cMo.translation().z());
  } else {
    std::string known;
    for (const auto& n : paperScenarioNames()) known += (known.empty() ? "" : ", ") + n;
    throw std::invalid_argument("unknown scenario '" + name + "' (known: " + known + ", or a .json file)");
  }
  return s;
}

}  // namespace invjac
