#pragma once
// ViSP's template trackers (vpTemplateTracker*) behind invjac's FrameTracker
// interface, so the tracking loop, the loss test and the statistics are the
// very ones invjac's hyperplane tracker goes through.
//
// Configuration follows ViSP's template-tracker tutorial: reference zone =
// two triangles (TL,TR,BR) and (TL,BR,BL) from the initial corners, sampling
// step 2x2, lambda 0.001, at most 200 iterations, pyramidal tracking on 2
// levels stopping at level 1 (half resolution). Warps: 8-DOF homography
// (vpTemplateTrackerWarpHomography); ESM needs an "ESM-compatible" warp, so
// it uses ViSP's SL(3) parametrisation of the same homography
// (vpTemplateTrackerWarpHomographySL3).
#include <memory>
#include <string>
#include <vector>

#include "invjac/track/baselines.hpp"

class vpTemplateTracker;
class vpTemplateTrackerWarp;

namespace invjac {

enum class VispTrackerKind { SsdInverseCompositional, SsdEsm, ZnccInverseCompositional };

// "visp-ssd-ic", "visp-ssd-esm", "visp-zncc-ic".
std::string toString(VispTrackerKind kind);
const std::vector<VispTrackerKind>& allVispTrackerKinds();

struct VispTrackerOptions {
  int sampling = 2;           // setSampling(s, s)
  double lambda = 0.001;      // setLambda
  int iteration_max = 200;    // setIterationMax
  int pyramid_levels = 2;     // setPyramidal(levels, stop_level)
  int pyramid_stop_level = 1;
};

class VispTemplateTracker : public TemplateBaseline {
 public:
  VispTemplateTracker(VispTrackerKind kind, const VispTrackerOptions& settings = {},
                      const BaselineOptions& options = {});
  ~VispTemplateTracker() override;

  std::string method() const override { return toString(kind_); }
  // Learns ViSP's reference zone on `frame` (plus the shared template and loss grid).
  void initialize(const cv::Mat& frame, const Corners& corners) override;
  // Starts ViSP from homography H (reference -> image) and runs track().
  Eigen::Matrix3d align(const cv::Mat& frame, const Eigen::Matrix3d& H, int* iterations) const override;

  // One ViSP alignment on `frame` starting from corners `start` (the
  // convergence study); returns the corners it ends at.
  Corners alignCorners(const cv::Mat& frame, const Corners& start, int* iterations = nullptr) const;

  // Builds ViSP's tracker again from the initial frame and corners. A
  // diverged track() leaves state behind in ViSP's tracker that changes the
  // outcome of later alignments from other starts (measured: the same 100
  // starts at sigma 30 px align 79 % of the time on a fresh tracker, 40 %
  // after the trials of smaller sigmas), so independent trials start fresh.
  void rebuild() const;
  void setRebuildOnRestart(bool on) { rebuild_on_restart_ = on; }

 private:
  void prepare() override {}
  // ViSP warp parameters whose warp sends the initial corners to `target`
  // (Gauss-Newton on the 4 corners, from the current parameters).
  std::vector<double> parametersFor(const Corners& target) const;
  Corners cornersFor(const std::vector<double>& p) const;

  VispTrackerKind kind_;
  VispTrackerOptions settings_;
  void build(const cv::Mat& frame, const Corners& corners) const;

  mutable std::unique_ptr<vpTemplateTrackerWarp> warp_;
  mutable std::unique_ptr<vpTemplateTracker> tracker_;
  cv::Mat initial_frame_;
  // Measured on datasets/very-fast: visp-ssd-ic loses 98 frames without the
  // rebuild, 51 with it (the rebuild's time counts in those frames' ms).
  bool rebuild_on_restart_ = true;
  Corners initial_{};
  // The parameters of the last alignment and the homography they give, so a
  // frame tracked from ViSP's own state continues it exactly.
  mutable std::vector<double> last_p_;
  mutable Eigen::Matrix3d last_H_ = Eigen::Matrix3d::Zero();
};

}  // namespace invjac
