#include "visp_tracker.hpp"

#include <Eigen/Dense>
#include <cmath>
#include <stdexcept>
#include <visp3/tt/vpTemplateTrackerSSDESM.h>
#include <visp3/tt/vpTemplateTrackerSSDInverseCompositional.h>
#include <visp3/tt/vpTemplateTrackerWarpHomography.h>
#include <visp3/tt/vpTemplateTrackerWarpHomographySL3.h>
#include <visp3/tt/vpTemplateTrackerZNCCInverseCompositional.h>
#include <visp3/tt/vpTemplateTrackerZone.h>

#include "invjac/core/stopwatch.hpp"
#include "visp_image.hpp"

namespace invjac {

std::string toString(VispTrackerKind kind) {
  switch (kind) {
    case VispTrackerKind::SsdInverseCompositional: return "visp-ssd-ic";
    case VispTrackerKind::SsdEsm: return "visp-ssd-esm";
    case VispTrackerKind::ZnccInverseCompositional: return "visp-zncc-ic";
  }
  return "visp";
}

const std::vector<VispTrackerKind>& allVispTrackerKinds() {
  static const std::vector<VispTrackerKind> kinds = {VispTrackerKind::SsdInverseCompositional, VispTrackerKind::SsdEsm,
                                                     VispTrackerKind::ZnccInverseCompositional};
  return kinds;
}

VispTemplateTracker::VispTemplateTracker(VispTrackerKind kind, const VispTrackerOptions& settings,
                                         const BaselineOptions& options)
    : TemplateBaseline(options), kind_(kind), settings_(settings) {}

VispTemplateTracker::~VispTemplateTracker() = default;

void VispTemplateTracker::build(const cv::Mat& frame, const Corners& corners) const {
  tracker_.reset();  // it refers to the warp: release it first
  if (kind_ == VispTrackerKind::SsdEsm)
    warp_ = std::make_unique<vpTemplateTrackerWarpHomographySL3>();
  else
    warp_ = std::make_unique<vpTemplateTrackerWarpHomography>();
  std::unique_ptr<vpTemplateTracker> t;
  if (kind_ == VispTrackerKind::SsdInverseCompositional)
    t = std::make_unique<vpTemplateTrackerSSDInverseCompositional>(warp_.get());
  else if (kind_ == VispTrackerKind::SsdEsm)
    t = std::make_unique<vpTemplateTrackerSSDESM>(warp_.get());
  else
    t = std::make_unique<vpTemplateTrackerZNCCInverseCompositional>(warp_.get());
  if (!t) throw std::logic_error(method() + ": no tracker");  // (tells the compiler t is set)
  t->setSampling(settings_.sampling, settings_.sampling);
  t->setLambda(settings_.lambda);
  t->setIterationMax(static_cast<unsigned>(settings_.iteration_max));
  t->setPyramidal(static_cast<unsigned>(settings_.pyramid_levels), static_cast<unsigned>(settings_.pyramid_stop_level));
  // vpImagePoint is (row, column) = (y, x).
  auto ip = [&](int k) {
    const Eigen::Vector2d& c = corners[static_cast<std::size_t>(k)];
    return vpImagePoint(c.y(), c.x());
  };
  vpTemplateTrackerZone zone;
  zone.add(vpTemplateTrackerTriangle(ip(0), ip(1), ip(2)));
  zone.add(vpTemplateTrackerTriangle(ip(0), ip(2), ip(3)));
  vpImage<unsigned char> I;
  toVispImage(frame, I);
  try {
    t->initFromZone(I, zone);
  } catch (const vpException& e) {
    throw std::runtime_error(method() + ": ViSP could not initialise on these corners: " + e.getMessage());
  }
  tracker_ = std::move(t);
  const vpColVector p = tracker_->getp();
  last_p_.assign(p.data, p.data + p.size());
}

void VispTemplateTracker::initialize(const cv::Mat& frame, const Corners& corners) {
  const Stopwatch watch;
  TemplateBaseline::initialize(frame, corners);  // validates the corners, builds the loss-test grid
  initial_ = corners;
  initial_frame_ = frame.clone();
  build(initial_frame_, initial_);
  last_H_ = H_;
  init_ms_ = watch.ms();
}

void VispTemplateTracker::rebuild() const {
  if (!tracker_) throw std::logic_error(method() + ": rebuild before initialize");
  build(initial_frame_, initial_);
}

Corners VispTemplateTracker::cornersFor(const std::vector<double>& pv) const {
  vpColVector p(static_cast<unsigned>(pv.size()));
  for (unsigned i = 0; i < p.size(); ++i) p[i] = pv[i];
  // ViSP's warps are stateful: coefficients (SL3) and the projective
  // denominator must be computed before warpX.
  warp_->computeCoeff(p);
  Corners out;
  for (std::size_t k = 0; k < 4; ++k) {
    vpColVector X1(2), X2(2);
    X1[0] = initial_[k].x();  // ViSP's warp points are (u, v) = (x, y)
    X1[1] = initial_[k].y();
    warp_->computeDenom(X1, p);
    warp_->warpX(X1, X2, p);
    out[k] = Eigen::Vector2d(X2[0], X2[1]);
  }
  return out;
}

std::vector<double> VispTemplateTracker::parametersFor(const Corners& target) const {
  auto residual = [&](const std::vector<double>& q) {
    const Corners c = cornersFor(q);
    Eigen::VectorXd r(8);
    for (std::size_t k = 0; k < 4; ++k) r.segment<2>(static_cast<Eigen::Index>(2 * k)) = c[k] - target[k];
    return r;
  };
  // Gauss-Newton with a forward-difference Jacobian, from the current
  // parameters and, failing that, from the identity warp (p = 0 for both warps).
  for (const bool from_current : {true, false}) {
    std::vector<double> p = from_current ? last_p_ : std::vector<double>(last_p_.size(), 0.0);
    const std::size_t n = p.size();
    Eigen::VectorXd r = residual(p);
    for (int it = 0; it < 50 && r.allFinite() && r.norm() > 1e-7; ++it) {
      Eigen::MatrixXd J(8, static_cast<Eigen::Index>(n));
      for (std::size_t i = 0; i < n; ++i) {
        std::vector<double> q = p;
        const double h = 1e-7 * (1.0 + std::abs(p[i]));
        q[i] += h;
        J.col(static_cast<Eigen::Index>(i)) = (residual(q) - r) / h;
      }
      const Eigen::VectorXd dp = J.colPivHouseholderQr().solve(-r);
      for (std::size_t i = 0; i < n; ++i) p[i] += dp(static_cast<Eigen::Index>(i));
      r = residual(p);
    }
    if (r.allFinite() && r.norm() < 1e-4) return p;
  }
  throw std::runtime_error("no ViSP warp parameters reach these corners");
}

Eigen::Matrix3d VispTemplateTracker::align(const cv::Mat& frame, const Eigen::Matrix3d& H, int* iterations) const {
  // Continue from ViSP's own parameters when the previous frame was
  // accepted; otherwise (restart after a lost frame) re-derive them.
  const bool continues = (H - last_H_).norm() <= 1e-9 * (1.0 + H.norm());
  // A restart follows a lost frame, i.e. a diverged alignment: start from a fresh tracker (see rebuild()).
  if (!continues && rebuild_on_restart_) rebuild();
  const Corners c = alignCorners(frame, continues ? corners(last_H_) : corners(H), iterations);
  last_H_ = homographyFor(c);
  return last_H_;
}

Corners VispTemplateTracker::alignCorners(const cv::Mat& frame, const Corners& start, int* iterations) const {
  if (!tracker_) throw std::logic_error(method() + ": align before initialize");
  const Corners current = cornersFor(last_p_);
  if (cornerError(current, start) > 1e-6) {
    last_p_ = parametersFor(start);
    vpColVector p(static_cast<unsigned>(last_p_.size()));
    for (unsigned i = 0; i < p.size(); ++i) p[i] = last_p_[i];
    tracker_->setp(p);
  }
  vpImage<unsigned char> I;
  toVispImage(frame, I);
  try {
    tracker_->track(I);
  } catch (const vpException& e) {
    throw std::runtime_error(std::string("ViSP track() failed: ") + e.getMessage());
  }
  const vpColVector p = tracker_->getp();
  last_p_.assign(p.data, p.data + p.size());
  if (iterations) *iterations = static_cast<int>(tracker_->getNbIteration());
  for (unsigned i = 0; i < p.size(); ++i)
    if (!std::isfinite(p[i])) throw std::runtime_error("ViSP returned non-finite warp parameters");
  return cornersFor(last_p_);
}

}  // namespace invjac
