#include "convert.hpp"

#include <Python.h>
#include <signal.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <opencv2/imgproc.hpp>

#include "invjac/core/interrupt.hpp"
#include "invjac/io/gray_scale.hpp"

namespace invjac::python {

namespace {

std::string shapeText(const py::array& a) {
  std::string s = "(";
  for (py::ssize_t i = 0; i < a.ndim(); ++i) s += (i ? ", " : "") + std::to_string(a.shape(i));
  return s + (a.ndim() == 1 ? ",)" : ")");
}

// Any array-like of numbers as a C-contiguous float64 array (lists, int
// arrays, strided views); objects that are not numbers raise ValueError.
py::array_t<double, py::array::c_style> doubles(const py::handle& obj, const std::string& what) {
  if (obj.is_none()) throw py::value_error(what + ": expected an array of numbers, got None");
  py::array a;
  try {
    a = py::array::ensure(obj);
  } catch (const py::error_already_set&) {
  }
  if (!a) throw py::value_error(what + ": expected an array of numbers");
  const char kind = a.dtype().kind();
  if (kind != 'f' && kind != 'i' && kind != 'u' && kind != 'b')
    throw py::value_error(what + ": expected numbers, got an array of dtype " + std::string(py::str(a.dtype())));
  auto d = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(a);
  if (!d) throw py::value_error(what + ": cannot convert to float64");
  return d;
}

}  // namespace

namespace {

// A Mat header on a NumPy image of one of `depths` (an OpenCV depth per NumPy dtype).
cv::Mat imageHeader(const py::handle& obj, py::object& keep, const std::string& what, bool any_depth) {
  if (!py::isinstance<py::array>(obj))
    throw py::value_error(what + ": expected a NumPy image array, got " +
                          std::string(py::str(py::type::handle_of(obj).attr("__name__"))));
  py::array a = py::reinterpret_borrow<py::array>(obj);
  int depth = -1;
  if (a.dtype().is(py::dtype::of<std::uint8_t>())) depth = CV_8U;
  else if (any_depth && a.dtype().is(py::dtype::of<std::uint16_t>())) depth = CV_16U;
  else if (any_depth && a.dtype().is(py::dtype::of<float>())) depth = CV_32F;
  else if (any_depth && a.dtype().is(py::dtype::of<double>())) depth = CV_64F;
  if (depth < 0)
    throw py::value_error(what + ": expected dtype " + (any_depth ? "uint8, uint16, float32 or float64" : "uint8") +
                          ", got " + std::string(py::str(a.dtype())));
  const py::ssize_t nd = a.ndim();
  const py::ssize_t channels = nd == 3 ? a.shape(2) : 1;
  if (!(nd == 2 || (nd == 3 && (channels == 1 || channels == 3 || channels == 4))))
    throw py::value_error(what + ": expected an H x W (gray) or H x W x 3 (BGR) image, got shape " + shapeText(a));
  if (a.shape(0) < 1 || a.shape(1) < 1) throw py::value_error(what + ": empty image, shape " + shapeText(a));
  if (a.shape(0) > 1000000 || a.shape(1) > 1000000) throw py::value_error(what + ": image too large");
  // Strided views (a[:, ::2], a.T) are copied into a contiguous array.
  a = py::array::ensure(a, py::array::c_style);
  if (!a) throw py::value_error(what + ": cannot make the image contiguous");
  keep = a;
  // A Mat header on NumPy's memory: no copy for gray images (the call's cost
  // stays the tracker's own).
  return cv::Mat(static_cast<int>(a.shape(0)), static_cast<int>(a.shape(1)), CV_MAKETYPE(depth, static_cast<int>(channels)),
                 const_cast<void*>(a.data()));
}

}  // namespace

cv::Mat grayImage(const py::handle& obj, py::object& keep, const std::string& what) {
  return grayChannel(imageHeader(obj, keep, what, false));
}

cv::Mat frameImage(const py::handle& obj, py::object& keep, const std::string& what) {
  return grayChannel(imageHeader(obj, keep, what, true));
}

py::array_t<std::uint8_t> toArray(const cv::Mat& gray) {
  if (gray.type() != CV_8UC1) throw std::logic_error("toArray: expected a CV_8UC1 image");
  py::array_t<std::uint8_t> out({static_cast<py::ssize_t>(gray.rows), static_cast<py::ssize_t>(gray.cols)});
  auto* dst = out.mutable_data();
  for (int r = 0; r < gray.rows; ++r)
    std::memcpy(dst + static_cast<std::size_t>(r) * static_cast<std::size_t>(gray.cols), gray.ptr<std::uint8_t>(r),
                static_cast<std::size_t>(gray.cols));
  return out;
}

Corners toCorners(const py::handle& obj, const std::string& what) {
  const auto d = doubles(obj, what);
  const bool ok_shape = (d.ndim() == 2 && d.shape(0) == 4 && d.shape(1) == 2) || (d.ndim() == 1 && d.shape(0) == 8);
  if (!ok_shape)
    throw py::value_error(what + ": expected 4 x 2 corners (TL, TR, BR, BL) or 8 numbers, got shape " + shapeText(d));
  Corners c;
  const double* p = d.data();
  for (std::size_t i = 0; i < 8; ++i)
    if (!std::isfinite(p[i])) throw py::value_error(what + ": corner coordinates must be finite numbers (NaN or Inf given)");
  for (std::size_t i = 0; i < 4; ++i) c[i] = Eigen::Vector2d(p[2 * i], p[2 * i + 1]);
  return c;
}

py::array_t<double> toArray(const Corners& corners) {
  py::array_t<double> out({py::ssize_t{4}, py::ssize_t{2}});
  auto m = out.mutable_unchecked<2>();
  for (py::ssize_t i = 0; i < 4; ++i) {
    m(i, 0) = corners[static_cast<std::size_t>(i)].x();
    m(i, 1) = corners[static_cast<std::size_t>(i)].y();
  }
  return out;
}

std::vector<Eigen::Vector2d> toPoints(const py::handle& obj, const std::string& what) {
  const auto d = doubles(obj, what);
  if (!((d.ndim() == 2 && d.shape(1) == 2) || (d.ndim() == 1 && d.shape(0) == 2)))
    throw py::value_error(what + ": expected N x 2 points, got shape " + shapeText(d));
  std::vector<Eigen::Vector2d> points(static_cast<std::size_t>(d.size() / 2));
  for (std::size_t i = 0; i < points.size(); ++i) points[i] = Eigen::Vector2d(d.data()[2 * i], d.data()[2 * i + 1]);
  return points;
}

py::array_t<double> toArray(const std::vector<Eigen::Vector2d>& points) {
  py::array_t<double> out({static_cast<py::ssize_t>(points.size()), py::ssize_t{2}});
  auto m = out.mutable_unchecked<2>();
  for (std::size_t i = 0; i < points.size(); ++i) {
    m(static_cast<py::ssize_t>(i), 0) = points[i].x();
    m(static_cast<py::ssize_t>(i), 1) = points[i].y();
  }
  return out;
}

Pose toPose(const py::handle& obj, const std::string& what) {
  const auto d = doubles(obj, what);
  if (!(d.ndim() == 2 && d.shape(0) == 4 && d.shape(1) == 4))
    throw py::value_error(what + ": expected a 4 x 4 rigid transform, got shape " + shapeText(d));
  const auto m = d.unchecked<2>();
  Eigen::Matrix3d R;
  Eigen::Vector3d t;
  for (py::ssize_t r = 0; r < 3; ++r) {
    for (py::ssize_t c = 0; c < 3; ++c) R(r, c) = m(r, c);
    t(r) = m(r, 3);
  }
  if (!R.allFinite() || !t.allFinite()) throw py::value_error(what + ": the pose must hold finite numbers");
  if (m(3, 0) != 0 || m(3, 1) != 0 || m(3, 2) != 0 || m(3, 3) != 1)
    throw py::value_error(what + ": the last row of a pose must be 0, 0, 0, 1");
  if ((R.transpose() * R - Eigen::Matrix3d::Identity()).norm() > 1e-6 || R.determinant() < 0)
    throw py::value_error(what + ": the rotation block is not a rotation (orthonormal, determinant +1)");
  return Pose(R, t);
}

py::array_t<double> toArray(const Pose& pose) {
  const Eigen::Matrix4d M = pose.matrix();
  py::array_t<double> out({py::ssize_t{4}, py::ssize_t{4}});
  auto m = out.mutable_unchecked<2>();
  for (py::ssize_t r = 0; r < 4; ++r)
    for (py::ssize_t c = 0; c < 4; ++c) m(r, c) = M(r, c);
  return out;
}

Eigen::VectorXd toVector(const py::handle& obj, const std::string& what) {
  const auto d = doubles(obj, what);
  if (d.ndim() != 1) throw py::value_error(what + ": expected a 1-D vector, got shape " + shapeText(d));
  Eigen::VectorXd v(d.shape(0));
  for (py::ssize_t i = 0; i < d.shape(0); ++i) v(i) = d.data()[i];
  return v;
}

py::array_t<double> toArray(const Eigen::VectorXd& v) {
  py::array_t<double> out(static_cast<py::ssize_t>(v.size()));
  for (Eigen::Index i = 0; i < v.size(); ++i) out.mutable_data()[i] = v(i);
  return out;
}

py::array_t<double> toArray(const Eigen::MatrixXd& M) {
  py::array_t<double> out({static_cast<py::ssize_t>(M.rows()), static_cast<py::ssize_t>(M.cols())});
  auto m = out.mutable_unchecked<2>();
  for (Eigen::Index r = 0; r < M.rows(); ++r)
    for (Eigen::Index c = 0; c < M.cols(); ++c) m(r, c) = M(r, c);
  return out;
}

void raiseOSError(const std::string& message) {
  PyErr_SetString(PyExc_OSError, message.c_str());
  throw py::error_already_set();
}

void raiseReadError(const std::string& path, const std::string& message) {
  std::error_code ec;
  const bool readable = std::filesystem::is_regular_file(path, ec) && std::ifstream(path).good();
  if (!readable) raiseOSError(message);
  throw py::value_error(message);
}

struct InterruptibleCall::Saved {
  struct sigaction sigint {}, sigterm {};
};

InterruptibleCall::InterruptibleCall() {
  const py::module_ threading = py::module_::import("threading");
  if (!threading.attr("current_thread")().is(threading.attr("main_thread")())) return;
  saved_ = new Saved;
  sigaction(SIGINT, nullptr, &saved_->sigint);
  sigaction(SIGTERM, nullptr, &saved_->sigterm);
  clearInterrupt();
  installInterruptHandler();
  active_ = true;
}

void InterruptibleCall::restore() {
  if (!active_) return;
  sigaction(SIGINT, &saved_->sigint, nullptr);
  sigaction(SIGTERM, &saved_->sigterm, nullptr);
  active_ = false;
}

InterruptibleCall::~InterruptibleCall() {
  restore();
  if (saved_) clearInterrupt();
  delete saved_;
}

void InterruptibleCall::raiseIfInterrupted() {
  restore();
  if (!saved_ || !interrupted()) return;
  const int sig = interruptSignal();
  clearInterrupt();
  if (sig == SIGTERM) {
    // Python's default for SIGTERM is to terminate: let it act now.
    raise(SIGTERM);
  }
  PyErr_SetNone(PyExc_KeyboardInterrupt);
  throw py::error_already_set();
}

}  // namespace invjac::python
