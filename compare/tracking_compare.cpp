#include "tracking_compare.hpp"

#include <chrono>
#include <filesystem>
#include <map>
#include <memory>
#include <stdexcept>

#include "figures.hpp"
#include "invjac/core/progress.hpp"
#include "invjac/core/random.hpp"
#include "invjac/io/csv.hpp"
#include "invjac/io/frame_source.hpp"
#include "invjac/io/plot.hpp"
#include "invjac/io/sequence.hpp"
#include "invjac/io/track_file.hpp"
#include "invjac/track/run.hpp"
#include "invjac/track/tracker.hpp"
#include "visp_tracker.hpp"

namespace fs = std::filesystem;
using nlohmann::json;

namespace invjac {

std::vector<std::string> trackingMethodNames() {
  std::vector<std::string> names = {"invjac"};
  for (VispTrackerKind k : allVispTrackerKinds()) names.push_back(toString(k));
  return names;
}

namespace {

// invjac with its defaults (what invjac-track runs without options).
std::unique_ptr<FrameTracker> makeTracker(const std::string& method) {
  if (method == "invjac") return std::make_unique<HyperplaneTracker>(LearnConfig{}, TrackOptions{});
  for (VispTrackerKind k : allVispTrackerKinds())
    if (toString(k) == method) return std::make_unique<VispTemplateTracker>(k);
  throw std::invalid_argument("unknown tracking method '" + method + "'");
}

void ensureDir(const std::string& d) {
  std::error_code ec;
  fs::create_directories(d, ec);
  if (!fs::is_directory(d)) throw std::runtime_error("cannot create directory '" + d + "'");
}

json summaryJson(const TrackSummary& s) {
  json j = {{"frames", s.frames},
            {"lost_frames", s.lost_frames},
            {"first_lost_frame", s.first_lost_frame},
            {"learn_ms", s.learn_ms},
            {"ms_per_frame_mean", s.ms_per_frame_mean},
            {"ms_per_frame_median", s.ms_per_frame_median}};
  if (s.has_gt) {
    j["corner_error_mean_px"] = s.corner_error_mean_px;
    j["corner_error_median_px"] = s.corner_error_median_px;
    j["share_under_5px"] = s.share_under_5px;
  }
  return j;
}

// Frame indices of the overlay panels for a sequence of n frames.
std::vector<int> overlayIndices(const std::vector<int>& wanted, int n, bool scale_to_length) {
  std::vector<int> out;
  for (int w : wanted) {
    int i = w;
    if (scale_to_length) i = static_cast<int>(std::lround(static_cast<double>(w) / 99.0 * (n - 1)));
    if (i >= 0 && i < n && (out.empty() || out.back() != i)) out.push_back(i);
  }
  return out;
}

struct SequenceRun {
  std::map<std::string, std::vector<TrackRow>> rows;  // per method
  std::map<std::string, TrackSummary> summaries;
  std::vector<cv::Mat> overlay_frames;
  std::vector<int> overlay_numbers;
};

// Every method on one source; frames for the overlays are kept on the way.
SequenceRun runSequence(const std::string& name, const std::string& spec, const Quad& init,
                        const std::vector<TrackRow>* gt, const TrackingCompareOptions& o, bool scale_overlays) {
  SequenceRun run;
  const std::string dir = o.out_dir + "/tracks/" + name;
  ensureDir(dir);
  int frames_total = gt ? static_cast<int>(gt->size()) : 0;
  if (!gt) {  // count the real sequence's frames once for the overlay positions
    FrameSource count(spec);
    cv::Mat f;
    while (count.read(f) && (o.max_frames <= 0 || frames_total < o.max_frames)) ++frames_total;
  }
  if (o.max_frames > 0) frames_total = std::min(frames_total, o.max_frames);
  const std::vector<int> wanted = overlayIndices(o.overlay_frames, frames_total, scale_overlays);
  for (const std::string& m : trackingMethodNames()) {
    FrameSource source(spec);
    std::unique_ptr<FrameTracker> tracker = makeTracker(m);
    TrackRunOptions ro;
    ro.output = dir + "/" + m + ".csv";
    ro.max_frames = o.max_frames;
    ro.progress = Progress::enabled();
    const bool keep = run.overlay_frames.empty();
    int index = 0;
    ro.on_frame = [&](const cv::Mat& frame, const TrackRow&, const TrackRow*) {
      if (keep && std::find(wanted.begin(), wanted.end(), index) != wanted.end()) {
        run.overlay_frames.push_back(frame.clone());
        run.overlay_numbers.push_back(index);
      }
      ++index;
    };
    std::vector<TrackRow> rows;
    run.summaries[m] = runTracking(source, *tracker, init, gt, ro, &rows);
    run.rows[m] = rows;
    std::fprintf(stderr, "  %-14s %-14s lost %3d  mean err %8.3f px  %.3f ms/frame\n", name.c_str(), m.c_str(),
                 run.summaries[m].lost_frames, run.summaries[m].corner_error_mean_px,
                 run.summaries[m].ms_per_frame_mean);
  }
  return run;
}

void writeOverlay(const std::string& path, const std::string& title, const SequenceRun& run,
                  const std::vector<TrackRow>* gt) {
  std::vector<QuadLayer> layers;
  if (gt) {
    QuadLayer g{"ground truth", cv::Scalar(255, 255, 255), {}, {}};
    for (int f : run.overlay_numbers) g.quads.push_back((*gt)[static_cast<std::size_t>(f)].corners), g.ok.push_back(true);
    layers.push_back(g);
  }
  std::size_t i = 0;
  for (const std::string& m : trackingMethodNames()) {
    QuadLayer l{m, methodColor(i++), {}, {}};
    const auto& rows = run.rows.at(m);
    for (int f : run.overlay_numbers) {
      const TrackRow& r = rows.at(static_cast<std::size_t>(f));
      l.quads.push_back(r.corners);
      l.ok.push_back(r.ok);
    }
    layers.push_back(l);
  }
  savePng(path, drawOverlayStrip(run.overlay_frames, run.overlay_numbers, layers, 320, title));
}

Quad perturbQuad(const Quad& q, double sigma, Rng& rng) {
  for (int attempt = 0; attempt < 1000; ++attempt) {
    Quad p = q;
    for (auto& c : p) c += Eigen::Vector2d(rng.normal(0, sigma), rng.normal(0, sigma));
    if (isValidQuad(p, 25.0)) return p;
  }
  throw std::runtime_error("could not draw a valid perturbed quadrilateral");
}

json convergenceExperiment(const TrackingCompareOptions& o) {
  const SequenceReader reader(o.convergence_dataset);
  const cv::Mat frame = reader.frame(0);
  const Quad truth = reader.groundTruth().at(0);
  const std::vector<std::string> methods = trackingMethodNames();
  json j = {{"dataset", fs::path(o.convergence_dataset).filename().string()},
            {"sigmas_px", o.sigmas},
            {"trials", o.trials},
            {"success_px", o.success_px},
            {"methods", json::object()}};
  LinePlot plot;
  plot.title = "Convergence frequency (" + j["dataset"].get<std::string>() + " frame 0, " +
               std::to_string(o.trials) + " trials per sigma)";
  plot.x_label = "corner perturbation sigma (px)";
  plot.y_label = "aligned within 1 px (%)";
  plot.y_min = 0, plot.y_max = 100;
  CsvTable table;
  table.header = {"method", "sigma_px", "successes", "trials", "rate", "ms_per_alignment", "mean_iterations"};
  std::size_t mi = 0;
  for (const std::string& m : methods) {
    std::unique_ptr<FrameTracker> tracker = makeTracker(m);
    tracker->initialize(frame, truth);
    auto* hyper = dynamic_cast<HyperplaneTracker*>(tracker.get());
    auto* visp = dynamic_cast<VispTemplateTracker*>(tracker.get());
    std::vector<double> rates, ms;
    PlotSeries series{m, {}, {}, methodColor(mi++), true};
    Progress progress("convergence (" + m + ")", o.sigmas.size() * static_cast<std::size_t>(o.trials),
                      Progress::enabled());
    for (std::size_t si = 0; si < o.sigmas.size(); ++si) {
      int successes = 0;
      double total_ms = 0, total_it = 0;
      for (int t = 0; t < o.trials; ++t) {
        // Same start for every method: a pure function of (seed, sigma, trial).
        Rng rng = Rng::stream(o.seed, si * 100000 + static_cast<std::uint64_t>(t));
        const Quad start = perturbQuad(truth, o.sigmas[si], rng);
        Quad result = start;
        int it = 0;
        const auto t0 = std::chrono::steady_clock::now();
        try {
          if (hyper) {
            const WarpState s = hyper->align(frame, hyper->warp().fromCorners(start), &it);
            result = hyper->warp().imageCorners(s);
          } else {
            result = visp->alignCorners(frame, start, &it);
          }
        } catch (const std::exception&) {
          result = start;  // a failed alignment counts as not converged
        }
        total_ms += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
        total_it += it;
        if (cornerError(result, truth) < o.success_px) ++successes;
        progress.tick();
      }
      const double rate = static_cast<double>(successes) / o.trials;
      rates.push_back(rate);
      ms.push_back(total_ms / o.trials);
      series.x.push_back(o.sigmas[si]);
      series.y.push_back(100 * rate);
      table.rows.push_back({m, formatNumber(o.sigmas[si]), std::to_string(successes), std::to_string(o.trials),
                            formatNumber(rate), formatNumber(total_ms / o.trials), formatNumber(total_it / o.trials)});
    }
    progress.finish();
    plot.series.push_back(series);
    j["methods"][m] = {{"rate", rates}, {"ms_per_alignment", ms}};
  }
  writeCsv(o.out_dir + "/convergence_frequency.csv", table);
  savePng(o.out_dir + "/img/convergence_frequency.png", drawLinePlot(plot));
  return j;
}

}  // namespace

json runTrackingComparison(const TrackingCompareOptions& o) {
  ensureDir(o.out_dir + "/img");
  json j = {{"methods", trackingMethodNames()}, {"sequences", json::object()}};
  CsvTable table;
  table.header = {"sequence", "method", "frames", "lost_frames", "first_lost_frame", "corner_error_mean_px",
                  "corner_error_median_px", "share_under_5px", "ms_per_frame_mean", "learn_ms"};
  for (const std::string& folder : o.datasets) {
    const std::string name = fs::path(folder).filename().string();
    const std::vector<TrackRow> gt = readCornerTrack(folder + "/groundtruth.csv");
    if (gt.empty()) throw std::runtime_error(folder + ": empty ground truth");
    const SequenceRun run = runSequence(name, folder, gt.front().corners, &gt, o, false);
    json js = json::object();
    for (const auto& [m, s] : run.summaries) {
      js[m] = summaryJson(s);
      table.rows.push_back({name, m, std::to_string(s.frames), std::to_string(s.lost_frames),
                            std::to_string(s.first_lost_frame), formatNumber(s.corner_error_mean_px),
                            formatNumber(s.corner_error_median_px), formatNumber(s.share_under_5px),
                            formatNumber(s.ms_per_frame_mean), formatNumber(s.learn_ms)});
    }
    j["sequences"][name] = js;
    writeOverlay(o.out_dir + "/img/track_" + name + ".png", name + ": ground truth (white) and trackers", run, &gt);
  }
  writeCsv(o.out_dir + "/tracking.csv", table);

  if (!o.real_pattern.empty()) {
    const SequenceRun run = runSequence(o.real_name, o.real_pattern, o.real_init, nullptr, o, true);
    json jr = {{"pattern", o.real_pattern}, {"init", quadToVector(o.real_init)}, {"methods", json::object()}};
    const auto& ref = run.rows.at("invjac");
    for (const auto& [m, s] : run.summaries) {
      json jm = summaryJson(s);
      if (m != "invjac") {  // agreement with invjac on frames both report ok
        std::vector<double> d;
        const auto& rows = run.rows.at(m);
        for (std::size_t i = 0; i < std::min(rows.size(), ref.size()); ++i)
          if (rows[i].ok && ref[i].ok) d.push_back(cornerError(rows[i].corners, ref[i].corners));
        double mean = 0;
        int under = 0;
        for (double v : d) mean += v, under += v < 5.0;
        jm["agreement_frames"] = d.size();
        jm["agreement_mean_px"] = d.empty() ? 0.0 : mean / static_cast<double>(d.size());
        jm["agreement_median_px"] = median(d);
        jm["agreement_share_under_5px"] = d.empty() ? 0.0 : static_cast<double>(under) / static_cast<double>(d.size());
      }
      jr["methods"][m] = jm;
    }
    j["real"] = jr;
    writeOverlay(o.out_dir + "/img/track_" + o.real_name + ".png", o.real_name + " (real sequence): trackers", run,
                 nullptr);
  }
  if (!o.convergence_dataset.empty()) j["convergence"] = convergenceExperiment(o);
  return j;
}

}  // namespace invjac
