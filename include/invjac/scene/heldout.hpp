#pragma once
// Held-out tracking sequences: a photograph (or drawn text) on a planar
// target, filmed by a camera moving in a static world and rendered by the ray
// caster (scene/raycast.hpp), not by the ViewRenderer the tracker was tuned
// on. The world has a textured background plane behind the target (parallax),
// optionally a card that passes between camera and target (an occluder that
// enters and leaves), a point light that moves and an exposure that steps
// (illumination change), temporal motion blur, and jumps (the camera skips
// ahead along its path, as when frames are dropped). Written as a sequence
// folder (scene/sequence.hpp) with ground truth at the middle of each
// frame's exposure. Deterministic in the seed, independent of the threads.
#include <cstdint>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "invjac/geometry/camera.hpp"

namespace invjac {

struct HeldoutOptions {
  std::string out_dir;
  std::string texture_path;             // image file; "text" draws a page of text with OpenCV
  std::vector<int> crop;                // optional x, y, w, h of the texture image to use
  std::string occluder_texture_path;    // the occluding card's texture ("" : a drawn pattern)
  PinholeCamera camera{250, 250, 159.5, 119.5, 320, 240};
  int frames = 120;
  std::uint64_t seed = 1;
  double target_px = 130;     // nominal target width in the image
  double speed = 1.0;         // scales how fast the camera moves along its path
  double tilt_deg = 25;       // out-of-plane rotation amplitude
  double roll_deg = 15;       // rotation about the optical axis
  double depth_ratio = 0.2;   // depth varies by +-depth_ratio
  double exposure = 0;        // motion blur: exposure as a share of the frame interval (0: none)
  int occluder_passes = 0;    // times a card crosses the target
  bool light_change = false;  // the light moves and the exposure steps
  int jumps = 0;              // frames at which the camera skips ahead
  double jump_frames = 8;     // how far a jump skips, in frames of motion
  double noise_sigma = 0;     // Gaussian noise, gray levels
  int supersampling = 4;      // rays per pixel side
  int threads = 0;            // 0: all
  bool progress = true;
};

struct HeldoutSummary {
  int frames = 0;
  double motion_mean_px = 0, motion_max_px = 0;
  int frames_inside = 0;            // whole target inside the image
  std::vector<int> jump_frames;     // frames reached by a jump
  std::vector<int> occluded_frames; // frames where the card covers part of the target
  std::string meta_json;
};

// Throws std::invalid_argument for bad options, std::runtime_error for I/O.
HeldoutSummary generateHeldoutSequence(const HeldoutOptions& options);

// The page of text used for texture "text": deterministic, w x h gray.
cv::Mat drawTextTexture(int width, int height);

}  // namespace invjac
