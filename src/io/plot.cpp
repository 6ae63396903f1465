#include "invjac/io/plot.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "invjac/core/atomic_file.hpp"

namespace invjac {
namespace {

const cv::Scalar kPalette[] = {{180, 119, 31}, {14, 127, 255}, {44, 160, 44}, {40, 39, 214},
                               {189, 103, 148}, {75, 86, 140}, {194, 119, 227}, {127, 127, 127}};
const cv::Scalar kInk(30, 30, 30), kGrid(225, 225, 225);
constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;

void putText(cv::Mat& img, const std::string& s, cv::Point at, double scale, cv::Scalar color, int align = 0) {
  int base = 0;
  const cv::Size sz = cv::getTextSize(s, kFont, scale, 1, &base);
  if (align == 1) at.x -= sz.width / 2;   // centred
  if (align == 2) at.x -= sz.width;       // right-aligned
  cv::putText(img, s, at, kFont, scale, color, 1, cv::LINE_AA);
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
  constexpr double inf = std::numeric_limits<double>::infinity();
  double x0 = inf, x1 = -inf, y0 = inf, y1 = -inf;
  const auto ty = [&](double y) { return plot.log_y ? std::log10(y) : y; };
  for (const auto& s : plot.series)
    for (std::size_t i = 0; i < std::min(s.x.size(), s.y.size()); ++i) {
      if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i]) || (plot.log_y && s.y[i] <= 0)) continue;
      x0 = std::min(x0, s.x[i]), x1 = std::max(x1, s.x[i]);
      y0 = std::min(y0, ty(s.y[i])), y1 = std::max(y1, ty(s.y[i]));
    }
  if (!std::isfinite(x0)) throw std::invalid_argument("plot '" + plot.title + "': no finite data to draw");
  if (std::isfinite(plot.y_min)) y0 = ty(plot.y_min);
  if (std::isfinite(plot.y_max)) y1 = ty(plot.y_max);
  if (x1 - x0 < 1e-12) x0 -= 0.5, x1 += 0.5;
  if (y1 - y0 < 1e-12) y0 -= 0.5, y1 += 0.5;
  const double ypad = 0.04 * (y1 - y0);
  y0 -= ypad, y1 += ypad;

  cv::Mat img(plot.height, plot.width, CV_8UC3, cv::Scalar(255, 255, 255));
  const int left = 80, right = 20, top = 40, bottom = 60;
  const cv::Rect area(left, top, plot.width - left - right, plot.height - top - bottom);
  const auto px = [&](double x) { return area.x + (x - x0) / (x1 - x0) * area.width; };
  const auto py = [&](double y) { return area.y + area.height - (y - y0) / (y1 - y0) * area.height; };

  // Ticks and grid.
  const double xs = niceTickStep(x1 - x0, 8);
  for (double x = std::ceil(x0 / xs) * xs; x <= x1 + 1e-9 * xs; x += xs) {
    const int u = static_cast<int>(std::lround(px(x)));
    cv::line(img, {u, area.y}, {u, area.y + area.height}, kGrid, 1);
    cv::line(img, {u, area.y + area.height}, {u, area.y + area.height + 5}, kInk, 1);
    putText(img, tickLabel(x), {u, area.y + area.height + 20}, 0.45, kInk, 1);
  }
  if (plot.log_y) {
    for (double e = std::floor(y0); e <= y1; e += 1) {
      if (e < y0) continue;
      const int v = static_cast<int>(std::lround(py(e)));
      cv::line(img, {area.x, v}, {area.x + area.width, v}, kGrid, 1);
      cv::line(img, {area.x - 5, v}, {area.x, v}, kInk, 1);
      putText(img, "1e" + tickLabel(e), {area.x - 8, v + 5}, 0.45, kInk, 2);
    }
  } else {
    const double ys = niceTickStep(y1 - y0, 6);
    for (double y = std::ceil(y0 / ys) * ys; y <= y1 + 1e-9 * ys; y += ys) {
      const int v = static_cast<int>(std::lround(py(y)));
      cv::line(img, {area.x, v}, {area.x + area.width, v}, kGrid, 1);
      cv::line(img, {area.x - 5, v}, {area.x, v}, kInk, 1);
      putText(img, tickLabel(y), {area.x - 8, v + 5}, 0.45, kInk, 2);
    }
  }
  cv::rectangle(img, area, kInk, 1);

  // Series, clipped to the plot area.
  cv::Mat roi = img(area);
  for (std::size_t k = 0; k < plot.series.size(); ++k) {
    const PlotSeries& s = plot.series[k];
    const cv::Scalar color = s.color == cv::Scalar(0, 0, 0) ? kPalette[k % 8] : s.color;
    std::vector<cv::Point> pts;
    for (std::size_t i = 0; i < std::min(s.x.size(), s.y.size()); ++i) {
      if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i]) || (plot.log_y && s.y[i] <= 0)) continue;
      pts.emplace_back(static_cast<int>(std::lround(px(s.x[i]) - area.x)),
                       static_cast<int>(std::lround(py(ty(s.y[i])) - area.y)));
    }
    if (pts.size() > 1) cv::polylines(roi, pts, false, color, 2, cv::LINE_AA);
    if (s.markers || pts.size() == 1)
      for (const auto& p : pts) cv::circle(roi, p, 4, color, cv::FILLED, cv::LINE_AA);
  }

  // Labels and legend.
  putText(img, plot.title, {plot.width / 2, 25}, 0.6, kInk, 1);
  putText(img, plot.x_label, {area.x + area.width / 2, plot.height - 15}, 0.5, kInk, 1);
  cv::Mat ylab(30, area.height, CV_8UC3, cv::Scalar(255, 255, 255));
  putText(ylab, plot.y_label, {area.height / 2, 20}, 0.5, kInk, 1);
  cv::rotate(ylab, ylab, cv::ROTATE_90_COUNTERCLOCKWISE);
  ylab.copyTo(img(cv::Rect(5, area.y, 30, area.height)));
  int ly = area.y + 18;
  for (std::size_t k = 0; k < plot.series.size(); ++k) {
    const PlotSeries& s = plot.series[k];
    if (s.label.empty()) continue;
    const cv::Scalar color = s.color == cv::Scalar(0, 0, 0) ? kPalette[k % 8] : s.color;
    const int lx = area.x + area.width - 190;
    cv::rectangle(img, cv::Rect(lx - 6, ly - 14, 192, 20), cv::Scalar(255, 255, 255), cv::FILLED);
    cv::line(img, {lx, ly - 5}, {lx + 25, ly - 5}, color, 2, cv::LINE_AA);
    putText(img, s.label, {lx + 32, ly}, 0.45, kInk);
    ly += 20;
  }
  return img;
}

void saveImage(const std::string& path, const cv::Mat& image) {
  writeAtomic(path, [&](const std::string& tmp) {
    if (!cv::imwrite(tmp, image)) throw std::runtime_error("cannot write image '" + path + "'");
  });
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
