// invjac.CalibratedCamera and invjac.load_camera: calibration files with
// lens distortion (OpenCV, ROS, ViSP, camera.json), read by content.
#include <pybind11/stl.h>

#include "bindings.hpp"
#include "convert.hpp"
#include "invjac/geometry/calibration_io.hpp"

namespace invjac::python {

namespace {

std::string modelName(const LensDistortion& l) {
  switch (l.model) {
    case LensDistortion::Model::Brown: return "opencv";
    case LensDistortion::Model::Visp: return "visp";
    case LensDistortion::Model::None: break;
  }
  return "none";
}

CalibratedCamera makeCalibrated(const PinholeCamera& camera, const std::string& model,
                                const std::vector<double>& coefficients) {
  LensDistortion lens;
  if (model == "opencv") {
    lens = LensDistortion::opencv(coefficients);
  } else if (model == "visp") {
    if (coefficients.size() != 2) throw py::value_error("model 'visp' takes coefficients (kud, kdu)");
    lens = LensDistortion::visp(coefficients[0], coefficients[1]);
  } else if (model != "none") {
    throw py::value_error("model must be 'none', 'opencv' or 'visp', got '" + model + "'");
  } else if (!coefficients.empty()) {
    throw py::value_error("model 'none' takes no coefficients");
  }
  CalibratedCamera c(camera, lens);
  c.validate();
  return c;
}

std::vector<double> coefficientsOf(const LensDistortion& l) {
  if (l.model == LensDistortion::Model::Visp) return {l.kud, l.kdu};
  return l.brown;
}

}  // namespace

CalibratedCamera loadCamera(const std::string& path, const std::string& name, int width, int height,
                            bool distortion) {
  CameraQuery q;
  q.name = name;
  q.width = width;
  q.height = height;
  q.distortion = distortion;
  try {
    return loadCalibration(path, q);
  } catch (const std::runtime_error& e) {
    raiseReadError(path, e.what());
  }
}

void bindLens(py::module_& m) {
  py::class_<CalibratedCamera>(
      m, "CalibratedCamera",
      "A pinhole camera and its lens distortion, as calibration tools define it.\n\n"
      "model 'opencv': OpenCV's (and ROS plumb_bob's) k1, k2, p1, p2[, k3[, k4, k5, k6[, s1, s2, s3, s4]]] "
      "on normalised coordinates; 'visp': ViSP's (kud, kdu), kud from undistorted to distorted pixels and kdu "
      "back, each used in its direction as ViSP does; 'none': a pinhole camera. 'Ideal' pixels are the "
      "undistorted image's (the pinhole camera's), 'observed' ones the image's as the lens took it.")
      .def(py::init(&makeCalibrated), py::arg("camera"), py::arg("model") = "none",
           py::arg("coefficients") = std::vector<double>{},
           "camera: the Camera of the ideal image (pixels); model: 'none', 'opencv' or 'visp'; coefficients: "
           "4, 5, 8 or 12 numbers for 'opencv', (kud, kdu) for 'visp'.")
      .def_readonly("camera", &CalibratedCamera::pinhole, "the pinhole Camera of the ideal (undistorted) image")
      .def_property_readonly("model", [](const CalibratedCamera& c) { return modelName(c.lens); },
                             "'none', 'opencv' or 'visp'")
      .def_property_readonly("coefficients", [](const CalibratedCamera& c) { return coefficientsOf(c.lens); },
                             "the model's coefficients (OpenCV's order; (kud, kdu) for ViSP)")
      .def_property_readonly("distorted", &CalibratedCamera::distorted, "True when the lens moves any pixel")
      .def(
          "distort",
          [](const CalibratedCamera& c, const py::object& points) {
            std::vector<Eigen::Vector2d> p = toPoints(points, "points");
            for (auto& x : p) x = c.distort(x);
            return toArray(p);
          },
          py::arg("points"), "Ideal pixels (N x 2) to observed pixels (N x 2).")
      .def(
          "undistort",
          [](const CalibratedCamera& c, const py::object& points) {
            std::vector<Eigen::Vector2d> p = toPoints(points, "points");
            for (auto& x : p) x = c.undistort(x).value_or(Eigen::Vector2d::Constant(std::nan("")));
            return toArray(p);
          },
          py::arg("points"),
          "Observed pixels (N x 2) to ideal pixels (N x 2); NaN where the OpenCV model cannot be inverted "
          "(far outside the calibrated field).")
      .def(
          "undistort_image",
          [](const CalibratedCamera& c, const py::object& image) {
            py::object keep;
            const cv::Mat gray = grayImage(image, keep, "image");
            cv::Mat out;
            {
              py::gil_scoped_release release;
              out = FrameUndistorter(c)(gray);
            }
            return toArray(out);
          },
          py::arg("image"),
          "The gray image (uint8, the camera's size) as the pinhole camera would take it: what the tracker "
          "sees; what the lens did not see is black.")
      .def("__repr__", [](const CalibratedCamera& c) {
        return "CalibratedCamera(" + std::to_string(c.pinhole.width) + "x" + std::to_string(c.pinhole.height) +
               ", fx=" + std::to_string(c.pinhole.fx) + ", " + c.lens.describe() + ")";
      });

  m.def("load_camera", &loadCamera, py::arg("path"), py::arg("name") = "", py::arg("width") = 0,
        py::arg("height") = 0, py::arg("distortion") = true,
        ("Reads a camera calibration file, recognised by its content: " + calibrationFormats() +
         ".\n\nname chooses a camera in a file of several (ViSP; '': the only one of that size); width and "
         "height (pixels, 0: unknown) are the frames' size: ViSP chooses the camera calibrated within 15 px "
         "of it, and a file without an image size takes it. distortion=False gives the pinhole camera alone "
         "(ViSP: its perspectiveProjWithoutDistortion model). Returns a CalibratedCamera; OSError when the "
         "file cannot be read, ValueError when its content is wrong.")
            .c_str());
}

}  // namespace invjac::python
