#pragma once
// The tracking loop behind invjac-track and the dataset regression tests:
// frames from a FrameSource through a FrameTracker, per-frame timing of the
// tracking alone, optional comparison with ground truth, the track file kept
// valid on disk while running, and the summary statistics.
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "invjac/io/frame_source.hpp"
#include "invjac/track/track_file.hpp"
#include "invjac/track/frame_tracker.hpp"
#include "invjac/track/pose_from_corners.hpp"

namespace invjac {

// The corner error beyond which a frame reported ok is a silent failure.
inline constexpr double kSilentFailurePx = 5.0;

struct TrackRunOptions {
  std::string output;             // track CSV ("" : not written)
  // Rewrite the CSV (atomically) every this many frames, and once the track
  // is long every 10 % of its rows: 0 never. An output that is written
  // through (stdout, a FIFO, a device: writesThrough()) gets no checkpoint.
  int checkpoint_every = 100;
  int max_frames = 0;             // 0: all
  bool progress = true;
  // Pose track: every row with finite corners also gets the target's pose
  // from them (the previous pose breaks IPPE's ambiguity). Not owned.
  const CornerPoseEstimator* pose = nullptr;
  // Called for every frame after tracking (e.g. overlay): frame, row, gt row
  // or null. Not called for unreadable frames (there is no image to show).
  std::function<void(const cv::Mat&, const TrackRow&, const TrackRow*)> on_frame;
};

struct TrackSummary {
  std::string method;
  int frames = 0;
  int lost_frames = 0;
  int first_lost_frame = -1;  // -1: none
  int unreadable_frames = 0;  // corrupt images in the sequence, reported lost
  bool interrupted = false;   // stopped early by SIGINT/SIGTERM (core/interrupt.hpp)
  double learn_ms = 0;
  double ms_per_frame_mean = 0, ms_per_frame_median = 0;  // tracking alone, frames 1..
  bool has_gt = false;
  int gt_frames = 0;          // frames compared with ground truth
  double corner_error_mean_px = 0, corner_error_median_px = 0, corner_error_max_px = 0;
  double share_under_5px = 0;  // 0..1
  // Frames reported ok while more than kSilentFailurePx from the ground truth
  // (or from the reference track standing in for it): the failures a user
  // cannot see. Lost frames are not counted here, whatever their error.
  int silent_failures = 0;
  std::vector<double> errors;  // per compared frame
};

// Tracks every frame of `source`: frame 0 initialises the tracker at `init`
// (reported `ok` with these corners), the others go through track(). With a
// ground truth (rows matched by frame number), computes the corner errors;
// lost frames count with the corners they report. An unreadable frame in
// the middle (FrameSource::Status::Unreadable) is reported lost with the
// previous corners and tracking goes on with the next one. Stops early,
// writing the rows so far, when interrupted() turns true. Throws what the
// tracker or the source throws (the output then keeps its last checkpoint,
// if any: never a half-written file).
TrackSummary runTracking(FrameSource& source, FrameTracker& tracker, const Corners& init,
                         const std::vector<TrackRow>* ground_truth, const TrackRunOptions& options,
                         std::vector<TrackRow>* rows_out = nullptr);

}  // namespace invjac
