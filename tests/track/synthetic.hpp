#pragma once
// Synthetic frames for the tracker tests: the project texture pasted into a
// frame by a homography (OpenCV warpPerspective), so ground truth is exact.
#include <cstdlib>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "invjac/scene/dataset.hpp"
#include "invjac/scene/target.hpp"
#include "invjac/track/homography.hpp"
#include "invjac/track/track_file.hpp"

namespace invjac::testing {

inline bool sanitized() { return std::getenv("INVJAC_SANITIZED") != nullptr; }

// 640 x 480 frame with the builtin texture mapped onto quad `corners`.
inline cv::Mat frameWithTexture(const Corners& corners, int width = 640, int height = 480, int texture_size = 256) {
  static const cv::Mat texture = builtinTexture(texture_size);
  const Corners tex = rectangleQuad(texture.cols, texture.rows);
  // Texture pixel centres at integers: its outer edges are at -0.5 and W - 0.5.
  Corners tex_edges;
  for (std::size_t i = 0; i < 4; ++i) tex_edges[i] = tex[i] - Eigen::Vector2d(0.5, 0.5);
  const Eigen::Matrix3d H = homographyFromQuads(tex_edges, corners);
  cv::Mat Hcv(3, 3, CV_64F);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) Hcv.at<double>(r, c) = H(r, c);
  cv::Mat frame(height, width, CV_8UC1, cv::Scalar(90));
  cv::warpPerspective(texture, frame, Hcv, frame.size(), cv::INTER_LINEAR, cv::BORDER_TRANSPARENT);
  return frame;
}

inline Corners offsetQuad(const Corners& q, const Eigen::Matrix<double, 8, 1>& d) {
  Corners out = q;
  for (std::size_t i = 0; i < 4; ++i) out[i] += d.segment<2>(static_cast<Eigen::Index>(2 * i));
  return out;
}

inline Corners defaultQuad() {
  return {Eigen::Vector2d(220, 140), Eigen::Vector2d(420, 140), Eigen::Vector2d(420, 340), Eigen::Vector2d(220, 340)};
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
