#include "cascade.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>

#include "sampling.hpp"

#include "invjac/core/statistics.hpp"
#include "invjac/learn/missing_features.hpp"
#include "invjac/track/features.hpp"

namespace invjac {

namespace {

// In index order: what presentResidual sums over the present samples when
// all are.
ReferenceSums referenceSums(const Eigen::VectorXf& reference) {
  ReferenceSums r;
  for (Eigen::Index k = 0; k < reference.size(); ++k) {
    const double f = static_cast<double>(reference(k));
    r.sum += f;
    r.squares += f * f;
  }
  return r;
}

// dx over the present samples (raw gray levels in r.raw); missing ones get 0.
void presentResidual(const TrackerModel& m, const ReferenceSums& all, SampleResidual& r) {
  const Eigen::Index n = r.raw.size();
  // Every sample present, as on most frames: the loops without a test per
  // sample, and the reference's sums known (the same sums, in the same order).
  const bool whole = std::memchr(r.present.data(), 0, r.present.size()) == nullptr;
  if (!m.config.normalize) {
    if (whole)
      r.dx = r.raw - m.reference;
    else
      for (Eigen::Index k = 0; k < n; ++k) r.dx(k) = r.present[static_cast<std::size_t>(k)] ? r.raw(k) - m.reference(k) : 0.0f;
    return;
  }
  // Map the present samples to the mean and spread the reference has on
  // them: with every sample present this is plain normalisation.
  double sc = 0, scc = 0, sr = 0, srr = 0;
  int count = 0;
  if (whole) {
    for (Eigen::Index k = 0; k < n; ++k) {
      const double c = static_cast<double>(r.raw(k));
      sc += c;
      scc += c * c;
    }
    sr = all.sum;
    srr = all.squares;
    count = static_cast<int>(n);
  } else {
    for (Eigen::Index k = 0; k < n; ++k) {
      if (!r.present[static_cast<std::size_t>(k)]) continue;
      const double c = static_cast<double>(r.raw(k)), f = static_cast<double>(m.reference(k));
      sc += c;
      scc += c * c;
      sr += f;
      srr += f * f;
      ++count;
    }
  }
  if (count == 0) {
    r.dx.setZero();
    return;
  }
  const double mc = sc / count, mr = sr / count;
  const double vc = std::max(0.0, scc / count - mc * mc), vr = std::max(0.0, srr / count - mr * mr);
  const double gain = vc > 1e-8 ? std::sqrt(vr / vc) : 0.0;
  if (whole)
    for (Eigen::Index k = 0; k < n; ++k)
      r.dx(k) = static_cast<float>(mr + gain * (static_cast<double>(r.raw(k)) - mc)) - m.reference(k);
  else
    for (Eigen::Index k = 0; k < n; ++k)
      r.dx(k) = r.present[static_cast<std::size_t>(k)]
                    ? static_cast<float>(mr + gain * (static_cast<double>(r.raw(k)) - mc)) - m.reference(k)
                    : 0.0f;
}

void listMissing(SampleResidual& r) {
  r.missing.clear();
  for (std::size_t k = 0; k < r.present.size(); ++k)
    if (!r.present[k]) r.missing.push_back(static_cast<int>(k));
}

}  // namespace

void Cascade::residual(const cv::Mat& frame, const WarpState& s, bool robust, SampleResidual& r) const {
  const TrackerModel& m = model_;
  sampleWarped(frame, s.H, m.points, r.raw, &r.inside);
  const std::size_t n = r.inside.size();
  r.present = r.inside;
  r.dx.resize(static_cast<Eigen::Index>(n));
  presentResidual(m, reference_sums_, r);
  if (robust) {
    // Occlusions and specularities show up as samples with residuals far
    // above the rest: beyond 3 robust standard deviations (MAD) they are left
    // out and the rest normalised again without them. A large occluder also
    // skews the normalisation itself, so this is repeated while it changes
    // the set (a few rounds).
    for (int round = 0; round < 4; ++round) {
      r.scratch.clear();
      for (std::size_t k = 0; k < n; ++k)
        if (r.present[k]) r.scratch.push_back(std::abs(r.dx(static_cast<Eigen::Index>(k))));
      if (r.scratch.size() < 16) break;
      const float limit = std::max(0.3f, 3.0f * kMadToSigma<float> * upperMedianOfNonNegative(r.scratch, r.median_scratch));
      bool changed = false;
      for (std::size_t k = 0; k < n; ++k)
        if (r.present[k] && std::abs(r.dx(static_cast<Eigen::Index>(k))) > limit) {
          r.present[k] = 0;
          changed = true;
        }
      if (!changed) break;
      presentResidual(m, reference_sums_, r);
    }
  }
  listMissing(r);
  // Missing samples count as much as a sample unrelated to the template
  // (the expected squared difference of two normalised values is 2), so a
  // state cannot look better by pushing samples out of the frame; a robust
  // pass also caps the present ones there.
  const double cap = 2.0;
  double cost = cap * static_cast<double>(r.missing.size());
  if (r.missing.empty() && !robust) {
    for (std::size_t k = 0; k < n; ++k) {
      const double e = static_cast<double>(r.dx(static_cast<Eigen::Index>(k)));
      cost += e * e;
    }
  } else {
    for (std::size_t k = 0; k < n; ++k) {
      if (!r.present[k]) continue;
      const double e = static_cast<double>(r.dx(static_cast<Eigen::Index>(k)));
      cost += robust ? std::min(e * e, cap) : e * e;
    }
  }
  r.cost = cost;
}

Cascade::Cascade(const TrackerModel& model, const WarpModel& warp, const CascadeOptions& options, bool aligned)
    : model_(model),
      warp_(warp),
      options_(options),
      aligned_(aligned),
      reference_(model.referenceState()),
      reference_sums_(referenceSums(model.reference)) {}

std::size_t Cascade::firstLevelWithin(double range) const {
  std::size_t l = 0;
  while (l + 1 < model_.levels.size() && model_.levels[l].range > range) ++l;
  return l;
}

Cascade::Pass Cascade::run(const cv::Mat& frame, const WarpState& start, bool robust, std::size_t first_level) const {
  const TrackerModel& m = model_;
  // Every iteration samples the frame anyway, so the pass keeps the state
  // that matched the template best and starts each level from it: a level
  // that extrapolates (a blurred frame, a start beyond its range) cannot
  // throw a good estimate away, and the finer levels carry on from the best.
  WarpState s = start, best = start;
  SampleResidual cur, next, best_r;
  residual(frame, s, robust, cur);
  best_r = cur;
  int count = 0;
  const std::size_t max_missing = m.points.size() / 2;
  const double size = std::max(warp_.width(), warp_.height());
  for (std::size_t l = first_level; l < m.levels.size(); ++l) {
    const CascadeLevel& level = m.levels[l];
    // A level's job is to bring the estimate well inside the next one's
    // range (the final alignment's, after the last); without the alignment
    // the last one iterates down to min_update_px.
    const double exit_px = l + 1 < m.levels.size() || aligned_
                               ? std::max(options_.min_update_px, options_.level_exit * level.range * size)
                               : options_.min_update_px;
    s = best;
    cur = best_r;
    MissingFeatureImputer imputer;
    for (int it = 0; it < options_.iterations; ++it) {
      // Predict from the present samples only (exactly the predictor learned
      // without the missing ones); past half missing the state is hopeless
      // anyway and the loss test will say so.
      if (!cur.missing.empty() && level.precision.size() > 0 && cur.missing.size() <= max_missing)
        imputer.fill(level.precision, cur.missing, cur.dx);
      const Eigen::VectorXd dtheta = (level.J * cur.dx).cast<double>();
      ++count;
      const double motion = warp_.cornerMotion(reference_, dtheta);
      // A correction this level would stop on is left to the next, finer
      // one, from the state already sampled: applying it would cost a
      // sampling of the frame and move the estimate by a coarse guess.
      if (l + 1 < m.levels.size() && motion < exit_px) break;
      WarpState moved;
      try {
        moved = warp_.correct(s, reference_, dtheta);
      } catch (const std::invalid_argument&) {
        break;  // a folded update: the level stops at its last usable state
      }
      if (!moved.H.allFinite()) break;
      s = moved;
      residual(frame, s, robust, next);
      std::swap(cur, next);
      if (cur.cost < best_r.cost) {
        best = s;
        best_r = cur;
      }
      if (motion < exit_px) break;
    }
  }
  return {best, count};
}

TemplateMatch matchSamples(const cv::Mat& frame, const Eigen::Matrix3d& H, const std::vector<Eigen::Vector2d>& points,
                           const Eigen::VectorXf& reference_raw, bool salient) {
  TemplateMatch mt;
  Eigen::VectorXf x;
  std::vector<char> in;
  mt.inside = sampleWarped(frame, H, points, x, &in);
  // Over the samples inside the frame only: the fill value outside would
  // weaken the correlation of a target partly out of view.
  Eigen::VectorXf a(x.size()), b(x.size());
  Eigen::Index n = 0;
  for (Eigen::Index k = 0; k < x.size(); ++k)
    if (in[static_cast<std::size_t>(k)]) {
      a(n) = x(k);
      b(n) = reference_raw(k);
      ++n;
    }
  a.conservativeResize(n);
  b.conservativeResize(n);
  mt.ncc = robustCorrelation(a, b, &mt.inliers, salient ? &mt.salient_inliers : nullptr);
  return mt;
}

TemplateMatch Cascade::match(const cv::Mat& frame, const WarpState& s) const {
  return matchSamples(frame, s.H, model_.points, model_.reference_raw);
}

}  // namespace invjac
