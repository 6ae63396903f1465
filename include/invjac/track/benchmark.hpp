#pragma once
// Planar-tracking benchmarks in their own formats (docs/design.md,
// "Benchmark formats"), and their scoring.
//
// - POT-210 (Liang, Wu, Ling, ICRA 2018): a sequence folder holding the
//   frames (directly or in frames/; the file number is the frame number,
//   from 1) and the annotation files whose names end in `gt_points.txt`
//   (row i = frame i+1: TL, TR, BR, BL as x y; a row of zeros is a frame
//   without annotation) and `flag.txt` (one integer per frame: 0 usable,
//   otherwise not scored; without a flag file every annotated frame is).
// - MTF / UCSB / TMT (Singh & Jagersand): a text file with the header
//   `frame ulx uly urx ury lrx lry llx lly` and one row per frame, its first
//   field the frame's file name (frame00001.jpg) or file number; the frames
//   lie in the folder named like the file without its extension, beside it,
//   else in the file's own folder (directly or in frames/).
//
// Scoring as those benchmarks do: the tracker starts from the first
// frame's annotation; e_AL is the RMS corner error (cornerError); a frame is
// scored when it is annotated and usable and is not the first; P@t is the
// share of scored frames with e_AL <= t, a lost frame counting as a failure.
#include <string>
#include <utility>
#include <vector>

#include "invjac/io/plot.hpp"
#include "invjac/track/track_file.hpp"

namespace invjac {

struct BenchmarkSequence {
  std::string name;    // the folder's (POT) or the annotation file's stem (MTF)
  std::string format;  // "pot" or "mtf"
  // FrameSource spec of the frames (an image pattern) and the number of the
  // first frame: FrameSource(frames, first_frame).
  std::string frames;
  int first_frame = 0;
  std::string frames_folder;              // the folder holding them
  std::vector<std::string> annotation_files;  // the files read
  Corners init{};                         // the first frame's annotation
  // The annotated frames that have an image, in frame order; ok: scored
  // (usable), false: flagged (kept for the record, never scored).
  std::vector<TrackRow> reference;
};

// Throw std::runtime_error naming the folder, file and row for what cannot
// be read: no annotation file or several, a row that is not 8 numbers
// (POT) or 9 fields (MTF), a flag that is not an integer, frames that
// cannot be found, a first frame without annotation. Annotation rows beyond
// the last frame on disk are dropped (an excerpt of a longer sequence).
BenchmarkSequence readPotSequence(const std::string& folder);
BenchmarkSequence readMtfSequence(const std::string& annotation_file);
// A directory: POT; a file: MTF.
BenchmarkSequence readBenchmarkSequence(const std::string& path);

// The reference of a part of the annotated target: `unit` is a
// quadrilateral in the target's unit square (the annotation's TL = (0,0),
// TR = (1,0), BR = (1,1), BL = (0,1)), mapped on every reference row through
// that row's homography. A degenerate annotation on a row that is not
// scored gives that row NaN corners; on a scored row it throws.
std::vector<TrackRow> partOfReference(const std::vector<TrackRow>& reference, const Corners& unit);

struct BenchmarkScore {
  int scored = 0;   // reference rows with ok, the track's first frame excepted
  int lost = 0;     // of them, reported lost (or missing from the track): failures
  int silent = 0;   // of them, reported ok while more than kSilentFailurePx off
  double p5 = 0, p15 = 0;  // precision at 5 and 15 px (0 when nothing is scored)
  // Mean e_AL of the scored frames reported ok (NaN when there is none):
  // how precise the reported track is; P@t says how much of it there is.
  double mean_px = 0;
  // e_AL per scored frame in frame order; +infinity for a lost or missing
  // frame (and for an ok frame without finite corners).
  std::vector<double> errors;
};

// Scores `track` (rows as runTracking writes them; its first row is the
// initialisation) against `reference`.
BenchmarkScore scoreTrack(const std::vector<TrackRow>& track, const std::vector<TrackRow>& reference);

// Share of `errors` at or below `threshold_px` (0 for no errors).
double precisionAt(const std::vector<double>& errors, double threshold_px);

// The benchmarks' precision plot: for each method (label, e_AL of its
// scored frames) the share of frames with e_AL <= t for t from 0 to
// max_px, one curve per method.
LinePlot precisionPlot(const std::vector<std::pair<std::string, std::vector<double>>>& methods,
                       const std::string& title, double max_px = 20);

}  // namespace invjac
