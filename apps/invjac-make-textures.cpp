// invjac-make-textures: writes the textures of the held-out servo scenes
// (datasets/servo-heldout/, see its README.md): three drawn here (text, a
// low-texture target with a few blobs, a repetitive dot pattern) and two
// photographs from ViSP's image data (the Klimt painting, the Solvay group
// photo), converted to gray and reduced. Deterministic: rerunning writes the
// same pixels.
#include <CLI/CLI.hpp>
#include "cli_checks.hpp"

#include <cstdio>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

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
  app.add_option("--out", out, "output folder")->required();
  app.add_option("--visp-images", visp, "ViSP-images folder (Klimt/, Solvay/)");
  CLI11_PARSE(app, argc, argv);
  invjac::ignoreFileSizeSignal();
  const invjac::NewFolder created(out);
  try {
    const std::string klimt = visp + "/Klimt/Klimt.pgm";
    const std::string solvay = visp + "/Solvay/Solvay_conference_1927_Version2_640x440.png";
    const std::vector<std::string> names = {"text.png", "blobs.png", "dots.png", "klimt.jpg", "solvay.jpg"};
    invjac::checkOutputDirectory("--out", out);  // before any work
    invjac::OutputPlan plan;
    plan.inputFolder("ViSP images folder (--visp-images)", visp);
    plan.input("Klimt photograph", klimt);
    plan.input("Solvay photograph", solvay);
    for (const std::string& n : names) plan.output("--out", out + "/" + n);
    plan.check();
    invjac::createDirectories(out, "output folder");
    save(out + "/" + names[0], textTexture());
    save(out + "/" + names[1], blobTexture());
    save(out + "/" + names[2], dotTexture());
    const std::vector<int> jpeg = {cv::IMWRITE_JPEG_QUALITY, 90};
    save(out + "/" + names[3], photo(klimt, 279), jpeg);
    save(out + "/" + names[4], photo(solvay, 512), jpeg);
    return invjac::finishStandardOutput("invjac-make-textures", 0);
  } catch (const std::exception& e) {
    created.removeIfNew();  // no partial folder
    std::fprintf(stderr, "invjac-make-textures: error: %s\n", e.what());
    return 1;
  }
}
