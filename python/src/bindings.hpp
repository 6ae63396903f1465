#pragma once
// The parts of the invjac Python module, one per library area.
#include <pybind11/pybind11.h>

#include <string>

#include "invjac/geometry/lens.hpp"

namespace invjac::python {

void bindScene(pybind11::module_& m);  // Camera, PlanarTarget, render, poses
void bindLens(pybind11::module_& m);   // CalibratedCamera, load_camera
void bindTrack(pybind11::module_& m);  // Tracker, TrackResult, FrameSource, read_track
void bindLearn(pybind11::module_& m);  // learn_inverse_jacobian
void bindServo(pybind11::module_& m);  // Scenario, load_scenario, run_servo

// load_camera(): the calibration file's camera for frames of that size (0:
// unknown); OSError or ValueError naming the file.
CalibratedCamera loadCamera(const std::string& path, const std::string& name, int width, int height, bool distortion);

}  // namespace invjac::python
