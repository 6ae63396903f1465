#include "invjac/servo/scenario_io.hpp"

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>
#include <type_traits>

#include "invjac/core/angles.hpp"
#include "invjac/core/atomic_file.hpp"
#include "invjac/io/json.hpp"

namespace fs = std::filesystem;
using nlohmann::json;

namespace invjac {
namespace {

// Scenario files report errors as "scenario: ..." (strict JSON: docs/scenario.md).
const std::string kContext = "scenario";

void checkKeys(const json& j, const std::string& where, std::initializer_list<const char*> allowed) {
  io::rejectUnknownFields(j, allowed, kContext, where);
}

double number(const json& j, const std::string& what) { return io::asNumber(j, what, kContext); }

int integer(const json& j, const std::string& what) { return io::asInteger(j, what, kContext); }

Eigen::Vector3d vector3(const json& j, const std::string& what) {
  if (!j.is_array() || j.size() != 3) throw std::invalid_argument("scenario: '" + what + "' must be an array of 3 numbers");
  return {number(j[0], what + "[0]"), number(j[1], what + "[1]"), number(j[2], what + "[2]")};
}

Pose pose(const json& j, const std::string& where, const Pose& fallback) {
  checkKeys(j, where, {"translation_m", "rotation_thetau_deg"});
  Eigen::Vector3d t = fallback.translation(), r = fallback.thetaU();
  if (j.contains("translation_m")) t = vector3(j["translation_m"], where + ".translation_m");
  if (j.contains("rotation_thetau_deg")) r = vector3(j["rotation_thetau_deg"], where + ".rotation_thetau_deg") * kDegree;
  return Pose::fromThetaU(t, r);
}

template <typename T>
void optionalField(const json& j, const char* key, const std::string& where, std::optional<T>& out) {
  if (!j.contains(key)) return;
  const std::string what = where + "." + key;
  if constexpr (std::is_same_v<T, int>) out = integer(j[key], what);
  else out = number(j[key], what);
}

IntensityStageOptions stageOptions(const json& j, const std::string& where) {
  checkKeys(j, where, {"samples", "grid", "blur_px", "max_rotation_deg", "max_translation_m", "max_roll_deg", "ridge"});
  IntensityStageOptions st;
  optionalField(j, "samples", where, st.samples);
  optionalField(j, "grid", where, st.grid);
  optionalField(j, "blur_px", where, st.blur_px);
  optionalField(j, "max_rotation_deg", where, st.max_rotation_deg);
  optionalField(j, "max_translation_m", where, st.max_translation_m);
  optionalField(j, "max_roll_deg", where, st.max_roll_deg);
  optionalField(j, "ridge", where, st.ridge);
  return st;
}

// The "learning" block: jplus-points at the top level (as before the
// cascade could be set), the intensity cascade under "intensity". Range
// checks are Scenario::validate's.
void readLearning(const json& l, Scenario& s) {
  checkKeys(l, "learning", {"samples", "max_rotation_deg", "max_translation_m", "roll_fraction", "ridge", "seed", "intensity"});
  optionalField(l, "samples", "learning", s.points.samples);
  optionalField(l, "max_rotation_deg", "learning", s.points.max_rotation_deg);
  optionalField(l, "max_translation_m", "learning", s.points.max_translation_m);
  optionalField(l, "roll_fraction", "learning", s.points.roll_fraction);
  optionalField(l, "ridge", "learning", s.points.ridge);
  if (l.contains("seed")) {
    const int seed = integer(l["seed"], "learning.seed");
    if (seed < 0) throw std::invalid_argument("scenario: 'learning.seed' must be non-negative");
    s.seed = static_cast<std::uint64_t>(seed);
  }
  if (!l.contains("intensity")) return;
  const json& in = l["intensity"];
  checkKeys(in, "learning.intensity", {"downscale", "roll_hypotheses", "far_refinements", "stages"});
  optionalField(in, "downscale", "learning.intensity", s.intensity.downscale);
  optionalField(in, "roll_hypotheses", "learning.intensity", s.intensity.roll_hypotheses);
  optionalField(in, "far_refinements", "learning.intensity", s.intensity.far_refinements);
  if (in.contains("stages")) {
    const json& st = in["stages"];
    if (!st.is_array()) throw std::runtime_error("scenario: 'learning.intensity.stages' must be an array of objects");
    if (st.empty()) throw std::invalid_argument("scenario: 'learning.intensity.stages' must not be empty");
    for (std::size_t k = 0; k < st.size(); ++k)
      s.intensity.stages.push_back(stageOptions(st[k], "learning.intensity.stages[" + std::to_string(k) + "]"));
  }
}

}  // namespace

Scenario scenarioFromJson(const std::string& text, const std::string& base_dir, const std::string& name) {
  const json j = io::parseJson(text, "scenario '" + name + "'");
  Scenario s;
  s.name = name;
  checkKeys(j, "", {"camera", "target", "desired_cMo", "initial_displacement", "lambda", "max_iterations", "convergence",
                   "learning"});
  if (j.contains("camera")) {
    // Same fields as camera.json (docs/design.md, "Sequence folders"), all optional here.
    const json& c = j["camera"];
    checkKeys(c, "camera", {"fx", "fy", "cx", "cy", "width", "height"});
    if (c.contains("fx")) s.camera.fx = number(c["fx"], "camera.fx");
    if (c.contains("fy")) s.camera.fy = number(c["fy"], "camera.fy");
    if (c.contains("width")) s.camera.width = integer(c["width"], "camera.width");
    if (c.contains("height")) s.camera.height = integer(c["height"], "camera.height");
    // Principal point defaults to the centre of the (possibly resized) image.
    s.camera.cx = c.contains("cx") ? number(c["cx"], "camera.cx") : 0.5 * s.camera.width - 0.5;
    s.camera.cy = c.contains("cy") ? number(c["cy"], "camera.cy") : 0.5 * s.camera.height - 0.5;
    try {
      s.camera.validate();
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(std::string("scenario: ") + e.what());  // e names the camera
    }
  }
  double width_m = 1.0, height_m = 1.0;
  if (j.contains("target")) {
    const json& t = j["target"];
    checkKeys(t, "target", {"texture", "width_m", "height_m"});
    if (t.contains("texture")) {
      s.texture = io::asString(t["texture"], "target.texture", kContext);
    }
    if (t.contains("width_m")) width_m = number(t["width_m"], "target.width_m");
    if (t.contains("height_m")) height_m = number(t["height_m"], "target.height_m");
    if (!(width_m > 0)) throw std::invalid_argument("scenario: 'target.width_m' must be positive");
    if (!(height_m > 0)) throw std::invalid_argument("scenario: 'target.height_m' must be positive");
  }
  if (s.texture == "builtin") {
    s.target = std::make_shared<const PlanarTarget>(PlanarTarget::builtin(width_m, height_m));
  } else {
    const fs::path p = fs::path(s.texture).is_absolute() ? fs::path(s.texture) : fs::path(base_dir) / s.texture;
    s.target = std::make_shared<const PlanarTarget>(PlanarTarget::fromImageFile(p.string(), width_m, height_m));
  }
  if (j.contains("desired_cMo")) s.desired_cMo = pose(j["desired_cMo"], "desired_cMo", s.desired_cMo);
  if (j.contains("initial_displacement"))
    s.initial_displacement = pose(j["initial_displacement"], "initial_displacement", Pose());
  if (j.contains("lambda")) s.lambda = number(j["lambda"], "lambda");
  if (j.contains("max_iterations")) s.max_iterations = integer(j["max_iterations"], "max_iterations");
  if (j.contains("convergence")) {
    const json& c = j["convergence"];
    checkKeys(c, "convergence", {"translation_mm", "rotation_deg"});
    if (c.contains("translation_mm")) s.converged_translation_m = 1e-3 * number(c["translation_mm"], "convergence.translation_mm");
    if (c.contains("rotation_deg")) s.converged_rotation_deg = number(c["rotation_deg"], "convergence.rotation_deg");
  }
  if (j.contains("learning")) readLearning(j["learning"], s);
  s.validate();
  return s;
}

Scenario loadScenarioFile(const std::string& path) {
  const std::string text = readText(path);
  const fs::path p(path);
  // The messages name the file ("scenario PATH: ..."), not only the scenario.
  const auto named = [&](const std::string& what) {
    const std::string by_name = "scenario '" + p.stem().string() + "': ";
    std::string rest = what;
    if (rest.rfind("scenario: ", 0) == 0) rest.erase(0, 10);
    else if (rest.rfind(by_name, 0) == 0) rest.erase(0, by_name.size());
    return "scenario " + path + ": " + rest;
  };
  try {
    return scenarioFromJson(text, p.parent_path().string(), p.stem().string());
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(named(e.what()));
  } catch (const std::runtime_error& e) {
    throw std::runtime_error(named(e.what()));
  }
}

std::vector<std::string> scenarioInputFiles(const std::string& name_or_path) {
  for (const auto& n : paperScenarioNames())
    if (n == name_or_path) return {};
  std::error_code ec;
  if (!fs::is_regular_file(name_or_path, ec)) return {name_or_path};  // missing or not a file: the loader says so
  std::vector<std::string> files = {name_or_path};
  try {
    const json j = json::parse(readText(name_or_path));
    const std::string texture = j.at("target").at("texture").get<std::string>();
    if (texture != "builtin")
      files.push_back(fs::path(texture).is_absolute() ? texture
                                                      : (fs::path(name_or_path).parent_path() / texture).string());
  } catch (const std::exception&) {
    // no texture named, or a malformed file the loader reports
  }
  return files;
}

Scenario loadScenario(const std::string& name_or_path) {
  for (const auto& n : paperScenarioNames())
    if (n == name_or_path) return paperScenario(n);
  if (fs::path(name_or_path).extension() != ".json" && !fs::exists(name_or_path))
    return paperScenario(name_or_path);  // unknown name: the error lists the known ones
  return loadScenarioFile(name_or_path);
}

}  // namespace invjac
