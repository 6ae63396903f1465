// invjac-make-dataset: writes a synthetic tracking sequence folder (frames,
// ground-truth corners and poses, camera, target, meta.json) rendered from a
// smooth random camera trajectory around a planar target.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>
#include <iostream>
#include <nlohmann/json.hpp>

#include "cli_checks.hpp"

#include "invjac/core/atomic_file.hpp"
#include "invjac/core/interrupt.hpp"
#include "invjac/core/output_path.hpp"
#include "invjac/core/progress.hpp"
#include "invjac/scene/dataset.hpp"
#include "invjac/scene/sequence.hpp"

int main(int argc, char** argv) {
  invjac::installInterruptHandler();
  CLI::App app{"Writes a synthetic sequence folder: frames/NNNN.png, groundtruth.csv, poses.csv, camera.json, "
               "target.json + texture.png and meta.json (docs/design.md). Camera 640x480, f = 500 px; target about "
               "250 px wide in the image."};
  invjac::cli::standardOptions(app, "invjac-make-dataset");
  invjac::DatasetOptions opt;
  std::string motion = "slow";
  bool json = false, quiet = false;
  app.add_option("--out", opt.out_dir, "output sequence folder (created)")->required();
  app.add_option("--texture", opt.texture_path, "target texture image (default: the built-in texture)")
      ->check(CLI::ExistingFile);
  app.add_option("--motion", motion, "motion model: 1-3 px (slow), 4-10 (medium), 10-20 (fast), 20-35 (very-fast) "
                                     "of corner motion per frame; leave-view slides the target out and back")
      ->check(CLI::IsMember({"slow", "medium", "fast", "very-fast", "leave-view"}));
  app.add_option("--frames", opt.frames, "number of frames")->check(CLI::Range(2, 100000));
  app.add_option("--seed", opt.seed, "seed of every random draw")->check(invjac::cli::nonNegativeInteger());
  app.add_flag("--photometric", opt.photometric, "smooth gain (0.6-1.4) and bias (+-30) changes");
  app.add_flag("--blur", opt.blur, "motion blur along the target's image motion");
  app.add_flag("--occluder", opt.occluder, "a moving striped patch that crosses the target");
  app.add_option("--noise", opt.noise_sigma, "Gaussian noise sigma, gray levels")->check(CLI::Range(0.0, 100.0));
  app.add_option("--threads", opt.threads, "worker threads (0: all); the output does not depend on it")
      ->check(CLI::Range(0, 1024));
  app.add_flag("--quiet", quiet, "no progress on stderr");
  app.add_flag("--json", json, "print a machine-readable summary as the last thing on stdout");
  CLI11_PARSE(app, argc, argv);

  const invjac::NewFolder created(opt.out_dir);
  try {
    invjac::checkSequenceOutputFolder("--out", opt.out_dir);  // before rendering anything
    invjac::OutputPlan plan;
    plan.input("texture (--texture)", opt.texture_path);
    plan.outputFolder("--out", opt.out_dir);
    plan.check();
    opt.motion = invjac::parseMotionModel(motion);
    opt.progress = !quiet;
    invjac::Progress::setEnabled(!quiet);
    const invjac::DatasetSummary s = invjac::generateDataset(opt);
    std::printf("wrote %s: %d frames, motion %s, corner motion per frame mean %.2f px, max %.2f px, min %.2f px; "
                "target fully inside in %d frames, fully outside in %d\n",
                opt.out_dir.c_str(), s.frames, motion.c_str(), s.motion_mean_px, s.motion_max_px, s.motion_min_px,
                s.frames_inside, s.frames_outside);
    if (json) {
      nlohmann::ordered_json j = nlohmann::ordered_json::parse(s.meta_json);
      j["out"] = opt.out_dir;
      std::printf("%s\n", j.dump().c_str());
    }
  } catch (const invjac::Interrupted& e) {
    std::cerr << "invjac-make-dataset: " << e.what() << "\n";
    return invjac::interruptExitCode();
  } catch (const std::exception& e) {
    std::fflush(stdout);
    created.removeIfNew();  // no partial folder
    std::cerr << "invjac-make-dataset: error: " << e.what() << "\n";
    return 1;
  }
  return invjac::finishStandardOutput("invjac-make-dataset", 0);
}
