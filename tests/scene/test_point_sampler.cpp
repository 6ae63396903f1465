// The point sampler against the full path it stands in for: render the whole
// view, GaussianBlur it, read it bilinearly at the sample points.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "invjac/core/angles.hpp"
#include "invjac/core/random.hpp"
#include "invjac/scene/point_sampler.hpp"
#include "invjac/scene/view.hpp"

namespace invjac {
namespace {

struct Agreement {
  double rms = 0;        // RMS of fast - full over all points and poses
  double signal = 0;     // RMS of full(pose) - full(goal): what the features vary by
  double worst = 0;      // largest |fast - full|
  double rms_change = 0; // RMS of (fast(pose) - fast(goal)) - (full(pose) - full(goal)): what learning sees
};

// Grid of points over the central part of the target in the goal view,
// at least `margin` pixels inside the image.
std::vector<Eigen::Vector2d> gridPoints(const PinholeCamera& cam, const PlanarTarget& target, const Pose& goal,
                                        int n, double margin) {
  std::vector<Eigen::Vector2d> pts;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      const double u = -0.45 + 0.9 * (j + 0.5) / n, v = -0.45 + 0.9 * (i + 0.5) / n;
      const Eigen::Vector2d p =
          cam.project(goal * Eigen::Vector3d(u * target.widthMetres(), v * target.heightMetres(), 0));
      if (cam.contains(p, margin)) pts.push_back(p);
    }
  return pts;
}

Agreement compare(const PinholeCamera& cam, const PlanarTarget& target, const Pose& goal, double sigma,
                  double max_rot_deg, double max_trans_m, int poses, bool continuous, double margin = -1,
                  bool model_border = true) {
  RenderOptions ro;
  ro.continuous_filter = continuous;
  const ViewRenderer renderer(cam, target, ro);
  const std::vector<Eigen::Vector2d> pts = gridPoints(cam, target, goal, 20, margin < 0 ? 2.5 * sigma + 2 : margin);
  double min_tex = 1e300;
  for (const auto& p : pts) min_tex = std::min(min_tex, SmoothedPointSampler::textureSigma(cam, target, goal, p, sigma));
  const SmoothedPointSampler sampler(cam, target, 128.0f, 0.5 * min_tex, model_border);
  auto full = [&](const Pose& cMo) {
    cv::Mat v = renderer.renderFloat(cMo), s;
    if (sigma > 0) cv::GaussianBlur(v, s, cv::Size(0, 0), sigma, sigma, cv::BORDER_REPLICATE);
    else s = v;
    Eigen::VectorXf out;
    sampleBilinear(s, pts, out);
    return out;
  };
  const Eigen::VectorXf x0 = full(goal);
  Eigen::VectorXf s0;
  sampler.sample(goal, pts, sigma, s0);
  double sc = 0;
  Rng rng(11);
  Agreement a;
  double se = 0, ss = 0;
  long n = 0;
  for (int k = 0; k < poses; ++k) {
    const Eigen::Vector3d w(rng.normal(), rng.normal(), rng.normal());
    const Eigen::Vector3d t(rng.normal(), rng.normal(), rng.normal());
    const double fr = rng.uniform(), ft = rng.uniform();
    // Orbit about the target centre (as the learning perturbations do).
    const Eigen::Matrix3d R = rotationExp(w.normalized() * fr * max_rot_deg * kDegree);
    const Eigen::Vector3d c(0, 0, goal.translation().z());
    const Pose cdMc(R, c - R * c + t.normalized() * ft * max_trans_m);
    const Pose cMo = cdMc.inverse() * goal;
    const Eigen::VectorXf f = full(cMo);
    Eigen::VectorXf s;
    sampler.sample(cMo, pts, sigma, s);
    se += double((s - f).squaredNorm());
    sc += double(((s - s0) - (f - x0)).squaredNorm());
    ss += double((f - x0).squaredNorm());
    a.worst = std::max(a.worst, double((s - f).cwiseAbs().maxCoeff()));
    n += f.size();
  }
  a.rms = std::sqrt(se / n);
  a.rms_change = std::sqrt(sc / n);
  a.signal = std::sqrt(ss / n);
  return a;
}

struct SamplerCase {
  const char* name;
  const char* texture;  // under datasets/servo-heldout, or nullptr: builtin
  double tolerance;     // on the RMS differences over the RMS feature change
  PinholeCamera cam;
  double width_m, height_m;
  Pose goal;
  double sigma, rot_deg, trans_m;
};

TEST(SmoothedPointSampler, AgreesWithRenderBlurAndBilinearRead) {
  const Pose paper = Pose::fromThetaU({0, 0, 3}, {0, 0, 0});
  const Pose close = Pose::fromThetaU({0, 0, 1}, {0, 0, 0});
  const Pose tilted = Pose::fromThetaU({0, 0, 1.5}, {30 * kDegree, 0, 0});
  const PinholeCamera half(250, 250, 159.5, 119.5, 320, 240);
  const PinholeCamera klimt(435, 435, 79.75, 59.75, 160, 120);
  const PinholeCamera wide(160, 160, 159.5, 119.5, 320, 240);
  const std::vector<SamplerCase> cases = {
      {"paper sigma 8", nullptr, 0.05, half, 1, 1, paper, 8, 40, 0.4},
      {"paper sigma 2", nullptr, 0.05, half, 1, 1, paper, 2, 5, 0.05},
      {"close fills view sigma 2", nullptr, 0.05, klimt, 0.6, 0.43, close, 2, 5, 0.02},
      {"tilted 30 sigma 8", nullptr, 0.05, half, 1, 1, tilted, 8, 40, 0.2},
      {"klimt fills view sigma 2", "klimt.jpg", 0.05, klimt, 0.6, 0.43, close, 2, 5, 0.02},
      {"solvay tilted 30 sigma 4", "solvay.jpg", 0.05, half, 0.6, 0.4125, tilted, 4, 15, 0.08},
      // Thin strokes minified 6x: the renderer's mip-map filter is far from a
      // Gaussian there and aliases (and without the continuous filter its tap
      // count also jumps at fronto-parallel views); the sampler is alias-free
      // (measured 11-13 %, 13-15 % with the legacy filter: docs/servo.md).
      {"text wide view sigma 2", "text.png", 0.2, wide, 0.8, 0.6, Pose::fromThetaU({0, 0, 1.5}, {0, 0, 0}), 2, 5, 0.05},
      {"dots sigma 8", "dots.png", 0.05, half, 1, 1, paper, 8, 40, 0.4},
  };
  for (const SamplerCase& c : cases) {
    const PlanarTarget target =
        c.texture ? PlanarTarget::fromImageFile(std::string(INVJAC_SOURCE_DIR) + "/datasets/servo-heldout/" + c.texture,
                                                c.width_m, c.height_m)
                  : PlanarTarget::builtin(c.width_m, c.height_m);
    // The servo's renderer (continuous filter), which learning stands in for.
    const Agreement a = compare(c.cam, target, c.goal, c.sigma, c.rot_deg, c.trans_m, 8, true);
    std::printf("%-28s rms %.3f  signal %.2f  ratio %.4f  worst %.2f  change ratio %.4f\n", c.name, a.rms, a.signal,
                a.rms / a.signal, a.worst, a.rms_change / a.signal);
    // Measured (continuous filter): ratios 0.009-0.028 (changes 0.021-0.039),
    // worst 0.9-4.4 gray levels, except on text (0.11 / 0.13 / 14).
    EXPECT_LT(a.rms / a.signal, c.tolerance) << c.name;
    EXPECT_LT(a.rms_change / a.signal, c.tolerance) << c.name;
    EXPECT_LT(a.worst, c.tolerance == 0.05 ? 8.0 : 25.0) << c.name;
    EXPECT_GT(a.signal, 5.0) << c.name;  // the poses do change the features
  }
}

// Samples up to 1 px from the image border, as the servo's grids have on a
// target that fills the view: GaussianBlur repeats the edge pixels there
// (BORDER_REPLICATE), which the sampler models as tails of the kernel moved
// onto the edge pixel.
struct BorderCase {
  const char* name;
  const char* texture;
  double sigma, rot_deg, trans_m;
};

TEST(SmoothedPointSampler, ModelsTheImageBorder) {
  const PinholeCamera klimt(435, 435, 79.75, 59.75, 160, 120);
  const Pose close = Pose::fromThetaU({0, 0, 1}, {0, 0, 0});
  const Pose tilted = Pose::fromThetaU({0, 0, 1}, {0, 30 * kDegree, 0});
  // Klimt's scene-scaled stages (sigma 13 / 6.6 / 3.3 px, docs/servo.md).
  const std::vector<BorderCase> cases = {{"klimt sigma 13", "klimt.jpg", 13, 40, 0.127},
                                         {"klimt sigma 6.6", "klimt.jpg", 6.6, 15, 0.048},
                                         {"klimt sigma 3.3", "klimt.jpg", 3.3, 5, 0.016},
                                         {"solvay sigma 6.6", "solvay.jpg", 6.6, 15, 0.048}};
  for (const BorderCase& c : cases) {
    const PlanarTarget target = PlanarTarget::fromImageFile(
        std::string(INVJAC_SOURCE_DIR) + "/datasets/servo-heldout/" + c.texture, 0.6, 0.43);
    for (int oblique = 0; oblique < 2; ++oblique) {
      const Pose& goal = oblique ? tilted : close;
      const Agreement with = compare(klimt, target, goal, c.sigma, c.rot_deg, c.trans_m, 8, true, 1.0, true);
      const Agreement without = compare(klimt, target, goal, c.sigma, c.rot_deg, c.trans_m, 8, true, 1.0, false);
      const Agreement inner = compare(klimt, target, goal, c.sigma, c.rot_deg, c.trans_m, 8, true, -1, true);
      std::printf("%-18s %s  change ratio: border model %.4f, without %.4f, %.1f px inside %.4f; worst %.2f / %.2f\n",
                  c.name, oblique ? "tilted" : "fronto", with.rms_change / with.signal,
                  without.rms_change / without.signal, 2.5 * c.sigma + 2, inner.rms_change / inner.signal, with.worst,
                  without.worst);
      EXPECT_GT(with.signal, 5.0) << c.name;
      EXPECT_LT(with.rms_change / with.signal, 0.07) << c.name;
      EXPECT_LT(with.rms / with.signal, 0.07) << c.name;
      // With the border samples the ratio stays within 3.5x the interior
      // samples' (measured 1.0-3.1x; without the model 1.1-7.9x)...
      EXPECT_LT(with.rms_change / with.signal, 3.5 * inner.rms_change / inner.signal) << c.name;
      // ...and the model is what brings them there where the blur reaches far
      // past the edge (at sigma 3.3 the interior's own 6-7 % dominates).
      if (c.sigma > 6) {
        EXPECT_LT(with.rms_change, 0.6 * without.rms_change) << c.name;
      }
    }
  }
}

}  // namespace
}  // namespace invjac
