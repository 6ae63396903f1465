// Servo scenarios (the paper's and the JSON files invjac-servo reads) and the
// servo loop, with the trajectory as NumPy arrays.
#include <pybind11/stl.h>

#include <algorithm>
#include <filesystem>
#include <optional>

#include "bindings.hpp"
#include "convert.hpp"
#include "invjac/core/angles.hpp"
#include "invjac/core/interrupt.hpp"
#include "invjac/servo/registry.hpp"
#include "invjac/servo/loop.hpp"
#include "invjac/servo/matrix_cache.hpp"
#include "invjac/servo/result_io.hpp"
#include "invjac/servo/scenario.hpp"
#include "invjac/servo/scenario_io.hpp"

namespace invjac::python {

namespace {

Scenario load(const std::string& name_or_path) {
  const auto& names = paperScenarioNames();
  const bool paper = std::find(names.begin(), names.end(), name_or_path) != names.end();
  try {
    return loadScenario(name_or_path);
  } catch (const std::runtime_error& e) {
    if (paper) throw;
    raiseReadError(name_or_path, e.what());
  }
}

// A scenario from the dict a scenario file would hold (docs/scenario.md).
Scenario fromDict(const py::dict& spec, const std::string& base_dir, const std::string& name) {
  std::string text;
  try {
    text = py::module_::import("json").attr("dumps")(spec, py::arg("allow_nan") = false).cast<std::string>();
  } catch (py::error_already_set& e) {
    throw py::value_error(std::string("scenario: the dict is not JSON data: ") + e.what());
  }
  try {
    return scenarioFromJson(text, base_dir.empty() ? "." : base_dir, name);
  } catch (const std::runtime_error& e) {
    throw py::value_error(e.what());
  }
}

// Sets one field of a scenario, which must stay valid (ValueError otherwise, the scenario unchanged).
template <typename F>
void edit(Scenario& s, F&& change) {
  Scenario changed = s;
  change(changed);
  changed.validate();  // std::invalid_argument -> ValueError
  s = std::move(changed);
}

// The run's per-iteration rows as arrays, and its summary as invjac-servo's summary.json has it.
py::dict resultDict(const ServoResult& r, const std::vector<cv::Mat>& views) {
  const auto K = static_cast<py::ssize_t>(r.steps.size());
  py::array_t<int> iteration(K);
  py::array_t<double> t_err(K), r_err(K), f_err(K);
  py::array_t<double> corners({K, py::ssize_t{4}, py::ssize_t{2}});
  py::array_t<double> twist({K, py::ssize_t{6}});
  auto c = corners.mutable_unchecked<3>();
  auto w = twist.mutable_unchecked<2>();
  for (py::ssize_t k = 0; k < K; ++k) {
    const ServoStep& s = r.steps[static_cast<std::size_t>(k)];
    iteration.mutable_data()[k] = s.iteration;
    t_err.mutable_data()[k] = s.translation_error_m;
    r_err.mutable_data()[k] = s.rotation_error_rad / kDegree;
    f_err.mutable_data()[k] = s.feature_error;
    for (py::ssize_t i = 0; i < 4; ++i) {
      c(k, i, 0) = s.corners_px[static_cast<std::size_t>(i)].x();
      c(k, i, 1) = s.corners_px[static_cast<std::size_t>(i)].y();
    }
    for (py::ssize_t i = 0; i < 6; ++i) w(k, i) = s.twist(static_cast<Eigen::Index>(i));
  }
  py::dict d;
  d["method"] = r.method;
  d["summary"] = py::module_::import("json").attr("loads")(toJson(r).dump());
  d["iteration"] = iteration;
  d["translation_error_m"] = t_err;
  d["rotation_error_deg"] = r_err;
  d["feature_error"] = f_err;
  d["corners"] = corners;
  d["twist"] = twist;
  py::list v;
  for (const cv::Mat& m : views) v.append(toArray(m));
  d["views"] = v;
  return d;
}

py::dict run(const Scenario& sc, const std::string& method, std::optional<int> max_iterations,
             const std::optional<std::string>& cache, int threads, bool progress, bool keep_views) {
  if (threads < 0 || threads > 1024) throw py::value_error("threads must be in [0, 1024] (0: all cores)");
  if (max_iterations && (*max_iterations < 1 || *max_iterations > 1000000))
    throw py::value_error("max_iterations must be in [1, 1000000]");
  const std::string cache_dir = !cache ? "" : *cache == "default" ? defaultCacheDirectory() : *cache;
  ServoResult r;
  std::vector<cv::Mat> views;
  InterruptibleCall call;
  try {
    py::gil_scoped_release release;  // learning and the loop are the library's alone
    const ServoContext ctx = sc.context(cache_dir, threads, progress);
    const std::unique_ptr<ServoLaw> law = makeLaw(method, ctx);
    ServoOptions so = sc.servoOptions();  // its convergence tolerances, as invjac-servo
    if (max_iterations) so.max_iterations = *max_iterations;
    so.keep_views = keep_views;
    r = runServo(*law, sc.camera, *sc.target, sc.desired_cMo, sc.initialCMo(), so);
    views = std::move(r.views);
  } catch (const Interrupted&) {
    call.raiseIfInterrupted();
    throw;
  }
  call.raiseIfInterrupted();  // a run stopped by Ctrl-C (stop reason "interrupted")
  return resultDict(r, views);
}

}  // namespace

void bindServo(py::module_& m) {
  py::class_<Scenario>(m, "Scenario",
                       "A servo scenario: camera, target, desired pose, the camera's initial displacement, gain "
                       "and learning set-up (docs/scenario.md). Scenario(dict) builds one from what a scenario "
                       "file holds; load_scenario() reads a file or a paper scenario. The fields with a setter "
                       "can be changed (a gain sweep without files); a change that makes the scenario invalid is a "
                       "ValueError and leaves it unchanged.")
      .def(py::init([](const std::optional<py::dict>& spec, const std::string& base_dir, const std::string& name) {
             return fromDict(spec ? *spec : py::dict(), base_dir, name);
           }),
           py::arg("spec") = py::none(), py::arg("base_dir") = "", py::arg("name") = "custom",
           "spec: a dict with the members of a scenario file (docs/scenario.md: camera, target, desired_cMo, "
           "initial_displacement, lambda, max_iterations, learning), each optional (None or {}: the paper's "
           "set-up with the camera at the goal); unknown fields and wrong types are a ValueError naming them. "
           "base_dir: where a relative texture path is found (''/default: the current folder); name: the "
           "scenario's name in summaries.")
      .def_property(
          "name", [](const Scenario& s) { return s.name; },
          [](Scenario& s, const std::string& v) { s.name = v; }, "the name shown in summaries")
      .def_property(
          "camera", [](const Scenario& s) { return s.camera; },
          [](Scenario& s, const PinholeCamera& c) { edit(s, [&](Scenario& x) { x.camera = c; }); },
          "the simulated pinhole Camera")
      .def_property(
          "target", [](const Scenario& s) { return std::const_pointer_cast<PlanarTarget>(s.target); },
          [](Scenario& s, const std::shared_ptr<PlanarTarget>& t) {
            if (!t) throw py::value_error("target: a PlanarTarget, not None");
            edit(s, [&](Scenario& x) {
              x.target = t;
              x.texture = "python";
            });
          },
          "the PlanarTarget")
      .def_property(
          "desired_cMo", [](const Scenario& s) { return toArray(s.desired_cMo); },
          [](Scenario& s, const py::object& M) {
            const Pose p = toPose(M, "desired_cMo");
            edit(s, [&](Scenario& x) { x.desired_cMo = p; });
          },
          "4 x 4 goal pose of the target in the camera frame (metres)")
      .def_property(
          "initial_displacement", [](const Scenario& s) { return toArray(s.initial_displacement); },
          [](Scenario& s, const py::object& M) {
            const Pose p = toPose(M, "initial_displacement");
            edit(s, [&](Scenario& x) { x.initial_displacement = p; });
          },
          "4 x 4 cdMc: the initial camera in the desired camera's frame (metres)")
      .def_property_readonly("initial_cMo", [](const Scenario& s) { return toArray(s.initialCMo()); },
                             "4 x 4 initial pose of the target in the camera frame (from the two above)")
      .def_property(
          "lambda_", [](const Scenario& s) { return s.lambda; },
          [](Scenario& s, double v) { edit(s, [&](Scenario& x) { x.lambda = v; }); },
          "the gain, > 0 (the scenario file's 'lambda')")
      .def_property(
          "max_iterations", [](const Scenario& s) { return s.max_iterations; },
          [](Scenario& s, int v) { edit(s, [&](Scenario& x) { x.max_iterations = v; }); },
          "the iteration limit of a run")
      .def_property_readonly(
          "points_samples", [](const Scenario& s) { return s.points.samples; },
          "jplus-points learning draws set by the scenario's learning block (None: derived from the scene)")
      .def_property(
          "seed", [](const Scenario& s) { return s.seed; },
          [](Scenario& s, std::uint64_t v) { edit(s, [&](Scenario& x) { x.seed = v; }); },
          "seed of the learned laws' random perturbations (the learning block's 'seed')")
      .def("__repr__", [](const Scenario& s) { return "Scenario('" + s.name + "')"; });

  m.def("load_scenario", &load, py::arg("name_or_path"),
        "A paper scenario (paper-rot50, paper-rot160, paper-rot180, paper-complex) or a scenario JSON file "
        "(OSError when it cannot be read, ValueError when its content is wrong).");
  m.def("paper_scenarios", &paperScenarioNames, "The names of the paper's scenarios load_scenario() knows.");
  m.def("servo_methods", &methodNames,
        "The control laws run_servo accepts, in the order invjac-servo's 'all' runs them.");
  m.def("_run_servo", &run, py::arg("scenario"), py::arg("method"), py::arg("max_iterations") = py::none(),
        py::arg("cache") = "default", py::arg("threads") = 0, py::arg("progress") = false,
        py::arg("keep_views") = false, "The compiled part of run_servo() (use that).");
}

}  // namespace invjac::python
