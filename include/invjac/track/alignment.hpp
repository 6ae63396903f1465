#pragma once
// The tracker's exact final alignment: inverse-compositional Gauss-Newton
// (Baker & Matthews, IJCV 2004) on the 8-DOF homography, with a gain and a
// bias, robust weights, on template points chosen where the gradient is,
// coarse to fine.
//
// The template T lives in reference coordinates, normalised to
// u = (r - c) / s (centre c, half the longer side s) so the 8 parameters are
// of comparable size. The steepest-descent images SD_k = dT/du dW/dp at
// p = 0 are computed once, on the template, when the aligner is built; every
// iteration then only samples the frame I at the current G (u -> image):
//
//   min_{dp, a, b} sum_k w_k (T_k + SD_k dp - a I(G u_k) - b)^2,
//   G <- G W(dp)^-1,
//
// W(p) = I + [p1 p2 p3; p4 p5 p6; p7 p8 0]. The problem is linear in
// (dp, a, b) jointly, so gain and bias are solved exactly at every
// iteration (a 10 x 10 system); only its last two rows depend on the frame.
// Weights: Huber on the residuals scaled by their MAD, then Tukey's
// biweight for the last iterations once the estimate has settled (an
// occluder then has no pull); points outside the frame have weight 0.
//
// Octaves: before the full-resolution points, the same problem on the
// template and on the frame's neighbourhood of the template halved by 2 x 2
// box averages (once per coarser octave), with a quarter of the points
// each. A blurred problem has fewer false minima and a wider basin, and the
// sharp template against a frame blurred by motion (hand-held video) is
// where Gauss-Newton on full resolution crawls: from 10 px off it took 24-35
// iterations on real footage, most of them along a plateau.
#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <vector>

namespace invjac {

struct AlignmentOptions {
  // Template points: the strongest-gradient ones of a regular grid of
  // points x candidates (even coverage of the edges; flat points carry no
  // geometry). 1600: on a weakly textured real template (mire-2) 400 points
  // end 3 px from the aligners using all pixels, 1600 within 0.25 px.
  // Candidates: 4 (the strongest quarter of a 6400-point grid) puts the
  // points on the edges' crests; with 2 (half of 3200) many are on their
  // flanks: photometric 0.029 px against 0.019, mire-2 0.18 px from ECC
  // against 0.13, at the same cost per frame.
  int points = 1600;
  int candidates = 4;
  // Octaves, the full resolution included (1: no coarse octave). Each
  // coarser one has a quarter of the points, at least min_octave_points.
  int octaves = 3;
  int min_octave_points = 100;
  int max_iterations = 15;   // per octave (2-5 from a cascade that converged)
  int huber_iterations = 3;     // then Tukey's biweight
  double huber_k = 2.0;         // robust sigmas
  double tukey_c = 4.685;       // robust sigmas
  double min_scale = 2.0;       // gray levels: the robust scale's floor (noise)
  // Stop when the corners move less (reference px). The update that falls
  // below it is applied, and Gauss-Newton shrinks the error several-fold per
  // iteration from there: 0.03 px ends as close as 0.01 did (very-fast
  // 0.017 px, photometric 0.019, mire-2 0.13 from ECC) an iteration sooner.
  double min_update_px = 0.03;
  // A coarse octave only has to bring the estimate into the next one's
  // basin: it stops when the corners move less than this (its own pixels).
  // A quarter of a pixel took an iteration more per octave for the same
  // final error (POT-210, the real-footage sweep, the bundled sequences).
  double coarse_update_px = 0.5;
  // Least squares must go downhill: a step that raises the cost is halved
  // up to this many times before the octave stops.
  int max_halvings = 2;
  double min_inside = 0.5;      // fewer points inside the frame: give up

  void validate() const;  // throws std::invalid_argument naming the bad field
};

class InverseCompositionalAligner {
 public:
  // The template is the width x height reference rectangle seen through H
  // (reference -> image) on `frame` (CV_8UC1 or CV_32FC1): its gradients
  // come from its rectified image, its gray levels straight from the frame
  // (resampling it twice would blur it against the frames it is matched
  // to). Throws std::invalid_argument for a template smaller than 8 x 8 or
  // without texture.
  InverseCompositionalAligner(const cv::Mat& frame, const Eigen::Matrix3d& H, int width, int height,
                              const AlignmentOptions& options = {});

  struct Result {
    Eigen::Matrix3d H = Eigen::Matrix3d::Identity();  // reference -> image
    int iterations = 0;
    bool converged = false;  // the last full-resolution update moved the corners by less than min_update_px
    double inside = 0;       // share of the points inside the frame at the end
    double gain = 1, bias = 0;
  };
  // Aligns from H (reference -> image) on `image` (CV_8UC1 or CV_32FC1).
  // Gives back the start when too few points are inside or the system is
  // singular.
  // robust: Huber then Tukey weights (occluders), on the full-resolution
  // points only; otherwise least squares, coarse to fine.
  Result align(const cv::Mat& image, const Eigen::Matrix3d& H, bool robust = true) const;

  // The full-resolution points (reference coordinates).
  const std::vector<Eigen::Vector2d>& points() const { return octaves_.back().set.points; }

  // How well the template's texture fixes its corners: the RMS change of
  // its gray levels, in units of their standard deviation, when the corners
  // move by 1 px RMS along the motion the texture constrains least (gain
  // and bias free). Near 0 some motion leaves the template unchanged (a
  // disc turned about its centre, a stripe slid along itself): no aligner
  // can find its corners along that motion. NaN: no texture at all.
  double weakestConstraint() const;

 private:
  using Matrix10d = Eigen::Matrix<double, 10, 10>;
  using Vector10d = Eigen::Matrix<double, 10, 1>;
  // Points with what least squares needs of them and does not depend on
  // the frame.
  struct PointSet {
    std::vector<Eigen::Vector2d> points;          // reference coordinates
    Eigen::VectorXf values;                        // T at the points
    Eigen::Matrix<float, Eigen::Dynamic, 8> sd;    // steepest-descent images
    // SD^T SD, SD^T 1, SD^T T, sum T.
    Eigen::Matrix<double, 8, 8> sd_gram;
    Eigen::Matrix<double, 8, 1> sd_sum, sd_t;
    double t_sum = 0;
    void precompute();
    // The least-squares cost per point with the best gain and bias for
    // the gray levels I sampled at the points (those `inside` the frame).
    double cost(const Eigen::VectorXf& I, const std::vector<char>& inside) const;
    // The upper triangle of the normal equations M z = g of
    // min sum w (T + [SD, -I, -1] z)^2, z = (dp, a, b), for the gray levels
    // I sampled at the points (`inside`: those in the frame, a share
    // `inside_share` of them). Least squares: w = 1 inside, 0 outside.
    void leastSquares(const Eigen::VectorXf& I, const std::vector<char>& inside, double inside_share, Matrix10d& M,
                      Vector10d& g) const;
    // Least squares with the mean of the template's and the frame's
    // steepest descent (ESM): dx, dy are d(I o G)/dr at the points, s and
    // N_inv the normalisation, gain the current one.
    void secondOrder(const Eigen::VectorXf& I, const Eigen::VectorXf& dx, const Eigen::VectorXf& dy,
                     const std::vector<char>& inside, double gain, double s, const Eigen::Matrix3d& N_inv, Matrix10d& M,
                     Vector10d& g) const;
    // Robust: weights from the residuals of the gain and bias given, Huber
    // or Tukey's biweight; w, e and scratch are work space.
    void robust(const Eigen::VectorXf& I, const std::vector<char>& inside, bool tukey, double gain, double bias,
                const AlignmentOptions& options, Eigen::VectorXf& w, Eigen::VectorXf& e, std::vector<float>& scratch,
                Matrix10d& M, Vector10d& g) const;
  };
  // One octave of the pyramid: its points, sampled on the frame's octave
  // image (factor 1: the frame itself).
  struct Octave {
    int factor = 1;
    PointSet set;
  };
  // Gauss-Newton iterations on one octave from H (in place); returns whether
  // the last update moved the corners by less than `stop_px`.
  bool iterate(const Octave& octave, const cv::Mat& image, const Eigen::Matrix3d& to_image, double stop_px,
               bool robust, Eigen::Matrix3d& H, Result& res) const;
  AlignmentOptions options_;
  std::vector<Octave> octaves_;  // coarsest first, full resolution last
  Eigen::Matrix3d N_, N_inv_;                       // reference -> normalised, and back
  double s_ = 1;                                    // normalised unit in reference px
  double width_ = 0, height_ = 0;                   // the template, reference px
};

}  // namespace invjac
