#pragma once
// NumPy <-> invjac conversions for the bindings, each checking its input so
// a bad array is a Python exception, never a crash: images are uint8 H x W
// (gray) or H x W x 3/4 (BGR/BGRA), corners 4 x 2 (or 8) finite numbers,
// poses 4 x 4 rigid transforms.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "invjac/geometry/camera.hpp"
#include "invjac/geometry/corners.hpp"
#include "invjac/geometry/pose.hpp"

namespace invjac::python {

namespace py = pybind11;

// A gray CV_8UC1 image from a NumPy array. `keep` receives the (possibly
// copied, C-contiguous) array the Mat points into: the Mat is valid while
// `keep` lives. Colour arrays are converted like FrameSource does (BGR).
// Throws py::value_error naming `what`.
cv::Mat grayImage(const py::handle& array, py::object& keep, const std::string& what);
// A frame as the command line reads frames: gray or BGR(A), uint8, uint16,
// float32 or float64, one channel of the same depth (FrameSource's
// GrayScale then makes it 8-bit). Throws py::value_error naming `what`.
cv::Mat frameImage(const py::handle& array, py::object& keep, const std::string& what);
// A CV_8UC1 Mat as a new H x W uint8 array (copied).
py::array_t<std::uint8_t> toArray(const cv::Mat& gray);

// 4 x 2 or 8 finite numbers (TL, TR, BR, BL).
Corners toCorners(const py::handle& array, const std::string& what);
py::array_t<double> toArray(const Corners& corners);

// A 4 x 4 rigid transform (rotation orthonormal with det +1, last row 0 0 0 1).
Pose toPose(const py::handle& array, const std::string& what);
py::array_t<double> toArray(const Pose& pose);

// Image points: an N x 2 array (or one point of 2 numbers); NaN allowed.
std::vector<Eigen::Vector2d> toPoints(const py::handle& array, const std::string& what);
py::array_t<double> toArray(const std::vector<Eigen::Vector2d>& points);  // N x 2

// A 1-D float64 vector of finite numbers.
Eigen::VectorXd toVector(const py::handle& array, const std::string& what);
py::array_t<double> toArray(const Eigen::VectorXd& v);
py::array_t<double> toArray(const Eigen::MatrixXd& m);

// Raises OSError with the library's message (a file that cannot be read or
// written).
[[noreturn]] void raiseOSError(const std::string& message);
// A library error about reading `path`: OSError when the file cannot be
// opened for reading (missing, a directory, no permission), ValueError when
// it can and its content is wrong. Python's own readers split them so.
[[noreturn]] void raiseReadError(const std::string& path, const std::string& message);

// Ctrl-C during a long C++ call (learning, a servo run), which runs with the
// GIL released and so never reaches Python's own SIGINT handler: on the
// main thread, the library's handler (core/interrupt.hpp) is installed for
// the call's duration, the library's loops stop at their next step, and
// raiseIfInterrupted() turns that into KeyboardInterrupt. Python's handler
// is put back in the destructor. On other threads it does nothing.
class InterruptibleCall {
 public:
  InterruptibleCall();  // with the GIL held
  ~InterruptibleCall();
  InterruptibleCall(const InterruptibleCall&) = delete;
  InterruptibleCall& operator=(const InterruptibleCall&) = delete;
  // Raises KeyboardInterrupt when Ctrl-C arrived during the call (with the GIL held).
  void raiseIfInterrupted();

 private:
  void restore();
  bool active_ = false;
  struct Saved;
  Saved* saved_ = nullptr;
};

}  // namespace invjac::python
