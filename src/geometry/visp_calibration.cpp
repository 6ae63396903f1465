// ViSP's camera files (vpXmlParserCamera): a <root> of <camera> elements,
// each with a <name>, the image size it was calibrated at and one <model>
// per projection model. A camera is chosen as vpXmlParserCamera::parse
// does: by name, by an image size within 15 px of the frames', and by the
// projection model; exactly one camera may match.
#include <cmath>
#include <cstdlib>
#include <optional>
#include <stdexcept>
#include <vector>

#include "io/xml.hpp"
#include "calibration_formats.hpp"

namespace invjac::calibration_detail {

namespace {

constexpr const char* kWithout = "perspectiveProjWithoutDistortion";
constexpr const char* kWith = "perspectiveProjWithDistortion";
constexpr int kSizeTolerancePx = 15;  // vpXmlParserCamera's allowedPixelDiffOnImageSize

double number(const io::XmlElement& e, const std::string& context) {
  const std::string t = e.trimmedText();
  char* end = nullptr;
  const double v = std::strtod(t.c_str(), &end);
  if (t.empty() || end != t.c_str() + t.size() || !std::isfinite(v))
    throw std::runtime_error(context + ": <" + e.name + "> must be a number, got '" + t + "'");
  return v;
}

struct VispModel {
  std::string type;
  double px = 0, py = 0, u0 = 0, v0 = 0, kud = 0, kdu = 0;
};

struct VispCamera {
  std::string name;
  int width = 0, height = 0;
  std::vector<VispModel> models;
  const VispModel* model(const char* type) const {
    for (const VispModel& m : models)
      if (m.type == type) return &m;
    return nullptr;
  }
};

VispModel readModel(const io::XmlElement& e, const std::string& context) {
  VispModel m;
  int seen = 0;
  for (const io::XmlElement& c : e.children) {
    const auto set = [&](double& v, int bit) {
      v = number(c, context);
      seen |= bit;
    };
    if (c.name == "type") m.type = c.trimmedText(), seen |= 1;
    else if (c.name == "px") set(m.px, 2);
    else if (c.name == "py") set(m.py, 4);
    else if (c.name == "u0") set(m.u0, 8);
    else if (c.name == "v0") set(m.v0, 16);
    else if (c.name == "kud") set(m.kud, 32);
    else if (c.name == "kdu") set(m.kdu, 64);
    else if (c.name != "k1" && c.name != "k2" && c.name != "k3" && c.name != "k4" && c.name != "k5")
      throw std::runtime_error(context + ": unknown element <" + c.name + "> in a <model>");
  }
  const int needed = m.type == kWith ? 127 : 31;
  if ((m.type == kWith || m.type == kWithout) && (seen & needed) != needed)
    throw std::runtime_error(context + ": the " + m.type + " model needs " +
                             (m.type == kWith ? "px, py, u0, v0, kud and kdu" : "px, py, u0 and v0"));
  return m;
}

VispCamera readCamera(const io::XmlElement& e, const std::string& context) {
  VispCamera cam;
  for (const io::XmlElement& c : e.children) {
    if (c.name == "name") cam.name = c.trimmedText();
    else if (c.name == "image_width") cam.width = static_cast<int>(number(c, context));
    else if (c.name == "image_height") cam.height = static_cast<int>(number(c, context));
    else if (c.name == "model") cam.models.push_back(readModel(c, context));
    // Subsampling, full size and notes do not change the intrinsics.
    else if (c.name != "subsampling_width" && c.name != "subsampling_height" && c.name != "full_width" &&
             c.name != "full_height" && c.name != "additional_information")
      throw std::runtime_error(context + ": unknown element <" + c.name + "> in a <camera>");
  }
  return cam;
}

bool sizeMatches(int file, int frames) { return frames == 0 || std::abs(file - frames) < kSizeTolerancePx; }

std::string describe(const VispCamera& c) {
  std::string s = "'" + c.name + "' " + std::to_string(c.width) + "x" + std::to_string(c.height) + " (";
  for (std::size_t i = 0; i < c.models.size(); ++i) s += (i ? ", " : "") + c.models[i].type;
  return s + ")";
}

}  // namespace

CalibratedCamera readVispXml(const std::string& text, const std::string& context, const CameraQuery& query) {
  const io::XmlElement root = io::parseXml(text, context);
  if (root.name != "root" || !root.child("camera"))
    throw std::runtime_error(context + ": XML that is not a camera file of a known format (" + calibrationFormats() +
                             ")");
  std::vector<VispCamera> cameras;
  for (const io::XmlElement& c : root.children)
    if (c.name == "camera") cameras.push_back(readCamera(c, context));

  std::vector<const VispCamera*> matches;
  for (const VispCamera& c : cameras)
    if ((query.name.empty() || c.name == query.name) && sizeMatches(c.width, query.width) &&
        sizeMatches(c.height, query.height) && (c.model(kWith) || c.model(kWithout)))
      matches.push_back(&c);
  std::string listing;
  for (const VispCamera& c : cameras) listing += (listing.empty() ? "" : "; ") + describe(c);
  const std::string wanted = (query.name.empty() ? std::string("a camera") : "camera '" + query.name + "'") +
                             (query.width > 0 ? " of about " + std::to_string(query.width) + "x" +
                                                    std::to_string(query.height) + " px"
                                              : "");
  if (matches.empty()) throw std::runtime_error(context + ": no " + wanted + " in the file (it has: " + listing + ")");
  if (matches.size() > 1)
    throw std::runtime_error(context + ": " + std::to_string(matches.size()) + " cameras match " + wanted +
                             "; choose one by name (" + listing + ")");
  const VispCamera& c = *matches.front();
  const VispModel* with = c.model(kWith);
  const VispModel& m = query.distortion && with ? *with : (c.model(kWithout) ? *c.model(kWithout) : *with);
  // The camera is for the frames it was chosen for (ViSP's cameras carry no size).
  const int w = query.width > 0 ? query.width : c.width, h = query.height > 0 ? query.height : c.height;
  CalibratedCamera camera;
  camera.pinhole = sized(m.px, m.py, m.u0, m.v0, w, h, query, context);
  if (m.type == kWith && query.distortion) camera.lens = LensDistortion::visp(m.kud, m.kdu);
  return camera;
}

}  // namespace invjac::calibration_detail
