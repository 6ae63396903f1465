// invjac.learn_inverse_jacobian: the generic J⊕ learner on a Python callable.
//
// The GIL: the learner runs with the GIL released and every call of f takes
// it back (py::gil_scoped_acquire), so f may run on the library's worker
// threads. Python code holds the GIL, so threads > 1 only pays off when f
// itself releases it (NumPy on large arrays, compiled code); the default is
// threads=1, which evaluates f on the calling thread, one call at a time
// (Ctrl-C then raises KeyboardInterrupt inside f as usual). An exception
// raised in f stops the learning and propagates as itself.
#include <pybind11/functional.h>
#include <pybind11/stl.h>

#include "bindings.hpp"
#include "convert.hpp"
#include "invjac/learn/learner.hpp"
#include "invjac/learn/sampler.hpp"

namespace invjac::python {

namespace {

LearnSolver solverFrom(const std::string& name) {
  if (name == "svd") return LearnSolver::SVD;
  if (name == "gram") return LearnSolver::Gram;
  throw py::value_error("solver must be 'svd' or 'gram', got '" + name + "'");
}

// f(theta) as a VectorFunction: a float64 vector from whatever f returns.
VectorFunction wrap(const py::function& f) {
  // By reference: f outlives the learning, and copying a py::object
  // without the GIL would touch its reference count unguarded.
  return [&f](const Eigen::VectorXd& theta) -> Eigen::VectorXd {
    py::gil_scoped_acquire acquire;
    const py::object x = f(toArray(theta));
    return toVector(x, "f(theta)");
  };
}

py::dict learn(const py::function& f, const py::object& theta0_obj, const py::object& half_ranges_obj, int samples,
               std::uint64_t seed, int heldout_samples, double ridge, double relative_ridge, double rank_tolerance,
               const std::string& solver, int threads, bool keep_samples, bool progress) {
  const Eigen::VectorXd theta0 = toVector(theta0_obj, "theta0");
  const Eigen::VectorXd half = toVector(half_ranges_obj, "half_ranges");
  if (half.size() != theta0.size())
    throw py::value_error("half_ranges has " + std::to_string(half.size()) + " values but theta0 has " +
                          std::to_string(theta0.size()));
  if (threads < 0 || threads > 1024) throw py::value_error("threads must be in [0, 1024] (0: all cores)");
  if (!std::isfinite(ridge) || ridge < 0) throw py::value_error("ridge must be finite and non-negative");
  LearnOptions o;
  o.samples = samples;
  o.heldout_samples = heldout_samples;
  o.ridge = ridge;
  o.relative_ridge = relative_ridge;
  o.rank_tolerance = rank_tolerance;
  o.solver = solverFrom(solver);
  o.seed = seed;
  o.threads = threads;
  o.keep_samples = keep_samples;
  o.progress = progress;
  const UniformBoxSampler sampler(half);  // std::invalid_argument -> ValueError
  const VectorFunction vf = wrap(f);
  LearnResult r;
  {
    py::gil_scoped_release release;
    r = learnInverseJacobian(vf, theta0, sampler, o);
  }
  const LearnDiagnostics& d = r.diagnostics;
  py::dict out;
  out["J"] = toArray(r.J);
  out["x0"] = toArray(r.x0);
  out["singular_values"] = toArray(d.singular_values);
  out["rank"] = d.rank;
  out["rank_tolerance"] = d.rank_tolerance;
  out["ridge"] = d.ridge;
  out["train_residual"] = d.train_residual;
  out["heldout_residual"] = d.heldout_residual < 0 ? py::object(py::none()) : py::object(py::float_(d.heldout_residual));
  out["condition_number"] = d.condition_number();
  if (keep_samples) {
    out["dTheta"] = toArray(r.dTheta);
    out["dX"] = toArray(r.dX);
  }
  return out;
}

}  // namespace

void bindLearn(py::module_& m) {
  m.def("_learn_inverse_jacobian", &learn, py::arg("f"), py::arg("theta0"), py::arg("half_ranges"),
        py::arg("samples"), py::arg("seed") = 1, py::arg("heldout_samples") = 0, py::arg("ridge") = 0.0,
        py::arg("relative_ridge") = 0.0, py::arg("rank_tolerance") = -1.0, py::arg("solver") = "svd",
        py::arg("threads") = 1, py::arg("keep_samples") = false, py::arg("progress") = false);
}

}  // namespace invjac::python
