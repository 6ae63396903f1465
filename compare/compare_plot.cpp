#include "compare_plot.hpp"

#include <map>
#include <utility>

namespace invjac {

LinePlot comparePlot(const std::string& title, const std::string& x_label, const std::string& y_label) {
  LinePlot p;
  p.title = title, p.x_label = x_label, p.y_label = y_label;
  p.legend = Legend::Right;
  p.width = 960, p.height = 480;
  return p;
}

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

PlotSeries methodSeries(const std::string& method, bool with_marker) {
  const MethodStyle st = methodStyle(method);
  PlotSeries s;
  s.label = method;
  s.color = st.color;
  s.dashed = st.dashed;
  s.marker = with_marker ? st.marker : Marker::None;
  return s;
}

}  // namespace invjac
