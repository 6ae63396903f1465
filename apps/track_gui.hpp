#pragma once
// invjac-track's windows (OpenCV highgui): --select picks the target's
// corners on the first frame with the mouse, --show watches the track live.
// Both need a display; without one they fail with a clear message before
// any work starts.
#include <opencv2/highgui.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <vector>

#include "invjac/track/homography.hpp"
#include "invjac/track/overlay.hpp"

namespace invjac::gui {

// Throws std::runtime_error naming `option` when no window can be opened.
inline void requireDisplay(const std::string& option) {
  const char* x = std::getenv("DISPLAY");
  const char* w = std::getenv("WAYLAND_DISPLAY");
  if ((!x || !*x) && (!w || !*w))
    throw std::runtime_error(option + " needs a display to open a window (DISPLAY is not set); " +
                             (option == "--select" ? "give the corners with --init or --init-file instead, or "
                                                   : "leave it out (--overlay writes the same drawing), or ") +
                             "run under a virtual display (xvfb-run)");
}

inline void openWindow(const std::string& name, const std::string& option) {
  requireDisplay(option);
  try {
    // No toolbar or status bar (Qt builds): the window is the image, pixel for pixel.
    cv::namedWindow(name, cv::WINDOW_AUTOSIZE | cv::WINDOW_GUI_NORMAL);
  } catch (const cv::Exception& e) {
    throw std::runtime_error(option + ": cannot open a window (" + e.err + ")");
  }
}

// The font scale at which `text` fits `width` pixels (0.5 at most, 0.3 at least).
inline double fittingScale(const std::string& text, int width) {
  int baseline = 0;
  const int w = cv::getTextSize(text, cv::FONT_HERSHEY_SIMPLEX, 0.5, 1, &baseline).width;
  return w <= width ? 0.5 : std::max(0.3, 0.5 * width / w);
}

// Lines of at most `width` pixels at `scale`, broken at blanks.
inline std::vector<std::string> wrapText(const std::string& text, int width, double scale) {
  std::vector<std::string> lines;
  std::string line, word;
  int baseline = 0;
  const auto fits = [&](const std::string& t) {
    return cv::getTextSize(t, cv::FONT_HERSHEY_SIMPLEX, scale, 1, &baseline).width <= width;
  };
  std::size_t i = 0;
  while (i <= text.size()) {
    const std::size_t j = std::min(text.find(' ', i), text.size());
    word = text.substr(i, j - i);
    i = j + 1;
    if (word.empty()) continue;
    const std::string longer = line.empty() ? word : line + " " + word;
    if (!line.empty() && !fits(longer)) {
      lines.push_back(line);
      line = word;
    } else {
      line = longer;
    }
  }
  if (!line.empty()) lines.push_back(line);
  return lines;
}

// Text in the window, shrunk and wrapped to fit its width (384 px wide
// frames too); `y` is the first line's baseline, `up` stacks the lines
// upwards from it (the bottom status). Returns the y after the last line.
inline int putLine(cv::Mat& img, const std::string& text, int y, const cv::Scalar& colour, bool up = false) {
  const int width = img.cols - 16;
  const double scale = fittingScale(text, width);
  const std::vector<std::string> lines = wrapText(text, width, scale);
  const int step = static_cast<int>(std::lround(40 * scale));
  if (up) y -= step * (static_cast<int>(lines.size()) - 1);
  for (const std::string& l : lines) {
    // Dark outline first: readable on any texture.
    cv::putText(img, l, cv::Point(8, y), cv::FONT_HERSHEY_SIMPLEX, scale, cv::Scalar(0, 0, 0), 3, cv::LINE_AA);
    cv::putText(img, l, cv::Point(8, y), cv::FONT_HERSHEY_SIMPLEX, scale, colour, 1, cv::LINE_AA);
    y += step;
  }
  return y;
}

// The mouse state of --select: up to four clicked corners, or a dragged rectangle.
struct Selection {
  std::vector<cv::Point2d> points;
  bool dragging = false;
  cv::Point2d drag_start, drag_now;
};

inline void onMouse(int event, int x, int y, int /*flags*/, void* data) {
  auto& s = *static_cast<Selection*>(data);
  const cv::Point2d p(x, y);
  if (event == cv::EVENT_LBUTTONDOWN) {
    s.dragging = true;
    s.drag_start = s.drag_now = p;
  } else if (event == cv::EVENT_MOUSEMOVE && s.dragging) {
    s.drag_now = p;
  } else if (event == cv::EVENT_LBUTTONUP && s.dragging) {
    s.dragging = false;
    const cv::Point2d d = p - s.drag_start;
    if (std::abs(d.x) >= 8 && std::abs(d.y) >= 8) {
      // A rectangle: its corners in corner order, whichever way it was dragged.
      const double x0 = std::min(p.x, s.drag_start.x), x1 = std::max(p.x, s.drag_start.x);
      const double y0 = std::min(p.y, s.drag_start.y), y1 = std::max(p.y, s.drag_start.y);
      s.points = {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}};
    } else if (s.points.size() < 4) {
      s.points.push_back(s.drag_start);  // a click
    }
  }
}

inline cv::Mat drawSelection(const cv::Mat& gray, const Selection& s) {
  static const char* names[] = {"1 top-left", "2 top-right", "3 bottom-right", "4 bottom-left"};
  cv::Mat img;
  cv::cvtColor(gray, img, cv::COLOR_GRAY2BGR);
  const cv::Scalar colour(0, 220, 255);
  // Each label outside its corner (TL up-left, TR up-right, BR down-right,
  // BL down-left), so that the labels of a small template do not overlap.
  for (std::size_t i = 0; i < s.points.size(); ++i) {
    cv::circle(img, s.points[i], 4, colour, 2, cv::LINE_AA);
    int baseline = 0;
    const cv::Size t = cv::getTextSize(names[i], cv::FONT_HERSHEY_SIMPLEX, 0.45, 1, &baseline);
    const bool left = i == 0 || i == 3, top = i == 0 || i == 1;
    cv::Point2d at = s.points[i] + cv::Point2d(left ? -6.0 - t.width : 6.0, top ? -6.0 : 6.0 + t.height);
    at.x = std::clamp(at.x, 2.0, static_cast<double>(img.cols - t.width - 2));
    at.y = std::clamp(at.y, static_cast<double>(t.height + 2), static_cast<double>(img.rows - 2));
    cv::putText(img, names[i], at, cv::FONT_HERSHEY_SIMPLEX, 0.45, colour, 1, cv::LINE_AA);
    if (i > 0) cv::line(img, s.points[i - 1], s.points[i], colour, 1, cv::LINE_AA);
  }
  if (s.points.size() == 4) cv::line(img, s.points[3], s.points[0], colour, 1, cv::LINE_AA);
  if (s.dragging) cv::rectangle(img, s.drag_start, s.drag_now, colour, 1, cv::LINE_AA);
  const std::string next = s.points.size() < 4 ? std::string("click corner ") + names[s.points.size()]
                                                : std::string("Enter/Space: accept");
  const int y = putLine(img, "click the corners TL, TR, BR, BL (clockwise from top-left) or drag a rectangle", 18, colour);
  putLine(img, next + " | Backspace: undo | Esc/q: cancel", y, colour);
  return img;
}

// Shows `frame` until the user has chosen four corners and accepted them.
// Throws std::runtime_error when cancelled or without a display.
inline Corners selectCorners(const cv::Mat& frame) {
  const std::string window = "invjac-track --select";
  openWindow(window, "--select");
  Selection s;
  cv::setMouseCallback(window, onMouse, &s);
  for (;;) {
    cv::imshow(window, drawSelection(frame, s));
    const int key = cv::waitKey(30);
    if (key == 27 || key == 'q') break;
    if ((key == 8 || key == 127 || key == 0xff08) && !s.points.empty()) s.points.pop_back();
    if ((key == 13 || key == 10 || key == ' ' || key == 0xff0d) && s.points.size() == 4) {
      Corners c;
      for (std::size_t i = 0; i < 4; ++i) c[i] = Eigen::Vector2d(s.points[i].x, s.points[i].y);
      const QuadCheck q = checkQuad(c, 25);
      if (q.ok()) {
        cv::destroyWindow(window);
        cv::waitKey(1);
        return c;
      }
      std::fprintf(stderr, "invjac-track: --select: %s; click the corners again\n", q.message.c_str());
      s.points.clear();
    }
  }
  cv::destroyWindow(window);
  cv::waitKey(1);
  throw std::runtime_error("--select: cancelled, no corners chosen");
}

// The --show window: the frame with the track (OverlayWriter's drawing), the
// status and the frame time, played at the input's frame rate (`fps`; 0:
// unknown, 30). Space pauses and resumes, f toggles full speed (as fast as
// the tracker goes); update() returns false once q or Esc is pressed.
class LiveView {
 public:
  explicit LiveView(double fps = 0) : interval_ms_(1000.0 / (fps > 0 ? fps : 30.0)) {
    openWindow(window_, "--show");
    last_ = std::chrono::steady_clock::now();
  }
  ~LiveView() {
    try {
      cv::destroyWindow(window_);
      cv::waitKey(1);
    } catch (const cv::Exception&) {
    }
  }
  LiveView(const LiveView&) = delete;
  LiveView& operator=(const LiveView&) = delete;

  bool update(const cv::Mat& frame, const TrackRow& row, const TrackRow* gt, double ms,
              const OverlayGeometry* geometry = nullptr) {
    cv::Mat img = OverlayWriter::draw(frame, row, gt, geometry);
    char text[160];
    std::snprintf(text, sizeof text, "%.2f ms/frame | %s | space: pause | f: %s | q/Esc: stop (outputs are written)",
                  ms, full_speed_ ? "full speed" : "real time", full_speed_ ? "real time" : "full speed");
    putLine(img, text, img.rows - 10, cv::Scalar(255, 255, 255), true);
    cv::imshow(window_, img);
    // Wait out the rest of the frame interval (at least 1 ms: the window needs its events).
    const double spent = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - last_).count();
    const int wait = full_speed_ ? 1 : std::max(1, static_cast<int>(std::lround(interval_ms_ - spent)));
    int key = cv::waitKey(wait);
    for (bool paused = key == ' '; paused;) {  // paused: only space, f, q and Esc count
      key = cv::waitKey(50);
      if (key == 27 || key == 'q' || key == 'Q') break;
      if (key == 'f' || key == 'F') full_speed_ = !full_speed_;
      paused = key != ' ';
    }
    if (key == 'f' || key == 'F') full_speed_ = !full_speed_;
    last_ = std::chrono::steady_clock::now();
    return !(key == 27 || key == 'q' || key == 'Q');
  }

 private:
  std::string window_ = "invjac-track --show";
  double interval_ms_;
  bool full_speed_ = false;
  std::chrono::steady_clock::time_point last_;
};

}  // namespace invjac::gui
