#include "invjac/scene/sequence.hpp"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <stdexcept>

#include "invjac/core/atomic_file.hpp"
#include "invjac/core/output_path.hpp"
#include "invjac/io/plot.hpp"
#include "invjac/geometry/camera_io.hpp"
#include "invjac/io/csv.hpp"
#include "invjac/io/image_file.hpp"
#include "invjac/scene/target_io.hpp"
#include "invjac/io/json.hpp"

namespace fs = std::filesystem;

namespace invjac {
namespace {

const std::vector<std::string> kGroundTruthHeader = {"frame", "x0", "y0", "x1", "y1", "x2", "y2", "x3", "y3"};
const std::vector<std::string> kPosesHeader = {"frame", "tx", "ty", "tz", "ux", "uy", "uz"};

std::string joinHeader(const std::vector<std::string>& h) {
  std::string s;
  for (std::size_t i = 0; i < h.size(); ++i) s += (i ? "," : "") + h[i];
  return s;
}

// Checks the header and the frame column (0, 1, 2, …); returns the numeric rows.
std::vector<std::vector<double>> readNumericTable(const std::string& path, const std::vector<std::string>& header) {
  const CsvTable t = readCsv(path);
  if (t.header != header)
    throw std::runtime_error(path + ": header must be '" + joinHeader(header) + "', got '" + joinHeader(t.header) +
                             "'");
  std::vector<std::vector<double>> rows;
  rows.reserve(t.rows.size());
  for (std::size_t r = 0; r < t.rows.size(); ++r) {
    const std::string where = path + " row " + std::to_string(r + 1);
    if (parseInteger(t.rows[r][0], where + " frame") != static_cast<long long>(r))
      throw std::runtime_error(where + ": frame must be " + std::to_string(r) + ", got '" + t.rows[r][0] + "'");
    std::vector<double> values;
    for (std::size_t c = 1; c < header.size(); ++c) values.push_back(parseNumber(t.rows[r][c], where + " " + header[c]));
    rows.push_back(std::move(values));
  }
  return rows;
}

}  // namespace

std::string frameFileName(std::size_t index) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%04zu.png", index);
  return buf;
}

std::vector<Corners> readGroundTruthCsv(const std::string& path) {
  std::vector<Corners> out;
  for (const auto& v : readNumericTable(path, kGroundTruthHeader)) {
    Corners c;
    for (std::size_t i = 0; i < 4; ++i) c[i] = Eigen::Vector2d(v[2 * i], v[2 * i + 1]);
    out.push_back(c);
  }
  return out;
}

void writeGroundTruthCsv(const std::string& path, const std::vector<Corners>& corners) {
  CsvTable t{kGroundTruthHeader, {}};
  for (std::size_t f = 0; f < corners.size(); ++f) {
    std::vector<std::string> row{std::to_string(f)};
    for (const auto& p : corners[f]) {
      row.push_back(formatNumber(p.x()));
      row.push_back(formatNumber(p.y()));
    }
    t.rows.push_back(std::move(row));
  }
  writeCsv(path, t);
}

std::vector<Pose> readPosesCsv(const std::string& path) {
  std::vector<Pose> out;
  for (const auto& v : readNumericTable(path, kPosesHeader))
    out.push_back(Pose::fromThetaU({v[0], v[1], v[2]}, {v[3], v[4], v[5]}));
  return out;
}

void writePosesCsv(const std::string& path, const std::vector<Pose>& poses) {
  CsvTable t{kPosesHeader, {}};
  for (std::size_t f = 0; f < poses.size(); ++f) {
    const Eigen::Vector3d tr = poses[f].translation(), u = poses[f].thetaU();
    t.rows.push_back({std::to_string(f), formatNumber(tr.x()), formatNumber(tr.y()), formatNumber(tr.z()),
                      formatNumber(u.x()), formatNumber(u.y()), formatNumber(u.z())});
  }
  writeCsv(path, t);
}

SequenceReader::SequenceReader(const std::string& dir) : dir_(dir) {
  const fs::path d(dir);
  std::error_code ec;
  if (!fs::is_directory(d, ec)) throw std::runtime_error("sequence '" + dir + "': not a directory");
  camera_ = loadCameraJson((d / "camera.json").string());

  const fs::path frames = d / "frames";
  if (!fs::is_directory(frames, ec)) throw std::runtime_error("sequence '" + dir + "': missing folder frames/");
  std::vector<long long> indices;
  for (const auto& entry : fs::directory_iterator(frames)) {
    if (!entry.is_regular_file() || entry.path().extension() != ".png") continue;
    const std::string stem = entry.path().stem().string();
    if (stem.empty() || stem.front() == '.') continue;  // temporary files of an interrupted write
    indices.push_back(parseInteger(stem, "sequence '" + dir + "': frame file name '" + entry.path().filename().string() + "'"));
  }
  std::sort(indices.begin(), indices.end());
  if (indices.empty()) throw std::runtime_error("sequence '" + dir + "': frames/ holds no PNG frames");
  for (std::size_t i = 0; i < indices.size(); ++i) {
    if (indices[i] != static_cast<long long>(i))
      throw std::runtime_error("sequence '" + dir + "': frames must be numbered 0.." +
                               std::to_string(indices.size() - 1) + " without gaps; frame " + std::to_string(i) +
                               " is missing");
    frame_paths_.push_back((frames / frameFileName(i)).string());
    if (!fs::exists(frame_paths_.back()))
      throw std::runtime_error("sequence '" + dir + "': expected frame file '" + frame_paths_.back() + "'");
  }

  const std::string gt = (d / "groundtruth.csv").string();
  corners_ = readGroundTruthCsv(gt);
  if (corners_.size() != size())
    throw std::runtime_error(gt + ": " + std::to_string(corners_.size()) + " rows for " + std::to_string(size()) +
                             " frames");
  const fs::path poses = d / "poses.csv";
  if (fs::exists(poses)) {
    poses_ = readPosesCsv(poses.string());
    if (poses_.size() != size())
      throw std::runtime_error(poses.string() + ": " + std::to_string(poses_.size()) + " rows for " +
                               std::to_string(size()) + " frames");
  }
  const fs::path target = d / "target.json";
  if (fs::exists(target)) target_ = loadTargetJson(target.string());
  const fs::path meta = d / "meta.json";
  if (fs::exists(meta)) {
    meta_json_ = readText(meta.string());
    io::parseJsonObject(meta_json_, meta.string());  // validates
  }
}

const PlanarTarget& SequenceReader::target() const {
  if (!target_) throw std::runtime_error("sequence '" + dir_ + "': no target.json");
  return *target_;
}

cv::Mat SequenceReader::frame(std::size_t i) const {
  if (i >= size())
    throw std::out_of_range("sequence '" + dir_ + "': frame " + std::to_string(i) + " of " + std::to_string(size()));
  const cv::Mat img = readImageFile(frame_paths_[i], cv::IMREAD_GRAYSCALE);
  if (img.empty()) throw std::runtime_error("cannot read frame '" + frame_paths_[i] + "'");
  if (img.cols != camera_.width || img.rows != camera_.height)
    throw std::runtime_error("frame '" + frame_paths_[i] + "' is " + std::to_string(img.cols) + "x" +
                             std::to_string(img.rows) + ", camera.json says " + std::to_string(camera_.width) + "x" +
                             std::to_string(camera_.height));
  return img;
}

namespace {

bool isFrameFile(const fs::path& name) {
  const std::string stem = name.stem().string();
  return name.extension() == ".png" && stem.size() >= 4 && stem.find_first_not_of("0123456789") == std::string::npos;
}

// `.<stem>.tmp<pid>_<n><ext>`: left by a killed atomic write (core/atomic_file).
bool isTemporaryFile(const fs::path& name) {
  const std::string n = name.string();
  return n.size() > 1 && n[0] == '.' && n.find(".tmp") != std::string::npos;
}

[[noreturn]] void refuseFolder(const std::string& option, const std::string& dir, const std::string& why) {
  throw std::invalid_argument(option + " " + dir + ": " + why + "; give an empty or new folder");
}

}  // namespace

void checkSequenceOutputFolder(const std::string& option, const std::string& dir) {
  checkOutputDirectory(option, dir);
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return;
  static const std::vector<std::string> files = {"camera.json", "target.json",  "texture.png", "groundtruth.csv",
                                                 "poses.csv",   "meta.json"};
  const auto notOurs = [&](const fs::path& p) {
    refuseFolder(option, dir, p.string() + " was not written by invjac-make-dataset or invjac-make-heldout");
  };
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const fs::path name = e.path().filename();
    if (isTemporaryFile(name)) continue;
    if (name == "frames" && e.is_directory(ec) && !e.is_symlink(ec)) {
      for (const auto& f : fs::directory_iterator(e.path(), ec))
        if (!(f.is_regular_file(ec) && !f.is_symlink(ec) && (isFrameFile(f.path().filename()) || isTemporaryFile(f.path().filename()))))
          notOurs(f.path());
      continue;
    }
    if (std::find(files.begin(), files.end(), name.string()) == files.end() || !e.is_regular_file(ec) ||
        e.is_symlink(ec))
      notOurs(e.path());
  }
  const fs::path d(dir);
  if (!fs::exists(d / "groundtruth.csv", ec) && !fs::exists(d / "poses.csv", ec)) return;  // no sequence (yet)
  std::string generator;
  try {
    const auto meta = nlohmann::json::parse(readText((d / "meta.json").string()));
    generator = meta.at("generator").get<std::string>();
  } catch (const std::exception&) {
  }
  if (generator != "invjac-make-dataset" && generator != "invjac-make-heldout")
    refuseFolder(option, dir,
                 "it holds a sequence that invjac-make-dataset or invjac-make-heldout did not generate (its "
                 "meta.json does not name them)");
}

void SequenceWriter::removeStale(std::size_t frames) const {
  std::error_code ec;
  for (const char* f : {"meta.json", "groundtruth.csv", "poses.csv"}) fs::remove(fs::path(dir_) / f, ec);
  for (const auto& e : fs::directory_iterator(fs::path(dir_) / "frames", ec)) {
    const fs::path name = e.path().filename();
    const std::string stem = name.stem().string();
    if (isFrameFile(name) && (stem.size() > 18 || std::stoull(stem) >= frames)) fs::remove(e.path(), ec);
  }
}

SequenceWriter::SequenceWriter(const std::string& dir, const PinholeCamera& camera, const PlanarTarget& target)
    : dir_(dir), camera_(camera) {
  camera_.validate();
  createDirectories((fs::path(dir) / "frames").string(), "sequence folder");
  saveCameraJson((fs::path(dir) / "camera.json").string(), camera_);
  saveTargetJson(dir, target, "texture.png");
}

void SequenceWriter::writeFrame(std::size_t index, const cv::Mat& image) const {
  if (image.type() != CV_8UC1 || image.cols != camera_.width || image.rows != camera_.height)
    throw std::invalid_argument("SequenceWriter: frame " + std::to_string(index) + " must be 8-bit gray " +
                                std::to_string(camera_.width) + "x" + std::to_string(camera_.height));
  const std::string path = (fs::path(dir_) / "frames" / frameFileName(index)).string();
  saveImage(path, image, {cv::IMWRITE_PNG_COMPRESSION, 9}, false);  // per frame: checked writes, no fsync
}

void SequenceWriter::finish(const std::vector<Corners>& corners, const std::vector<Pose>& poses,
                            const std::string& meta_json) const {
  if (corners.empty()) throw std::invalid_argument("SequenceWriter: no frames");
  if (!poses.empty() && poses.size() != corners.size())
    throw std::invalid_argument("SequenceWriter: " + std::to_string(poses.size()) + " poses for " +
                                std::to_string(corners.size()) + " frames");
  for (std::size_t i = 0; i < corners.size(); ++i)
    if (!fs::exists(fs::path(dir_) / "frames" / frameFileName(i)))
      throw std::runtime_error("SequenceWriter: frame " + std::to_string(i) + " was not written");
  const fs::path d(dir_);
  writeGroundTruthCsv((d / "groundtruth.csv").string(), corners);
  if (!poses.empty()) writePosesCsv((d / "poses.csv").string(), poses);
  if (!meta_json.empty()) {
    io::parseJsonObject(meta_json, "meta.json");
    writeTextAtomic((d / "meta.json").string(), meta_json + (meta_json.back() == '\n' ? "" : "\n"));
  }
}

}  // namespace invjac
