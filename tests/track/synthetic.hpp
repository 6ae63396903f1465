#pragma once
// Synthetic sequences for the tracker tests (single frames: track/synthetic_frame.hpp).
#include <cstdlib>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "invjac/scene/dataset.hpp"
#include "invjac/scene/target.hpp"
#include "invjac/track/homography.hpp"
#include "invjac/track/synthetic_frame.hpp"
#include "invjac/track/track_file.hpp"

namespace invjac::testing {

inline bool sanitized() { return std::getenv("INVJAC_SANITIZED") != nullptr; }

inline Corners offsetQuad(const Corners& q, const Eigen::Matrix<double, 8, 1>& d) {
  Corners out = q;
  for (std::size_t i = 0; i < 4; ++i) out[i] += d.segment<2>(static_cast<Eigen::Index>(2 * i));
  return out;
}

// One blurred disc on a flat face at the centre of exampleQuad(): a
// template that does not see itself turned about its centre.
inline cv::Mat discFrame() {
  Eigen::Vector2d c = Eigen::Vector2d::Zero();
  for (const Eigen::Vector2d& p : exampleQuad()) c += p / 4;
  cv::Mat f(480, 640, CV_8UC1, cv::Scalar(40));
  cv::circle(f, cv::Point(static_cast<int>(c.x()), static_cast<int>(c.y())), 40, cv::Scalar(220), cv::FILLED);
  cv::GaussianBlur(f, f, cv::Size(0, 0), 3.0);
  return f;
}

// A generated sequence in `dir` whose target leaves the image and comes back
// (the LeaveView motion, seed 2): what the loss and recovery tests track.
struct LeaveViewSequence {
  DatasetSummary made;
  std::vector<TrackRow> ground_truth;
};

inline LeaveViewSequence writeLeaveViewSequence(const std::string& dir) {
  DatasetOptions o;
  o.out_dir = dir;
  o.motion = MotionModel::LeaveView;
  o.frames = sanitized() ? 40 : 80;
  o.seed = 2;
  o.progress = false;
  o.threads = 2;
  LeaveViewSequence seq;
  seq.made = generateDataset(o);
  seq.ground_truth = readCornerTrack(dir + "/groundtruth.csv");
  return seq;
}

}  // namespace invjac::testing
