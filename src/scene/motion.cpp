#include "invjac/scene/motion.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "invjac/core/angles.hpp"
#include "invjac/core/random.hpp"

namespace invjac {
namespace {

// A smooth, non-periodic signal in [-1, 1]: two sines of incommensurate
// random frequencies. Only low harmonics: the target must stay in view, so a
// fast sequence turns often, and higher harmonics would make it jerk.
struct SmoothSignal {
  double weight[2], omega[2], phase[2];

  static SmoothSignal random(Rng& rng) {
    SmoothSignal s{};
    const double lo[2] = {0.7, 1.3}, hi[2] = {1.2, 1.9}, w[2] = {1.0, 0.4};
    for (int j = 0; j < 2; ++j) {
      s.weight[j] = w[j] / 1.4;
      s.omega[j] = 2 * kPi * rng.uniform(lo[j], hi[j]) / 4.0;
      s.phase[j] = rng.uniform(0, 2 * kPi);
    }
    return s;
  }
  double operator()(double t) const { return weight[0] * std::sin(omega[0] * t + phase[0]) + weight[1] * std::sin(omega[1] * t + phase[1]); }
};

// The random path: pose as a function of the path parameter t.
struct Path {
  SmoothSignal sig[6];
  MotionSpec spec;
  double scale;  // shrinks every excursion when a path leaves the image
  double z0, fx, fy;

  Pose at(double t, double extra_x_px) const {
    const double cu = scale * spec.centre_range_px_x * sig[0](t) + extra_x_px;
    const double cv = scale * spec.centre_range_px_y * sig[1](t);
    const double z = z0 * (1 + scale * spec.depth_ratio * sig[2](t));
    const Eigen::Vector3d tilt(scale * spec.tilt_deg * kDegree * sig[3](t), scale * spec.tilt_deg * kDegree * sig[4](t), 0);
    const Eigen::Vector3d roll(0, 0, scale * spec.roll_deg * kDegree * sig[5](t));
    const Eigen::Matrix3d R = rotationExp(roll) * rotationExp(tilt);
    return Pose(R, Eigen::Vector3d(cu * z / fx, cv * z / fy, z));
  }
};

// Leave-view excursion (fraction of the way out) at frame k of n: out over
// [0.25, 0.40] of the sequence, away until 0.55, back by 0.70.
double exitProfile(int k, int n) {
  const double f = static_cast<double>(k) / (n - 1);
  auto smooth = [](double x) {
    x = std::clamp(x, 0.0, 1.0);
    return x * x * (3 - 2 * x);
  };
  return smooth((f - 0.25) / 0.15) - smooth((f - 0.55) / 0.15);
}

bool allInside(const PinholeCamera& cam, const Corners& c, double margin) {
  for (const auto& p : c)
    if (!cam.contains(p, margin)) return false;
  return true;
}

}  // namespace

MotionModel parseMotionModel(const std::string& name) {
  if (name == "slow") return MotionModel::Slow;
  if (name == "medium") return MotionModel::Medium;
  if (name == "fast") return MotionModel::Fast;
  if (name == "very-fast") return MotionModel::VeryFast;
  if (name == "leave-view") return MotionModel::LeaveView;
  throw std::invalid_argument("unknown motion model '" + name +
                              "' (expected slow, medium, fast, very-fast or leave-view)");
}

std::string motionModelName(MotionModel model) {
  switch (model) {
    case MotionModel::Slow: return "slow";
    case MotionModel::Medium: return "medium";
    case MotionModel::Fast: return "fast";
    case MotionModel::VeryFast: return "very-fast";
    case MotionModel::LeaveView: return "leave-view";
  }
  return "?";
}

MotionSpec motionSpec(MotionModel model) {
  switch (model) {
    case MotionModel::Slow: return {1, 3, 60, 40, 250, 0.10, 12, 15, false};
    case MotionModel::Medium: return {4, 10, 70, 45, 250, 0.12, 18, 25, false};
    case MotionModel::Fast: return {10, 20, 80, 45, 250, 0.12, 20, 35, false};
    case MotionModel::VeryFast: return {20, 35, 80, 45, 250, 0.12, 20, 60, false};
    case MotionModel::LeaveView: return {2, 5, 50, 30, 250, 0.08, 10, 15, true};
  }
  throw std::invalid_argument("motionSpec: bad model");
}

double cornerDistance(const Corners& a, const Corners& b) {
  double s = 0;
  for (std::size_t i = 0; i < 4; ++i) s += (a[i] - b[i]).squaredNorm();
  return std::sqrt(s / 4);
}

std::vector<Pose> generateTrajectory(const PinholeCamera& camera, const PlanarTarget& target, MotionModel model,
                                     int frames, std::uint64_t seed) {
  if (frames < 2) throw std::invalid_argument("generateTrajectory: need at least 2 frames, got " + std::to_string(frames));
  camera.validate();
  const MotionSpec spec = motionSpec(model);
  // Far enough out that the whole target clears the image's right edge.
  const double exit_px = camera.width * 0.5 + spec.target_px + spec.centre_range_px_x + 40;
  const double margin = 6;

  for (int attempt = 0; attempt < 60; ++attempt) {
    Rng rng = Rng::stream(seed, static_cast<std::uint64_t>(attempt));
    Path path{};
    for (auto& s : path.sig) s = SmoothSignal::random(rng);
    path.spec = spec;
    path.scale = std::max(0.3, 1.0 - 0.02 * attempt);
    path.z0 = camera.fx * target.widthMetres() / spec.target_px;
    path.fx = camera.fx;
    path.fy = camera.fy;
    // Speed per frame: a slow random wave through the model's range.
    const double speed_omega = 2 * kPi * rng.uniform(1.0, 2.0) / frames;
    const double speed_phase = rng.uniform(0, 2 * kPi);

    // Re-time the path: from each frame, walk the path in small steps until
    // the corners have moved by that frame's speed (chord, not arc length,
    // so the measured motion is the wanted one even where the path turns).
    auto cornersAt = [&](double t) { return projectCorners(camera, target, path.at(t, 0)); };
    const double dt = 5e-4;
    double t = 0;
    std::vector<double> times{0.0};
    long steps = 0;
    bool stuck = false;
    for (int k = 1; k < frames && !stuck; ++k) {
      const double goal = spec.min_px_per_frame + (spec.max_px_per_frame - spec.min_px_per_frame) *
                                                      (0.5 + 0.5 * std::sin(speed_omega * k + speed_phase));
      const Corners from = cornersAt(t);
      double before = 0;
      while (true) {
        const double d = cornerDistance(from, cornersAt(t + dt));
        if (d >= goal) {
          t += dt * (goal - before) / (d - before);
          times.push_back(t);
          break;
        }
        t += dt;
        before = d;
        if (++steps > 20000000L) {
          stuck = true;
          break;
        }
      }
    }
    if (stuck) continue;

    std::vector<Pose> poses;
    bool ok = true;
    for (int k = 0; k < frames && ok; ++k) {
      const double exit = spec.leaves_view ? exitProfile(k, frames) : 0.0;
      poses.push_back(path.at(times[static_cast<std::size_t>(k)], exit * exit_px));
      const Corners c = projectCorners(camera, target, poses.back());
      if (exit == 0.0) ok = allInside(camera, c, margin);
      if (exit == 1.0)
        for (const auto& p : c) ok = ok && p.x() > camera.width + margin;
    }
    if (ok) return poses;
  }
  throw std::runtime_error("generateTrajectory: found no trajectory keeping the target in view (image " +
                           std::to_string(camera.width) + "x" + std::to_string(camera.height) + " too small?)");
}

}  // namespace invjac
