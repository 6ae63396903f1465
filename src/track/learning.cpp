#include "invjac/track/learning.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "invjac/learn/learner.hpp"
#include "invjac/learn/missing_features.hpp"
#include "invjac/learn/sampler.hpp"

namespace invjac {

Eigen::Vector2i templateSizeFor(const Quad& c, int max_side) {
  double w = 0.5 * ((c[1] - c[0]).norm() + (c[2] - c[3]).norm());
  double h = 0.5 * ((c[3] - c[0]).norm() + (c[2] - c[1]).norm());
  const double scale = std::min(1.0, max_side / std::max(w, h));
  w = std::max(8.0, std::round(w * scale));
  h = std::max(8.0, std::round(h * scale));
  return {static_cast<int>(w), static_cast<int>(h)};
}

std::string initialCornersProblem(const Quad& corners, int image_width, int image_height) {
  const std::string p = quadProblem(corners, 64.0);
  if (!p.empty()) return "initial corners: " + p;
  for (std::size_t i = 0; i < 4; ++i) {
    const auto& q = corners[i];
    if (q.x() < -0.5 || q.y() < -0.5 || q.x() > image_width - 0.5 || q.y() > image_height - 0.5) {
      std::ostringstream os;
      os << "initial corners: corner " << i << " (" << q.x() << ", " << q.y() << ") lies outside the "
         << image_width << " x " << image_height << " image";
      return os.str();
    }
  }
  return "";
}

TrackerModel learnTrackerModel(const cv::Mat& frame, const Quad& corners, const LearnConfig& config_in) {
  const auto t0 = std::chrono::steady_clock::now();
  config_in.validate();
  if (frame.empty() || frame.channels() != 1) throw std::invalid_argument("tracker: expected a gray first frame");
  const std::string problem = initialCornersProblem(corners, frame.cols, frame.rows);
  if (!problem.empty()) throw std::invalid_argument(problem);

  TrackerModel model;
  model.config = config_in;
  if (model.config.template_width == 0 || model.config.template_height == 0) {
    const Eigen::Vector2i size = templateSizeFor(corners, config_in.max_template_side);
    model.config.template_width = size.x();
    model.config.template_height = size.y();
  }
  const LearnConfig& cfg = model.config;
  const auto warp = model.makeWarp();
  const WarpState ref = warp->fromCorners(corners);
  model.reference_pose = ref.cMo;

  if (cfg.layout == SampleLayout::Gradient)
    model.points = gradientPoints(rectifyTemplate(frame, ref.H, cfg.template_width, cfg.template_height), cfg.points);
  else
    model.points = gridPoints(cfg.template_width, cfg.template_height, cfg.points);
  const int m = static_cast<int>(model.points.size());
  const int n = warp->dimension();

  sampleWarped(frame, ref.H, model.points, model.reference_raw);
  model.reference = model.reference_raw;
  if (cfg.normalize) {
    if (!normalizeFeatures(model.reference))
      throw std::runtime_error("tracker: the template is textureless (constant gray level); nothing to track");
  } else if (normalizedCorrelation(model.reference, model.reference) == 0.0) {
    throw std::runtime_error("tracker: the template is textureless (constant gray level); nothing to track");
  }

  // x(dtheta): features of the first frame seen through the perturbed warp.
  const std::vector<Eigen::Vector2d>& pts = model.points;
  const bool normalize = cfg.normalize;
  const VectorFunction features = [&](const Eigen::VectorXd& dtheta) -> Eigen::VectorXd {
    Eigen::VectorXf x;
    sampleWarped(frame, warp->perturb(ref, dtheta).H, pts, x);
    if (normalize) normalizeFeatures(x);
    return x.cast<double>();
  };
  const Eigen::VectorXd x0 = model.reference.cast<double>();
  const int N = cfg.samples_per_level > 0 ? cfg.samples_per_level : 3 * m;

  for (std::size_t level = 0; level < cfg.ranges.size(); ++level) {
    // Redrawn while the perturbed template would fold (the tracker would
    // never be in such a state).
    const WarpModel* w = warp.get();
    const double fraction = cfg.ranges[level];
    FunctionSampler sampler(n, [w, ref, fraction](Rng& rng) {
      Eigen::VectorXd d;
      for (int attempt = 0;; ++attempt) {
        d = w->drawPerturbation(ref, fraction, rng);
        if (attempt >= 100 || isValidQuad(w->imageCorners(w->perturb(ref, d)), 1.0)) break;
      }
      return d;
    });
    const Eigen::MatrixXd dTheta = sampler.draw(N, cfg.seed * 1000003ULL + level);
    std::ostringstream label;
    label << "learning tracker level " << level + 1 << "/" << cfg.ranges.size();
    const Eigen::MatrixXd dX = featureDifferences(features, Eigen::VectorXd::Zero(n), x0, dTheta, cfg.threads,
                                                  cfg.progress, label.str());
    const double ridge = cfg.relative_ridge * dX.squaredNorm() / m;
    LearnDiagnostics diag;
    const Eigen::MatrixXd J = solveInverseJacobian(dTheta, dX, ridge, -1.0, LearnSolver::Gram, &diag);
    if (diag.rank < n) {
      std::ostringstream os;
      os << "tracker: the template has too little texture: dX has numerical rank " << diag.rank << " < " << n
         << " parameters at cascade level " << level + 1;
      throw std::runtime_error(os.str());
    }
    // Rank alone misses templates that only constrain some motions (a
    // single edge: interpolation keeps dX numerically full rank). Each
    // parameter must be predicted far better than by guessing zero (less so
    // for the pose, whose tilts and sideways shifts look alike in a narrow
    // field of view).
    const double min_explained = cfg.warp == WarpType::Homography ? 0.5 : 0.1;
    const Eigen::MatrixXd E = J * dX - dTheta;
    for (int i = 0; i < n; ++i) {
      const double explained = 1.0 - E.row(i).squaredNorm() / dTheta.row(i).squaredNorm();
      if (!(explained > min_explained)) {
        std::ostringstream os;
        os << "tracker: the template has too little texture: parameter " << i << " of the " << toString(cfg.warp)
           << " warp is not observable (the learned predictor explains " << std::lround(100 * std::max(0.0, explained))
           << " % of it at cascade level " << level + 1 << "; dX is effectively rank-deficient)";
        throw std::runtime_error(os.str());
      }
    }
    CascadeLevel lv;
    lv.range = cfg.ranges[level];
    lv.J = J.cast<float>();
    if (ridge > 0) lv.precision = ridgePrecision(dX, ridge).cast<float>();
    lv.rank = diag.rank;
    lv.train_residual = diag.train_residual;
    model.levels.push_back(std::move(lv));
  }
  model.learn_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return model;
}

}  // namespace invjac
