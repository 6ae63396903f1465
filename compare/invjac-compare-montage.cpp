// invjac-compare-montage: a small PNG montage of frames written by
// invjac-track --overlay DIR (e.g. the real mire-2 sequence), one row per
// overlay directory, each panel labelled with the row's label and its frame
// number, for docs/RESULTS.md.
//   invjac-compare-montage --dir A --label default --dir B --label refine --frames 0,100,200 --out fig.png
#include <CLI/CLI.hpp>
#include "cli_checks.hpp"
#include <filesystem>
#include <iostream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "figures.hpp"
#include "invjac/core/atomic_file.hpp"
#include "invjac/core/interrupt.hpp"
#include "invjac/core/output_path.hpp"

namespace fs = std::filesystem;
using namespace invjac;

int main(int argc, char** argv) {
  CLI::App app{"Montage of invjac-track overlay frames (DIR/NNNN.png) with frame labels."};
  invjac::cli::standardOptions(app, "invjac-compare-montage");
  std::vector<std::string> dirs, labels;
  std::string out, frames_text, title;
  int panel_width = 192;
  app.add_option("--dir", dirs, "overlay directory written by invjac-track --overlay (repeat: one row each)")->required();
  app.add_option("--label", labels, "label of each row (as many as --dir)");
  app.add_option("--frames", frames_text, "comma-separated frame numbers")->required();
  app.add_option("--out", out, "PNG to write")->required();
  app.add_option("--title", title, "title above the panels (none: no title)");
  app.add_option("--panel-width", panel_width, "width of a panel in pixels")->check(CLI::Range(32, 2000));
  CLI11_PARSE(app, argc, argv);
  ignoreFileSizeSignal();
  try {
    checkOutputFile("--out", out);  // before any work
    OutputPlan plan;
    for (const std::string& d : dirs) plan.inputFolder("overlay folder (--dir)", d);
    plan.output("--out", out);
    plan.check();
    if (!labels.empty() && labels.size() != dirs.size())
      throw std::invalid_argument("--label: give one per --dir (" + std::to_string(dirs.size()) + ")");
    std::vector<int> frames;
    std::stringstream ss(frames_text);
    std::string item;
    while (std::getline(ss, item, ',')) {
      std::size_t used = 0;
      int f = -1;
      try {
        f = std::stoi(item, &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (used != item.size() || f < 0) throw std::invalid_argument("--frames: '" + item + "' is not a frame number");
      frames.push_back(f);
    }
    if (frames.empty()) throw std::invalid_argument("--frames: no frame given");
    std::vector<Cell> cells;
    for (std::size_t r = 0; r < dirs.size(); ++r)
      for (std::size_t c = 0; c < frames.size(); ++c) {
        const int f = frames[c];
        const std::string& dir = dirs[r];
        char name[32];
        std::snprintf(name, sizeof name, "%04d.png", f);
        const fs::path path = fs::path(dir) / name;
        const cv::Mat img = cv::imread(path.string(), cv::IMREAD_COLOR);
        if (img.empty()) throw std::runtime_error("cannot read overlay frame " + path.string());
        cv::Mat panel;
        const double s = static_cast<double>(panel_width) / img.cols;
        cv::resize(img, panel, cv::Size(panel_width, static_cast<int>(std::lround(img.rows * s))), 0, 0, cv::INTER_AREA);
        const std::string label = (labels.empty() ? "" : labels[r] + ", ") + "frame " + std::to_string(f);
        const cv::Point at(5, panel.rows - 7);
        cv::putText(panel, label, at, cv::FONT_HERSHEY_SIMPLEX, 0.42, cv::Scalar(0, 0, 0), 3, cv::LINE_AA);
        cv::putText(panel, label, at, cv::FONT_HERSHEY_SIMPLEX, 0.42, cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
        cells.push_back({static_cast<int>(r), static_cast<int>(c), panel});
      }
    savePng(out, placeCells(cells, title));
    return finishStandardOutput("invjac-compare-montage", 0);
  } catch (const std::exception& e) {
    std::cerr << "invjac-compare-montage: error: " << e.what() << "\n";
    return 1;
  }
}
