// Cameras, planar targets, poses and rendering: the scene the servo loop and
// the generated datasets are made of.
#include <memory>

#include "bindings.hpp"
#include "convert.hpp"
#include "invjac/geometry/camera_io.hpp"
#include "invjac/scene/target.hpp"
#include "invjac/scene/view.hpp"

namespace invjac::python {

namespace {

PinholeCamera makeCamera(double fx, double fy, double cx, double cy, int width, int height) {
  PinholeCamera c(fx, fy, cx, cy, width, height);
  c.validate();  // std::invalid_argument -> ValueError naming the field
  return c;
}

PlanarTarget makeTarget(const py::object& texture, double width_m, double height_m) {
  py::object keep;
  const cv::Mat gray = grayImage(texture, keep, "texture");
  return PlanarTarget(gray.clone(), width_m, height_m);  // owns its texture
}

RenderOptions renderOptions(double background, bool antialias) {
  if (!(background >= 0 && background <= 255)) throw py::value_error("background must be a gray level in [0, 255]");
  RenderOptions o;
  o.background = static_cast<float>(background);
  o.antialias = antialias;
  return o;
}

py::array_t<std::uint8_t> renderView(const ViewRenderer& r, const py::object& cMo) {
  const Pose pose = toPose(cMo, "cMo");
  cv::Mat view;
  {
    py::gil_scoped_release release;
    view = r.render(pose);
  }
  return toArray(view);
}

void bindCamera(py::module_& m) {
  py::class_<PinholeCamera>(m, "Camera",
                            "Pinhole camera without distortion; pixel centres at integers (a W x H image spans "
                            "[-0.5, W-0.5] x [-0.5, H-0.5]).")
      .def(py::init(&makeCamera), py::arg("fx") = 500.0, py::arg("fy") = 500.0, py::arg("cx") = 319.5,
           py::arg("cy") = 239.5, py::arg("width") = 640, py::arg("height") = 480,
           "fx, fy: focal lengths (pixels, > 0); cx, cy: principal point (pixels); width, height: image size "
           "(pixels). ValueError names a bad field.")
      .def_static(
          "load",
          [](const std::string& path) {
            const CalibratedCamera c = loadCamera(path, "", 0, 0, true);
            if (c.distorted())
              throw py::value_error(path + ": the camera has lens distortion (" + c.lens.describe() +
                                    "), which Camera leaves out; load_camera() keeps it");
            return c.pinhole;
          },
          py::arg("path"),
          "Reads a pinhole camera from a calibration file (camera.json or any format load_camera() reads); a "
          "camera with lens distortion is a ValueError (load_camera() keeps it).")
      .def_readonly("fx", &PinholeCamera::fx, "focal length along x (pixels)")
      .def_readonly("fy", &PinholeCamera::fy, "focal length along y (pixels)")
      .def_readonly("cx", &PinholeCamera::cx, "principal point x (pixels)")
      .def_readonly("cy", &PinholeCamera::cy, "principal point y (pixels)")
      .def_readonly("width", &PinholeCamera::width, "image width (pixels)")
      .def_readonly("height", &PinholeCamera::height, "image height (pixels)")
      .def_property_readonly("K", [](const PinholeCamera& c) { return toArray(Eigen::MatrixXd(c.K())); },
                             "the 3 x 3 intrinsic matrix [fx 0 cx; 0 fy cy; 0 0 1]")
      .def("__repr__", [](const PinholeCamera& c) { return "Camera(" + cameraToJson(c) + ")"; });
}

void bindTarget(py::module_& m) {
  py::class_<PlanarTarget, std::shared_ptr<PlanarTarget>>(
      m, "PlanarTarget", "A planar textured target: a gray texture and its metric size (centred, Z = 0).")
      .def(py::init(&makeTarget), py::arg("texture"), py::arg("width_m"), py::arg("height_m"),
           "texture: a gray (or BGR) uint8 image; width_m, height_m: its size in metres (> 0).")
      .def_static("builtin", &PlanarTarget::builtin, py::arg("width_m") = 1.0, py::arg("height_m") = 1.0,
                  "The project's own generated texture, width_m x height_m metres.")
      .def_static(
          "from_image",
          [](const std::string& path, double w, double h) {
            try {
              return PlanarTarget::fromImageFile(path, w, h);
            } catch (const std::runtime_error& e) {
              raiseReadError(path, e.what());
            }
          },
          py::arg("path"), py::arg("width_m"), py::arg("height_m"),
          "A target textured with the image file at `path` (OSError when it cannot be read), width_m x height_m "
          "metres.")
      .def_property_readonly("texture", [](const PlanarTarget& t) { return toArray(t.texture()); },
                             "the gray texture (H x W uint8)")
      .def_property_readonly("width_m", &PlanarTarget::widthMetres, "width in metres")
      .def_property_readonly("height_m", &PlanarTarget::heightMetres, "height in metres")
      .def_property_readonly("corners", [](const PlanarTarget& t) {
        Eigen::MatrixXd c(4, 3);
        const auto k = t.corners();
        for (int i = 0; i < 4; ++i) c.row(i) = k[static_cast<std::size_t>(i)].transpose();
        return toArray(c);
      }, "target-frame corners TL, TR, BR, BL (4 x 3, metres)");
}

// Views, projections and poses.
void bindViews(py::module_& m) {
  py::class_<ViewRenderer>(m, "Renderer", "Renders many views of one target (keeps its mip-map pyramid).")
      .def(py::init([](const PinholeCamera& c, const PlanarTarget& t, double background, bool antialias) {
             return std::make_unique<ViewRenderer>(c, t, renderOptions(background, antialias));
           }),
           py::arg("camera"), py::arg("target"), py::arg("background") = 128.0, py::arg("antialias") = true,
           "background: the gray level (0 to 255) where the target is not seen; antialias: supersampled edges.")
      .def("render", &renderView, py::arg("cMo"), "The 8-bit gray view (H x W uint8) at target pose cMo (4 x 4).");

  m.def(
      "render",
      [](const PinholeCamera& c, const PlanarTarget& t, const py::object& cMo, double background, bool antialias) {
        const ViewRenderer r(c, t, renderOptions(background, antialias));
        return renderView(r, cMo);
      },
      py::arg("camera"), py::arg("target"), py::arg("cMo"), py::arg("background") = 128.0, py::arg("antialias") = true,
      "The 8-bit gray view (H x W uint8) of the target at pose cMo (4 x 4, target in camera frame).");
  m.def(
      "project_corners",
      [](const PinholeCamera& c, const PlanarTarget& t, const py::object& cMo) {
        return toArray(projectCorners(c, t, toPose(cMo, "cMo")));
      },
      py::arg("camera"), py::arg("target"), py::arg("cMo"), "Image corners (4 x 2, TL, TR, BR, BL) at pose cMo.");
  m.def(
      "pose",
      [](const py::object& translation, const py::object& thetau) {
        const Eigen::VectorXd t = toVector(translation, "translation"), u = toVector(thetau, "thetau");
        if (t.size() != 3 || u.size() != 3) throw py::value_error("pose: translation and thetau are 3-vectors");
        if (!t.allFinite() || !u.allFinite()) throw py::value_error("pose: translation and thetau must be finite");
        return toArray(Pose::fromThetaU(t, u));
      },
      py::arg("translation"), py::arg("thetau"),
      "The 4 x 4 pose of a translation (metres) and a theta-u rotation (radians).");
  m.def(
      "thetau", [](const py::object& M) { return toArray(Eigen::VectorXd(toPose(M, "pose").thetaU())); },
      py::arg("pose"), "The theta-u vector (radians) of a 4 x 4 pose's rotation.");
}

}  // namespace

void bindScene(py::module_& m) {
  bindCamera(m);
  bindTarget(m);
  bindViews(m);
}

}  // namespace invjac::python
