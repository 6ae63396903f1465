#pragma once
// Control laws on gray levels: J⊕ on intensities (learned) and photometric
// servoing (Collewet, Marchand, Chaumette ICRA 2008).
//
// Both are a coarse-to-fine cascade of constant linear maps C_k on the
// features of stage k (gray levels of a smoothed view at fixed pixels):
//   d_k = C_k (x_k - x_k*)       estimate of the displacement log(cdMc)
// Stage k+1 takes over when d_k lies well inside its range, so coarse stages
// (strong smoothing, large range) bring the camera into the basin of the
// fine ones (little smoothing, small range, precise). The twist is
// -lambda d of the finest stage reached. For J⊕, C_k is learned from
// rendered views; for photometric servoing C_k = (H + mu diag H)⁻¹ L_Iᵀ with
// L_I from the desired view's gradients, so it gets exactly the same
// smoothing. An optional roll search first tries the grid rotated about the
// optical axis (the features of the camera rolled by that angle) and keeps
// the best match, which extends J⊕ to the paper's 160° and 180° rolls. It
// runs on the first stage, only when that stage's grid stays in the image
// at every roll (IntensityLayout::roll_disc), and under a roll hypothesis
// the cascade descends only through stages whose grids do.
#include <memory>
#include <vector>

#include "invjac/servo/displacement.hpp"
#include "invjac/servo/intensity_features.hpp"
#include "invjac/servo/intensity_learning.hpp"
#include "invjac/servo/law.hpp"

namespace invjac {

struct IntensityStageSpec {
  IntensityLayout layout;
  // Learning perturbations (J⊕) and the range used to switch stages.
  double max_rotation_deg = 10;
  double max_translation_m = 0.1;
  double max_roll_deg = 0;
  int samples = 2000;
  // Tikhonov term relative to the mean squared feature difference (J⊕).
  double ridge = 1e-3;
};

struct IntensityLawOptions {
  int downscale = 2;                        // working camera = scenario camera / downscale
  std::vector<IntensityStageSpec> stages;   // coarse to fine
  int roll_hypotheses = 24;                 // grid rotations tried (<= 1: no roll search)
  // A rolled hypothesis replaces the unrolled grid only when its squared
  // residual is below this share of the unrolled one: under large tilts a
  // wrong roll can match slightly better, and the J⊕ stages handle moderate
  // rolls themselves.
  double roll_preference = 0.3;
  double switch_margin = 0.5;               // next stage when |d| < margin * its range
  // With the roll search: the camera turned about its centre by pans that
  // shift the image by these shares of the visible target's half-size (8
  // directions each, with every roll), for targets off the image centre.
  std::vector<double> pan_shifts = {0.5, 1.0, 1.5};
  // Far from the goal (the coarse estimate beyond the next stage's range)
  // and when the coarse grid holds the whole target: up to this many
  // re-reads of the coarse grid through the plane's homography for the
  // pose estimated so far, each kept only if it lowers the coarse residual;
  // the cascade then reads every stage there (docs/servo.md, "Refining far
  // from the goal"). 4: on five scenes it was not chosen on, of 2,200
  // paired study starts 40 converged only with it, 25 only without.
  int far_refinements = 4;
  double mu = 1e-4;                         // photometric: Levenberg-Marquardt damping
  DisplacementDistribution::Shape shape = DisplacementDistribution::Shape::Ball;
  DisplacementDistribution::Centre centre = DisplacementDistribution::Centre::Target;
  // How J⊕ stages are learned (docs/servo.md, "Learning time"): features
  // from the point sampler and the single-precision normal equations, or
  // (the reference) full rendered views and the SVD.
  IntensityLearningRender learning_render = IntensityLearningRender::Points;
  LearnSolver learning_solver = LearnSolver::NormalEquationsFloat;
  std::string describe() const;
};

// The cascade docs/servo.md measured on the paper's scene (3 stages on a
// 320x240 working view; the coarse grid rolled by the roll search stays in
// the image).
IntensityLawOptions defaultIntensityOptions();

// The perturbations stage `s` of the cascade is learned on, for a target at
// `depth` metres (the bench profiles the same draws the law learns on).
DisplacementDistribution stageDistribution(const IntensityLawOptions& o, const IntensityStageSpec& s, double depth);
// The same cascade for the context's scene: translation ranges times
// SceneScale::translationFactor(true), blur times SceneScale::pixelFactor of
// the working camera; then context.intensity's settings (a "stages" list
// replaces the cascade, each unset field taking the scaled default of its
// index, the finest beyond the third).
IntensityLawOptions intensityOptionsFor(const ServoContext& context);

class IntensityCascadeLaw : public ServoLaw {
 public:
  struct Stage {
    std::shared_ptr<const IntensityFeatures> features;
    std::shared_ptr<const Eigen::MatrixXd> C;  // 6 x m
    Eigen::VectorXd x_star;
    double max_rotation_rad = 0, max_translation_m = 0;
  };
  IntensityCascadeLaw(std::string name, const ServoContext& context, const IntensityLawOptions& options,
                      std::vector<Stage> stages, double learn_ms);

  std::string name() const override { return name_; }
  const PinholeCamera* viewCamera() const override { return &camera_; }
  Eigen::VectorXd features(const Observation& obs) override;
  Vector6d control(const Eigen::VectorXd& x, const Observation& obs) override;
  double featureError() const override { return error_; }
  std::unique_ptr<ServoLaw> clone() const override { return std::make_unique<IntensityCascadeLaw>(*this); }
  double learnMilliseconds() const override { return learn_ms_; }
  void reset() override { roll_ = 0, predicted_roll_ = 0, panned_ = false, refined_ = false; }
  void setGoalView(const cv::Mat& view) override;

  const std::vector<Stage>& stages() const { return stages_; }
  int lastStage() const { return last_stage_; }   // stage used by the last control()
  double lastRoll() const { return roll_; }       // roll hypothesis of the last features()
  bool lastPanned() const { return panned_; }     // whether a pan hypothesis was in charge
  std::size_t panHypotheses() const { return turns_.size(); }  // pan x roll turns searched
  // The turn (cMv) of the virtual camera the last features() were read for.
  Eigen::Matrix3d turn() const;

 private:
  std::string name_;
  PinholeCamera camera_;
  double lambda_, margin_, depth_;
  int roll_hypotheses_;
  int far_refinements_;
  double roll_preference_;
  std::vector<Stage> stages_;
  double learn_ms_;
  double roll_ = 0, error_ = 0;
  // A pan hypothesis: the camera turned by `pan` about its centre after a
  // roll of `roll` hypothesis steps.
  struct Turn {
    Eigen::Matrix3d pan;
    int roll;
  };
  // The goal view read through a turn matching better than this share of
  // the median turn's residual is a twin of the goal: that turn is left out.
  static constexpr double kTwinShare = 0.2;
  Eigen::Matrix3d turnOf(const Turn& t) const;
  std::vector<Turn> turns_;
  Eigen::Matrix3d pan_ = Eigen::Matrix3d::Identity();
  bool panned_ = false;
  // The goal's plane in the desired camera frame (n . X = plane_d_), and
  // the far refinement's estimate when it moved (the grids are then read
  // through refined_warp_ = warpOf(refined_cdMc_)).
  Eigen::Vector3d plane_n_ = Eigen::Vector3d::UnitZ();
  double plane_d_ = 1.0;
  bool refined_ = false;
  Pose refined_cdMc_;
  Eigen::Matrix3d refined_warp_ = Eigen::Matrix3d::Identity();
  // The homography (normalized coordinates) taking the goal's rays of the
  // target's plane to those of a camera at cdMc.
  Eigen::Matrix3d warpOf(const Pose& cdMc) const;
  void refineFar(const std::vector<cv::Mat>& smoothed);
  std::vector<bool> complete_;  // per stage: the turned grid read every sample
  // The roll the camera is expected to have at the next features(): the
  // last estimate moved by the commanded twist. The roll search keeps the
  // hypothesis nearest to it unless another matches far better.
  double predicted_roll_ = 0;
  bool track_roll_ = false;  // off on textures with a roll symmetry
  int last_stage_ = 0;
};

// J⊕ on intensities: learns (or loads from context.cache_dir) one J⊕ per stage.
std::unique_ptr<IntensityCascadeLaw> makeJPlusIntensityLaw(const ServoContext& context,
                                                           const IntensityLawOptions& options);
// Photometric servoing with the same stages (roll search off unless options ask for it).
std::unique_ptr<IntensityCascadeLaw> makePhotometricLaw(const ServoContext& context,
                                                        const IntensityLawOptions& options);

// m x 6 luminance interaction matrix of features f at the desired pose, from
// the gradients of the smoothed desired view (depths from the target plane).
Eigen::MatrixXd luminanceInteractionMatrix(const IntensityFeatures& f, const cv::Mat& smoothed_desired,
                                           const Pose& desired_cMo);

// Rotation angle and orbit translation of a displacement cdMc, in the terms
// of DisplacementDistribution::Centre::Target with centre depth `depth`.
void displacementSize(const Pose& cdMc, double depth, double* rotation_rad, double* translation_m);

}  // namespace invjac
