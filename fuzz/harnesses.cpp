#include "harnesses.hpp"

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <stdexcept>

#include "invjac/geometry/calibration_io.hpp"
#include "invjac/geometry/camera_io.hpp"
#include "invjac/io/csv.hpp"
#include "invjac/servo/scenario_io.hpp"
#include "invjac/scene/sequence.hpp"
#include "invjac/scene/target_io.hpp"
#include "invjac/track/track_file.hpp"
#include "invjac/track/model_io.hpp"

namespace invjac::fuzz {
namespace {

[[noreturn]] void finding(const std::string& what) {
  std::fprintf(stderr, "fuzz finding: %s\n", what.c_str());
  std::abort();
}

void check(bool ok, const std::string& what) {
  if (!ok) finding(what);
}

std::string text(const std::uint8_t* data, std::size_t size) {
  return std::string(reinterpret_cast<const char*>(data), size);
}

// Loaders that take a path get the bytes through a per-process temporary file.
std::string tempFile(const std::uint8_t* data, std::size_t size, const char* ext) {
  const auto path = std::filesystem::temp_directory_path() /
                    ("invjac-fuzz-" + std::to_string(::getpid()) + ext);
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  out.close();
  return path.string();
}

// Runs a parser: its documented exceptions are fine, any other is a finding.
template <typename Fn>
void expectCleanFailureOr(Fn fn) {
  try {
    fn();
  } catch (const std::invalid_argument&) {
  } catch (const std::runtime_error&) {
  } catch (const std::exception& e) {
    finding(std::string("unexpected exception type: ") + e.what());
  }
}

bool finiteCorners(const Corners& c) {
  for (const auto& p : c)
    if (!p.allFinite()) return false;
  return true;
}

}  // namespace

void cameraJson(const std::uint8_t* data, std::size_t size) {
  expectCleanFailureOr([&] {
    const PinholeCamera cam = parseCameraJson(text(data, size));
    cam.validate();  // an accepted camera must be valid...
    const PinholeCamera again = parseCameraJson(cameraToJson(cam));  // ...and round-trip
    check(again.fx == cam.fx && again.fy == cam.fy && again.cx == cam.cx && again.cy == cam.cy &&
              again.width == cam.width && again.height == cam.height,
          "camera JSON does not round-trip");
  });
}

void calibration(const std::uint8_t* data, std::size_t size) {
  expectCleanFailureOr([&] {
    CameraQuery frames;
    frames.width = 640;
    frames.height = 480;
    const CalibratedCamera cam = parseCalibration(text(data, size), "fuzz", frames);
    cam.validate();  // an accepted camera must be valid...
    const Eigen::Vector2d centre(cam.pinhole.cx, cam.pinhole.cy);
    check(cam.distort(centre).allFinite(), "calibration: the principal point does not map to a finite pixel");
  });
}

void targetJson(const std::uint8_t* data, std::size_t size) {
  expectCleanFailureOr([&] {
    const TargetSpec t = parseTargetJson(text(data, size));
    check(std::isfinite(t.width_m) && t.width_m > 0 && std::isfinite(t.height_m) && t.height_m > 0,
          "target JSON accepted a bad size");
    const TargetSpec again = parseTargetJson(targetToJson(t));
    check(again.texture == t.texture && again.width_m == t.width_m && again.height_m == t.height_m,
          "target JSON does not round-trip");
  });
}

void scenarioJson(const std::uint8_t* data, std::size_t size) {
  expectCleanFailureOr([&] {
    // A texture path other than "builtin" resolves against a directory that holds no images.
    const Scenario s = scenarioFromJson(text(data, size), "/nonexistent-invjac-fuzz", "fuzz");
    s.validate();
    check(std::isfinite(s.lambda) && s.lambda > 0 && s.max_iterations > 0, "scenario accepted a bad gain or count");
  });
}

void csv(const std::uint8_t* data, std::size_t size) {
  expectCleanFailureOr([&] {
    const CsvTable t = parseCsv(text(data, size));
    for (const auto& row : t.rows) check(row.size() == t.header.size(), "CSV row of the wrong width accepted");
    const CsvTable again = parseCsv(formatCsv(t));
    check(again.header == t.header && again.rows == t.rows, "CSV does not round-trip");
  });
}

void groundTruthCsv(const std::uint8_t* data, std::size_t size) {
  expectCleanFailureOr([&] {
    for (const auto& c : readGroundTruthCsv(tempFile(data, size, ".csv")))
      check(finiteCorners(c), "ground truth accepted non-finite corners");
  });
}

void posesCsv(const std::uint8_t* data, std::size_t size) {
  expectCleanFailureOr([&] {
    for (const auto& p : readPosesCsv(tempFile(data, size, ".csv")))
      check(p.rotation().allFinite() && p.translation().allFinite(), "poses accepted non-finite values");
  });
}

void trackFile(const std::uint8_t* data, std::size_t size) {
  expectCleanFailureOr([&] {
    for (const auto& row : readCornerTrack(tempFile(data, size, ".csv")))
      if (row.ok) check(finiteCorners(row.corners), "track file accepted non-finite corners in an ok row");
  });
}

void trackerModel(const std::uint8_t* data, std::size_t size) {
  expectCleanFailureOr([&] {
    const TrackerModel m = loadTrackerModel(tempFile(data, size, ".model"));
    (void)m;
  });
}

const std::vector<Target>& targets() {
  static const std::vector<Target> all = {
      {"camera_json", cameraJson}, {"calibration", calibration},   {"target_json", targetJson},
      {"scenario_json", scenarioJson},
      {"csv", csv},                {"groundtruth_csv", groundTruthCsv}, {"poses_csv", posesCsv},
      {"track_file", trackFile},   {"tracker_model", trackerModel},
  };
  return all;
}

}  // namespace invjac::fuzz
