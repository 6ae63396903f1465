#include "figures.hpp"

#include <algorithm>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "invjac/core/atomic_file.hpp"

namespace invjac {

cv::Scalar methodColor(std::size_t i) {
  static const cv::Scalar palette[] = {{0, 170, 0},   {0, 0, 230},   {230, 120, 0}, {200, 0, 200},
                                       {0, 160, 230}, {120, 70, 20}, {90, 90, 90},  {0, 110, 110},
                                       {180, 180, 0}, {60, 20, 160}};
  return palette[i % (sizeof palette / sizeof palette[0])];
}

namespace {

cv::Point toPoint(const Eigen::Vector2d& p, double scale) {
  return cv::Point(static_cast<int>(std::lround(p.x() * scale * 16)), static_cast<int>(std::lround(p.y() * scale * 16)));
}

void drawQuad(cv::Mat& img, const Quad& q, double scale, const cv::Scalar& color, int thickness) {
  for (std::size_t k = 0; k < 4; ++k) {
    const int t = k == 0 ? thickness + 1 : thickness;  // the top edge shows the orientation
    cv::line(img, toPoint(q[k], scale), toPoint(q[(k + 1) % 4], scale), color, t, cv::LINE_AA, 4);
  }
}

}  // namespace

cv::Mat drawOverlayStrip(const std::vector<cv::Mat>& frames, const std::vector<int>& frame_numbers,
                         const std::vector<QuadLayer>& layers, int panel_width, const std::string& title) {
  std::vector<cv::Mat> panels;
  for (std::size_t f = 0; f < frames.size(); ++f) {
    const double scale = static_cast<double>(panel_width) / frames[f].cols;
    cv::Mat small, bgr;
    cv::resize(frames[f], small, cv::Size(), scale, scale, cv::INTER_AREA);
    if (small.channels() == 1)
      cv::cvtColor(small, bgr, cv::COLOR_GRAY2BGR);
    else
      bgr = small;
    // Earlier layers are drawn thicker so coinciding quadrilaterals stay visible.
    for (std::size_t li = 0; li < layers.size(); ++li) {
      const QuadLayer& l = layers[li];
      if (f >= l.quads.size()) continue;
      const bool ok = f < l.ok.size() ? l.ok[f] : true;
      const int thickness = std::max(1, 4 - static_cast<int>(li));
      drawQuad(bgr, l.quads[f], scale, l.color, ok ? thickness : 1);
    }
    cv::putText(bgr, "frame " + std::to_string(frame_numbers[f]), cv::Point(6, 18), cv::FONT_HERSHEY_SIMPLEX, 0.5,
                cv::Scalar(0, 0, 0), 3, cv::LINE_AA);
    cv::putText(bgr, "frame " + std::to_string(frame_numbers[f]), cv::Point(6, 18), cv::FONT_HERSHEY_SIMPLEX, 0.5,
                cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
    panels.push_back(bgr);
  }
  const int h = panels.empty() ? 100 : panels[0].rows;
  cv::Mat strip(h, panel_width * static_cast<int>(std::max<std::size_t>(1, panels.size())), CV_8UC3,
                cv::Scalar(255, 255, 255));
  for (std::size_t i = 0; i < panels.size(); ++i)
    panels[i].copyTo(strip(cv::Rect(static_cast<int>(i) * panel_width, 0, panels[i].cols, std::min(h, panels[i].rows))));
  // Title above, legend below.
  const int title_h = 26, legend_h = 26;
  cv::Mat out(strip.rows + title_h + legend_h, strip.cols, CV_8UC3, cv::Scalar(255, 255, 255));
  strip.copyTo(out(cv::Rect(0, title_h, strip.cols, strip.rows)));
  cv::putText(out, title, cv::Point(8, 18), cv::FONT_HERSHEY_SIMPLEX, 0.55, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  int x = 8;
  const int y = title_h + strip.rows + 18;
  for (const QuadLayer& l : layers) {
    cv::line(out, cv::Point(x, y - 5), cv::Point(x + 24, y - 5), l.color, 3, cv::LINE_AA);
    cv::putText(out, l.label, cv::Point(x + 30, y), cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
    int baseline = 0;
    x += 30 + cv::getTextSize(l.label, cv::FONT_HERSHEY_SIMPLEX, 0.45, 1, &baseline).width + 20;
  }
  return out;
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

cv::Mat montage(const std::vector<cv::Mat>& panels, int columns, int panel_width, int panel_height) {
  const int n = static_cast<int>(panels.size());
  const int rows = std::max(1, (n + columns - 1) / columns);
  cv::Mat out(rows * panel_height, columns * panel_width, CV_8UC3, cv::Scalar(255, 255, 255));
  for (int i = 0; i < n; ++i) {
    cv::Mat p = panels[static_cast<std::size_t>(i)], bgr;
    if (p.channels() == 1)
      cv::cvtColor(p, bgr, cv::COLOR_GRAY2BGR);
    else
      bgr = p;
    cv::Mat resized;
    cv::resize(bgr, resized, cv::Size(panel_width, panel_height), 0, 0, cv::INTER_AREA);
    resized.copyTo(out(cv::Rect((i % columns) * panel_width, (i / columns) * panel_height, panel_width, panel_height)));
  }
  return out;
}

}  // namespace invjac
