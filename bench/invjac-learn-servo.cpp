// invjac-learn-servo: where the learning time of the jplus-intensity
// cascade goes, and the learning time before/after the point sampler and the
// fast solve, measured in one process (ratios stay meaningful on a busy
// machine).
//   Profile, per stage: the feature evaluations (full-view path split into
//   rendering, GaussianBlur and the bilinear read; the point sampler), and
//   the solve (SVD, Gram, normal equations in double and single precision).
//   Then makeJPlusIntensityLaw end to end, no cache: "before" = full views
//   + SVD (the previous default), "after" = the current default; with
//   --study-trials N, both laws' convergence study from the same poses.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <ctime>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

#include "invjac/core/angles.hpp"
#include "invjac/core/atomic_file.hpp"
#include "invjac/core/parallel.hpp"
#include "invjac/core/progress.hpp"
#include "invjac/core/stopwatch.hpp"
#include "invjac/learn/learner.hpp"
#include "invjac/scene/view.hpp"
#include "invjac/servo/displacement.hpp"
#include "invjac/servo/intensity_laws.hpp"
#include "invjac/servo/intensity_learning.hpp"
#include "invjac/servo/interaction.hpp"
#include "invjac/servo/scenario_io.hpp"
#include "invjac/servo/study.hpp"

using namespace invjac;
using nlohmann::json;

namespace {

const char* solverName(LearnSolver s) {
  switch (s) {
    case LearnSolver::SVD: return "svd";
    case LearnSolver::Gram: return "gram";
    case LearnSolver::NormalEquations: return "normal-double";
    case LearnSolver::NormalEquationsFloat: return "normal-float";
  }
  return "?";
}

// Per-view cost of the three steps of the full-view path, single thread.
json profileFullView(const ViewRenderer& renderer, const IntensityFeatures& f, const Pose& cdMo, int views) {
  double render = 0, blur = 0, read = 0;
  for (int k = 0; k < views; ++k) {
    const Pose cMo = applyTwist(cdMo, (Vector6d() << 0.01 * k, 0, 0, 0, 0.002 * k, 0).finished());
    Stopwatch w;
    const cv::Mat v = renderer.renderFloat(cMo);
    render += w.ms();
    w.restart();
    const cv::Mat s = f.smooth(v);
    blur += w.ms();
    w.restart();
    const Eigen::VectorXd x = f.sample(s);
    read += w.ms();
    if (x.size() == 0) std::abort();
  }
  return {{"render_ms", render / views}, {"blur_ms", blur / views}, {"read_ms", read / views}};
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Learning time of the jplus-intensity cascade: profile and before/after ratio in one process."};
  std::string scenario = "paper-rot50", json_path;
  int threads = 0, repeats = 1, study_trials = 0;
  bool profile = true;
  app.add_option("--scenario", scenario, "paper scenario name or scenario .json");
  app.add_option("--threads", threads, "learning threads (0: all cores)");
  app.add_option("--repeats", repeats, "end-to-end repeats (the fastest is kept)")->check(CLI::Range(1, 100));
  app.add_flag("!--no-profile", profile, "skip the per-stage profile");
  app.add_option("--json", json_path, "write the numbers as JSON");
  app.add_option("--study-trials", study_trials,
                 "also run the study (relative default levels, 300 iterations) with both learned laws")
      ->check(CLI::Range(0, 100000));
  CLI11_PARSE(app, argc, argv);
  try {
    Progress::setEnabled(false);
    const Scenario sc = loadScenario(scenario);
    ServoContext ctx = sc.context("", threads, false);
    const IntensityLawOptions opts = defaultIntensityOptions();
    const PinholeCamera cam = downscaledCamera(sc.camera, opts.downscale);
    auto renderer = std::make_shared<const ViewRenderer>(cam, *sc.target);
    const Pose cdMo = sc.desired_cMo;
    const double depth = planeDepth(cdMo, 0, 0);
    json out = {{"scenario", sc.name}, {"threads", resolveThreads(threads)}};
    std::printf("scenario %s, working view %dx%d, %d threads\n", sc.name.c_str(), cam.width, cam.height,
                resolveThreads(threads));
    if (profile) {
      double min_blur = 1e300;
      for (const auto& s : opts.stages) min_blur = std::min(min_blur, s.layout.blur_sigma_px);
      Stopwatch sw;
      auto sampler = makeLearningSampler(cam, *sc.target, cdMo, min_blur);
      const double sampler_ms = sw.ms();
      std::printf("point sampler: scale space built in %.1f ms (once per target, shared by the stages)\n", sampler_ms);
      out["sampler_build_ms"] = sampler_ms;
      std::printf("%-6s %6s %5s | %9s %9s %9s | %10s %10s | %8s %8s %8s %8s\n", "stage", "N", "m", "render", "blur",
                  "read", "full dX", "points dX", "svd", "gram", "normal", "nfloat");
      std::printf("%-6s %6s %5s | %9s %9s %9s | %10s %10s | %8s %8s %8s %8s\n", "", "", "", "ms/view", "ms/view",
                  "ms/view", "ms (all)", "ms (all)", "ms", "ms", "ms", "ms");
      json stages = json::array();
      for (std::size_t k = 0; k < opts.stages.size(); ++k) {
        const IntensityStageSpec& spec = opts.stages[k];
        auto features = std::make_shared<const IntensityFeatures>(cam, *sc.target, cdMo, spec.layout);
        const json per_view = profileFullView(*renderer, *features, cdMo, 20);
        const DisplacementDistribution dist = stageDistribution(opts, spec, depth);
        const Eigen::MatrixXd dTheta = displacementSampler(dist).draw(spec.samples, Rng::deriveSeed(ctx.seed, k));
        const Eigen::VectorXd zero = Eigen::VectorXd::Zero(6);
        json st = {{"stage", k}, {"samples", spec.samples}, {"features", features->size()}, {"full_view", per_view}};
        Eigen::MatrixXd dX_full, dX_points;
        for (const auto render : {IntensityLearningRender::FullView, IntensityLearningRender::Points}) {
          const VectorFunction f = stageFeatureFunction(render, renderer, sampler, features, cdMo);
          Stopwatch w;
          const Eigen::VectorXd x0 = f(zero);
          Eigen::MatrixXd dX = featureDifferences(f, zero, x0, dTheta, threads);
          st[toString(render) + "_dX_ms"] = w.ms();
          (render == IntensityLearningRender::FullView ? dX_full : dX_points) = std::move(dX);
        }
        const double rho = spec.ridge * dX_points.squaredNorm() / static_cast<double>(dX_points.rows());
        Eigen::MatrixXd J_ref;
        for (const auto solver : {LearnSolver::SVD, LearnSolver::Gram, LearnSolver::NormalEquations,
                                  LearnSolver::NormalEquationsFloat}) {
          Stopwatch w;
          const Eigen::MatrixXd J = solveInverseJacobian(dTheta, dX_points, rho, -1.0, solver);
          st[std::string(solverName(solver)) + "_ms"] = w.ms();
          if (solver == LearnSolver::SVD) J_ref = J;
          else st[std::string(solverName(solver)) + "_relative_difference"] = (J - J_ref).norm() / J_ref.norm();
        }
        // How far the point-sampled features are from the full views'.
        st["points_vs_full_relative_rms"] = (dX_points - dX_full).norm() / dX_full.norm();
        std::printf("%-6zu %6d %5d | %9.3f %9.3f %9.3f | %10.1f %10.1f | %8.1f %8.1f %8.1f %8.1f\n", k + 1,
                    spec.samples, features->size(), per_view["render_ms"].get<double>(),
                    per_view["blur_ms"].get<double>(), per_view["read_ms"].get<double>(),
                    st["full-view_dX_ms"].get<double>(), st["points-v1_dX_ms"].get<double>(),
                    st["svd_ms"].get<double>(), st["gram_ms"].get<double>(), st["normal-double_ms"].get<double>(),
                    st["normal-float_ms"].get<double>());
        std::printf("       |dX_points - dX_full| / |dX_full| = %.4f; |J - J_svd| / |J_svd|: gram %.2g, normal %.2g, "
                    "float %.2g\n",
                    st["points_vs_full_relative_rms"].get<double>(), st["gram_relative_difference"].get<double>(),
                    st["normal-double_relative_difference"].get<double>(),
                    st["normal-float_relative_difference"].get<double>());
        stages.push_back(st);
      }
      out["stages"] = stages;
    }
    // End to end, no cache, the fastest of `repeats` runs of each.
    IntensityLawOptions before = opts;
    before.learning_render = IntensityLearningRender::FullView;
    before.learning_solver = LearnSolver::SVD;
    // Wall time, and the process's CPU time (all threads): on a shared
    // machine CPU time / threads estimates the wall time when idle.
    double ms_before = 1e300, ms_after = 1e300, cpu_before = 1e300, cpu_after = 1e300;
    auto cpuMs = [] { return 1000.0 * static_cast<double>(std::clock()) / CLOCKS_PER_SEC; };
    std::unique_ptr<IntensityCascadeLaw> law_before, law_after;
    for (int r = 0; r < repeats; ++r) {
      Stopwatch w;
      double c = cpuMs();
      law_before = makeJPlusIntensityLaw(ctx, before);
      ms_before = std::min(ms_before, w.ms());
      cpu_before = std::min(cpu_before, cpuMs() - c);
      w.restart();
      c = cpuMs();
      law_after = makeJPlusIntensityLaw(ctx, opts);
      ms_after = std::min(ms_after, w.ms());
      cpu_after = std::min(cpu_after, cpuMs() - c);
    }
    std::printf("learning the default cascade (%s, %s): before (full views, svd) %.0f ms, after (%s, %s) %.0f ms, "
                "ratio %.1fx\n",
                sc.name.c_str(), "no cache", ms_before, toString(opts.learning_render).c_str(),
                solverName(opts.learning_solver), ms_after, ms_before / ms_after);
    std::printf("CPU time (all threads): before %.0f ms, after %.0f ms (ratio %.1fx)\n", cpu_before, cpu_after,
                cpu_before / cpu_after);
    out["cpu_ms_before"] = cpu_before;
    out["cpu_ms_after"] = cpu_after;
    out["learn_ms_before"] = ms_before;
    out["learn_ms_after"] = ms_after;
    out["ratio"] = ms_before / ms_after;
    if (study_trials > 0) {
      // Same poses for both laws: the learning change must not cost convergence.
      StudyOptions so;
      so.trials = study_trials;
      so.levels = defaultRelativeStudyLevels();
      so.servo.max_iterations = 300;
      so.servo.max_translation_error_m = 3.0;
      so.progress = false;
      const StudyResult res = runStudy(sc, {law_before.get(), law_after.get()}, so);
      std::printf("%-24s %12s %12s   (%d trials per level, same poses)\n", "level", "before", "after", study_trials);
      json levels = json::array();
      for (std::size_t l = 0; l < res.levels.size(); ++l) {
        std::printf("%-24s %11.0f%% %11.0f%%\n", res.levels[l].label().c_str(), 100 * res.cells[l][0].rate(),
                    100 * res.cells[l][1].rate());
        levels.push_back({{"label", res.levels[l].label()},
                          {"before", res.cells[l][0].rate()},
                          {"after", res.cells[l][1].rate()}});
      }
      out["study"] = levels;
    }
    if (!json_path.empty()) writeTextAtomic(json_path, out.dump(2) + "\n");
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "invjac-learn-servo: error: %s\n", e.what());
    return 1;
  }
}
