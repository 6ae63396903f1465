// invjac-make-textures: writes the textures of the held-out servo scenes
// (datasets/servo-heldout/, see its README.md): five drawn here (text, a
// low-texture target with a few blobs, a repetitive dot pattern, random
// shapes, a checkerboard), three photographs from ViSP's image data (the
// Klimt painting, the Solvay group photo, a desk with AprilTags), converted
// to gray and reduced, and the printed target of a real video (POT's V25_2,
// frame 1), rectified from its annotated corners. Deterministic: rerunning
// writes the same pixels.
#include <CLI/CLI.hpp>
#include "cli_checks.hpp"

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <random>

#include "invjac/core/atomic_file.hpp"
#include "invjac/core/interrupt.hpp"
#include "invjac/core/output_path.hpp"

namespace fs = std::filesystem;

namespace {

// A page of text: a title, lines in three fonts and sizes, a frame and a
// rule, all different under any rotation.
cv::Mat textTexture() {
  cv::Mat t(384, 512, CV_8UC1, cv::Scalar(235));
  cv::rectangle(t, {6, 6}, {505, 377}, cv::Scalar(40), 3, cv::LINE_AA);
  cv::putText(t, "Held-out scene", {22, 62}, cv::FONT_HERSHEY_TRIPLEX, 1.5, cv::Scalar(20), 3, cv::LINE_AA);
  cv::line(t, {22, 80}, {330, 80}, cv::Scalar(60), 2, cv::LINE_AA);
  const char* lines[] = {"J+ = dTheta dX+", "learned inverse", "Jacobians for", "visual servoing", "ICRA 2004"};
  const int fonts[] = {cv::FONT_HERSHEY_SIMPLEX, cv::FONT_HERSHEY_DUPLEX, cv::FONT_HERSHEY_COMPLEX,
                       cv::FONT_HERSHEY_SIMPLEX, cv::FONT_HERSHEY_DUPLEX};
  for (int i = 0; i < 5; ++i)
    cv::putText(t, lines[i], {22 + 14 * (i % 2), 128 + 52 * i}, fonts[i], 1.05 + 0.12 * (i % 3), cv::Scalar(25), 2,
                cv::LINE_AA);
  cv::putText(t, "42", {400, 330}, cv::FONT_HERSHEY_SIMPLEX, 2.2, cv::Scalar(70), 5, cv::LINE_AA);
  return t;
}

// Low texture: a light uniform board with five soft discs of different
// sizes and gray levels.
cv::Mat blobTexture() {
  cv::Mat t(512, 512, CV_8UC1, cv::Scalar(175));
  const struct { int x, y, r, g; } discs[] = {{130, 140, 60, 40}, {370, 110, 35, 90},
                                              {300, 330, 80, 60}, {110, 400, 30, 230}, {430, 430, 22, 20}};
  for (const auto& d : discs) cv::circle(t, {d.x, d.y}, d.r, cv::Scalar(d.g), cv::FILLED, cv::LINE_AA);
  cv::GaussianBlur(t, t, cv::Size(0, 0), 3.0);
  return t;
}

// Repetitive: a 6 x 6 grid of black dots on white, the same after rolls of
// 90°, 180° and 270° (and after a shift of one period, up to the edges).
cv::Mat dotTexture() {
  cv::Mat t(512, 512, CV_8UC1, cv::Scalar(240));
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j)
      cv::circle(t, {static_cast<int>(std::lround(42.67 + 85.33 * j)), static_cast<int>(std::lround(42.67 + 85.33 * i))},
                 22, cv::Scalar(20), cv::FILLED, cv::LINE_AA);
  return t;
}

// Random shapes: 40 filled ellipses, rectangles and lines of random gray
// levels on mid-gray, slightly blurred; no symmetry, large flat areas.
// std::mt19937's outputs are fixed by the standard (its distributions are
// not), so the pixels are the same with every standard library.
cv::Mat shapeTexture() {
  std::mt19937 rng(2026);
  const auto draw = [&](int lo, int hi) { return lo + static_cast<int>(rng() % static_cast<std::uint32_t>(hi - lo + 1)); };
  cv::Mat t(384, 512, CV_8UC1, cv::Scalar(128));
  for (int i = 0; i < 40; ++i) {
    const cv::Scalar gray(draw(0, 255));
    const cv::Point p(draw(0, 511), draw(0, 383));
    if (i % 3 == 0) {
      const int a = draw(8, 70);
      cv::ellipse(t, p, {a, a / 2 + 4}, draw(0, 179), 0, 360, gray, cv::FILLED, cv::LINE_AA);
    } else if (i % 3 == 1) {
      cv::rectangle(t, p, p + cv::Point(draw(8, 70), draw(8, 70)), gray, cv::FILLED, cv::LINE_AA);
    } else {
      cv::line(t, p, {draw(0, 511), draw(0, 383)}, gray, 1 + draw(8, 70) / 20, cv::LINE_AA);
    }
  }
  cv::GaussianBlur(t, t, cv::Size(0, 0), 1.2);
  return t;
}

// Repetitive and sharp: an 8 x 6 checkerboard, the same after a half turn.
cv::Mat checkerTexture() {
  cv::Mat t(384, 512, CV_8UC1, cv::Scalar(230));
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 8; ++j)
      if ((i + j) % 2) cv::rectangle(t, {64 * j, 64 * i}, {64 * j + 63, 64 * i + 63}, cv::Scalar(25), cv::FILLED);
  return t;
}

// POT V25_2's printed cover (0.75:1), rectified from frame 1's annotated
// corners (gt_points.txt, first row: TL, TR, BR, BL).
cv::Mat rectifiedCover(const std::string& frame) {
  const cv::Mat in = cv::imread(frame, cv::IMREAD_GRAYSCALE);
  if (in.empty()) throw std::runtime_error("cannot read '" + frame + "'");
  const std::vector<cv::Point2f> corners = {{452, 183}, {733, 189}, {730, 565}, {447, 565}};
  const std::vector<cv::Point2f> square = {{0, 0}, {299, 0}, {299, 399}, {0, 399}};
  cv::Mat out;
  cv::warpPerspective(in, out, cv::getPerspectiveTransform(corners, square), cv::Size(300, 400), cv::INTER_AREA);
  return out;
}

cv::Mat photo(const std::string& path, int width) {
  const cv::Mat in = cv::imread(path, cv::IMREAD_GRAYSCALE);
  if (in.empty()) throw std::runtime_error("cannot read '" + path + "' (install visp-images-data)");
  cv::Mat out;
  const int height = static_cast<int>(std::lround(in.rows * static_cast<double>(width) / in.cols));
  cv::resize(in, out, cv::Size(width, height), 0, 0, cv::INTER_AREA);
  return out;
}

void save(const std::string& path, const cv::Mat& image, const std::vector<int>& params = {}) {
  std::vector<unsigned char> bytes;
  if (!cv::imencode(fs::path(path).extension().string(), image, bytes, params))
    throw std::runtime_error("cannot encode '" + path + "'");
  invjac::writeTextAtomic(path, std::string(bytes.begin(), bytes.end()));
  std::printf("%s: %dx%d, %zu bytes\n", path.c_str(), image.cols, image.rows, bytes.size());
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Writes the textures of the held-out servo scenes (datasets/servo-heldout)."};
  invjac::cli::standardOptions(app, "invjac-make-textures");
  std::string out, visp = "/usr/share/visp-images-data/ViSP-images";
  std::string pot = "datasets/real/pot-V25_2/frames/00000001.jpg";
  app.add_option("--out", out, "output folder")->required();
  app.add_option("--visp-images", visp, "ViSP-images folder (Klimt/, Solvay/, AprilTag/)");
  app.add_option("--pot-frame", pot, "POT V25_2's first frame");
  CLI11_PARSE(app, argc, argv);
  invjac::ignoreFileSizeSignal();
  const invjac::NewFolder created(out);
  try {
    const std::string klimt = visp + "/Klimt/Klimt.pgm";
    const std::string solvay = visp + "/Solvay/Solvay_conference_1927_Version2_640x440.png";
    const std::string desk = visp + "/AprilTag/AprilTag.pgm";
    const std::vector<std::string> names = {"text.png",   "blobs.png",   "dots.png", "klimt.jpg", "solvay.jpg",
                                            "shapes.png", "checker.png", "desk.jpg", "pot-cover.jpg"};
    invjac::checkOutputDirectory("--out", out);  // before any work
    invjac::OutputPlan plan;
    plan.inputFolder("ViSP images folder (--visp-images)", visp);
    plan.input("Klimt photograph", klimt);
    plan.input("Solvay photograph", solvay);
    plan.input("AprilTag photograph", desk);
    plan.input("POT frame (--pot-frame)", pot);
    for (const std::string& n : names) plan.output("--out", out + "/" + n);
    plan.check();
    // Every input read before the first file is written: a missing photo
    // leaves the folder as it was.
    const std::vector<cv::Mat> images = {textTexture(),  blobTexture(),    dotTexture(),
                                         photo(klimt, 279), photo(solvay, 512), shapeTexture(),
                                         checkerTexture(),  photo(desk, 512),   rectifiedCover(pot)};
    invjac::createDirectories(out, "output folder");
    const std::vector<int> jpeg = {cv::IMWRITE_JPEG_QUALITY, 90};
    for (std::size_t k = 0; k < names.size(); ++k)
      save(out + "/" + names[k], images[k], fs::path(names[k]).extension() == ".jpg" ? jpeg : std::vector<int>{});
    return invjac::finishStandardOutput("invjac-make-textures", 0);
  } catch (const std::exception& e) {
    created.removeIfNew();  // no partial folder
    std::fprintf(stderr, "invjac-make-textures: error: %s\n", e.what());
    return 1;
  }
}
