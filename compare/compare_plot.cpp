#include "compare_plot.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "invjac/io/plot.hpp"

namespace invjac {

namespace {

const cv::Scalar kInk(30, 30, 30), kGrid(228, 228, 228), kWhite(255, 255, 255);
constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;


// align: 0 left, 1 centred, 2 right.
void text(cv::Mat& img, const std::string& s, cv::Point at, double scale, int align = 0, int thickness = 1) {
  int base = 0;
  const cv::Size sz = cv::getTextSize(s, kFont, scale, thickness, &base);
  if (align == 1) at.x -= sz.width / 2;
  if (align == 2) at.x -= sz.width;
  cv::putText(img, s, at, kFont, scale, kInk, thickness, cv::LINE_AA);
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
      if (on) {
        const cv::Point2d p = a + d * (t / len), q = a + d * ((t + step) / len);
        cv::line(img, cv::Point(cvRound(p.x), cvRound(p.y)), cv::Point(cvRound(q.x), cvRound(q.y)), color, thickness,
                 cv::LINE_AA);
      }
      t += step;
      phase = std::fmod(phase + step, dash + gap);
    }
  }
}

void marker(cv::Mat& img, cv::Point2d c, Marker m, const cv::Scalar& color) {
  const cv::Point p(cvRound(c.x), cvRound(c.y));
  const int r = 5;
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

}  // namespace

MethodStyle methodStyle(const std::string& method) {
  const bool visp = method.rfind("visp-", 0) == 0;
  const std::string base = visp ? method.substr(5) : method;
  // BGR; ViSP's laws take the colour of invjac's law of the same name.
  static const std::map<std::string, std::pair<cv::Scalar, Marker>> styles = {
      {"invjac", {{0, 150, 0}, Marker::Circle}},
      {"ssd-ic", {{40, 40, 220}, Marker::Square}},
      {"ssd-esm", {{200, 110, 0}, Marker::Triangle}},
      {"zncc-ic", {{180, 0, 180}, Marker::Diamond}},
      {"ecc", {{0, 140, 255}, Marker::Square}},
      {"lk-ceres", {{90, 90, 90}, Marker::Triangle}},
      {"jplus-intensity", {{0, 150, 0}, Marker::Circle}},
      {"jplus-points", {{0, 140, 255}, Marker::Square}},
      {"ibvs-current", {{200, 110, 0}, Marker::Triangle}},
      {"ibvs-desired", {{150, 40, 120}, Marker::Diamond}},
      {"ibvs-mean", {{130, 130, 0}, Marker::Square}},
      {"photometric", {{40, 40, 220}, Marker::Circle}},
  };
  const auto it = styles.find(base);
  const auto [color, mark] = it != styles.end() ? it->second : std::make_pair(cv::Scalar(90, 90, 90), Marker::Circle);
  return {color, visp, mark};
}

cv::Mat drawComparePlot(const ComparePlot& plot) {
  const auto ty = [&](double y) { return plot.log_y ? std::log10(y) : y; };
  const auto usable = [&](double x, double y) { return std::isfinite(x) && std::isfinite(y) && (!plot.log_y || y > 0); };
  double x0 = INFINITY, x1 = -INFINITY, y0 = INFINITY, y1 = -INFINITY;
  for (const auto& s : plot.series)
    for (std::size_t i = 0; i < std::min(s.x.size(), s.y.size()); ++i)
      if (usable(s.x[i], s.y[i])) {
        x0 = std::min(x0, s.x[i]), x1 = std::max(x1, s.x[i]);
        y0 = std::min(y0, ty(s.y[i])), y1 = std::max(y1, ty(s.y[i]));
      }
  if (!std::isfinite(x0)) throw std::invalid_argument("plot '" + plot.title + "': no finite data to draw");
  if (std::isfinite(plot.y_min)) y0 = ty(plot.y_min);
  if (std::isfinite(plot.y_max)) y1 = ty(plot.y_max);
  if (plot.log_y) y0 = std::floor(y0), y1 = std::ceil(y1);  // whole decades
  if (x1 - x0 < 1e-12) x0 -= 0.5, x1 += 0.5;
  if (y1 - y0 < 1e-12) y0 -= 0.5, y1 += 0.5;
  const double ypad = 0.04 * (y1 - y0), xpad = 0.02 * (x1 - x0);
  const double ylo = y0 - ypad, yhi = y1 + ypad, xlo = x0 - xpad, xhi = x1 + xpad;

  cv::Mat img(plot.height, plot.width, CV_8UC3, kWhite);
  const int legend_w = 200, left = 96, right = 16 + legend_w, top = 40, bottom = 58;
  const cv::Rect area(left, top, plot.width - left - right, plot.height - top - bottom);
  const auto px = [&](double x) { return area.x + (x - xlo) / (xhi - xlo) * area.width; };
  const auto py = [&](double y) { return area.y + area.height - (y - ylo) / (yhi - ylo) * area.height; };

  const double xs = niceTickStep(x1 - x0, 8);
  for (double x = std::ceil(x0 / xs) * xs; x <= x1 + 1e-9 * xs; x += xs) {
    const int u = cvRound(px(x));
    cv::line(img, {u, area.y}, {u, area.y + area.height}, kGrid, 1);
    cv::line(img, {u, area.y + area.height}, {u, area.y + area.height + 5}, kInk, 1);
    text(img, tickLabel(x), {u, area.y + area.height + 21}, 0.5, 1);
  }
  const double ys = plot.log_y ? std::max(1.0, std::ceil((y1 - y0) / 8)) : niceTickStep(y1 - y0, 6);
  for (double y = std::ceil(y0 / ys) * ys; y <= y1 + 1e-9 * ys; y += ys) {
    const int v = cvRound(py(y));
    cv::line(img, {area.x, v}, {area.x + area.width, v}, kGrid, 1);
    cv::line(img, {area.x - 5, v}, {area.x, v}, kInk, 1);
    text(img, plot.log_y ? "1e" + tickLabel(y) : tickLabel(y), {area.x - 8, v + 5}, 0.5, 2);
  }
  cv::rectangle(img, area, kInk, 1);

  cv::Mat roi = img(area);  // series are clipped to the axes
  for (const StyledSeries& s : plot.series) {
    std::vector<cv::Point2d> pts;
    for (std::size_t i = 0; i < std::min(s.x.size(), s.y.size()); ++i)
      if (usable(s.x[i], s.y[i])) pts.emplace_back(px(s.x[i]) - area.x, py(ty(s.y[i])) - area.y);
    if (s.dashed) {
      dashedPolyline(roi, pts, s.color, s.thickness);
    } else if (pts.size() > 1) {
      std::vector<cv::Point> ip;
      for (const auto& p : pts) ip.emplace_back(cvRound(p.x), cvRound(p.y));
      cv::polylines(roi, ip, false, s.color, s.thickness, cv::LINE_AA);
    }
    for (const auto& p : pts) marker(roi, p, s.marker, s.color);
  }

  text(img, plot.title, {area.x + area.width / 2, 26}, 0.6, 1);
  text(img, plot.x_label, {area.x + area.width / 2, plot.height - 14}, 0.55, 1);
  cv::Mat ylab(30, area.height, CV_8UC3, kWhite);
  text(ylab, plot.y_label, {area.height / 2, 21}, 0.55, 1);
  cv::rotate(ylab, ylab, cv::ROTATE_90_COUNTERCLOCKWISE);
  ylab.copyTo(img(cv::Rect(6, area.y, 30, area.height)));

  const int lx = area.x + area.width + 14;
  int ly = area.y + 14;
  for (const StyledSeries& s : plot.series) {
    if (s.label.empty()) continue;
    const std::vector<cv::Point2d> seg = {{double(lx), ly - 5.0}, {lx + 34.0, ly - 5.0}};
    if (s.dashed)
      dashedPolyline(img, seg, s.color, s.thickness);
    else
      cv::line(img, {lx, ly - 5}, {lx + 34, ly - 5}, s.color, s.thickness, cv::LINE_AA);
    marker(img, {lx + 17.0, ly - 5.0}, s.marker, s.color);
    text(img, s.label, {lx + 42, ly}, 0.48);
    ly += 22;
  }
  return img;
}

}  // namespace invjac
