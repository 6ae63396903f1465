// The compiled part of the `invjac` Python package (python/invjac/__init__.py
// re-exports it). Built only from the public headers in include/invjac/.
#include "bindings.hpp"

#ifndef INVJAC_VERSION
#define INVJAC_VERSION "unknown"
#endif

PYBIND11_MODULE(_invjac, m) {
  m.doc() = "invjac: learned inverse Jacobians for tracking and visual servoing";
  m.attr("__version__") = INVJAC_VERSION;
  invjac::python::bindScene(m);  // first: the other parts take cameras and targets
  invjac::python::bindLens(m);
  invjac::python::bindTrack(m);
  invjac::python::bindLearn(m);
  invjac::python::bindServo(m);
}
