#include "invjac/track/benchmark.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <limits>
#include <map>
#include <stdexcept>

#include "invjac/core/atomic_file.hpp"
#include "invjac/io/csv.hpp"
#include "invjac/track/homography.hpp"
#include "invjac/track/run.hpp"
#include "text_fields.hpp"

namespace invjac {

namespace fs = std::filesystem;

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// The lines of a text file (LF or CRLF), trailing blank lines dropped.
std::vector<std::string> linesOf(const std::string& path) {
  std::vector<std::string> lines;
  const std::string text = readText(path);
  std::size_t start = 0;
  while (start <= text.size()) {
    std::size_t end = text.find('\n', start);
    if (end == std::string::npos) end = text.size();
    std::string line = text.substr(start, end - start);
    if (!line.empty() && line.back() == '\r') line.pop_back();
    lines.push_back(line);
    start = end + 1;
  }
  while (!lines.empty() && lines.back().find_first_not_of(" \t") == std::string::npos) lines.pop_back();
  return lines;
}

std::string rowName(const std::string& path, std::size_t line) { return path + " row " + std::to_string(line + 1); }

Corners cornersOf(const std::vector<std::string>& f, std::size_t first, const std::string& where) {
  Corners c;
  for (std::size_t k = 0; k < 4; ++k)
    c[k] = {parseNumber(f[first + 2 * k], where + ", x" + std::to_string(k)),
            parseNumber(f[first + 2 * k + 1], where + ", y" + std::to_string(k))};
  return c;
}

bool isImageFile(const fs::path& p) {
  std::string ext = p.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char ch) { return std::tolower(ch); });
  for (const char* e : {".jpg", ".jpeg", ".png", ".pgm", ".ppm", ".bmp", ".tif", ".tiff"})
    if (ext == e) return true;
  return false;
}

// A numbered file name split around its last run of digits.
struct NumberedName {
  std::string prefix, digits, suffix;
  bool valid() const { return !digits.empty(); }
  int number() const { return digits.size() > 9 ? -1 : std::stoi(digits); }
};

NumberedName splitNumbered(const std::string& name) {
  NumberedName n;
  const std::size_t last = name.find_last_of("0123456789");
  if (last == std::string::npos) return n;
  std::size_t first = last;
  while (first > 0 && std::isdigit(static_cast<unsigned char>(name[first - 1]))) --first;
  n.prefix = name.substr(0, first);
  n.digits = name.substr(first, last - first + 1);
  n.suffix = name.substr(last + 1);
  return n;
}

// A numbered image series in a folder: its pattern and its numbers.
struct ImageSeries {
  std::string pattern;
  std::vector<int> numbers;  // sorted
};

std::string patternFor(const fs::path& dir, const NumberedName& n, bool fixed_width) {
  const std::string field = fixed_width ? "%0" + std::to_string(n.digits.size()) + "d" : "%d";
  return (dir / (n.prefix + field + n.suffix)).string();
}

// The one series of numbered images in `dir` (an empty pattern when there
// is none; names starting with a dot, temporary files, are not frames);
// throws when there are several.
ImageSeries findImageSeries(const fs::path& dir, const std::string& what) {
  std::map<std::pair<std::string, std::string>, std::vector<NumberedName>> groups;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const std::string name = e.path().filename().string();
    if (!e.is_regular_file(ec) || !isImageFile(e.path()) || name.front() == '.') continue;
    const NumberedName n = splitNumbered(name);
    if (n.valid() && n.number() >= 0) groups[{n.prefix, n.suffix}].push_back(n);
  }
  ImageSeries series;
  if (groups.empty()) return series;
  if (groups.size() > 1) {
    std::string names;
    for (const auto& [key, list] : groups) names += (names.empty() ? "" : ", ") + key.first + "N" + key.second;
    throw std::runtime_error(what + ": " + dir.string() + " holds several numbered image series (" + names +
                             "); keep one per folder");
  }
  const auto& list = groups.begin()->second;
  const bool fixed = std::all_of(list.begin(), list.end(),
                                 [&](const NumberedName& n) { return n.digits.size() == list.front().digits.size(); });
  series.pattern = patternFor(dir, list.front(), fixed);
  for (const NumberedName& n : list) series.numbers.push_back(n.number());
  std::sort(series.numbers.begin(), series.numbers.end());
  return series;
}

// The last number of the run of consecutive numbers starting at the first
// (what FrameSource plays).
int lastConsecutive(const std::vector<int>& sorted) {
  int last = sorted.front();
  for (std::size_t i = 1; i < sorted.size() && sorted[i] == last + 1; ++i) last = sorted[i];
  return last;
}

// The images of a folder, directly or in frames/.
ImageSeries seriesIn(const fs::path& folder, const std::string& what) {
  std::error_code ec;
  if (fs::is_directory(folder / "frames", ec)) {
    ImageSeries s = findImageSeries(folder / "frames", what);
    if (!s.numbers.empty()) return s;
  }
  return findImageSeries(folder, what);
}

// The file of `dir` whose name ends in `ending`: "" when none, throws when several.
std::string fileEndingIn(const fs::path& dir, const std::string& ending, const std::string& what) {
  std::vector<std::string> found;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const std::string name = e.path().filename().string();
    if (e.is_regular_file(ec) && name.size() >= ending.size() &&
        name.compare(name.size() - ending.size(), ending.size(), ending) == 0)
      found.push_back(e.path().string());
  }
  std::sort(found.begin(), found.end());
  if (found.size() > 1) {
    std::string names;
    for (const auto& f : found) names += (names.empty() ? "" : ", ") + fs::path(f).filename().string();
    throw std::runtime_error(what + " " + dir.string() + ": several files end in " + ending + " (" + names +
                             "); keep one per sequence folder");
  }
  return found.empty() ? "" : found.front();
}

std::string folderName(const std::string& path) {
  fs::path p = fs::path(path).lexically_normal();
  if (p.filename().empty()) p = p.parent_path();
  const std::string name = p.filename().string();
  return name.empty() || name == "." ? fs::absolute(p).lexically_normal().filename().string() : name;
}

}  // namespace

BenchmarkSequence readPotSequence(const std::string& folder) {
  const std::string what = "POT sequence";
  std::error_code ec;
  if (!fs::is_directory(folder, ec)) throw std::runtime_error(what + " " + folder + ": not a directory");
  BenchmarkSequence seq;
  seq.format = "pot";
  seq.name = folderName(folder);
  const std::string points = fileEndingIn(folder, "gt_points.txt", what);
  if (points.empty())
    throw std::runtime_error(what + " " + folder + ": no annotation file (a name ending in gt_points.txt)");
  const std::string flags = fileEndingIn(folder, "flag.txt", what);
  seq.annotation_files.push_back(points);
  if (!flags.empty()) seq.annotation_files.push_back(flags);

  const ImageSeries images = seriesIn(folder, what + " " + folder);
  if (images.numbers.empty())
    throw std::runtime_error(what + " " + folder + ": no numbered images (e.g. 00000001.jpg) in it or in frames/");
  if (images.numbers.front() != 1)
    throw std::runtime_error(what + " " + folder + ": its frames start at " + std::to_string(images.numbers.front()) +
                             " (" + images.pattern + "); POT numbers them from 1, row i of " +
                             fs::path(points).filename().string() + " being frame i");
  seq.frames = images.pattern;
  seq.frames_folder = fs::path(images.pattern).parent_path().string();
  seq.first_frame = 1;
  const int last = lastConsecutive(images.numbers);

  const std::vector<std::string> rows = linesOf(points);
  std::vector<int> flag_values;
  if (!flags.empty()) {
    const std::vector<std::string> lines = linesOf(flags);
    for (std::size_t i = 0; i < lines.size(); ++i) {
      const std::vector<std::string> f = textFields(lines[i]);
      if (f.size() != 1)
        throw std::runtime_error(rowName(flags, i) + ": one integer expected (0: usable), found " +
                                 std::to_string(f.size()) + " fields");
      flag_values.push_back(static_cast<int>(parseInteger(f[0], rowName(flags, i))));
    }
    if (flag_values.size() < std::min(rows.size(), static_cast<std::size_t>(last)))
      throw std::runtime_error(flags + ": " + std::to_string(flag_values.size()) + " rows, but " +
                               fs::path(points).filename().string() + " annotates " +
                               std::to_string(std::min(rows.size(), static_cast<std::size_t>(last))) +
                               " frames that have an image");
  }
  for (std::size_t i = 0; i < rows.size() && static_cast<int>(i) < last; ++i) {
    const std::vector<std::string> f = textFields(rows[i]);
    if (f.size() != 8)
      throw std::runtime_error(rowName(points, i) + ": 8 numbers expected (TL, TR, BR, BL as x y), found " +
                               std::to_string(f.size()) + " fields");
    TrackRow row;
    row.frame = static_cast<int>(i) + 1;
    row.corners = cornersOf(f, 0, rowName(points, i));
    const bool annotated = std::any_of(row.corners.begin(), row.corners.end(),
                                       [](const Eigen::Vector2d& c) { return c.x() != 0 || c.y() != 0; });
    if (!annotated) continue;
    row.ok = flag_values.empty() || flag_values[i] == 0;
    seq.reference.push_back(row);
  }
  if (seq.reference.empty() || seq.reference.front().frame != 1)
    throw std::runtime_error(points + ": frame 1 is not annotated (row 1), nothing to start the tracker from");
  seq.init = seq.reference.front().corners;
  return seq;
}

// The frames of an MTF annotation file: in the folder named like it beside
// it, or in its own folder, directly or in frames/; named by the rows
// (`named`: first_field, e.g. frame00001.jpg) or numbered.
ImageSeries findMtfFrames(const std::string& file, bool named, const std::string& first_field,
                          const NumberedName& first_name) {
  const std::string what = "MTF annotation";
  std::error_code ec;
  const fs::path beside = fs::path(file).parent_path() / fs::path(file).stem();
  const fs::path own = fs::path(file).parent_path().empty() ? fs::path(".") : fs::path(file).parent_path();
  std::vector<fs::path> candidates;
  for (const fs::path& d : {beside, beside / "frames", own, own / "frames"})
    if (fs::is_directory(d, ec)) candidates.push_back(d);
  ImageSeries images;
  for (const fs::path& d : candidates) {
    if (named) {
      if (fs::is_regular_file(d / first_field, ec)) {
        images.pattern = patternFor(d, first_name, true);
        break;
      }
    } else if (const ImageSeries s = findImageSeries(d, what + " " + file); !s.numbers.empty()) {
      images = s;
      break;
    }
  }
  if (images.pattern.empty())
    throw std::runtime_error(what + " " + file + ": no frames found (" +
                             (named ? first_field : std::string("numbered images")) + " in " + beside.string() +
                             "/ or " + own.string() + "/, directly or in frames/)");
  return images;
}

BenchmarkSequence readMtfSequence(const std::string& file) {
  const std::string what = "MTF annotation";
  std::error_code ec;
  if (!fs::is_regular_file(file, ec)) throw std::runtime_error(what + " " + file + ": not a file");
  BenchmarkSequence seq;
  seq.format = "mtf";
  seq.name = fs::path(file).stem().string();
  seq.annotation_files.push_back(file);
  const std::vector<std::string> lines = linesOf(file);
  const std::vector<std::string> expected = {"frame", "ulx", "uly", "urx", "ury", "lrx", "lry", "llx", "lly"};
  std::vector<std::string> header = lines.empty() ? std::vector<std::string>{} : textFields(lines.front());
  for (std::string& h : header)
    std::transform(h.begin(), h.end(), h.begin(), [](unsigned char ch) { return std::tolower(ch); });
  if (header != expected)
    throw std::runtime_error(rowName(file, 0) + ": the header 'frame ulx uly urx ury lrx lry llx lly' expected, found '" +
                             (lines.empty() ? std::string() : lines.front()) + "'");
  if (lines.size() < 2) throw std::runtime_error(file + ": no frame after the header");

  // The frames: named by the rows (frame00001.jpg), or by number.
  const std::string first_field = textFields(lines[1]).empty() ? "" : textFields(lines[1]).front();
  const bool named = first_field.find_first_not_of("0123456789") != std::string::npos;
  const NumberedName first_name = splitNumbered(first_field);
  if (named && !first_name.valid())
    throw std::runtime_error(rowName(file, 1) + ": the frame name " + first_field + " holds no frame number");
  const ImageSeries images = findMtfFrames(file, named, first_field, first_name);
  seq.frames = images.pattern;
  seq.frames_folder = fs::path(images.pattern).parent_path().string();

  int previous = -1;
  for (std::size_t i = 1; i < lines.size(); ++i) {
    const std::vector<std::string> f = textFields(lines[i]);
    if (f.size() != 9)
      throw std::runtime_error(rowName(file, i) + ": 9 fields expected (frame ulx uly urx ury lrx lry llx lly), found " +
                               std::to_string(f.size()));
    TrackRow row;
    if (named) {
      const NumberedName n = splitNumbered(f[0]);
      if (!n.valid() || n.prefix != first_name.prefix || n.suffix != first_name.suffix || n.number() < 0)
        throw std::runtime_error(rowName(file, i) + ": the frame name " + f[0] + " does not follow the first row's " +
                                 first_field);
      row.frame = n.number();
    } else {
      row.frame = static_cast<int>(parseInteger(f[0], rowName(file, i) + ", frame"));
    }
    if (row.frame <= previous)
      throw std::runtime_error(rowName(file, i) + ": frame " + std::to_string(row.frame) +
                               " does not come after the previous row's " + std::to_string(previous));
    previous = row.frame;
    row.corners = cornersOf(f, 1, rowName(file, i));
    seq.reference.push_back(row);
  }
  seq.first_frame = seq.reference.front().frame;
  seq.init = seq.reference.front().corners;
  // The frames on disk from the first row's on (what FrameSource plays): the
  // rows after them are dropped.
  auto on_disk = [&](int number) {
    if (!named) return std::binary_search(images.numbers.begin(), images.numbers.end(), number);
    std::string digits = std::to_string(number);
    if (digits.size() < first_name.digits.size()) digits.insert(0, first_name.digits.size() - digits.size(), '0');
    return fs::is_regular_file(fs::path(seq.frames_folder) / (first_name.prefix + digits + first_name.suffix), ec);
  };
  if (!on_disk(seq.first_frame))
    throw std::runtime_error(rowName(file, 1) + ": no image for the first frame (" + std::to_string(seq.first_frame) +
                             ") in " + seq.frames_folder);
  int last = seq.first_frame;
  while (on_disk(last + 1)) ++last;
  seq.reference.erase(std::remove_if(seq.reference.begin(), seq.reference.end(),
                                     [&](const TrackRow& r) { return r.frame > last; }),
                      seq.reference.end());
  return seq;
}

BenchmarkSequence readBenchmarkSequence(const std::string& path) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) return readPotSequence(path);
  if (fs::is_regular_file(path, ec)) return readMtfSequence(path);
  throw std::runtime_error("benchmark sequence " + path + ": neither a POT folder nor an MTF annotation file");
}

std::vector<TrackRow> partOfReference(const std::vector<TrackRow>& reference, const Corners& unit) {
  std::vector<TrackRow> out;
  out.reserve(reference.size());
  for (const TrackRow& r : reference) {
    TrackRow part = r;
    try {
      part.corners = applyHomography(homographyFromQuads(rectangleQuad(1, 1), r.corners), unit);
    } catch (const std::invalid_argument& e) {
      if (r.ok) throw std::invalid_argument("reference frame " + std::to_string(r.frame) + ": " + e.what());
      part.corners.fill(Eigen::Vector2d::Constant(std::numeric_limits<double>::quiet_NaN()));
    }
    out.push_back(part);
  }
  return out;
}

BenchmarkScore scoreTrack(const std::vector<TrackRow>& track, const std::vector<TrackRow>& reference) {
  BenchmarkScore s;
  std::map<int, const TrackRow*> by_frame;
  for (const TrackRow& r : track) by_frame[r.frame] = &r;
  const int init_frame = track.empty() ? std::numeric_limits<int>::min() : track.front().frame;
  double sum = 0;
  int tracked = 0;
  for (const TrackRow& ref : reference) {
    if (!ref.ok || ref.frame == init_frame) continue;
    ++s.scored;
    const auto it = by_frame.find(ref.frame);
    if (it == by_frame.end() || !it->second->ok) {
      ++s.lost;
      s.errors.push_back(kInf);
      continue;
    }
    const double e = cornerError(it->second->corners, ref.corners);
    s.errors.push_back(std::isfinite(e) ? e : kInf);
    if (!(e <= kSilentFailurePx)) ++s.silent;
    if (std::isfinite(e)) {
      sum += e;
      ++tracked;
    }
  }
  s.p5 = precisionAt(s.errors, 5);
  s.p15 = precisionAt(s.errors, 15);
  s.mean_px = tracked > 0 ? sum / tracked : std::numeric_limits<double>::quiet_NaN();
  return s;
}

double precisionAt(const std::vector<double>& errors, double threshold_px) {
  if (errors.empty()) return 0;
  const auto n = std::count_if(errors.begin(), errors.end(), [&](double e) { return e <= threshold_px; });
  return static_cast<double>(n) / static_cast<double>(errors.size());
}

LinePlot precisionPlot(const std::vector<std::pair<std::string, std::vector<double>>>& methods,
                       const std::string& title, double max_px) {
  LinePlot plot;
  plot.title = title;
  plot.x_label = "location error threshold (px)";
  plot.y_label = "precision";
  plot.y_min = 0;
  plot.y_max = 1;
  plot.legend = Legend::Right;
  constexpr int kSteps = 80;
  for (const auto& [label, errors] : methods) {
    PlotSeries s;
    s.label = label;
    for (int i = 0; i <= kSteps; ++i) {
      const double t = max_px * i / kSteps;
      s.x.push_back(t);
      s.y.push_back(precisionAt(errors, t));
    }
    plot.series.push_back(std::move(s));
  }
  return plot;
}

}  // namespace invjac
