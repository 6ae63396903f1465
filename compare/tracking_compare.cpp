#include "tracking_compare.hpp"

#include <cmath>
#include <filesystem>
#include <map>
#include <memory>
#include <stdexcept>

#include "compare_plot.hpp"
#include "figures.hpp"
#include "invjac/core/atomic_file.hpp"
#include "invjac/core/progress.hpp"
#include "invjac/core/statistics.hpp"
#include "invjac/core/stopwatch.hpp"
#include "invjac/io/csv.hpp"
#include "invjac/io/frame_source.hpp"
#include "invjac/scene/sequence.hpp"
#include "invjac/track/track_file.hpp"
#include "invjac/track/baselines.hpp"
#include "invjac/track/convergence.hpp"
#include "invjac/track/run.hpp"
#include "invjac/track/summary_io.hpp"
#include "invjac/track/tracker.hpp"
#include "visp_tracker.hpp"

namespace fs = std::filesystem;
using nlohmann::json;

namespace invjac {

std::vector<std::string> trackingMethodNames() {
  std::vector<std::string> names = {"invjac"};
  for (VispTrackerKind k : allVispTrackerKinds()) names.push_back(toString(k));
  names.push_back("ecc");  // invjac's own baselines, so their ratios to invjac are measured in this run too
  names.push_back("lk-ceres");
  return names;
}

namespace {
// Methods drawn in the overlays (the baselines are in the tables only, to keep the figures small).
bool inOverlay(const std::string& m) { return m != "ecc" && m != "lk-ceres"; }
}  // namespace

namespace {

// invjac with its defaults (what invjac-track runs without options).
std::unique_ptr<FrameTracker> makeTracker(const std::string& method) {
  if (method == "invjac") return std::make_unique<HyperplaneTracker>(TrackerLearnOptions{}, TrackOptions{});
  for (VispTrackerKind k : allVispTrackerKinds())
    if (toString(k) == method) return std::make_unique<VispTemplateTracker>(k);
  if (method == "ecc") return std::make_unique<EccTracker>();
  if (method == "lk-ceres") return std::make_unique<LucasKanadeTracker>();
  throw std::invalid_argument("unknown tracking method '" + method + "'");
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
  std::map<std::string, std::string> errors;  // methods that refused the sequence, why
  std::vector<cv::Mat> overlay_frames;
  std::vector<int> overlay_numbers;
};

// Every method on one source; frames for the overlays are kept on the way.
SequenceRun runSequence(const std::string& name, const std::string& spec, const Corners& init,
                        const std::vector<TrackRow>* gt, const TrackingCompareOptions& o, bool scale_overlays) {
  SequenceRun run;
  const std::string dir = o.out_dir + "/tracks/" + name;
  createDirectories(dir);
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
    try {
      run.summaries[m] = runTracking(source, *tracker, init, gt, ro, &rows);
    } catch (const std::exception& e) {
      // A method that cannot start on a sequence (a template it cannot
      // learn) is a result of the comparison, not its end.
      run.errors[m] = e.what();
      std::fprintf(stderr, "  %-14s %-14s refused: %s\n", name.c_str(), m.c_str(), e.what());
      continue;
    }
    run.rows[m] = rows;
    std::fprintf(stderr, "  %-14s %-14s lost %3d  silent %3d  mean err %8.3f px  %.3f ms/frame\n", name.c_str(),
                 m.c_str(), run.summaries[m].lost_frames, run.summaries[m].silent_failures,
                 run.summaries[m].corner_error_mean_px, run.summaries[m].ms_per_frame_mean);
  }
  return run;
}

void writeOverlay(const std::string& path, const std::string& title, const SequenceRun& run,
                  const std::vector<TrackRow>* gt, int panel_width) {
  QuadLayer g{"ground truth", cv::Scalar(255, 255, 255), {}, {}};
  if (gt)
    for (int f : run.overlay_numbers) g.quads.push_back((*gt)[static_cast<std::size_t>(f)].corners), g.ok.push_back(true);
  std::vector<QuadLayer> layers;
  for (const std::string& m : trackingMethodNames()) {
    if (!inOverlay(m) || !run.rows.count(m)) continue;
    QuadLayer l{m, methodStyle(m).color, {}, {}};
    const auto& rows = run.rows.at(m);
    for (int f : run.overlay_numbers) {
      const TrackRow& r = rows.at(static_cast<std::size_t>(f));
      l.quads.push_back(r.corners);
      l.ok.push_back(r.ok);
    }
    layers.push_back(l);
  }
  savePng(path, drawOverlayGrid(run.overlay_frames, run.overlay_numbers, layers, gt ? &g : nullptr, panel_width, title));
}

// The alignment of a placed tracker: ViSP's adapter or one of invjac's (convergence.hpp).
CornerAlignment alignment(const FrameTracker& tracker, const cv::Mat& frame) {
  if (const auto* visp = dynamic_cast<const VispTemplateTracker*>(&tracker))
    return [visp, &frame](const Corners& start, int* iterations) { return visp->alignCorners(frame, start, iterations); };
  return alignmentOf(tracker, frame);
}

json convergenceExperiment(const TrackingCompareOptions& o) {
  const SequenceReader reader(o.convergence_dataset);
  const cv::Mat frame = reader.frame(0);
  const Corners truth = reader.groundTruth().at(0);
  const std::vector<std::string> methods = trackingMethodNames();
  json j = {{"dataset", fs::path(o.convergence_dataset).filename().string()},
            {"sigmas_px", o.sigmas},
            {"trials", o.trials},
            {"success_px", o.success_px},
            {"methods", json::object()}};
  LinePlot plot = comparePlot("Convergence frequency (" + j["dataset"].get<std::string>() + " frame 0, " +
                                  std::to_string(o.trials) + " trials per sigma)",
                              "corner perturbation sigma (px)", "aligned within 1 px (%)");
  plot.y_min = 0, plot.y_max = 100;
  CsvTable table;
  table.header = {"method", "sigma_px", "successes", "trials", "rate", "ms_per_alignment", "mean_iterations", "errors"};
  ConvergenceOptions options;
  options.sigmas_px = o.sigmas;
  options.trials = o.trials;
  options.seed = o.seed;
  options.success_px = o.success_px;
  options.parallel = false;  // ViSP's trackers keep state between alignments
  for (const std::string& m : methods) {
    std::unique_ptr<FrameTracker> tracker = makeTracker(m);
    tracker->initialize(frame, truth);
    auto* visp = dynamic_cast<VispTemplateTracker*>(tracker.get());
    const CornerAlignment aligned = alignment(*tracker, frame);
    bool said = false;
    const CornerAlignment align = [&](const Corners& start, int* iterations) {
      try {
        return aligned(start, iterations);
      } catch (const std::exception& e) {
        if (!said && Progress::enabled()) std::fprintf(stderr, "\n  %s: alignment failed: %s\n", m.c_str(), e.what());
        said = true;
        throw;
      }
    };
    Progress progress("convergence (" + m + ")", o.sigmas.size() * static_cast<std::size_t>(o.trials),
                      Progress::enabled());
    ConvergenceHooks hooks;
    hooks.tick = [&] { progress.tick(); };
    // Trials are independent: a diverged ViSP alignment must not bias the next (untimed).
    hooks.after_trial = [&](bool converged) {
      if (visp && !converged) visp->rebuild();
    };
    const std::vector<ConvergencePoint> points = convergenceStudy(truth, align, options, hooks);
    progress.finish();
    std::vector<double> rates, ms;
    std::vector<int> errors_per_sigma;
    PlotSeries series = methodSeries(m);
    for (const ConvergencePoint& p : points) {
      rates.push_back(p.rate());
      ms.push_back(p.ms_mean);
      errors_per_sigma.push_back(p.gave_up);
      series.x.push_back(p.sigma_px);
      series.y.push_back(100 * p.rate());
      table.rows.push_back({m, formatNumber(p.sigma_px), std::to_string(p.successes), std::to_string(p.trials),
                            formatNumber(p.rate()), formatNumber(p.ms_mean), formatNumber(p.iterations_mean),
                            std::to_string(p.gave_up)});
    }
    plot.series.push_back(series);
    // errors: alignments that threw (e.g. no ViSP warp parameters reach the start).
    j["methods"][m] = {{"rate", rates}, {"ms_per_alignment", ms}, {"errors", errors_per_sigma}};
  }
  writeCsv(o.out_dir + "/convergence_frequency.csv", table);
  saveLinePlot(o.out_dir + "/img/convergence_frequency.png", plot);
  return j;
}

// Agreement of a method's track with the reference's on the frames both
// report tracked.
void addAgreement(json& jm, const std::vector<TrackRow>& rows, const std::vector<TrackRow>& ref) {
  std::vector<double> d;
  int silent = 0;  // reported ok but over 5 px from the reference
  for (std::size_t i = 0; i < std::min(rows.size(), ref.size()); ++i)
    if (rows[i].ok && ref[i].ok) {
      d.push_back(cornerError(rows[i].corners, ref[i].corners));
      silent += d.back() >= 5.0;
    }
  double mean = 0;
  int under = 0;
  for (double v : d) mean += v, under += v < 5.0;
  jm["agreement_frames"] = d.size();
  jm["agreement_mean_px"] = d.empty() ? 0.0 : mean / static_cast<double>(d.size());
  jm["agreement_median_px"] = median(d);
  jm["agreement_max_px"] = d.empty() ? 0.0 : *std::max_element(d.begin(), d.end());
  jm["agreement_share_under_5px"] = d.empty() ? 0.0 : static_cast<double>(under) / static_cast<double>(d.size());
  jm["ok_but_over_5px"] = silent;
  jm["silent_failures"] = silent;  // the name the bench and the sequence tables use
}

// Overlay panels: the first frame, the frame where a method is farthest
// from the reference (where a failure shows), and the last frame.
void pickRealOverlayFrames(SequenceRun& run, const std::vector<TrackRow>& ref, const std::string& pattern) {
  int worst = 0, last = static_cast<int>(ref.size()) - 1;
  double worst_d = -1;
  for (const auto& [m, rows] : run.rows)
    for (std::size_t i = 0; i < std::min(rows.size(), ref.size()); ++i) {
      const double d = cornerError(rows[i].corners, ref[i].corners);
      if (std::isfinite(d) && d > worst_d) worst_d = d, worst = static_cast<int>(i);
    }
  run.overlay_numbers.clear();
  for (int f : {0, worst, last})
    if (f >= 0 && (run.overlay_numbers.empty() || f > run.overlay_numbers.back())) run.overlay_numbers.push_back(f);
  run.overlay_frames.clear();
  FrameSource again(pattern);
  cv::Mat frame;
  for (int i = 0; i <= run.overlay_numbers.back() && again.read(frame); ++i)
    if (std::find(run.overlay_numbers.begin(), run.overlay_numbers.end(), i) != run.overlay_numbers.end())
      run.overlay_frames.push_back(frame.clone());
  run.overlay_numbers.resize(run.overlay_frames.size());
}

// The real sequence has no ground truth: every method is compared with ECC
// (the most accurate method on the synthetic sequences).
json realSequenceComparison(const TrackingCompareOptions& o) {
  SequenceRun run = runSequence(o.real_name, o.real_pattern, o.real_init, nullptr, o, true);
  json jr = {{"pattern", o.real_pattern}, {"init", quadToVector(o.real_init)}, {"methods", json::object()}};
  const std::string ref_name = "ecc";
  jr["agreement_reference"] = ref_name;
  const auto& ref = run.rows.at(ref_name);
  for (const auto& [m, s] : run.summaries) {
    json jm = toJson(s);
    if (m != ref_name) addAgreement(jm, run.rows.at(m), ref);
    jr["methods"][m] = jm;
  }
  pickRealOverlayFrames(run, ref, o.real_pattern);
  jr["overlay_frames"] = run.overlay_numbers;
  writeOverlay(o.out_dir + "/img/track_" + o.real_name + ".png", o.real_name + " (real, no ground truth): every tracker",
               run, nullptr, 192);
  return jr;
}

}  // namespace

json runTrackingComparison(const TrackingCompareOptions& o) {
  createDirectories(o.out_dir + "/img");
  json j = {{"methods", trackingMethodNames()}, {"sequences", json::object()}};
  CsvTable table;
  table.header = {"sequence", "method", "frames", "lost_frames", "first_lost_frame", "corner_error_mean_px",
                  "corner_error_median_px", "corner_error_max_px", "share_under_5px", "silent_failures",
                  "ms_per_frame_mean", "learn_ms"};
  for (const std::string& folder : o.datasets) {
    const std::string name = fs::path(folder).filename().string();
    const std::vector<TrackRow> gt = readCornerTrack(folder + "/groundtruth.csv");
    if (gt.empty()) throw std::runtime_error(folder + ": empty ground truth");
    const SequenceRun run = runSequence(name, folder, gt.front().corners, &gt, o, false);
    json js = json::object();
    for (const auto& [m, why] : run.errors) js[m] = {{"method", m}, {"error", why}};
    for (const auto& [m, s] : run.summaries) {
      js[m] = toJson(s);
      table.rows.push_back({name, m, std::to_string(s.frames), std::to_string(s.lost_frames),
                            std::to_string(s.first_lost_frame), formatNumber(s.corner_error_mean_px),
                            formatNumber(s.corner_error_median_px), formatNumber(s.corner_error_max_px),
                            formatNumber(s.share_under_5px), std::to_string(s.silent_failures),
                            formatNumber(s.ms_per_frame_mean), formatNumber(s.learn_ms)});
    }
    j["sequences"][name] = js;
    writeOverlay(o.out_dir + "/img/track_" + name + ".png", name + ": every tracker on the same frames", run, &gt, 200);
  }
  writeCsv(o.out_dir + "/tracking.csv", table);

  if (!o.real_pattern.empty()) j["real"] = realSequenceComparison(o);
  if (!o.convergence_dataset.empty()) j["convergence"] = convergenceExperiment(o);
  return j;
}

}  // namespace invjac
