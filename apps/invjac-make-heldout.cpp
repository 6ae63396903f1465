// invjac-make-heldout: writes a held-out tracking sequence folder rendered by
// the ray caster (scene/raycast.hpp), not by the renderer the tracker was
// tuned on: a photograph or drawn text on a planar target in a static world,
// with optional temporal motion blur, an occluding card, a moving light,
// jumps and noise. scripts/make-heldout.sh regenerates datasets/heldout/.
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
#include "invjac/scene/heldout.hpp"
#include "invjac/scene/sequence.hpp"

int main(int argc, char** argv) {
  invjac::installInterruptHandler();
  CLI::App app{"Writes a held-out sequence folder (docs/design.md) ray cast from a photograph or drawn text: "
               "frames/NNNN.png, groundtruth.csv, poses.csv, camera.json, target.json + texture.png, meta.json. "
               "Camera 320x240, f = 250 px."};
  invjac::cli::standardOptions(app, "invjac-make-heldout");
  invjac::HeldoutOptions o;
  bool json = false, quiet = false;
  app.add_option("--out", o.out_dir, "output sequence folder (created)")->required();
  app.add_option("--texture", o.texture_path, "target texture: an image file, or 'text' for a drawn page of text")
      ->required();
  app.add_option("--crop", o.crop, "x,y,w,h of the texture image to use")->delimiter(',')->expected(4);
  app.add_option("--occluder-texture", o.occluder_texture_path, "texture of the occluding card (default: drawn)")
      ->check(CLI::ExistingFile);
  app.add_option("--frames", o.frames, "number of frames")->check(CLI::Range(2, 10000));
  app.add_option("--seed", o.seed, "seed of every random draw")->check(invjac::cli::nonNegativeInteger());
  app.add_option("--target-px", o.target_px, "nominal target width in the image (px)")->check(CLI::Range(16.0, 2000.0));
  app.add_option("--speed", o.speed, "how fast the camera moves along its path (1: one to two cycles)")
      ->check(CLI::Range(0.01, 10.0));
  app.add_option("--tilt", o.tilt_deg, "out-of-plane rotation amplitude (deg)")->check(CLI::Range(0.0, 70.0));
  app.add_option("--roll", o.roll_deg, "rotation about the optical axis, amplitude (deg)")->check(CLI::Range(0.0, 180.0));
  app.add_option("--depth-ratio", o.depth_ratio, "depth varies by +- this share")->check(CLI::Range(0.0, 0.6));
  app.add_option("--exposure", o.exposure, "motion blur: exposure as a share of the frame interval (0: none)")
      ->check(CLI::Range(0.0, 1.0));
  app.add_option("--occluder-passes", o.occluder_passes, "times a card crosses between camera and target")
      ->check(CLI::Range(0, 10));
  app.add_flag("--light-change", o.light_change, "the point light moves and the exposure steps");
  app.add_option("--jumps", o.jumps, "frames at which the camera skips ahead along its path")->check(CLI::Range(0, 1000));
  app.add_option("--jump-frames", o.jump_frames, "how far a jump skips (frames of motion)")->check(CLI::Range(1.0, 100.0));
  app.add_option("--noise", o.noise_sigma, "Gaussian noise sigma, gray levels")->check(CLI::Range(0.0, 50.0));
  app.add_option("--supersampling", o.supersampling, "n x n rays per pixel")->check(CLI::Range(1, 16));
  app.add_option("--threads", o.threads, "worker threads (0: all); the output does not depend on it")
      ->check(CLI::Range(0, 1024));
  app.add_flag("--quiet", quiet, "no progress on stderr");
  app.add_flag("--json", json, "print meta.json as the last thing on stdout");
  CLI11_PARSE(app, argc, argv);

  const invjac::NewFolder created(o.out_dir);
  try {
    invjac::checkSequenceOutputFolder("--out", o.out_dir);  // before rendering anything
    invjac::OutputPlan plan;
    if (o.texture_path != "text") plan.input("texture (--texture)", o.texture_path);
    plan.input("occluder texture (--occluder-texture)", o.occluder_texture_path);
    plan.outputFolder("--out", o.out_dir);
    plan.check();
    o.progress = !quiet;
    invjac::Progress::setEnabled(!quiet);
    const invjac::HeldoutSummary s = invjac::generateHeldoutSequence(o);
    std::printf("wrote %s: %d frames, corner motion per frame mean %.2f px, max %.2f px; target fully inside in %d "
                "frames, %zu jumps, card over the target in %zu frames\n",
                o.out_dir.c_str(), s.frames, s.motion_mean_px, s.motion_max_px, s.frames_inside, s.jump_frames.size(),
                s.occluded_frames.size());
    if (json) {
      nlohmann::ordered_json j = nlohmann::ordered_json::parse(s.meta_json);
      j["out"] = o.out_dir;
      std::printf("%s\n", j.dump().c_str());
    }
  } catch (const invjac::Interrupted& e) {
    std::cerr << "invjac-make-heldout: " << e.what() << "\n";
    return invjac::interruptExitCode();
  } catch (const std::exception& e) {
    std::fflush(stdout);
    created.removeIfNew();  // no partial folder
    std::cerr << "invjac-make-heldout: error: " << e.what() << "\n";
    return 1;
  }
  return invjac::finishStandardOutput("invjac-make-heldout", 0);
}
