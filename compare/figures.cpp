#include "figures.hpp"

#include <algorithm>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "invjac/core/atomic_file.hpp"

namespace invjac {

namespace {

cv::Point toPoint(const Eigen::Vector2d& p, double scale) {
  return cv::Point(static_cast<int>(std::lround(p.x() * scale * 16)), static_cast<int>(std::lround(p.y() * scale * 16)));
}

void drawQuad(cv::Mat& img, const Corners& q, double scale, const cv::Scalar& color, int thickness) {
  for (std::size_t k = 0; k < 4; ++k) {
    const int t = k == 0 ? thickness + 1 : thickness;  // the top edge shows the orientation
    cv::line(img, toPoint(q[k], scale), toPoint(q[(k + 1) % 4], scale), color, t, cv::LINE_AA, 4);
  }
}

void label(cv::Mat& img, const std::string& s, cv::Point at, double scale, const cv::Scalar& color) {
  cv::putText(img, s, at, cv::FONT_HERSHEY_SIMPLEX, scale, cv::Scalar(0, 0, 0), 3, cv::LINE_AA);
  cv::putText(img, s, at, cv::FONT_HERSHEY_SIMPLEX, scale, color, 1, cv::LINE_AA);
}

void dashedQuad(cv::Mat& img, const Corners& q, double scale, const cv::Scalar& color, int thickness) {
  for (std::size_t k = 0; k < 4; ++k) {
    const Eigen::Vector2d a = q[k] * scale, d = q[(k + 1) % 4] * scale - a;
    const double len = d.norm();
    for (double t = 0; t < len; t += 9) {
      const Eigen::Vector2d p = a + d * (t / len), e = a + d * (std::min(len, t + 5) / len);
      cv::line(img, cv::Point(cvRound(p.x()), cvRound(p.y())), cv::Point(cvRound(e.x()), cvRound(e.y())), color,
               thickness, cv::LINE_AA);
    }
  }
}

cv::Mat titled(const cv::Mat& body, const std::string& title, const std::string& footer) {
  const int title_h = title.empty() ? 0 : 28, footer_h = footer.empty() ? 0 : 24;
  cv::Mat out(body.rows + title_h + footer_h, body.cols, CV_8UC3, cv::Scalar(255, 255, 255));
  body.copyTo(out(cv::Rect(0, title_h, body.cols, body.rows)));
  if (!title.empty())
    cv::putText(out, title, cv::Point(8, 19), cv::FONT_HERSHEY_SIMPLEX, 0.55, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  if (!footer.empty())
    cv::putText(out, footer, cv::Point(8, title_h + body.rows + 17), cv::FONT_HERSHEY_SIMPLEX, 0.45,
                cv::Scalar(60, 60, 60), 1, cv::LINE_AA);
  return out;
}

}  // namespace

cv::Mat drawOverlayGrid(const std::vector<cv::Mat>& frames, const std::vector<int>& frame_numbers,
                        const std::vector<QuadLayer>& layers, const QuadLayer* reference, int panel_width,
                        const std::string& title) {
  if (frames.empty() || layers.empty()) throw std::invalid_argument("overlay grid: no frames or no methods");
  const double scale = static_cast<double>(panel_width) / frames[0].cols;
  const int panel_h = static_cast<int>(std::lround(frames[0].rows * scale)), gap = 3;
  const int cols = static_cast<int>(frames.size()), rows = static_cast<int>(layers.size());
  cv::Mat body(rows * (panel_h + gap), cols * (panel_width + gap), CV_8UC3, cv::Scalar(255, 255, 255));
  for (int r = 0; r < rows; ++r) {
    const QuadLayer& l = layers[static_cast<std::size_t>(r)];
    for (int c = 0; c < cols; ++c) {
      const auto f = static_cast<std::size_t>(c);
      cv::Mat small, bgr;
      cv::resize(frames[f], small, cv::Size(panel_width, panel_h), 0, 0, cv::INTER_AREA);
      if (small.channels() == 1)
        cv::cvtColor(small, bgr, cv::COLOR_GRAY2BGR);
      else
        bgr = small;
      if (reference && f < reference->quads.size()) drawQuad(bgr, reference->quads[f], scale, reference->color, 1);
      const bool ok = f < l.ok.size() ? l.ok[f] : true;
      if (f < l.quads.size()) {
        if (ok)
          drawQuad(bgr, l.quads[f], scale, l.color, 2);
        else
          dashedQuad(bgr, l.quads[f], scale, l.color, 2);
      }
      label(bgr, l.label, cv::Point(5, 15), 0.45, cv::Scalar(255, 255, 255));
      label(bgr, "frame " + std::to_string(frame_numbers[f]) + (ok ? "" : " LOST"),
            cv::Point(5, panel_h - 7), 0.42, ok ? cv::Scalar(255, 255, 255) : cv::Scalar(80, 80, 255));
      bgr.copyTo(body(cv::Rect(c * (panel_width + gap), r * (panel_h + gap), panel_width, panel_h)));
    }
  }
  const std::string footer =
      std::string(reference ? "white: ground truth | " : "") + "thick edge: target top | dashed: frame lost";
  return titled(body, title, footer);
}

cv::Mat drawTrajectoryPanel(const std::vector<Corners>& corners,
                            const Corners& goal, int image_width, int image_height,
                            const std::string& title, int panel_width) {
  // The image rectangle takes 76 % of the panel width; the rest is margin.
  const double s = 0.76 * panel_width / image_width;
  const int mx = (panel_width - static_cast<int>(std::lround(image_width * s))) / 2, top = 24;
  const int panel_h = top + static_cast<int>(std::lround(image_height * s)) + 2 * mx;
  cv::Mat img(panel_h, panel_width, CV_8UC3, cv::Scalar(243, 243, 243));
  const cv::Rect image_rect(mx, top + mx, static_cast<int>(std::lround(image_width * s)),
                            static_cast<int>(std::lround(image_height * s)));
  cv::rectangle(img, image_rect, cv::Scalar(255, 255, 255), cv::FILLED);
  cv::rectangle(img, image_rect, cv::Scalar(40, 40, 40), 1);
  const auto P = [&](const Eigen::Vector2d& p) {
    return cv::Point(static_cast<int>(std::lround((mx + (p.x() + 0.5) * s) * 16)),
                     static_cast<int>(std::lround((top + mx + (p.y() + 0.5) * s) * 16)));
  };
  const auto finite = [](const Eigen::Vector2d& p) { return p.allFinite() && p.cwiseAbs().maxCoeff() < 1e6; };
  const auto outline = [&](const Corners& q, const cv::Scalar& color) {
    for (std::size_t k = 0; k < 4; ++k)
      if (finite(q[k]) && finite(q[(k + 1) % 4])) cv::line(img, P(q[k]), P(q[(k + 1) % 4]), color, 1, cv::LINE_AA, 4);
  };
  // Corner colours (BGR): TL blue, TR orange, BR green, BL red.
  const cv::Scalar colors[4] = {{200, 110, 0}, {0, 140, 255}, {0, 150, 0}, {40, 40, 220}};
  const char* names[4] = {"TL", "TR", "BR", "BL"};
  if (!corners.empty()) outline(corners.front(), cv::Scalar(150, 150, 150));
  outline(goal, cv::Scalar(0, 0, 0));
  for (std::size_t k = 0; k < 4; ++k) {
    std::vector<cv::Point> path;
    for (const auto& c : corners)
      if (finite(c[k])) path.push_back(P(c[k]));
    if (path.size() > 1) cv::polylines(img, path, false, colors[k], 2, cv::LINE_AA, 4);
    if (!path.empty()) cv::circle(img, path.front(), 5 * 16, colors[k], 2, cv::LINE_AA, 4);
    const cv::Point g = P(goal[k]);
    cv::drawMarker(img, cv::Point(g.x / 16, g.y / 16), cv::Scalar(0, 0, 0), cv::MARKER_CROSS, 12, 2, cv::LINE_AA);
    cv::putText(img, names[k], cv::Point(g.x / 16 + 6, g.y / 16 - 6), cv::FONT_HERSHEY_SIMPLEX, 0.4, colors[k], 1,
                cv::LINE_AA);
  }
  // Paths beyond the margin are cut at the panel's edge; the title stays clear.
  cv::rectangle(img, cv::Rect(0, 0, panel_width, top), cv::Scalar(243, 243, 243), cv::FILLED);
  int base = 0;
  const cv::Size ts = cv::getTextSize(title, cv::FONT_HERSHEY_SIMPLEX, 0.48, 1, &base);
  cv::putText(img, title, cv::Point(std::max(2, (panel_width - ts.width) / 2), 17), cv::FONT_HERSHEY_SIMPLEX, 0.48,
              cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  cv::rectangle(img, cv::Rect(0, 0, panel_width, panel_h), cv::Scalar(200, 200, 200), 1);
  return img;
}

void savePng(const std::string& path, const cv::Mat& image) {
  std::vector<unsigned char> bytes;
  if (!cv::imencode(".png", image, bytes, {cv::IMWRITE_PNG_COMPRESSION, 9}))
    throw std::runtime_error("cannot encode PNG for " + path);
  writeAtomic(path, [&](const std::string& tmp) {
    std::ofstream f(tmp, std::ios::binary);
    f.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
    if (!f) throw std::runtime_error("cannot write " + tmp);
  });
}

cv::Mat placeCells(const std::vector<Cell>& cells, const std::string& title) {
  if (cells.empty()) throw std::invalid_argument("placeCells: no panels");
  const int w = cells[0].panel.cols, h = cells[0].panel.rows, gap = 4;
  int rows = 0, cols = 0;
  for (const Cell& c : cells) rows = std::max(rows, c.row + 1), cols = std::max(cols, c.column + 1);
  cv::Mat body(rows * (h + gap), cols * (w + gap), CV_8UC3, cv::Scalar(255, 255, 255));
  for (const Cell& c : cells) {
    cv::Mat bgr;
    if (c.panel.channels() == 1)
      cv::cvtColor(c.panel, bgr, cv::COLOR_GRAY2BGR);
    else
      bgr = c.panel;
    if (bgr.cols != w || bgr.rows != h) cv::resize(bgr, bgr, cv::Size(w, h), 0, 0, cv::INTER_AREA);
    bgr.copyTo(body(cv::Rect(c.column * (w + gap), c.row * (h + gap), w, h)));
  }
  return titled(body, title, "");
}

}  // namespace invjac
