#include "invjac/servo/scenario.hpp"

#include <cmath>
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
void checkPose(const Pose& p, const std::string& what) {
  if (!p.rotation().allFinite() || !p.translation().allFinite())
    throw std::invalid_argument("scenario: " + what + " is not finite");
}
}  // namespace

void Scenario::validate() const {
  camera.validate();
  if (!target) throw std::invalid_argument("scenario: no target");
  checkPositive(lambda, "lambda");
  // Upper bounds catch absurd values that would run for hours or exhaust
  // memory (each learning sample renders a view and stores its features).
  if (max_iterations < 1 || max_iterations > 1000000)
    throw std::invalid_argument("scenario: max_iterations must be in [1, 1000000]");
  if (samples < 7 || samples > 100000) throw std::invalid_argument("scenario: learning.samples must be in [7, 100000]");
  checkNonNegative(max_rotation_deg, "learning.max_rotation_deg");
  if (max_rotation_deg > 360) throw std::invalid_argument("scenario: learning.max_rotation_deg must be at most 360");
  checkNonNegative(max_translation_m, "learning.max_translation_m");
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
  c.samples = samples;
  c.max_rotation_rad = max_rotation_deg * kDegree;
  c.max_translation_m = max_translation_m;
  c.seed = seed;
  c.cache_dir = cache_dir;
  c.threads = threads;
  c.progress = progress;
  return c;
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
