#include "invjac/track/model_io.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>

#include "core/hash.hpp"
#include "invjac/core/atomic_file.hpp"
#include "invjac/geometry/camera_io.hpp"
#include "invjac/track/features.hpp"

namespace invjac {

namespace {

constexpr char kMagic[8] = {'I', 'N', 'V', 'J', 'A', 'C', 'T', 'M'};
// Version 2 carries each level's precision matrix (missing-sample
// prediction), version 3 a checksum of the whole file after the payload;
// files of versions 1 (no precision) and 2 (no checksum) are still read.
constexpr std::uint32_t kVersion = 3;
constexpr std::size_t kChecksumBytes = 8;

template <typename T>
void put(std::string& out, const T& v) {
  out.append(reinterpret_cast<const char*>(&v), sizeof(T));
}

void putFloats(std::string& out, const float* data, std::size_t n) {
  out.append(reinterpret_cast<const char*>(data), n * sizeof(float));
}

nlohmann::json configJson(const TrackerModel& m) {
  const TrackerLearnOptions& c = m.config;
  nlohmann::json j;
  j["warp"] = toString(c.warp);
  j["layout"] = toString(c.layout);
  j["points"] = m.points.size();
  j["normalize"] = c.normalize;
  j["ranges"] = c.ranges;
  j["samples_per_level"] = c.samples_per_level;
  j["relative_ridge"] = c.relative_ridge;
  j["seed"] = c.seed;
  j["template_width"] = c.template_width;
  j["template_height"] = c.template_height;
  j["parameters"] = m.parameters();
  j["learn_ms"] = m.learn_ms;
  if (c.warp == WarpType::Pose) {
    j["camera"] = nlohmann::json::parse(cameraToJson(c.camera));  // the camera file's own format
    j["target_width_m"] = c.target_width_m;
    j["target_height_m"] = c.target_height_m;
    const Eigen::Vector3d t = m.reference_pose.translation(), u = m.reference_pose.thetaU();
    j["reference_pose"] = {{"translation_m", {t.x(), t.y(), t.z()}}, {"thetau_rad", {u.x(), u.y(), u.z()}}};
  }
  return j;
}

// Points (2 m), reference and raw reference (2 m), each level's J⊕ (n m) and,
// in version 2, the precision matrix (m m) of each level that has one.
std::size_t payloadFloats(std::size_t m, std::size_t n, std::size_t levels, std::size_t precisions) {
  return 2 * m + 2 * m + levels * n * m + precisions * m * m;
}

// Refuses a folder, a FIFO or a device up front (reading one would fail
// obscurely or block); a missing file keeps its own message.
std::string readWholeFile(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw std::runtime_error("load model " + path + ": cannot open the file");
  try {
    return readText(path);
  } catch (const std::exception& e) {
    throw std::runtime_error("load model " + path + ": " + e.what());
  }
}

// The fixed 20-byte prefix (magic, version, header length) and the JSON header.
struct ModelHeader {
  std::uint32_t version = 0;
  std::uint64_t length = 0;  // of the JSON text
  nlohmann::json json;
};

ModelHeader readHeader(const std::string& data, const std::string& err) {
  if (data.size() < 20 || std::memcmp(data.data(), kMagic, 8) != 0)
    throw std::runtime_error(err + "not an invjac tracker model (bad magic)");
  ModelHeader h;
  std::memcpy(&h.version, data.data() + 8, 4);
  std::memcpy(&h.length, data.data() + 12, 8);
  if (h.version < 1 || h.version > kVersion)
    throw std::runtime_error(err + "unsupported model version " + std::to_string(h.version) + " (this build reads " +
                             std::to_string(kVersion) + ")");
  if (h.length > data.size() - 20) throw std::runtime_error(err + "truncated file (header)");
  try {
    h.json = nlohmann::json::parse(data.substr(20, h.length));
  } catch (const std::exception& e) {
    throw std::runtime_error(err + "corrupt header: " + e.what());
  }
  return h;
}

// Sizes of the payload that follows the header.
struct PayloadShape {
  std::size_t points = 0, parameters = 0, precisions = 0;
  std::vector<bool> has_precision;  // per level
};

// An integer field in [lo, hi]: get<int>() would wrap 2^62 to 0 unnoticed.
long long integerField(const nlohmann::json& j, const char* key, long long lo, long long hi) {
  const nlohmann::json& v = j.at(key);
  if (!v.is_number_integer()) throw std::runtime_error(std::string(key) + " must be an integer");
  if (v.is_number_unsigned()) {
    const auto u = v.get<unsigned long long>();
    if (u <= static_cast<unsigned long long>(hi) && static_cast<long long>(u) >= lo) return static_cast<long long>(u);
  } else if (const auto x = v.get<long long>(); x >= lo && x <= hi) {
    return x;
  }
  throw std::runtime_error(std::string(key) + " " + v.dump() + " is out of range [" + std::to_string(lo) + ", " +
                           std::to_string(hi) + "]");
}

void readConfig(const nlohmann::json& j, TrackerModel& model, PayloadShape& shape) {
  TrackerLearnOptions& c = model.config;
  c.warp = warpTypeFromString(j.at("warp").get<std::string>());
  c.layout = sampleLayoutFromString(j.at("layout").get<std::string>());
  shape.points = static_cast<std::size_t>(integerField(j, "points", 0, std::int64_t{1} << 16));
  c.points = static_cast<int>(shape.points);
  c.normalize = j.at("normalize").get<bool>();
  c.ranges = j.at("ranges").get<std::vector<double>>();
  c.samples_per_level = static_cast<int>(integerField(j, "samples_per_level", 0, std::numeric_limits<int>::max()));
  c.relative_ridge = j.at("relative_ridge").get<double>();
  c.seed = j.at("seed").get<std::uint64_t>();
  c.template_width = static_cast<int>(integerField(j, "template_width", 1, std::numeric_limits<int>::max()));
  c.template_height = static_cast<int>(integerField(j, "template_height", 1, std::numeric_limits<int>::max()));
  shape.parameters = static_cast<std::size_t>(integerField(j, "parameters", 0, 64));
  model.learn_ms = j.value("learn_ms", 0.0);
  if (c.warp != WarpType::Pose) return;
  c.camera = parseCameraJson(j.at("camera").dump(), "the model's camera");
  c.target_width_m = j.at("target_width_m").get<double>();
  c.target_height_m = j.at("target_height_m").get<double>();
  const auto t = j.at("reference_pose").at("translation_m").get<std::vector<double>>();
  const auto u = j.at("reference_pose").at("thetau_rad").get<std::vector<double>>();
  if (t.size() != 3 || u.size() != 3) throw std::runtime_error("reference_pose needs 3-vectors");
  model.reference_pose = Pose::fromThetaU(Eigen::Vector3d(t[0], t[1], t[2]), Eigen::Vector3d(u[0], u[1], u[2]));
}

// The model's configuration and levels from the header, checked against
// each other; any failure is a "bad header".
PayloadShape readHeaderModel(const ModelHeader& h, TrackerModel& model, const std::string& err) {
  PayloadShape shape;
  try {
    const nlohmann::json& j = h.json;
    readConfig(j, model, shape);
    for (const auto& l : j.at("levels")) {
      CascadeLevel lv;
      lv.range = l.at("range").get<double>();
      lv.rank = static_cast<int>(integerField(l, "rank", 0, std::numeric_limits<int>::max()));
      lv.train_residual = l.at("train_residual").get<double>();
      shape.has_precision.push_back(h.version >= 2 && l.at("precision").get<bool>());
      shape.precisions += shape.has_precision.back() ? 1 : 0;
      model.levels.push_back(lv);
    }
    const TrackerLearnOptions& c = model.config;
    if (shape.parameters != (c.warp == WarpType::Pose ? 6u : 8u))
      throw std::runtime_error("parameter count does not match the warp");
    if (model.levels.size() != c.ranges.size()) throw std::runtime_error("levels do not match ranges");
    c.validate();
    if (shape.points > (std::size_t{1} << 16)) throw std::runtime_error("implausible number of points");
    if (j.at("payload_floats").get<std::size_t>() !=
        payloadFloats(shape.points, shape.parameters, model.levels.size(), shape.precisions))
      throw std::runtime_error("payload size does not match the configuration");
  } catch (const nlohmann::json::exception& e) {
    throw std::runtime_error(err + "bad header: " + e.what());
  } catch (const std::exception& e) {
    throw std::runtime_error(err + "bad header: " + e.what());
  }
  return shape;
}

// Points, references, each level's J⊕ and precision, from `p` on.
void readPayload(const char* p, const PayloadShape& shape, TrackerModel& model, const std::string& err) {
  const std::size_t m = shape.points, n = shape.parameters;
  auto take = [&p](float* dst, std::size_t count) {
    std::memcpy(dst, p, count * sizeof(float));
    p += count * sizeof(float);
  };
  // Sample points lie on the template (reference pixels, [0, W] x [0, H]):
  // a NaN or 1e30 one would sample outside every image, silently.
  const double w = model.config.template_width, h = model.config.template_height;
  model.points.resize(m);
  for (std::size_t k = 0; k < m; ++k) {
    float xy[2];
    take(xy, 2);
    const Eigen::Vector2d q(static_cast<double>(xy[0]), static_cast<double>(xy[1]));
    if (!(q.x() >= -1 && q.x() <= w + 1 && q.y() >= -1 && q.y() <= h + 1))
      throw std::runtime_error(err + "sample point " + std::to_string(k) + " (" + std::to_string(q.x()) + ", " +
                               std::to_string(q.y()) + ") lies off the " + std::to_string(model.config.template_width) +
                               "x" + std::to_string(model.config.template_height) + " template (corrupt file)");
    model.points[k] = q;
  }
  model.reference.resize(static_cast<Eigen::Index>(m));
  model.reference_raw.resize(static_cast<Eigen::Index>(m));
  take(model.reference.data(), m);
  take(model.reference_raw.data(), m);
  if (!model.reference.allFinite() || !model.reference_raw.allFinite())
    throw std::runtime_error(err + "non-finite reference values (corrupt file)");
  for (CascadeLevel& l : model.levels) {
    Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> J(n, m);
    take(J.data(), n * m);
    l.J = J;
    if (!l.J.allFinite()) throw std::runtime_error(err + "non-finite J⊕ values (corrupt file)");
  }
  for (std::size_t i = 0; i < model.levels.size(); ++i) {
    if (!shape.has_precision[i]) continue;
    Eigen::MatrixXf& P = model.levels[i].precision;
    P.resize(static_cast<Eigen::Index>(m), static_cast<Eigen::Index>(m));
    take(P.data(), m * m);
    if (!P.allFinite()) throw std::runtime_error(err + "non-finite precision values (corrupt file)");
  }
}

}  // namespace

void saveTrackerModel(const std::string& path, const TrackerModel& model) {
  const std::size_t m = model.points.size(), n = static_cast<std::size_t>(model.parameters());
  if (m == 0 || model.levels.empty()) throw std::runtime_error("save model " + path + ": the model is empty");
  nlohmann::json j = configJson(model);
  j["levels"] = nlohmann::json::array();
  std::size_t precisions = 0;
  for (const CascadeLevel& l : model.levels) {
    const bool has = l.precision.size() > 0;
    if (has && (static_cast<std::size_t>(l.precision.rows()) != m || static_cast<std::size_t>(l.precision.cols()) != m))
      throw std::runtime_error("save model " + path + ": inconsistent precision matrix size");
    precisions += has ? 1 : 0;
    j["levels"].push_back(
        {{"range", l.range}, {"rank", l.rank}, {"train_residual", l.train_residual}, {"precision", has}});
  }
  j["payload_floats"] = payloadFloats(m, n, model.levels.size(), precisions);
  const std::string header = j.dump();

  std::string out;
  out.append(kMagic, 8);
  put(out, kVersion);
  put(out, static_cast<std::uint64_t>(header.size()));
  out += header;
  for (const auto& p : model.points) {
    const float xy[2] = {static_cast<float>(p.x()), static_cast<float>(p.y())};
    putFloats(out, xy, 2);
  }
  putFloats(out, model.reference.data(), m);
  putFloats(out, model.reference_raw.data(), m);
  for (const CascadeLevel& l : model.levels) {
    if (static_cast<std::size_t>(l.J.rows()) != n || static_cast<std::size_t>(l.J.cols()) != m)
      throw std::runtime_error("save model " + path + ": inconsistent J⊕ size");
    const Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> J = l.J;
    putFloats(out, J.data(), n * m);
  }
  for (const CascadeLevel& l : model.levels)
    if (l.precision.size() > 0) putFloats(out, l.precision.data(), m * m);
  put(out, fnv1a64(out.data(), out.size()));
  writeTextAtomic(path, out);  // checked to the end: a full disk names the file and errno
}

TrackerModel loadTrackerModel(const std::string& path) {
  const std::string data = readWholeFile(path);
  const std::string err = "load model " + path + ": ";
  const ModelHeader h = readHeader(data, err);
  TrackerModel model;
  const PayloadShape shape = readHeaderModel(h, model, err);
  const std::size_t expected =
      20 + h.length + payloadFloats(shape.points, shape.parameters, model.levels.size(), shape.precisions) * sizeof(float) +
      (h.version >= 3 ? kChecksumBytes : 0);
  if (data.size() < expected)
    throw std::runtime_error(err + "truncated file (" + std::to_string(data.size()) + " of " + std::to_string(expected) +
                             " bytes)");
  if (data.size() > expected) throw std::runtime_error(err + "unexpected trailing bytes after the model");
  if (h.version >= 3) {
    std::uint64_t stored = 0;
    std::memcpy(&stored, data.data() + expected - kChecksumBytes, kChecksumBytes);
    if (stored != fnv1a64(data.data(), expected - kChecksumBytes))
      throw std::runtime_error(err + "checksum mismatch (a damaged file)");
  }
  readPayload(data.data() + 20 + h.length, shape, model, err);
  return model;
}

ModelFit checkModelFits(const TrackerModel& model, const TrackerLearnOptions& req, const ExplicitLearnOptions& given) {
  const TrackerLearnOptions& c = model.config;
  std::ostringstream os;
  if (given.layout && c.layout != req.layout)
    return {ModelMismatch::Layout, "the model was learned with the " + toString(c.layout) + " sample layout, not " + toString(req.layout)};
  if (given.points) {
    // A grid rounds the count to its rows and columns: compare with what
    // the request would have given on the model's template.
    const std::size_t want = req.layout == SampleLayout::Grid && req.points >= 9
                                 ? gridPoints(c.template_width, c.template_height, req.points).size()
                                 : static_cast<std::size_t>(std::max(0, req.points));
    if (want != model.points.size()) {
      os << "the model was learned with " << model.points.size() << " sample points, not " << req.points;
      return {ModelMismatch::Points, os.str()};
    }
  }
  if (given.normalize && c.normalize != req.normalize)
    return {ModelMismatch::Normalize, std::string("the model was learned ") + (c.normalize ? "with" : "without") +
                                          " normalised intensities (TrackerLearnOptions::normalize)"};
  if (given.ranges && c.ranges != req.ranges) {
    os << "the model was learned with cascade ranges ";
    for (std::size_t i = 0; i < c.ranges.size(); ++i) os << (i ? "," : "") << c.ranges[i];
    return {ModelMismatch::Ranges, os.str() + ", not the ones asked for (TrackerLearnOptions::ranges)"};
  }
  if (given.samples && c.samples_per_level != req.samples_per_level) {
    os << "the model was learned with " << c.samples_per_level << " samples per level, not " << req.samples_per_level;
    return {ModelMismatch::Samples, os.str()};
  }
  if (given.seed && c.seed != req.seed) {
    os << "the model was learned with seed " << c.seed << ", not " << req.seed;
    return {ModelMismatch::Seed, os.str()};
  }
  if (c.warp != req.warp)
    return {ModelMismatch::Warp, "the model was learned for the " + toString(c.warp) + " warp, not " + toString(req.warp)};
  if (req.warp == WarpType::Pose) {
    const PinholeCamera &a = c.camera, &b = req.camera;
    if (std::abs(a.fx - b.fx) > 1e-6 || std::abs(a.fy - b.fy) > 1e-6 || std::abs(a.cx - b.cx) > 1e-6 ||
        std::abs(a.cy - b.cy) > 1e-6 || a.width != b.width || a.height != b.height)
      return {ModelMismatch::Camera, "the model was learned for a different camera"};
    if (std::abs(c.target_width_m - req.target_width_m) > 1e-9 || std::abs(c.target_height_m - req.target_height_m) > 1e-9)
      return {ModelMismatch::TargetSize, "the model was learned for a different target size"};
  }
  return {};
}

}  // namespace invjac
