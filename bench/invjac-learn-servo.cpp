// invjac-learn-servo: where the learning time of the jplus-intensity
// cascade goes, and the learning time before/after the point sampler and the
// fast solve, measured in one process (ratios stay meaningful on a busy
// machine).
//   Profile, per stage of the scene's cascade (intensityOptionsFor): the
//   feature evaluations (full-view path split into rendering, GaussianBlur
//   and the bilinear read; the point sampler with and without its model of
//   the image border), the sampler's disagreement with the views as the
//   law checks it (and whether that stage falls back to rendered views),
//   and the solve (SVD, Gram, normal equations in double and single
//   precision). "stage time" adds the dX of the path the law takes to the
//   single-precision solve: before = the sampler without its border model,
//   whole rendered views where it strays; after = with the border model,
//   rendered crops (IntensityLearningRender::Crop) where it strays.
//   Then makeJPlusIntensityLaw end to end, no cache: "before" = full views
//   + SVD (the previous default), "after" = the current default; with
//   --study-trials N, both laws' convergence study from the same poses.
#include <CLI/CLI.hpp>
#include "cli_checks.hpp"

#include <cstdio>
#include <ctime>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

#include "invjac/core/angles.hpp"
#include "invjac/core/atomic_file.hpp"
#include "invjac/core/interrupt.hpp"
#include "invjac/core/output_path.hpp"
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

// What every stage of the profile works on.
struct Setup {
  Scenario sc;
  ServoContext ctx;
  IntensityLawOptions opts;
  PinholeCamera cam;
  std::shared_ptr<const ViewRenderer> renderer;
  int threads = 0;
};

// The feature differences of one stage by every path, the solvers on the
// point-sampled ones, and the time of the path the law takes before and
// after the border model.
json profileStage(const Setup& u, std::size_t k, const std::shared_ptr<const SmoothedPointSampler>& sampler,
                  const std::shared_ptr<const SmoothedPointSampler>& sampler_no_border) {
  const Pose cdMo = u.sc.desired_cMo;
  const IntensityStageSpec& spec = u.opts.stages[k];
  auto features = std::make_shared<const IntensityFeatures>(u.cam, *u.sc.target, cdMo, spec.layout);
  const json per_view = profileFullView(*u.renderer, *features, cdMo, 20);
  const DisplacementDistribution dist = stageDistribution(u.opts, spec, planeDepth(cdMo, 0, 0));
  // The law's own check (checkSampler: 8 draws, 32 near the threshold);
  // before: 8 draws, threshold 6 % (8 % with the border model, docs/servo.md).
  // How much 8 draws move: the four groups of 8 among the first 32.
  const FunctionSampler draws = displacementSampler(dist);
  const Eigen::MatrixXd check = draws.draw(32, Rng::deriveSeed(u.ctx.seed, 0xA6EE0000 + k));
  const double gap_before = samplerDisagreement(*u.renderer, *sampler_no_border, *features, cdMo, check.leftCols(8));
  const SamplerCheck after = checkSampler(*u.renderer, *sampler, *features, cdMo, draws, u.ctx.seed, k);
  json groups = json::array();
  for (int g = 0; g < 4; ++g)
    groups.push_back(samplerDisagreement(*u.renderer, *sampler, *features, cdMo, check.middleCols(8 * g, 8)));
  const double gap_after = after.disagreement;
  const bool fb_before = gap_before > 0.06, fb_after = after.fallBack();
  const Eigen::MatrixXd dTheta = displacementSampler(dist).draw(spec.samples, Rng::deriveSeed(u.ctx.seed, k));
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(6);
  json st = {{"stage", k},
             {"samples", spec.samples},
             {"features", features->size()},
             {"sigma_px", spec.layout.blur_sigma_px},
             {"full_view", per_view},
             {"disagreement_no_border", gap_before},
             {"disagreement", gap_after},
             {"disagreement_draws", after.draws},
             {"disagreement_of_groups_of_8", groups},
             {"fallback_no_border", fb_before},
             {"fallback", fb_after}};
  Eigen::MatrixXd dX_full, dX_points, dX_nb, dX_crop;
  auto timeDX = [&](IntensityLearningRender render, const std::shared_ptr<const SmoothedPointSampler>& with,
                    Eigen::MatrixXd* dX) {
    const VectorFunction f = stageFeatureFunction(render, u.renderer, with, features, cdMo);
    Stopwatch w;
    const Eigen::VectorXd x0 = f(zero);
    *dX = featureDifferences(f, zero, x0, dTheta, u.threads);
    return w.ms();
  };
  st["full-view_dX_ms"] = timeDX(IntensityLearningRender::FullView, sampler, &dX_full);
  st["crop_dX_ms"] = timeDX(IntensityLearningRender::Crop, sampler, &dX_crop);
  st["crop_vs_full_max_abs"] = (dX_crop - dX_full).cwiseAbs().maxCoeff();
  st["points-no-border_dX_ms"] = timeDX(IntensityLearningRender::Points, sampler_no_border, &dX_nb);
  st["points_dX_ms"] = timeDX(IntensityLearningRender::Points, sampler, &dX_points);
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
  // How far the point-sampled features are from the full views', on all N draws.
  st["points_vs_full_relative_rms"] = (dX_points - dX_full).norm() / dX_full.norm();
  st["points_no_border_vs_full_relative_rms"] = (dX_nb - dX_full).norm() / dX_full.norm();
  const double solve = st["normal-float_ms"].get<double>();
  st["stage_ms_before"] = (fb_before ? st["full-view_dX_ms"] : st["points-no-border_dX_ms"]).get<double>() + solve;
  st["stage_ms_after"] = (fb_after ? st["crop_dX_ms"] : st["points_dX_ms"]).get<double>() + solve;
  st["crop_px"] = std::to_string(stageCrop(*features).width) + "x" + std::to_string(stageCrop(*features).height);
  return st;
}

void printStage(const json& st) {
  const json& v = st["full_view"];
  std::printf("%-5zu %5d %4d %5.1f | %7.3f %7.3f %7.3f | %7.1f%% %7.1f%% | %3s %3s | %8.1f %8.1f %8.1f | %7.1f %7.1f "
              "%7.1f | %8.1f %8.1f\n",
              st["stage"].get<std::size_t>() + 1, st["samples"].get<int>(), st["features"].get<int>(),
              st["sigma_px"].get<double>(), v["render_ms"].get<double>(), v["blur_ms"].get<double>(),
              v["read_ms"].get<double>(), 100 * st["disagreement_no_border"].get<double>(),
              100 * st["disagreement"].get<double>(), st["fallback_no_border"].get<bool>() ? "yes" : "no",
              st["fallback"].get<bool>() ? "yes" : "no", st["full-view_dX_ms"].get<double>(),
              st["points-no-border_dX_ms"].get<double>(), st["points_dX_ms"].get<double>(), st["svd_ms"].get<double>(),
              st["normal-double_ms"].get<double>(), st["normal-float_ms"].get<double>(),
              st["stage_ms_before"].get<double>(), st["stage_ms_after"].get<double>());
  std::printf("      crop %s px: dX in %.1f ms (max |dX_crop - dX_full| = %.2g)\n",
              st["crop_px"].get<std::string>().c_str(), st["crop_dX_ms"].get<double>(),
              st["crop_vs_full_max_abs"].get<double>());
  const json& g = st["disagreement_of_groups_of_8"];
  std::printf("      the check on %d draws; on the four groups of 8 among the first 32: %.1f / %.1f / %.1f / %.1f %%\n",
              st["disagreement_draws"].get<int>(), 100 * g[0].get<double>(), 100 * g[1].get<double>(),
              100 * g[2].get<double>(), 100 * g[3].get<double>());
  std::printf("      over the N draws |dX_points - dX_full| / |dX_full|: %.4f without the border model, %.4f with "
              "it; |J - J_svd| / |J_svd|: gram %.2g, normal %.2g, float %.2g\n",
              st["points_no_border_vs_full_relative_rms"].get<double>(), st["points_vs_full_relative_rms"].get<double>(),
              st["gram_relative_difference"].get<double>(), st["normal-double_relative_difference"].get<double>(),
              st["normal-float_relative_difference"].get<double>());
}

// The per-stage profile (feature paths, sampler disagreement, solvers).
void profileStages(const Setup& u, json& out) {
  const Pose cdMo = u.sc.desired_cMo;
  double min_blur = 1e300;
  for (const auto& s : u.opts.stages) min_blur = std::min(min_blur, s.layout.blur_sigma_px);
  Stopwatch sw;
  const std::shared_ptr<const SmoothedPointSampler> sampler = makeLearningSampler(u.cam, *u.sc.target, cdMo, min_blur);
  const double sampler_ms = sw.ms();
  std::printf("point sampler: scale space built in %.1f ms (once per target, shared by the stages)\n", sampler_ms);
  out["sampler_build_ms"] = sampler_ms;
  // The same scale space without the border model: the sampler before it.
  const std::shared_ptr<const SmoothedPointSampler> sampler_no_border =
      makeLearningSampler(u.cam, *u.sc.target, cdMo, min_blur, false);
  std::printf("%-5s %5s %4s %5s | %7s %7s %7s | %8s %8s | %3s %3s | %8s %8s %8s | %7s %7s %7s | %8s %8s\n", "stage",
              "N", "m", "sigma", "render", "blur", "read", "gap", "gap", "fb", "fb", "full dX", "pts dX", "pts dX",
              "svd", "normal", "nfloat", "stage", "stage");
  std::printf("%-5s %5s %4s %5s | %7s %7s %7s | %8s %8s | %3s %3s | %8s %8s %8s | %7s %7s %7s | %8s %8s\n", "", "",
              "", "px", "ms/view", "ms/view", "ms/view", "before", "after", "bef", "aft", "ms", "no bord", "border",
              "ms", "ms", "ms", "ms bef", "ms aft");
  json stages = json::array();
  double total_before = 0, total_after = 0;
  for (std::size_t k = 0; k < u.opts.stages.size(); ++k) {
    json st = profileStage(u, k, sampler, sampler_no_border);
    printStage(st);
    total_before += st["stage_ms_before"].get<double>();
    total_after += st["stage_ms_after"].get<double>();
    st.erase("crop_px");
    stages.push_back(st);
  }
  std::printf("stages (dX of the path the law takes + float solve): before the border model %.0f ms, with it %.0f "
              "ms, ratio %.1fx\n",
              total_before, total_after, total_before / total_after);
  out["stages_ms_before"] = total_before;
  out["stages_ms_after"] = total_after;
  out["stages"] = stages;
}

struct Laws {
  std::unique_ptr<IntensityCascadeLaw> before, after;
};

// End to end, no cache, the fastest of `repeats` runs of each.
Laws learnBoth(const Setup& u, int repeats, json& out) {
  IntensityLawOptions before = u.opts;
  before.learning_render = IntensityLearningRender::FullView;
  before.learning_solver = LearnSolver::SVD;
  // Wall time, and the process's CPU time (all threads): on a shared
  // machine CPU time / threads estimates the wall time when idle.
  double ms_before = 1e300, ms_after = 1e300, cpu_before = 1e300, cpu_after = 1e300;
  auto cpuMs = [] { return 1000.0 * static_cast<double>(std::clock()) / CLOCKS_PER_SEC; };
  Laws laws;
  for (int r = 0; r < repeats; ++r) {
    Stopwatch w;
    double c = cpuMs();
    laws.before = makeJPlusIntensityLaw(u.ctx, before);
    ms_before = std::min(ms_before, w.ms());
    cpu_before = std::min(cpu_before, cpuMs() - c);
    w.restart();
    c = cpuMs();
    laws.after = makeJPlusIntensityLaw(u.ctx, u.opts);
    ms_after = std::min(ms_after, w.ms());
    cpu_after = std::min(cpu_after, cpuMs() - c);
  }
  std::printf("learning the default cascade (%s, %s): before (full views, svd) %.0f ms, after (%s, %s) %.0f ms, "
              "ratio %.1fx\n",
              u.sc.name.c_str(), "no cache", ms_before, toString(u.opts.learning_render).c_str(),
              solverName(u.opts.learning_solver), ms_after, ms_before / ms_after);
  std::printf("CPU time (all threads): before %.0f ms, after %.0f ms (ratio %.1fx)\n", cpu_before, cpu_after,
              cpu_before / cpu_after);
  out["cpu_ms_before"] = cpu_before;
  out["cpu_ms_after"] = cpu_after;
  out["learn_ms_before"] = ms_before;
  out["learn_ms_after"] = ms_after;
  out["ratio"] = ms_before / ms_after;
  return laws;
}

// Same poses for both laws: the learning change must not cost convergence.
json studyBoth(const Scenario& sc, const Laws& laws, int trials) {
  StudyOptions so;
  so.trials = trials;
  so.levels = defaultRelativeStudyLevels();
  so.servo.max_iterations = 300;
  so.servo.max_translation_error_m = 3.0;
  so.progress = false;
  const StudyResult res = runStudy(sc, {laws.before.get(), laws.after.get()}, so);
  std::printf("%-24s %12s %12s   (%d trials per level, same poses)\n", "level", "before", "after", trials);
  json levels = json::array();
  for (std::size_t l = 0; l < res.levels.size(); ++l) {
    std::printf("%-24s %11.0f%% %11.0f%%\n", res.levels[l].label().c_str(), 100 * res.cells[l][0].rate(),
                100 * res.cells[l][1].rate());
    levels.push_back(
        {{"label", res.levels[l].label()}, {"before", res.cells[l][0].rate()}, {"after", res.cells[l][1].rate()}});
  }
  return levels;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Learning time of the jplus-intensity cascade: profile and before/after ratio in one process."};
  invjac::cli::standardOptions(app, "invjac-learn-servo");
  std::string scenario = "paper-rot50", json_path;
  int threads = 0, repeats = 1, study_trials = 0;
  bool profile = true;
  app.add_option("--scenario", scenario, "paper scenario name or scenario .json");
  app.add_option("--threads", threads, "learning threads (0: all cores)")->check(CLI::Range(0, 1024));
  app.add_option("--repeats", repeats, "end-to-end repeats (the fastest is kept)")->check(CLI::Range(1, 100));
  app.add_flag("!--no-profile", profile, "skip the per-stage profile");
  app.add_option("--json", json_path, "write the numbers as JSON to this file (none: not written)");
  app.add_option("--study-trials", study_trials,
                 "also run the study (relative default levels, 300 iterations) with both learned laws")
      ->check(CLI::Range(0, 100000));
  CLI11_PARSE(app, argc, argv);
  ignoreFileSizeSignal();
  try {
    if (!json_path.empty()) checkOutputFile("--json", json_path);  // before minutes of learning
    OutputPlan plan;
    for (const std::string& f : scenarioInputFiles(scenario)) plan.input("scenario file", f);
    plan.output("--json", json_path);
    plan.check();
    Progress::setEnabled(false);
    Setup u;
    u.sc = loadScenario(scenario);
    u.ctx = u.sc.context("", threads, false);
    u.opts = intensityOptionsFor(u.ctx);
    u.cam = downscaledCamera(u.sc.camera, u.opts.downscale);
    u.renderer = std::make_shared<const ViewRenderer>(u.cam, *u.sc.target, servoRenderOptions());  // as the law
    u.threads = threads;
    json out = {{"scenario", u.sc.name}, {"threads", resolveThreads(threads)}};
    std::printf("scenario %s, working view %dx%d, %d threads\n", u.sc.name.c_str(), u.cam.width, u.cam.height,
                resolveThreads(threads));
    if (profile) profileStages(u, out);
    const Laws laws = learnBoth(u, repeats, out);
    if (study_trials > 0) out["study"] = studyBoth(u.sc, laws, study_trials);
    if (!json_path.empty()) writeTextAtomic(json_path, out.dump(2) + "\n");
    return finishStandardOutput("invjac-learn-servo", 0);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "invjac-learn-servo: error: %s\n", e.what());
    return 1;
  }
}
