#include "invjac/io/plot.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "invjac/core/atomic_file.hpp"

namespace invjac {
namespace {

const cv::Scalar kPalette[] = {{180, 119, 31}, {14, 127, 255}, {44, 160, 44}, {40, 39, 214},
                               {189, 103, 148}, {75, 86, 140}, {194, 119, 227}, {127, 127, 127}};
const cv::Scalar kInk(30, 30, 30), kGrid(225, 225, 225), kWhite(255, 255, 255);
constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;

void putText(cv::Mat& img, const std::string& s, cv::Point at, double scale, cv::Scalar color, int align = 0) {
  int base = 0;
  const cv::Size sz = cv::getTextSize(s, kFont, scale, 1, &base);
  if (align == 1) at.x -= sz.width / 2;   // centred
  if (align == 2) at.x -= sz.width;       // right-aligned
  cv::putText(img, s, at, kFont, scale, color, 1, cv::LINE_AA);
}

cv::Point rounded(const cv::Point2d& p) { return {cvRound(p.x), cvRound(p.y)}; }

// Margins and type sizes: a legend column to the right takes its width from
// the axes and goes with the larger figures of the comparison tools.
struct Layout {
  int left, right, top, bottom;
  double tick_scale, label_scale, legend_scale;
  int marker_radius;
};
Layout layoutFor(Legend legend) {
  if (legend == Legend::Right) return {96, 216, 40, 58, 0.5, 0.55, 0.48, 5};
  return {80, 20, 40, 60, 0.45, 0.5, 0.45, 4};
}

// The data range and its mapping onto the axes' pixels.
struct Axes {
  double x0, x1, y0, y1;      // data range (log10 for a log axis), ticks within
  double xlo, xhi, ylo, yhi;  // padded range the axes show
  cv::Rect area;
  double px(double x) const { return area.x + (x - xlo) / (xhi - xlo) * area.width; }
  double py(double y) const { return area.y + area.height - (y - ylo) / (yhi - ylo) * area.height; }
};

bool usable(const LinePlot& plot, double x, double y) {
  return std::isfinite(x) && std::isfinite(y) && (!plot.log_y || y > 0);
}
double axisY(const LinePlot& plot, double y) { return plot.log_y ? std::log10(y) : y; }

Axes axesFor(const LinePlot& plot, const Layout& layout) {
  constexpr double inf = std::numeric_limits<double>::infinity();
  Axes a{inf, -inf, inf, -inf, 0, 0, 0, 0, {}};
  for (const auto& s : plot.series)
    for (std::size_t i = 0; i < std::min(s.x.size(), s.y.size()); ++i)
      if (usable(plot, s.x[i], s.y[i])) {
        a.x0 = std::min(a.x0, s.x[i]), a.x1 = std::max(a.x1, s.x[i]);
        a.y0 = std::min(a.y0, axisY(plot, s.y[i])), a.y1 = std::max(a.y1, axisY(plot, s.y[i]));
      }
  if (!std::isfinite(a.x0)) throw std::invalid_argument("plot '" + plot.title + "': no finite data to draw");
  if (std::isfinite(plot.y_min)) a.y0 = axisY(plot, plot.y_min);
  if (std::isfinite(plot.y_max)) a.y1 = axisY(plot, plot.y_max);
  if (plot.log_y) a.y0 = std::floor(a.y0), a.y1 = std::ceil(a.y1);
  if (a.x1 - a.x0 < 1e-12) a.x0 -= 0.5, a.x1 += 0.5;
  if (a.y1 - a.y0 < 1e-12) a.y0 -= 0.5, a.y1 += 0.5;
  // Padding keeps the markers of the first and last points inside the axes.
  const double xpad = 0.02 * (a.x1 - a.x0), ypad = 0.04 * (a.y1 - a.y0);
  a.xlo = a.x0 - xpad, a.xhi = a.x1 + xpad, a.ylo = a.y0 - ypad, a.yhi = a.y1 + ypad;
  a.area = cv::Rect(layout.left, layout.top, plot.width - layout.left - layout.right,
                    plot.height - layout.top - layout.bottom);
  return a;
}

void drawGrid(cv::Mat& img, const LinePlot& plot, const Axes& a, const Layout& layout) {
  const cv::Rect& area = a.area;
  const double xs = niceTickStep(a.x1 - a.x0, 8);
  for (double x = std::ceil(a.x0 / xs) * xs; x <= a.x1 + 1e-9 * xs; x += xs) {
    const int u = cvRound(a.px(x));
    cv::line(img, {u, area.y}, {u, area.y + area.height}, kGrid, 1);
    cv::line(img, {u, area.y + area.height}, {u, area.y + area.height + 5}, kInk, 1);
    putText(img, tickLabel(x), {u, area.y + area.height + 20}, layout.tick_scale, kInk, 1);
  }
  const double ys = plot.log_y ? std::max(1.0, std::ceil((a.y1 - a.y0) / 8)) : niceTickStep(a.y1 - a.y0, 6);
  for (double y = std::ceil(a.y0 / ys) * ys; y <= a.y1 + 1e-9 * ys; y += ys) {
    const int v = cvRound(a.py(y));
    cv::line(img, {area.x, v}, {area.x + area.width, v}, kGrid, 1);
    cv::line(img, {area.x - 5, v}, {area.x, v}, kInk, 1);
    putText(img, plot.log_y ? "1e" + tickLabel(y) : tickLabel(y), {area.x - 8, v + 5}, layout.tick_scale, kInk, 2);
  }
  cv::rectangle(img, area, kInk, 1);
}

// A polyline with 10 px dashes and 6 px gaps measured along its length.
void dashedPolyline(cv::Mat& img, const std::vector<cv::Point2d>& pts, const cv::Scalar& color, int thickness) {
  const double dash = 10, gap = 6;
  double phase = 0;  // position inside the current dash+gap period
  for (std::size_t i = 1; i < pts.size(); ++i) {
    const cv::Point2d a = pts[i - 1], d = pts[i] - a;
    const double len = std::hypot(d.x, d.y);
    double t = 0;
    while (t < len) {
      const bool on = phase < dash;
      const double step = std::min(len - t, on ? dash - phase : dash + gap - phase);
      if (on) cv::line(img, rounded(a + d * (t / len)), rounded(a + d * ((t + step) / len)), color, thickness, cv::LINE_AA);
      t += step;
      phase = std::fmod(phase + step, dash + gap);
    }
  }
}

void polyline(cv::Mat& img, const std::vector<cv::Point2d>& pts, const PlotSeries& s, const cv::Scalar& color) {
  if (s.dashed) return dashedPolyline(img, pts, color, s.thickness);
  if (pts.size() < 2) return;
  std::vector<cv::Point> ip;
  for (const auto& p : pts) ip.push_back(rounded(p));
  cv::polylines(img, ip, false, color, s.thickness, cv::LINE_AA);
}

void drawMarker(cv::Mat& img, cv::Point2d c, Marker m, int r, const cv::Scalar& color) {
  const cv::Point p = rounded(c);
  switch (m) {
    case Marker::None: break;
    case Marker::Circle: cv::circle(img, p, r, color, cv::FILLED, cv::LINE_AA); break;
    case Marker::Square: cv::rectangle(img, p - cv::Point(r - 1, r - 1), p + cv::Point(r - 1, r - 1), color, cv::FILLED); break;
    case Marker::Triangle: {
      const std::vector<cv::Point> t = {p + cv::Point(0, -r - 1), p + cv::Point(r + 1, r), p + cv::Point(-r - 1, r)};
      cv::fillConvexPoly(img, t, color, cv::LINE_AA);
      break;
    }
    case Marker::Diamond: {
      const std::vector<cv::Point> t = {p + cv::Point(0, -r - 1), p + cv::Point(r + 1, 0), p + cv::Point(0, r + 1),
                                        p + cv::Point(-r - 1, 0)};
      cv::fillConvexPoly(img, t, color, cv::LINE_AA);
      break;
    }
  }
}

cv::Scalar seriesColor(const LinePlot& plot, std::size_t k) {
  const cv::Scalar& c = plot.series[k].color;
  return c == cv::Scalar(0, 0, 0) ? kPalette[k % 8] : c;
}

// Series, clipped to the axes.
void drawSeries(cv::Mat& img, const LinePlot& plot, const Axes& a, const Layout& layout) {
  cv::Mat roi = img(a.area);
  for (std::size_t k = 0; k < plot.series.size(); ++k) {
    const PlotSeries& s = plot.series[k];
    const cv::Scalar color = seriesColor(plot, k);
    std::vector<cv::Point2d> pts;
    for (std::size_t i = 0; i < std::min(s.x.size(), s.y.size()); ++i)
      if (usable(plot, s.x[i], s.y[i])) pts.emplace_back(a.px(s.x[i]) - a.area.x, a.py(axisY(plot, s.y[i])) - a.area.y);
    polyline(roi, pts, s, color);
    const Marker m = pts.size() == 1 && s.marker == Marker::None ? Marker::Circle : s.marker;
    for (const auto& p : pts) drawMarker(roi, p, m, layout.marker_radius, color);
  }
}

void drawLabels(cv::Mat& img, const LinePlot& plot, const Axes& a, const Layout& layout) {
  const cv::Rect& area = a.area;
  putText(img, plot.title, {area.x + area.width / 2, 25}, 0.6, kInk, 1);
  putText(img, plot.x_label, {area.x + area.width / 2, plot.height - 15}, layout.label_scale, kInk, 1);
  cv::Mat ylab(30, area.height, CV_8UC3, kWhite);
  putText(ylab, plot.y_label, {area.height / 2, 20}, layout.label_scale, kInk, 1);
  cv::rotate(ylab, ylab, cv::ROTATE_90_COUNTERCLOCKWISE);
  ylab.copyTo(img(cv::Rect(5, area.y, 30, area.height)));
}

void drawLegend(cv::Mat& img, const LinePlot& plot, const Axes& a, const Layout& layout) {
  const bool right = plot.legend == Legend::Right;
  const int lx = right ? a.area.x + a.area.width + 14 : a.area.x + a.area.width - 190;
  const int line = right ? 34 : 25, spacing = right ? 22 : 20;
  int ly = a.area.y + (right ? 14 : 18);
  for (std::size_t k = 0; k < plot.series.size(); ++k) {
    const PlotSeries& s = plot.series[k];
    if (s.label.empty()) continue;
    const cv::Scalar color = seriesColor(plot, k);
    if (!right) cv::rectangle(img, cv::Rect(lx - 6, ly - 14, 192, 20), kWhite, cv::FILLED);
    polyline(img, {{double(lx), ly - 5.0}, {double(lx + line), ly - 5.0}}, s, color);
    drawMarker(img, {lx + line / 2.0, ly - 5.0}, s.marker, layout.marker_radius, color);
    putText(img, s.label, {lx + line + 7, ly}, layout.legend_scale, kInk);
    ly += spacing;
  }
}

}  // namespace

double niceTickStep(double range, int n) {
  const double raw = range / std::max(n, 1);
  const double p = std::pow(10.0, std::floor(std::log10(raw)));
  const double m = raw / p;
  return (m < 1.5 ? 1 : m < 3.5 ? 2 : m < 7.5 ? 5 : 10) * p;
}

std::string tickLabel(double v) {
  char buf[32];
  if (std::abs(v) < 1e-12) v = 0;
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

cv::Mat drawLinePlot(const LinePlot& plot) {
  const Layout layout = layoutFor(plot.legend);
  const Axes axes = axesFor(plot, layout);
  cv::Mat img(plot.height, plot.width, CV_8UC3, kWhite);
  drawGrid(img, plot, axes, layout);
  drawSeries(img, plot, axes, layout);
  drawLabels(img, plot, axes, layout);
  drawLegend(img, plot, axes, layout);
  return img;
}

void saveImage(const std::string& path, const cv::Mat& image, const std::vector<int>& params, bool sync) {
  std::string ext = std::filesystem::path(followSymlinks(path)).extension().string();
  if (ext.empty()) ext = ".png";  // a device or FIFO without extension
  std::vector<uchar> bytes;
  if (!cv::imencode(ext, image, bytes, params)) throw std::runtime_error("cannot encode image '" + path + "'");
  writeTextAtomic(path, std::string(bytes.begin(), bytes.end()), sync);
}

void saveLinePlot(const std::string& path, const LinePlot& plot) { saveImage(path, drawLinePlot(plot)); }

cv::Mat drawImageTrajectories(const std::vector<std::array<Eigen::Vector2d, 4>>& corners,
                              const std::array<Eigen::Vector2d, 4>& goal, int image_width, int image_height,
                              const std::string& title) {
  // Image plane with a margin, so paths that leave the image stay visible.
  const int margin = 60, top = 30;
  const double scale = std::min(1.0, 900.0 / image_width);
  cv::Mat img(static_cast<int>(image_height * scale) + 2 * margin + top,
              static_cast<int>(image_width * scale) + 2 * margin, CV_8UC3, cv::Scalar(245, 245, 245));
  const auto P = [&](const Eigen::Vector2d& p) {
    return cv::Point2d(margin + (p.x() + 0.5) * scale, top + margin + (p.y() + 0.5) * scale);
  };
  cv::rectangle(img, cv::Rect(margin, top + margin, static_cast<int>(image_width * scale), static_cast<int>(image_height * scale)),
                cv::Scalar(255, 255, 255), cv::FILLED);
  cv::rectangle(img, cv::Rect(margin, top + margin, static_cast<int>(image_width * scale), static_cast<int>(image_height * scale)),
                kInk, 1);
  const auto outline = [&](const std::array<Eigen::Vector2d, 4>& q, cv::Scalar color) {
    for (int k = 0; k < 4; ++k) cv::line(img, P(q[static_cast<std::size_t>(k)]), P(q[static_cast<std::size_t>((k + 1) % 4)]), color, 1, cv::LINE_AA);
  };
  const char* names[4] = {"TL", "TR", "BR", "BL"};
  if (!corners.empty()) outline(corners.front(), cv::Scalar(160, 160, 160));
  outline(goal, cv::Scalar(0, 0, 0));
  for (int k = 0; k < 4; ++k) {
    const auto ks = static_cast<std::size_t>(k);
    std::vector<cv::Point> path;
    for (const auto& c : corners) {
      if (!c[ks].allFinite()) continue;
      const cv::Point2d q = P(c[ks]);
      if (std::abs(q.x) > 1e5 || std::abs(q.y) > 1e5) continue;
      path.emplace_back(static_cast<int>(std::lround(q.x)), static_cast<int>(std::lround(q.y)));
    }
    if (path.size() > 1) cv::polylines(img, path, false, kPalette[k], 2, cv::LINE_AA);
    if (!path.empty()) cv::circle(img, path.front(), 6, kPalette[k], 2, cv::LINE_AA);
    const cv::Point g(static_cast<int>(std::lround(P(goal[ks]).x)), static_cast<int>(std::lround(P(goal[ks]).y)));
    cv::drawMarker(img, g, kInk, cv::MARKER_CROSS, 14, 2, cv::LINE_AA);
    putText(img, names[k], g + cv::Point(8, -8), 0.45, kPalette[k]);
  }
  putText(img, title, {img.cols / 2, 22}, 0.6, kInk, 1);
  putText(img, "o start   + goal", {margin, img.rows - 15}, 0.45, kInk);
  return img;
}

}  // namespace invjac
