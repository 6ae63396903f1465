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
                       "and learning set-up (docs/scenario.md).")
      .def_readonly("name", &Scenario::name)
      .def_readonly("camera", &Scenario::camera)
      .def_property_readonly("target",
                             [](const Scenario& s) { return std::const_pointer_cast<PlanarTarget>(s.target); })
      .def_property_readonly("desired_cMo", [](const Scenario& s) { return toArray(s.desired_cMo); })
      .def_property_readonly("initial_displacement", [](const Scenario& s) { return toArray(s.initial_displacement); },
                             "cdMc: the initial camera in the desired camera's frame")
      .def_property_readonly("initial_cMo", [](const Scenario& s) { return toArray(s.initialCMo()); })
      .def_readonly("lambda_", &Scenario::lambda, "the gain (the scenario file's 'lambda')")
      .def_readonly("max_iterations", &Scenario::max_iterations)
      .def_property_readonly(
          "points_samples", [](const Scenario& s) { return s.points.samples; },
          "jplus-points learning draws set by the scenario's learning block (None: derived from the scene)")
      .def_readonly("seed", &Scenario::seed)
      .def("__repr__", [](const Scenario& s) { return "Scenario('" + s.name + "')"; });

  m.def("load_scenario", &load, py::arg("name_or_path"),
        "A paper scenario (paper-rot50, paper-rot160, paper-rot180, paper-complex) or a scenario JSON file.");
  m.def("paper_scenarios", &paperScenarioNames);
  m.def("servo_methods", &methodNames, "The control laws run_servo accepts, in the order invjac-servo's 'all' runs them.");
  m.def("_run_servo", &run, py::arg("scenario"), py::arg("method"), py::arg("max_iterations") = py::none(),
        py::arg("cache") = "default", py::arg("threads") = 0, py::arg("progress") = false,
        py::arg("keep_views") = false);
}

}  // namespace invjac::python
