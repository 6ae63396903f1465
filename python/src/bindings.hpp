#pragma once
// The parts of the invjac Python module, one per library area.
#include <pybind11/pybind11.h>

namespace invjac::python {

void bindScene(pybind11::module_& m);  // Camera, PlanarTarget, render, poses
void bindTrack(pybind11::module_& m);  // Tracker, TrackResult, FrameSource, read_track
void bindLearn(pybind11::module_& m);  // learn_inverse_jacobian
void bindServo(pybind11::module_& m);  // Scenario, load_scenario, run_servo

}  // namespace invjac::python
