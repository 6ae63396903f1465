#include "invjac/track/run.hpp"

#include <algorithm>
#include <map>
#include <numeric>
#include <stdexcept>

#include "checkpoint.hpp"
#include "invjac/core/statistics.hpp"
#include "invjac/core/atomic_file.hpp"
#include "invjac/core/interrupt.hpp"
#include "invjac/core/progress.hpp"
#include "invjac/core/stopwatch.hpp"

namespace invjac {

std::size_t nextCheckpoint(std::size_t rows, int every) {
  if (every <= 0) return 0;
  return rows + std::max(static_cast<std::size_t>(every), rows / 10);
}

namespace {

// The pose of a row's corners, the latest pose before it breaking IPPE's ambiguity.
void addPose(const CornerPoseEstimator& pose, const std::vector<TrackRow>& rows, TrackRow& row) {
  const Pose* previous = nullptr;
  for (auto it = rows.rbegin(); it != rows.rend() && !previous; ++it)
    if (it->cMo) previous = &*it->cMo;
  if (const auto p = pose.estimate(row.corners, previous)) {
    row.cMo = p->cMo;
    row.reprojection_px = p->reprojection_px;
  }
}

// The statistics of the per-frame times and of the corner errors.
void summarize(const std::vector<double>& ms, TrackSummary& s) {
  if (!ms.empty()) {
    s.ms_per_frame_mean = std::accumulate(ms.begin(), ms.end(), 0.0) / static_cast<double>(ms.size());
    s.ms_per_frame_median = median(ms);
  }
  s.gt_frames = static_cast<int>(s.errors.size());
  if (s.errors.empty()) return;
  s.corner_error_mean_px = std::accumulate(s.errors.begin(), s.errors.end(), 0.0) / static_cast<double>(s.errors.size());
  s.corner_error_median_px = median(s.errors);
  s.corner_error_max_px = *std::max_element(s.errors.begin(), s.errors.end());
  s.share_under_5px = static_cast<double>(std::count_if(s.errors.begin(), s.errors.end(), [](double e) { return e < 5.0; })) /
                      static_cast<double>(s.errors.size());
}

}  // namespace

TrackSummary runTracking(FrameSource& source, FrameTracker& tracker, const Corners& init,
                         const std::vector<TrackRow>* gt, const TrackRunOptions& options,
                         std::vector<TrackRow>* rows_out) {
  // Ground truth in increasing frame order (what readCornerTrack reads) is
  // searched in place: a map of millions of rows would double its memory.
  std::map<int, const TrackRow*> gt_by_frame;
  const auto by_frame = [](const TrackRow& a, const TrackRow& b) { return a.frame < b.frame; };
  const bool gt_sorted = gt && std::is_sorted(gt->begin(), gt->end(), by_frame);
  if (gt && !gt_sorted)
    for (const TrackRow& r : *gt) gt_by_frame[r.frame] = &r;
  const auto gtRow = [&](int f) -> const TrackRow* {
    if (!gt) return nullptr;
    if (!gt_sorted) {
      const auto g = gt_by_frame.find(f);
      return g == gt_by_frame.end() ? nullptr : g->second;
    }
    TrackRow key;
    key.frame = f;
    const auto it = std::lower_bound(gt->begin(), gt->end(), key, by_frame);
    return it != gt->end() && it->frame == f ? &*it : nullptr;
  };

  TrackSummary s;
  s.method = tracker.method();
  s.has_gt = gt != nullptr;
  std::vector<TrackRow> rows;
  std::vector<double> ms;
  // A stream (stdout, a FIFO, a device) takes the track once, at the end:
  // checkpoints would write it several times over.
  const bool stream = !options.output.empty() && writesThrough(options.output);
  std::size_t checkpoint = stream ? 0 : nextCheckpoint(0, options.checkpoint_every);
  cv::Mat frame;
  // The frames to track: the source's count (image sequences; a video's
  // container count), else the ground truth's; unknown for a camera (0:
  // frames done only).
  std::size_t total = gt ? gt->size() : 0;
  if (source.frameCount() > 0) total = static_cast<std::size_t>(source.frameCount());
  if (options.max_frames > 0 && (total == 0 || total > static_cast<std::size_t>(options.max_frames)))
    total = total == 0 ? 0 : static_cast<std::size_t>(options.max_frames);
  Progress progress("tracking (" + tracker.method() + ")", total, options.progress);
  while (options.max_frames <= 0 || static_cast<int>(rows.size()) < options.max_frames) {
    if (interrupted()) {
      s.interrupted = true;
      break;
    }
    const FrameSource::Status status = source.next(frame);
    if (status == FrameSource::Status::End) break;
    TrackRow row;
    row.frame = source.index();
    if (status == FrameSource::Status::Unreadable) {
      // Keep the previous estimate; the tracker state is untouched. (The
      // first frame is never unreadable: FrameSource reads it at opening.)
      if (rows.empty()) throw std::runtime_error(source.unreadableReason());
      ++s.unreadable_frames;
      row.corners = rows.back().corners;
      row.ok = false;
    } else if (rows.empty()) {
      tracker.initialize(frame, init);
      s.learn_ms = tracker.initializeMs();
      row.corners = init;
      row.ok = true;
    } else {
      const Stopwatch watch;
      const TrackStep step = tracker.track(frame);
      ms.push_back(watch.ms());
      row.corners = step.corners;
      row.ok = step.ok();
    }
    if (!row.ok) {
      ++s.lost_frames;
      if (s.first_lost_frame < 0) s.first_lost_frame = row.frame;
    }
    if (options.pose) addPose(*options.pose, rows, row);
    const TrackRow* grow = gtRow(row.frame);
    if (grow) {
      s.errors.push_back(cornerError(row.corners, grow->corners));
      // A non-finite error (no estimate) on an ok row is a failure too; a
      // reference track that lost the frame (ok false) cannot judge it.
      if (row.ok && grow->ok && !(s.errors.back() <= kSilentFailurePx)) ++s.silent_failures;
    }
    rows.push_back(row);
    if (options.on_frame && status == FrameSource::Status::Frame) options.on_frame(frame, row, grow);
    if (!options.output.empty() && checkpoint > 0 && rows.size() >= checkpoint) {
      writeTrackCsv(options.output, rows);
      checkpoint = nextCheckpoint(rows.size(), options.checkpoint_every);
    }
    progress.tick();
  }
  progress.finish();
  // Interrupted before the first frame: no file rather than an empty track.
  if (!options.output.empty() && !rows.empty()) writeTrackCsv(options.output, rows);
  s.frames = static_cast<int>(rows.size());
  summarize(ms, s);
  if (rows_out) *rows_out = std::move(rows);
  return s;
}

}  // namespace invjac
