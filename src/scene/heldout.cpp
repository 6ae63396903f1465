#include "invjac/scene/heldout.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <optional>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "invjac/core/angles.hpp"
#include "invjac/core/interrupt.hpp"
#include "invjac/core/parallel.hpp"
#include "invjac/core/progress.hpp"
#include "invjac/core/random.hpp"
#include "invjac/io/image_file.hpp"
#include "invjac/scene/motion.hpp"
#include "invjac/scene/perturb.hpp"
#include "invjac/scene/raycast.hpp"
#include "invjac/scene/sequence.hpp"
#include "invjac/scene/target.hpp"
#include "invjac/geometry/corners.hpp"

namespace invjac {
// Named, so that a unity build does not merge these helpers with other files' anonymous ones.
namespace heldout_generation {
namespace {

// Sub-streams of the seed, one per kind of draw.
enum Stream : std::uint64_t { kPath = 1, kJumps, kOccluder, kLight, kBackground, kNoise = 1u << 20 };

void validate(const HeldoutOptions& o) {
  if (o.out_dir.empty()) throw std::invalid_argument("heldout: no output folder");
  if (o.texture_path.empty()) throw std::invalid_argument("heldout: no texture (an image file or 'text')");
  if (o.frames < 2 || o.frames > 10000) throw std::invalid_argument("heldout: frames must be in [2, 10000]");
  if (!(o.target_px >= 16)) throw std::invalid_argument("heldout: target must be at least 16 px wide");
  if (!(o.speed > 0 && o.speed <= 10)) throw std::invalid_argument("heldout: speed must be in (0, 10]");
  if (!(o.exposure >= 0 && o.exposure <= 1)) throw std::invalid_argument("heldout: exposure must be in [0, 1]");
  if (o.occluder_passes < 0 || o.occluder_passes > 10) throw std::invalid_argument("heldout: occluder passes in [0, 10]");
  if (o.jumps < 0 || o.jumps > o.frames / 4) throw std::invalid_argument("heldout: at most frames / 4 jumps");
  if (!(o.noise_sigma >= 0 && o.noise_sigma <= 50)) throw std::invalid_argument("heldout: noise sigma in [0, 50]");
  if (!o.crop.empty() && o.crop.size() != 4) throw std::invalid_argument("heldout: crop is x, y, w, h");
  o.camera.validate();
}

cv::Mat readHeldoutImage(const std::string& path, const std::string& what) {
  cv::Mat img;
  try {
    img = readImageFile(path, cv::IMREAD_GRAYSCALE);
  } catch (const std::exception& e) {
    throw std::runtime_error("heldout: cannot read " + what + " image '" + path + "': " + e.what());
  }
  if (img.empty()) throw std::runtime_error("heldout: cannot read " + what + " image '" + path + "'");
  return img;
}

// Ray casting reads the texture at most ~supersampling times per texel side;
// beyond that it would alias, so the texture is brought to about twice the
// target's nominal size in the image first (area averaging).
cv::Mat loadTexture(const HeldoutOptions& o) {
  cv::Mat img = o.texture_path == "text" ? drawTextTexture(640, 480) : readHeldoutImage(o.texture_path, "texture");
  if (!o.crop.empty()) {
    const cv::Rect r(o.crop[0], o.crop[1], o.crop[2], o.crop[3]);
    if (r.width < 8 || r.height < 8 || (r & cv::Rect(0, 0, img.cols, img.rows)) != r)
      throw std::invalid_argument("heldout: crop is not inside the " + std::to_string(img.cols) + "x" +
                                  std::to_string(img.rows) + " texture image");
    img = img(r).clone();
  }
  const double want = 2 * o.target_px;
  if (img.cols > want) {
    cv::Mat small;
    cv::resize(img, small, cv::Size(static_cast<int>(want), static_cast<int>(std::lround(want * img.rows / img.cols))),
               0, 0, cv::INTER_AREA);
    img = small;
  }
  return img;
}

// A smooth, low-contrast background (a wall): sums of random waves.
cv::Mat backgroundTexture(std::uint64_t seed) {
  Rng rng = Rng::stream(seed, kBackground);
  cv::Mat t(256, 256, CV_32FC1);
  struct Wave { double kx, ky, phase, amp; };
  std::vector<Wave> waves;
  for (int i = 0; i < 6; ++i)
    waves.push_back({rng.uniform(-0.08, 0.08), rng.uniform(-0.08, 0.08), rng.uniform(0, 2 * kPi), rng.uniform(6, 14)});
  for (int y = 0; y < t.rows; ++y)
    for (int x = 0; x < t.cols; ++x) {
      double v = 120;
      for (const Wave& w : waves) v += w.amp * std::sin(w.kx * x + w.ky * y + w.phase);
      t.at<float>(y, x) = static_cast<float>(v);
    }
  return t;
}

// The occluding card: an image, or drawn bars and discs.
cv::Mat occluderTexture(const HeldoutOptions& o) {
  cv::Mat img;
  if (!o.occluder_texture_path.empty()) {
    img = readHeldoutImage(o.occluder_texture_path, "occluder");
    cv::resize(img, img, cv::Size(128, std::max(8, 128 * img.rows / img.cols)), 0, 0, cv::INTER_AREA);
  } else {
    img = cv::Mat(96, 128, CV_8UC1, cv::Scalar(70));
    for (int x = 0; x < img.cols; x += 16) cv::rectangle(img, cv::Rect(x, 0, 7, img.rows), cv::Scalar(150), cv::FILLED);
    cv::circle(img, cv::Point(64, 48), 22, cv::Scalar(220), cv::FILLED, cv::LINE_AA);
  }
  cv::Mat f;
  img.convertTo(f, CV_32F);
  return f;
}

// The camera's path: every pose parameter a sum of two sines of random
// frequency and phase; s is the path's time in frames.
struct Path {
  double depth;        // nominal distance to the target
  double ex, ey;       // image-centre excursion (metres at the nominal depth)
  struct Sine { double a, w, p; };
  std::array<std::array<Sine, 2>, 6> s;  // tx, ty, tz ratio, rx, ry, rz
  Pose at(double t) const {
    auto v = [&](int i) { return s[i][0].a * std::sin(s[i][0].w * t + s[i][0].p) + s[i][1].a * std::sin(s[i][1].w * t + s[i][1].p); };
    const Eigen::Matrix3d R = rotationExp({0, 0, v(5)}) * rotationExp({v(3), 0, 0}) * rotationExp({0, v(4), 0});
    return Pose(R, Eigen::Vector3d(v(0), v(1), depth * (1 + v(2))));
  }
};

Path drawPath(const HeldoutOptions& o, double width_m, double span, Rng& rng) {
  Path p;
  p.depth = o.camera.fx * width_m / o.target_px;
  const double ex = 0.22 * o.camera.width * p.depth / o.camera.fx, ey = 0.15 * o.camera.height * p.depth / o.camera.fy;
  const double amp[6] = {ex, ey, o.depth_ratio, o.tilt_deg * kDegree, o.tilt_deg * kDegree, o.roll_deg * kDegree};
  for (int i = 0; i < 6; ++i)
    for (int k = 0; k < 2; ++k) {
      // About one to two cycles over the path for the main wave, faster for the second.
      const double cycles = (k == 0 ? rng.uniform(0.8, 1.8) : rng.uniform(2.5, 4.0)) * o.speed;
      p.s[i][k] = {amp[i] * (k == 0 ? 0.7 : 0.3), 2 * kPi * cycles / span, rng.uniform(0, 2 * kPi)};
    }
  return p;
}

// The rectangle's corners (TL, TR, BR, BL) projected for pose cMo.
Corners projectRect(const PinholeCamera& cam, double w, double h, const Pose& cMo) {
  const double x[4] = {-0.5 * w, 0.5 * w, 0.5 * w, -0.5 * w}, y[4] = {-0.5 * h, -0.5 * h, 0.5 * h, 0.5 * h};
  Corners c;
  for (int i = 0; i < 4; ++i) c[static_cast<std::size_t>(i)] = cam.project(cMo * Eigen::Vector3d(x[i], y[i], 0));
  return c;
}

bool quadInside(const Corners& c, const PinholeCamera& cam, double margin) {
  return std::all_of(c.begin(), c.end(), [&](const Eigen::Vector2d& p) { return cam.contains(p, margin); });
}

// Everything a frame is rendered from.
struct Scene {
  cv::Mat texture8;                 // the target's texture as written to texture.png
  std::vector<RaycastPlane> planes; // target, background, card
  Path path;
  std::vector<double> t;            // path time of each frame
  std::vector<int> jump_frames;
  double exposure_span = 0;         // path time covered by one exposure
  struct Pass { int first, last; double y, tilt; };
  std::vector<Pass> passes;
  double card_depth = 0, card_width = 0;
  struct LightPath { double ax, ay, wx, wy, px, py; } light{};
  std::vector<double> gain;         // exposure gain per frame
};

// The card's pose in the camera frame at (fractional) frame f: it crosses the
// image from left to right during each pass, between camera and target.
std::optional<Pose> cardPose(const Scene& sc, const HeldoutOptions& o, double f) {
  for (const auto& pass : sc.passes) {
    if (f < pass.first - 1 || f > pass.last + 1) continue;
    const double u = (f - pass.first) / std::max(1, pass.last - pass.first);
    const double half_w_img = 0.5 * sc.card_width * o.camera.fx / sc.card_depth;
    const double x_img = -half_w_img + u * (o.camera.width + 2 * half_w_img);
    const Eigen::Vector3d t((x_img - o.camera.cx) * sc.card_depth / o.camera.fx,
                            (pass.y - o.camera.cy) * sc.card_depth / o.camera.fy, sc.card_depth);
    return Pose(rotationExp({0, 0, pass.tilt + 0.6 * u}), t);
  }
  return std::nullopt;
}

Scene makeScene(const HeldoutOptions& o) {
  Scene sc;
  sc.texture8 = loadTexture(o);
  cv::Mat tex;
  sc.texture8.convertTo(tex, CV_32F);
  const double width_m = 1.0, height_m = static_cast<double>(tex.rows) / tex.cols;
  sc.planes.push_back({tex, width_m, height_m, true});
  sc.planes.push_back({backgroundTexture(o.seed), 12.0, 12.0, false});  // a wall lit on its own

  // Jumps: the path time skips ahead at evenly spread frames (jittered).
  Rng jr = Rng::stream(o.seed, kJumps);
  for (int j = 0; j < o.jumps; ++j) {
    const int at = static_cast<int>((j + 1.0) * o.frames / (o.jumps + 1) + jr.uniform(-0.2, 0.2) * o.frames / (o.jumps + 1));
    sc.jump_frames.push_back(std::clamp(at, 2, o.frames - 1));
  }
  sc.t.resize(static_cast<std::size_t>(o.frames));
  double t = 0;
  for (int k = 0; k < o.frames; ++k) {
    if (std::find(sc.jump_frames.begin(), sc.jump_frames.end(), k) != sc.jump_frames.end()) t += o.jump_frames;
    sc.t[static_cast<std::size_t>(k)] = t;
    t += 1;
  }
  const double span = t;
  sc.exposure_span = o.exposure;

  // A path whose first frame shows the whole target with a margin and that
  // keeps it whole in view on nearly every frame.
  Rng pr = Rng::stream(o.seed, kPath);
  bool found = false;
  for (int attempt = 0; attempt < 200 && !found; ++attempt) {
    sc.path = drawPath(o, width_m, span, pr);
    int inside = 0;
    for (double tk : sc.t) inside += quadInside(projectRect(o.camera, width_m, height_m, sc.path.at(tk)), o.camera, 0);
    found = quadInside(projectRect(o.camera, width_m, height_m, sc.path.at(0)), o.camera, 4) && inside >= 0.9 * o.frames;
  }
  if (!found) throw std::runtime_error("heldout: no camera path keeps the target in view; make it smaller");

  if (o.occluder_passes > 0) {
    Rng orng = Rng::stream(o.seed, kOccluder);
    sc.card_depth = 0.55 * sc.path.depth;
    sc.card_width = 0.45 * width_m * sc.card_depth / sc.path.depth;  // 45 % of the target's width in the image
    const cv::Mat card = occluderTexture(o);
    sc.planes.push_back({card, sc.card_width, sc.card_width * card.rows / card.cols, true});
    const int slot = o.frames / o.occluder_passes;
    for (int p = 0; p < o.occluder_passes; ++p) {
      const int len = static_cast<int>(orng.uniform(0.45, 0.7) * slot);
      const int first = p * slot + static_cast<int>(orng.uniform(0.1, 0.3) * slot);
      sc.passes.push_back({first, std::min(o.frames - 1, first + len),
                           o.camera.cy + orng.uniform(-0.2, 0.2) * o.camera.height, orng.uniform(-0.5, 0.5)});
    }
  }

  Rng lr = Rng::stream(o.seed, kLight);
  sc.light = {o.light_change ? 1.2 * sc.path.depth : 0.0, o.light_change ? 0.8 * sc.path.depth : 0.0,
              2 * kPi * lr.uniform(0.6, 1.2) / o.frames, 2 * kPi * lr.uniform(0.6, 1.2) / o.frames,
              lr.uniform(0, 2 * kPi), lr.uniform(0, 2 * kPi)};
  // Exposure: 1, or with light changes an auto-exposure that steps every
  // 20-40 frames to a new level in [0.7, 1.3].
  sc.gain.assign(static_cast<std::size_t>(o.frames), 1.0);
  if (o.light_change) {
    double g = 1.0;
    int next = static_cast<int>(lr.uniform(20, 40));
    for (int k = 0; k < o.frames; ++k) {
      if (k == next) g = lr.uniform(0.7, 1.3), next += static_cast<int>(lr.uniform(20, 40));
      sc.gain[static_cast<std::size_t>(k)] = g;
    }
  }
  return sc;
}

// The background plane sits 1.5 nominal depths behind the target, parallel to it.
Pose backgroundPose(const Pose& cMo, const Scene& sc) {
  return cMo * Pose(Eigen::Matrix3d::Identity(), Eigen::Vector3d(0, 0, 1.5 * sc.path.depth));
}

cv::Mat renderFrame(const HeldoutOptions& o, const Scene& sc, int k) {
  const double tk = sc.t[static_cast<std::size_t>(k)];
  const auto poses_at = [&](double s) {
    const double dt = (s - 0.5) * sc.exposure_span;  // centred on the frame's instant
    const Pose cMo = sc.path.at(tk + dt);
    PlanePoses p = {cMo, backgroundPose(cMo, sc)};
    if (sc.planes.size() > 2) {
      // A card out of its passes is parked far to the side, out of view.
      const std::optional<Pose> card = cardPose(sc, o, k + dt);
      p.push_back(card ? *card : Pose(Eigen::Matrix3d::Identity(), Eigen::Vector3d(1e3, 0, 1)));
    }
    return p;
  };
  RaycastLight light;
  // Far behind the camera by default, so that a tilted target is lit almost
  // evenly (a point light at the camera makes the near side of a tilted
  // target up to twice as bright as the far side); with light changes it
  // comes closer and sweeps sideways.
  const double back = o.light_change ? 1.0 : 4.0;
  light.position_c = {sc.light.ax * std::sin(sc.light.wx * k + sc.light.px),
                      sc.light.ay * std::sin(sc.light.wy * k + sc.light.py), -back * sc.path.depth};
  light.reference_distance_m = (1 + back) * sc.path.depth;
  RaycastOptions ro;
  ro.supersampling = o.supersampling;
  ro.time_samples = o.exposure > 0 ? 8 : 1;
  ro.seed = Rng::deriveSeed(o.seed, static_cast<std::uint64_t>(k));
  cv::Mat view = raycastView(o.camera, sc.planes, poses_at, light, ro);
  applyGainBias(view, sc.gain[static_cast<std::size_t>(k)], 0);
  if (o.noise_sigma > 0) {
    Rng noise = Rng::stream(o.seed, kNoise + static_cast<std::uint64_t>(k));
    addGaussianNoise(view, o.noise_sigma, noise);
  }
  cv::Mat frame;
  view.convertTo(frame, CV_8U);
  return frame;
}

// Frames where the card's image covers part of the target's quadrilateral
// (bounding boxes overlap), from the ground truth.
bool cardOverTarget(const Scene& sc, const HeldoutOptions& o, int k, const Corners& target) {
  const std::optional<Pose> card = cardPose(sc, o, k);
  if (!card) return false;
  const Corners c = projectRect(o.camera, sc.planes[2].width_m, sc.planes[2].height_m, *card);
  auto box = [](const Corners& q) {
    Eigen::Vector2d lo = q[0], hi = q[0];
    for (const auto& p : q) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
    return std::make_pair(lo, hi);
  };
  const auto [alo, ahi] = box(c);
  const auto [blo, bhi] = box(target);
  return alo.x() < bhi.x() && blo.x() < ahi.x() && alo.y() < bhi.y() && blo.y() < ahi.y();
}

std::string metaJson(const HeldoutOptions& o, const Scene& sc, const HeldoutSummary& sum) {
  nlohmann::ordered_json m;
  m["generator"] = "invjac-make-heldout";
  m["renderer"] = "raycast";
  m["seed"] = o.seed;
  m["frames"] = o.frames;
  // The image's file name only: the folder keeps the texture itself, and no
  // path of the machine it was made on.
  m["texture"] = o.texture_path.substr(o.texture_path.find_last_of('/') + 1);
  if (!o.occluder_texture_path.empty())
    m["occluder_texture"] = o.occluder_texture_path.substr(o.occluder_texture_path.find_last_of('/') + 1);
  if (!o.crop.empty()) m["crop"] = o.crop;
  m["target_px"] = o.target_px;
  m["speed"] = o.speed;
  m["tilt_deg"] = o.tilt_deg;
  m["roll_deg"] = o.roll_deg;
  m["depth_ratio"] = o.depth_ratio;
  m["supersampling"] = o.supersampling;
  m["perturbations"] = {{"exposure", o.exposure},
                        {"occluder_passes", o.occluder_passes},
                        {"light_change", o.light_change},
                        {"jumps", o.jumps},
                        {"jump_frames", o.jump_frames},
                        {"noise_sigma", o.noise_sigma}};
  m["corner_motion_px"] = {{"mean", sum.motion_mean_px}, {"max", sum.motion_max_px}};
  m["frames_target_inside"] = sum.frames_inside;
  m["jump_at"] = sc.jump_frames;
  m["occluded_frames"] = sum.occluded_frames.size();
  return m.dump(2);
}

HeldoutSummary generate(const HeldoutOptions& o) {
  validate(o);
  const Scene sc = makeScene(o);
  const PlanarTarget target(sc.texture8, sc.planes[0].width_m, sc.planes[0].height_m);
  const SequenceWriter writer(o.out_dir, o.camera, target);
  writer.removeStale(static_cast<std::size_t>(o.frames));

  Progress progress("ray casting " + std::to_string(o.frames) + " frames", static_cast<std::size_t>(o.frames),
                    o.progress);
  try {
    parallelFor(
        static_cast<std::size_t>(o.frames),
        [&](std::size_t i) {
          writer.writeFrame(i, renderFrame(o, sc, static_cast<int>(i)));
          progress.tick();
        },
        o.threads);
  } catch (const Interrupted&) {
    // Every frame file is whole (atomic writes), but the files that mark the folder done are not written.
    throw Interrupted("interrupted: sequence folder '" + o.out_dir +
                      "' is incomplete (some frames, no groundtruth.csv, poses.csv or meta.json)");
  }
  progress.finish();

  HeldoutSummary sum;
  sum.frames = o.frames;
  sum.jump_frames = sc.jump_frames;
  std::vector<Pose> poses;
  std::vector<Corners> corners;
  for (int k = 0; k < o.frames; ++k) {
    poses.push_back(sc.path.at(sc.t[static_cast<std::size_t>(k)]));
    corners.push_back(projectRect(o.camera, target.widthMetres(), target.heightMetres(), poses.back()));
    sum.frames_inside += quadInside(corners.back(), o.camera, 0);
    if (!sc.passes.empty() && cardOverTarget(sc, o, k, corners.back())) sum.occluded_frames.push_back(k);
    if (k > 0) {
      const double d = cornerDistance(corners[static_cast<std::size_t>(k - 1)], corners.back());
      sum.motion_mean_px += d / (o.frames - 1);
      sum.motion_max_px = std::max(sum.motion_max_px, d);
    }
  }
  sum.meta_json = metaJson(o, sc, sum);
  writer.finish(corners, poses, sum.meta_json);
  return sum;
}

}  // namespace
}  // namespace heldout_generation


cv::Mat drawTextTexture(int width, int height) {
  // Big, bold letters: seen ~130 px wide, a stroke stays 2-3 px thick, as
  // text is when someone tracks it (finer print is aliasing, not texture).
  cv::Mat page(height, width, CV_8UC1, cv::Scalar(235));
  const char* lines[] = {"invjac", "J+ = dT dX+", "Jurie & Dhome", "PAMI 2002"};
  const int fonts[] = {cv::FONT_HERSHEY_DUPLEX, cv::FONT_HERSHEY_SIMPLEX, cv::FONT_HERSHEY_COMPLEX,
                       cv::FONT_HERSHEY_TRIPLEX};
  const double s = width / 640.0;
  for (int i = 0; i < 4; ++i)
    cv::putText(page, lines[i], cv::Point(static_cast<int>(24 * s), static_cast<int>((100 + 112 * i) * s)), fonts[i],
                (i == 0 ? 3.2 : 2.0) * s, cv::Scalar(20), static_cast<int>(std::lround((i == 0 ? 12 : 8) * s)),
                cv::LINE_AA);
  return page;
}

HeldoutSummary generateHeldoutSequence(const HeldoutOptions& o) { return heldout_generation::generate(o); }

}  // namespace invjac
