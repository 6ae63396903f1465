#include "invjac/track/overlay.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio/registry.hpp>
#include <stdexcept>
#include <vector>

#include "invjac/core/atomic_file.hpp"
#include "invjac/core/output_path.hpp"
#include "invjac/io/plot.hpp"

namespace invjac {

namespace fs = std::filesystem;

namespace {

std::string lowerExtension(const std::string& path) {
  std::string e = fs::path(path).extension().string();
  std::transform(e.begin(), e.end(), e.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return e;
}

// Fixed-point coordinates (4 fractional bits) keep sub-pixel positions visible.
constexpr int kShift = 4;
cv::Point fixedPoint(const Eigen::Vector2d& p) {
  return cv::Point(static_cast<int>(std::lround(p.x() * (1 << kShift))),
                   static_cast<int>(std::lround(p.y() * (1 << kShift))));
}

bool drawable(const Eigen::Vector2d& p) { return p.allFinite() && p.cwiseAbs().maxCoeff() < 1e5; }

// Through a lens with distortion, each edge is the image of a straight line
// of the ideal image: a polyline of points mapped through the lens.
void drawQuad(cv::Mat& img, const Corners& q, const cv::Scalar& colour, int thickness,
              const CalibratedCamera* lens = nullptr) {
  const bool bend = lens && lens->distorted();
  const Corners ideal = bend ? lens->undistort(q) : q;
  for (std::size_t i = 0; i < 4; ++i) {
    const int t = i == 0 ? thickness + 1 : thickness;
    const Eigen::Vector2d a = ideal[i], b = ideal[(i + 1) % 4];
    if (!bend || !a.allFinite() || !b.allFinite()) {
      if (drawable(q[i]) && drawable(q[(i + 1) % 4]))
        cv::line(img, fixedPoint(q[i]), fixedPoint(q[(i + 1) % 4]), colour, t, cv::LINE_AA, kShift);
      continue;
    }
    std::vector<cv::Point> line;
    for (int k = 0; k <= 16; ++k) {
      const Eigen::Vector2d p = lens->distort(a + (b - a) * (k / 16.0));
      if (drawable(p)) line.push_back(fixedPoint(p));
    }
    cv::polylines(img, line, false, colour, t, cv::LINE_AA, kShift);
  }
}

// The pose's axes from the target's centre, half its smaller side long.
void drawAxes(cv::Mat& img, const OverlayGeometry& g, const Pose& cMo) {
  const double l = 0.5 * std::min(g.width_m, g.height_m);
  const Eigen::Vector3d o = cMo * Eigen::Vector3d::Zero();
  if (!(o.z() > 0)) return;
  const Eigen::Vector2d po = g.camera.project(o);
  const cv::Scalar colours[3] = {cv::Scalar(0, 0, 255), cv::Scalar(0, 255, 0), cv::Scalar(255, 0, 0)};
  for (int a = 0; a < 3; ++a) {
    const Eigen::Vector3d e = cMo * (Eigen::Vector3d::Unit(a) * l);
    if (!(e.z() > 0)) continue;
    const Eigen::Vector2d pe = g.camera.project(e);
    if (drawable(po) && drawable(pe)) cv::line(img, fixedPoint(po), fixedPoint(pe), colours[a], 2, cv::LINE_AA, kShift);
  }
}

bool isFrameName(const fs::path& name) {
  const std::string stem = name.stem().string();
  return name.extension() == ".png" && !stem.empty() && stem.find_first_not_of("0123456789") == std::string::npos;
}

const std::vector<std::string> kVideoExtensions = {".mp4", ".avi", ".mkv", ".mov"};

// Marks a frame directory as this writer's: NNNN.png files are what a
// sequence's frames/ or a user's own frames hold too, so the names alone
// cannot say whose they are.
constexpr const char* kMarker = ".invjac-overlay";

}  // namespace

bool OverlayWriter::isVideoPath(const std::string& target) {
  const std::string e = lowerExtension(target);
  return std::find(kVideoExtensions.begin(), kVideoExtensions.end(), e) != kVideoExtensions.end();
}

void OverlayWriter::checkTarget(const std::string& option, const std::string& target) {
  if (target.empty()) throw std::invalid_argument(option + " \"\": empty path");
  std::error_code ec;
  const bool is_dir = fs::is_directory(target, ec);
  if (is_dir && isVideoPath(target))
    throw std::invalid_argument(option + " " + target + ": is a directory, but its extension names a video file");
  if (!is_dir && (isVideoPath(target) || !fs::path(target).extension().empty())) {
    checkOutputFile(option, target, kVideoExtensions);  // also names an unknown extension
    // The encoder seeks in its file: a FIFO would block it, a device take garbage.
    if (const std::string kind = nonRegularKind(target); !kind.empty())
      throw std::invalid_argument(option + " " + target + ": is " + kind + "; a video is written to a regular file");
    return;
  }
  checkOutputDirectory(option, target);
  if (!is_dir) return;
  const bool ours = fs::is_regular_file(fs::path(target) / kMarker, ec);
  for (const auto& e : fs::directory_iterator(target, ec)) {
    const fs::path name = e.path().filename();
    if (name == kMarker) continue;
    if (!e.is_regular_file() || !isFrameName(name))
      throw std::invalid_argument(option + " " + target + ": the directory holds '" + name.string() +
                                  "', which is not an overlay frame (NNNN.png); give an empty or new directory");
    if (!ours)
      throw std::invalid_argument(option + " " + target + ": the directory holds '" + name.string() +
                                  "', which invjac-track did not write (no " + kMarker +
                                  " beside it); give an empty or new directory");
  }
}

OverlayWriter::OverlayWriter(const std::string& target, double fps) : target_(target), fps_(fps) {
  video_ = isVideoPath(target);
  if (video_) {
    const fs::path parent = fs::path(target).parent_path();
    std::error_code ec;
    if (!parent.empty() && !fs::is_directory(parent, ec))
      throw std::runtime_error("overlay: the directory of " + target + " does not exist");
    file_ = std::make_unique<AtomicFile>(target);
  } else {
    createDirectories(target, "overlay directory");
    // The previous run's frames go (checkTarget made sure they are ours): a
    // shorter run must not leave its tail.
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(target, ec))
      if (e.is_regular_file() && isFrameName(e.path().filename())) fs::remove(e.path(), ec);
    writeTextAtomic((fs::path(target) / kMarker).string(), "frames written by invjac-track --overlay\n", false);
  }
}

OverlayWriter::~OverlayWriter() {
  if (writer_.isOpened()) writer_.release();
  // file_'s destructor removes an uncommitted temporary video.
}

void OverlayWriter::finish() {
  if (!video_ || !file_) return;
  if (writer_.isOpened()) writer_.release();
  file_->commit();
  file_.reset();
}

cv::Mat OverlayWriter::draw(const cv::Mat& gray, const TrackRow& row, const TrackRow* gt,
                            const OverlayGeometry* geometry) {
  cv::Mat bgr;
  cv::cvtColor(gray, bgr, cv::COLOR_GRAY2BGR);
  const CalibratedCamera* lens = geometry ? &geometry->camera : nullptr;
  if (gt) drawQuad(bgr, gt->corners, cv::Scalar(255, 80, 0), 1, lens);
  const cv::Scalar ok_colour(0, 220, 0), lost_colour(0, 0, 255), gt_colour(255, 80, 0);
  drawQuad(bgr, row.corners, row.ok ? ok_colour : lost_colour, 1, lens);
  if (geometry && row.cMo) drawAxes(bgr, *geometry, *row.cMo);
  // Legend, top left on a dark box: the frame and its status, then what the
  // colours mean (ok green, lost red, ground truth blue).
  const int lines = gt ? 3 : 2;
  cv::Mat box = bgr(cv::Rect(0, 0, std::min(bgr.cols, 150), std::min(bgr.rows, 10 + 16 * lines)));
  box *= 0.35;
  auto text = [&](const std::string& t, int line, const cv::Scalar& colour) {
    cv::putText(bgr, t, cv::Point(6, 18 + 16 * line), cv::FONT_HERSHEY_SIMPLEX, 0.45, colour, 1, cv::LINE_AA);
  };
  text("frame " + std::to_string(row.frame) + (row.ok ? "  ok" : "  LOST"), 0, row.ok ? ok_colour : lost_colour);
  text("green ok, red lost", 1, cv::Scalar(230, 230, 230));
  if (gt) text("blue ground truth", 2, gt_colour);
  return bgr;
}

void OverlayWriter::write(const cv::Mat& gray, const TrackRow& row, const TrackRow* gt) {
  const cv::Mat img = draw(gray, row, gt, geometry_ ? &*geometry_ : nullptr);
  if (video_) {
    if (!writer_.isOpened()) {
      const std::string e = lowerExtension(target_);
      const int fourcc = e == ".avi" ? cv::VideoWriter::fourcc('M', 'J', 'P', 'G') : cv::VideoWriter::fourcc('m', 'p', '4', 'v');
      // FFmpeg as for reading: other back-ends (GStreamer) print their own
      // errors on a failure, before ours.
      if (cv::videoio_registry::hasBackend(cv::CAP_FFMPEG))
        writer_.open(file_->tempPath(), cv::CAP_FFMPEG, fourcc, fps_, img.size(), true);
      else
        writer_.open(file_->tempPath(), fourcc, fps_, img.size(), true);
      if (!writer_.isOpened())
        throw std::runtime_error("overlay: cannot open video writer for " + target_ +
                                 " (codec unavailable?); give a directory to write PNG frames instead");
    }
    writer_.write(img);
    return;
  }
  char name[32];
  std::snprintf(name, sizeof name, "%04d.png", row.frame);
  const std::string path = (fs::path(target_) / name).string();
  saveImage(path, img, {}, false);  // per frame: checked writes, no fsync
}

}  // namespace invjac
