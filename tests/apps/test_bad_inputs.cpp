// The table of bad inputs (docs/hardening.md): every app run as a
// user runs it, against missing, unreadable, corrupt and truncated files,
// malformed or hostile JSON/CSV/model files and absurd option values. Each
// case must exit with a non-zero status (not a signal, not a hang), say what
// is wrong on stderr, and leave its output path absent or, when it existed
// before, unchanged.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "../common/temp_dir.hpp"
#include "child_process.hpp"
#include "../common/datasets.hpp"

namespace fs = std::filesystem;

namespace invjac {
namespace {

// Frame 0 of datasets/slow (its ground truth, rounded).
const std::string kInit = "213.27,124.74,479.67,127.96,490.27,395.01,214.12,406.93";
const std::string kPrevious = "previous content, must survive a failed run\n";

struct BadInput {
  std::string name;
  std::string app;
  std::vector<std::string> args;  // "@" stands for the case's scratch folder
  std::string expect;             // substring of stderr
  std::string output;             // must stay absent (or unchanged when `existing`)
  bool existing = false;          // output exists beforehand with kPrevious
  bool needs_model = false;       // a model file @/model.bin learned on @/seq (144 points)
  bool needs_non_root = false;    // permissions do not stop root
  // Files made before the run (inputs, links) that must keep their bytes
  // and kind (a link stays a link to the same place).
  std::vector<std::string> kept = {};
  long long file_size_limit = 0;  // `ulimit -f` for the run, in bytes
};

// A row run under `ulimit -f` (RLIMIT_FSIZE) of `bytes`.
BadInput limited(BadInput row, long long bytes) {
  row.file_size_limit = bytes;
  return row;
}

std::string bytesOf(const fs::path& p) { return testing::slurp(p.string()); }

void writeFile(const fs::path& p, const std::string& text) {
  fs::create_directories(p.parent_path());
  std::ofstream(p, std::ios::binary) << text;
}

// A 5-frame copy of datasets/slow with its ground truth, camera and target.
void makeSequence(const fs::path& dir) {
  fs::create_directories(dir / "frames");
  for (int i = 0; i < 5; ++i) {
    const std::string f = "000" + std::to_string(i) + ".png";
    fs::copy_file(testing::datasetDir("slow") / "frames" / f, dir / "frames" / f);
  }
  std::istringstream gt(bytesOf(testing::datasetDir("slow") / "groundtruth.csv"));
  std::string line, head;
  for (int i = 0; i < 6 && std::getline(gt, line); ++i) head += line + "\n";
  writeFile(dir / "groundtruth.csv", head);
  for (const char* f : {"camera.json", "target.json", "texture.png"}) fs::copy_file(testing::datasetDir("slow") / f, dir / f);
}

// A POT-210 folder: frames/00000001.png, 00000002.png (datasets/slow's
// first two), gt_points.txt with frame 1's row and `second_row`.
void makePotSequence(const fs::path& dir, const std::string& second_row) {
  fs::create_directories(dir / "frames");
  fs::copy_file(testing::datasetDir("slow") / "frames" / "0000.png", dir / "frames" / "00000001.png");
  fs::copy_file(testing::datasetDir("slow") / "frames" / "0001.png", dir / "frames" / "00000002.png");
  writeFile(dir / "gt_points.txt", "213 124 479 127 490 395 214 406\n" + second_row);
}

std::string noiseBytes() {
  std::string noise(3000, '\0');
  for (std::size_t i = 0; i < noise.size(); ++i) noise[i] = static_cast<char>((i * 2654435761u) >> 13);
  return noise;
}

void writeImage(const fs::path& p, const cv::Mat& m) {
  fs::create_directories(p.parent_path());
  ASSERT_TRUE(cv::imwrite(p.string(), m)) << p;
}

// The bad inputs, each made on demand (only those a case names), keyed by
// their first path component under the scratch folder.
using Builder = std::function<void(const fs::path& path)>;
const std::map<std::string, Builder>& builders() {
  static const std::string png = bytesOf(testing::datasetDir("slow") / "frames" / "0000.png");
  static const std::string gt = bytesOf(testing::datasetDir("slow") / "groundtruth.csv");
  static const std::string camera = bytesOf(testing::datasetDir("slow") / "camera.json");
  auto text = [](std::string t) { return [t](const fs::path& p) { writeFile(p, t); }; };
  const Builder fifo = [](const fs::path& p) { ASSERT_EQ(::mkfifo(p.c_str(), 0600), 0) << "mkfifo " << p; };
  static const std::map<std::string, Builder> b = {
      {"seq", makeSequence},
      {"notseq", [](const fs::path& p) { fs::create_directories(p); }},
      {"notseq.mp4", [](const fs::path& p) { fs::create_directories(p); }},
      {"empty_seq", [](const fs::path& p) { fs::create_directories(p / "frames"); }},
      {"corrupt_seq", [](const fs::path& p) { writeFile(p / "frames" / "0000.png", "\x89PNG but not really an image\n"); }},
      {"truncated_seq", [](const fs::path& p) { writeFile(p / "frames" / "0000.png", png.substr(0, png.size() / 3)); }},
      {"flat_seq",
       [](const fs::path& p) {
         for (const char* f : {"0000.png", "0001.png"}) writeImage(p / "frames" / f, cv::Mat(480, 640, CV_8U, cv::Scalar(128)));
         fs::copy_file(testing::datasetDir("slow") / "groundtruth.csv", p / "groundtruth.csv");
       }},
      // Frames of changing size: the third one is half as large.
      {"sizes",
       [](const fs::path& p) {
         fs::create_directories(p);
         fs::copy_file(testing::datasetDir("slow") / "frames" / "0000.png", p / "0000.png");
         fs::copy_file(testing::datasetDir("slow") / "frames" / "0001.png", p / "0001.png");
         writeImage(p / "0002.png", cv::Mat(240, 320, CV_8U, cv::Scalar(100)));
       }},
      // Videos: random bytes, empty, and a real one cut in half.
      {"corrupt.mp4", text(noiseBytes())},
      {"empty.mp4", text("")},
      {"truncated.mp4",
       [](const fs::path& p) {
         const fs::path full = p.parent_path() / "full.mp4";
         {
           cv::VideoWriter w(full.string(), cv::VideoWriter::fourcc('m', 'p', '4', 'v'), 25, cv::Size(640, 480), false);
           ASSERT_TRUE(w.isOpened()) << "no mp4v writer";
           for (int i = 0; i < 5; ++i)
             w.write(cv::imread((testing::datasetDir("slow") / "frames" / ("000" + std::to_string(i) + ".png")).string(), cv::IMREAD_GRAYSCALE));
         }
         writeFile(p, bytesOf(full).substr(0, fs::file_size(full) / 2));
       }},
      // POT-210 sequence folders (invjac-bench --pot): two frames, and one with a short annotation row.
      {"pot", [](const fs::path& p) { makePotSequence(p, "213 124 479 127 490 395 214 406\n"); }},
      {"pot_bad", [](const fs::path& p) { makePotSequence(p, "213 124 479 127 490 395\n"); }},
      // Ground-truth CSVs.
      {"gt_header.csv", text("frame,x,y\n0,1,2\n")},
      {"gt_truncated.csv", text(gt.substr(0, gt.find('\n', gt.find('\n') + 1) + 20))},
      {"gt_type.csv", text("frame,x0,y0,x1,y1,x2,y2,x3,y3\n0,213,124,479,127,490,395,zero,406\n")},
      {"gt_nan.csv", text("frame,x0,y0,x1,y1,x2,y2,x3,y3\n0,213,124,479,127,490,395,nan,406\n")},
      {"unreadable.csv",
       [](const fs::path& p) {
         writeFile(p, gt);
         ::chmod(p.c_str(), 0);
       }},
      // Camera JSON.
      {"cam_malformed.json", text("{\"fx\": 500, \"fy\": 500,")},
      {"cam_truncated.json", text(camera.substr(0, camera.size() / 2))},
      {"cam_unknown.json", text(R"({"fx":500,"fy":500,"cx":319.5,"cy":239.5,"width":640,"height":480,"fz":1})")},
      {"cam_type.json", text(R"({"fx":"500","fy":500,"cx":319.5,"cy":239.5,"width":640,"height":480})")},
      {"cam_zero_focal.json", text(R"({"fx":0,"fy":500,"cx":319.5,"cy":239.5,"width":640,"height":480})")},
      {"cam_negative_size.json", text(R"({"fx":500,"fy":500,"cx":319.5,"cy":239.5,"width":-640,"height":480})")},
      {"cam_overflow.json", text(R"({"fx":1e999,"fy":500,"cx":319.5,"cy":239.5,"width":640,"height":480})")},
      // A sequence whose target.json has a field nobody knows.
      {"badtarget_seq",
       [](const fs::path& p) {
         makeSequence(p);
         writeFile(p / "target.json", R"({"texture":"texture.png","width_m":1,"height_m":1,"depth_m":2})");
       }},
      {"model_garbage.bin", text(noiseBytes())},
      // Scenario files and textures.
      {"sc_malformed.json", text(R"({"lambda": 0.2,)")},
      {"sc_truncated.json", text(R"({"camera": {"fx": 500, "fy": 5)")},
      {"sc_array.json", text("[1, 2, 3]")},
      {"sc_unknown.json", text(R"({"lamda": 0.2})")},
      {"sc_unknown_nested.json", text(R"({"camera": {"fx": 500, "fz": 1}})")},
      {"sc_type.json", text(R"({"lambda": "fast"})")},
      {"sc_integer_type.json", text(R"({"camera": {"width": 640.5}})")},
      {"sc_nan.json", text(R"({"lambda": NaN})")},
      {"sc_overflow.json", text(R"({"lambda": 1e999})")},
      {"sc_negative_size.json", text(R"({"camera": {"width": -640}})")},
      {"sc_zero_focal.json", text(R"({"camera": {"fx": 0}})")},
      {"sc_behind.json", text(R"({"desired_cMo": {"translation_m": [0, 0, -3]}})")},
      {"sc_initial_behind.json", text(R"({"initial_displacement": {"translation_m": [0, 0, 5]}})")},
      {"sc_negative_target.json", text(R"({"target": {"width_m": -1}})")},
      {"sc_lambda.json", text(R"({"lambda": -0.2})")},
      {"sc_iterations.json", text(R"({"max_iterations": 0})")},
      {"sc_samples.json", text(R"({"learning": {"samples": 1000000000}})")},
      {"sc_vector.json", text(R"({"desired_cMo": {"rotation_thetau_deg": [0, 0]}})")},
      {"sc_texture_missing.json", text(R"({"target": {"texture": "missing.png"}})")},
      {"sc_texture_corrupt.json",
       [](const fs::path& p) {
         writeFile(p, R"({"target": {"texture": "corrupt.png"}})");
         writeFile(p.parent_path() / "corrupt.png", noiseBytes());
       }},
      {"sc_texture_tiny.json",
       [](const fs::path& p) {
         writeFile(p, R"({"target": {"texture": "tiny.png"}})");
         writeImage(p.parent_path() / "tiny.png", cv::Mat(1, 1, CV_8U, cv::Scalar(7)));
       }},
      {"corrupt.png", text(noiseBytes())},
      {"tiny.png", [](const fs::path& p) { writeImage(p, cv::Mat(1, 1, CV_8U, cv::Scalar(7))); }},
      {"afile", text(kPrevious)},
      // Issue 14: outputs onto inputs, devices made here (never the machine's).
      {"clip.mp4",
       [](const fs::path& p) {
         cv::VideoWriter w(p.string(), cv::VideoWriter::fourcc('m', 'p', '4', 'v'), 25, cv::Size(640, 480), false);
         ASSERT_TRUE(w.isOpened()) << "no mp4v writer";
         for (int i = 0; i < 3; ++i)
           w.write(cv::imread((testing::datasetDir("slow") / "frames" / ("000" + std::to_string(i) + ".png")).string(),
                              cv::IMREAD_GRAYSCALE));
       }},
      {"full", [](const fs::path& p) { ASSERT_EQ(::mknod(p.c_str(), S_IFCHR | 0666, makedev(1, 7)), 0) << "mknod"; }},
      // FIFOs nobody writes to or reads from: an open(2) of one blocks.
      {"fifo.csv", fifo},
      {"fifo.bin", fifo},
      {"fifo.json", fifo},
      {"fifo.png", fifo},
      {"fifo.mp4", fifo},
      {"fifo.out", fifo},
      {"devlink.mp4", [](const fs::path& p) {
         ASSERT_EQ(::mknod((p.string() + ".node").c_str(), S_IFCHR | 0666, makedev(1, 7)), 0) << "mknod";
         fs::create_symlink(p.filename().string() + ".node", p);
       }},
      // Values that must be refused, naming the field.
      {"sc_huge_camera.json", text(R"({"camera": {"width": 20000, "height": 20000}})")},
      {"sc_lambda_huge.json", text(R"({"lambda": 1e308})")},
      {"sc_target_huge.json", text(R"({"target": {"width_m": 1e300}})")},
      {"sc_duplicate.json", text(R"({"camera": {"fx": 500, "fx": 600}})")},
      {"sc_far.json", text(R"({"desired_cMo": {"translation_m": [0, 0, 1e300]}})")},
      {"cam_focal_huge.json", text(R"({"fx":1e308,"fy":500,"cx":319.5,"cy":239.5,"width":640,"height":480})")},
      {"cam_focal_denormal.json", text(R"({"fx":5e-324,"fy":500,"cx":319.5,"cy":239.5,"width":640,"height":480})")},
      {"cam_centre_far.json", text(R"({"fx":500,"fy":500,"cx":50000,"cy":239.5,"width":640,"height":480})")},
      {"cam_duplicate.json", text(R"({"fx":500,"fy":500,"cx":319.5,"cy":239.5,"width":640,"height":480,"fx":400})")},
      {"gt_huge_corner.csv", text("frame,x0,y0,x1,y1,x2,y2,x3,y3\n0,213,124,479,127,490,395,1e308,406\n")},
      // A PNG whose header claims 60000 x 60000 (the rest is missing).
      {"giant_seq",
       [](const fs::path& p) {
         std::string head = png.substr(0, 33);  // signature and IHDR
         for (int i = 0; i < 2; ++i) head[16 + 4 * i] = 0, head[17 + 4 * i] = 0, head[18 + 4 * i] = '\xEA', head[19 + 4 * i] = '\x60';
         writeFile(p / "frames" / "0000.png", head);
       }},
      {"foreign_dir", [](const fs::path& p) { writeFile(p / "notes.txt", "mine\n"); }},
      {"servo_used", [](const fs::path& p) { writeFile(p / "jplus-points" / "notes.txt", "mine\n"); }},
      {"gt_duplicate.csv", text("frame,x0,y0,x1,y1,x2,y2,x3,y3\n0,1,2,3,4,5,6,7,8\n1,1,2,3,4,5,6,7,8\n1,1,2,3,4,5,6,7,8\n")},
      {"gt_unordered.csv", text("frame,x0,y0,x1,y1,x2,y2,x3,y3\n0,1,2,3,4,5,6,7,8\n2,1,2,3,4,5,6,7,8\n1,1,2,3,4,5,6,7,8\n")},
      {"cam_small.json", text(R"({"fx":250,"fy":250,"cx":159.5,"cy":119.5,"width":320,"height":240})")},
      // A sequence whose ground truth is broken (rows out of order): --init must win.
      {"brokengt_seq",
       [](const fs::path& p) {
         makeSequence(p);
         writeFile(p / "groundtruth.csv", "frame,x0,y0,x1,y1,x2,y2,x3,y3\n1,1,2,3,4,5,6,7,8\n0,1,2,3,4,5,6,7,8\n");
       }},
      // The frames of an image pattern, and links, folders and
      // sequences an output must not replace.
      {"pv",
       [](const fs::path& p) {
         fs::create_directories(p);
         for (int i = 0; i < 5; ++i) {
           const std::string f = "000" + std::to_string(i) + ".png";
           fs::copy_file(testing::datasetDir("slow") / "frames" / f, p / f);
         }
       }},
      // ld -> real/sub and real/sub/out.csv -> ../gt.csv: the kernel reads
      // the second link in real/sub, so ld/out.csv is real/gt.csv (not ./gt.csv).
      {"links",
       [](const fs::path& p) {
         fs::create_directories(p / "real/sub");
         fs::create_directory_symlink("real/sub", p / "ld");
         fs::create_symlink("../gt.csv", p / "real/sub/out.csv");
         writeFile(p / "real/gt.csv", bytesOf(testing::datasetDir("slow") / "groundtruth.csv"));
         writeFile(p / "gt.csv", bytesOf(testing::datasetDir("slow") / "groundtruth.csv"));
       }},
      {"seq2", makeSequence},
      {"sv", [](const fs::path& p) { writeFile(p / "summary.json", "{}\n"); }},
      {"s.json", text("{}\n")},
      {"userseq",
       [](const fs::path& p) {
         makeSequence(p);
         writeFile(p / "notes.txt", "my notes\n");
       }},
      {"oldseq", makeSequence},
      {"texdir", [](const fs::path& p) { writeFile(p / "texture.png", bytesOf(testing::datasetDir("slow") / "texture.png")); }},  // a sequence no generator wrote (no meta.json)
      {"dupl", [](const fs::path& p) {
         fs::create_directories(p);
         fs::create_symlink("dup.csv", p / "link.csv");  // dangling until --output writes dup.csv
       }},
      {"hard",
       [](const fs::path& p) {
         writeFile(p / "gt.csv", bytesOf(testing::datasetDir("slow") / "groundtruth.csv"));
         fs::create_hard_link(p / "gt.csv", p / "out.csv");
       }},
      // Frames 0 and 1 8-bit, frame 2 the same image in 16 bits.
      {"depths",
       [](const fs::path& p) {
         fs::create_directories(p);
         fs::copy_file(testing::datasetDir("slow") / "frames" / "0000.png", p / "0000.png");
         fs::copy_file(testing::datasetDir("slow") / "frames" / "0001.png", p / "0001.png");
         cv::Mat m = cv::imread((testing::datasetDir("slow") / "frames" / "0002.png").string(), cv::IMREAD_GRAYSCALE), m16;
         m.convertTo(m16, CV_16U, 257);
         writeImage(p / "0002.png", m16);
       }},
  };
  return b;
}

// Makes every input that `args` names as "@/NAME...".
void makeInputs(const fs::path& d, const std::vector<std::string>& args) {
  for (const std::string& a : args) {
    const std::size_t at = a.find("@/");
    if (at == std::string::npos) continue;
    const std::string rest = a.substr(at + 2);
    const std::string name = rest.substr(0, rest.find('/'));
    const auto it = builders().find(name);
    if (it != builders().end() && !fs::exists(d / name)) it->second(d / name);
  }
}

const char* T = "invjac-track";
const char* S = "invjac-servo";
const char* D = "invjac-make-dataset";
const char* P = "invjac-paper";
const char* B = "../bench/invjac-bench";
const char* L = "../bench/invjac-learn-servo";
const char* H = "invjac-make-heldout";

std::vector<std::string> track(std::vector<std::string> extra, const std::string& input = "@/seq") {
  std::vector<std::string> a = {"--input", input, "--output", "@/out.csv", "--quiet", "--threads", "1"};
  a.insert(a.end(), extra.begin(), extra.end());
  return a;
}
std::vector<std::string> pose(std::vector<std::string> extra, const std::string& camera) {
  extra.insert(extra.end(), {"--warp", "pose", "--camera", camera, "--target-size", "0.5,0.5"});
  return track(extra);
}
std::vector<std::string> servo(const std::string& scenario, std::vector<std::string> extra = {}) {
  std::vector<std::string> a = {"--scenario", scenario, "--out", "@/servo", "--quiet", "--no-cache", "--method",
                                "jplus-points"};
  a.insert(a.end(), extra.begin(), extra.end());
  return a;
}
std::vector<std::string> dataset(std::vector<std::string> extra) {
  std::vector<std::string> a = {"--out", "@/ds", "--quiet", "--frames", "3"};
  a.insert(a.end(), extra.begin(), extra.end());
  return a;
}

const std::vector<BadInput>& table() {
  static const std::vector<BadInput> t = {
      // invjac-track: sources.
      {"track_missing_input", T, track({}, "@/nope.mp4"), "does not exist", "@/out.csv"},
      {"track_directory_not_a_sequence", T, track({}, "@/notseq"), "not a sequence folder", "@/out.csv"},
      {"track_empty_sequence_folder", T, track({}, "@/empty_seq"), "has no frames/0000.png", "@/out.csv"},
      {"track_pattern_matching_nothing", T, track({"--init", kInit}, "@/notseq/%04d.png"), "no image matches", "@/out.csv"},
      {"track_corrupt_first_frame", T, track({"--init", kInit}, "@/corrupt_seq"), "cannot read image", "@/out.csv"},
      {"track_truncated_first_frame", T, track({"--init", kInit}, "@/truncated_seq"), "cannot read image", "@/out.csv", true},
      {"track_corrupt_video", T, track({"--init", kInit}, "@/corrupt.mp4"), "cannot open", "@/out.csv"},
      {"track_empty_video", T, track({"--init", kInit}, "@/empty.mp4"), "cannot open", "@/out.csv"},
      {"track_truncated_video", T, track({"--init", kInit}, "@/truncated.mp4"), "cannot open", "@/out.csv"},
      {"track_frames_of_changing_size", T, track({"--init", kInit, "--points", "144"}, "@/sizes/%04d.png"),
       "frame 2 of", "@/out.csv", true},
      {"track_textureless_first_frame", T, track({}, "@/flat_seq"), "textureless", "@/out.csv"},
      // invjac-track: ground truth.
      {"track_gt_is_a_directory", T, track({"--gt", "@/seq"}), "is a directory", "@/out.csv"},
      {"track_gt_missing", T, track({"--gt", "@/nope.csv"}), "file not found", "@/out.csv"},
      {"track_gt_unreadable", T, track({"--gt", "@/unreadable.csv"}), "cannot read", "@/out.csv", false, false, true},
      {"track_gt_bad_header", T, track({"--gt", "@/gt_header.csv"}), "header must be", "@/out.csv"},
      {"track_gt_truncated_row", T, track({"--gt", "@/gt_truncated.csv"}), "line 3 has", "@/out.csv"},
      {"track_gt_wrong_type", T, track({"--gt", "@/gt_type.csv"}), "'zero' is not a finite number", "@/out.csv", true},
      {"track_gt_nan", T, track({"--gt", "@/gt_nan.csv"}), "'nan' is not a finite number", "@/out.csv"},
      // invjac-track: initial corners.
      {"track_init_seven_numbers", T, track({"--init", "1,2,3,4,5,6,7"}), "expected 8", "@/out.csv"},
      {"track_init_not_a_number", T, track({"--init", "a,2,3,4,5,6,7,8"}), "\"a\" is not a number", "@/out.csv"},
      {"track_init_nan", T, track({"--init", "nan,124,479,127,490,395,214,406"}), "non-finite", "@/out.csv"},
      {"track_init_mostly_outside_the_image", T, track({"--init", "500,124,900,127,910,395,520,406"}),
       "less than half of the template lies inside the 640 x 480",
       "@/out.csv", true},
      {"track_init_collinear", T, track({"--init", "100,100,200,100,300,100,100,300"}), "collinear", "@/out.csv"},
      {"track_init_mirrored", T, track({"--init", "479,127,213,124,214,406,490,395"}), "mirrored", "@/out.csv"},
      {"track_init_tiny", T, track({"--init", "100,100,105,100,105,105,100,105"}), "area 25 px^2", "@/out.csv"},
      // invjac-track: absurd options.
      {"track_points_too_few", T, track({"--points", "4"}), "points must be at least 9", "@/out.csv"},
      {"track_points_absurd", T, track({"--points", "100000000"}), "GB to learn", "@/out.csv"},
      {"track_samples_negative", T, track({"--samples", "-1"}), "--samples must be >= 0", "@/out.csv"},
      {"track_ranges_nan", T, track({"--ranges", "nan"}), "cascade ranges must lie in (0, 1)", "@/out.csv"},
      {"track_ranges_above_one", T, track({"--ranges", "0.3,1.5"}), "cascade ranges must lie in (0, 1)", "@/out.csv"},
      {"track_ranges_not_coarse_to_fine", T, track({"--ranges", "0.1,0.3"}),
       "cascade ranges go coarse to fine, each smaller than the one before; got 0.1,0.3", "@/out.csv"},
      {"track_ranges_too_large", T, track({"--ranges", "0.5,0.3"}),
       "the cascade range 0.5 of level 1 is too large for the template", "@/out.csv"},
      {"track_iterations_zero", T, track({"--iterations", "0"}), "--iterations must be in [1, 1000], got 0", "@/out.csv"},
      {"track_min_correlation_nan", T, track({"--min-correlation", "nan"}), "--min-correlation must be in", "@/out.csv"},
      {"track_threads_negative", T, {"--input", "@/seq", "--output", "@/out.csv", "--quiet", "--threads", "-2"},
       "--threads must be in [0, 1024]", "@/out.csv"},
      {"track_max_frames_negative", T, track({"--max-frames", "-1"}), "--max-frames", "@/out.csv"},
      {"track_seed_negative", T, track({"--seed", "-1"}), "'-1' is not a non-negative integer", "@/out.csv"},
      {"track_unknown_option", T, track({"--frobnicate"}), "frobnicate", "@/out.csv"},
      {"track_output_directory_missing", T, {"--input", "@/seq", "--output", "@/nodir/out.csv", "--quiet"},
       "directory '", "@/nodir"},
      {"track_output_is_a_directory", T, {"--input", "@/seq", "--output", "@/notseq", "--quiet"}, "is a directory",
       "@/notseq/.tmp"},
      {"track_overlay_directory_missing", T, track({"--points", "144", "--overlay", "@/nodir/o.mp4"}),
       "directory '", "@/out.csv", true},
      // invjac-track: outputs, all refused before learning.
      {"track_output_empty", T, {"--input", "@/seq", "--output", "", "--quiet"}, "--output \"\": empty path", ""},
      {"track_overlay_empty", T, track({"--overlay", ""}), "--overlay \"\": empty path", "@/out.csv"},
      {"track_save_model_empty", T, track({"--save-model", ""}), "--save-model \"\": empty path", "@/out.csv"},
      {"track_output_is_the_input_video", T, {"--input", "@/clip.mp4", "--output", "@/./clip.mp4", "--quiet", "--init", kInit},
       "is the input video", "@/clip.mp4"},
      {"track_overlay_is_the_input_video", T, track({"--init", kInit, "--overlay", "@/clip.mp4"}, "@/clip.mp4"),
       "is the input video", "@/clip.mp4"},
      {"track_overlay_in_the_frames_folder", T, track({"--overlay", "@/seq/frames"}),
       "lies in the input sequence's frames folder", "@/seq/frames/0000.png"},
      {"track_output_onto_the_ground_truth", T, {"--input", "@/seq", "--output", "@/seq/../seq/groundtruth.csv", "--quiet"},
       "is the input sequence's groundtruth.csv", "@/seq/groundtruth.csv"},
      {"track_one_path_for_two_outputs", T, track({"--save-model", "@/./out.csv"}), "is also given to --output",
       "@/out.csv", true},
      {"track_overlay_unknown_extension", T, track({"--overlay", "@/o.webm"}), "unknown extension '.webm'", "@/o.webm"},
      {"track_overlay_folder_of_other_files", T, track({"--overlay", "@/foreign_dir"}), "which is not an overlay frame",
       "@/out.csv"},
      {"track_save_model_directory_missing", T, track({"--save-model", "@/nodir/m.bin"}), "directory '", "@/out.csv"},
      {"track_output_full_device", T, {"--input", "@/seq", "--output", "@/full", "--quiet", "--threads", "1", "--points", "144"},
       "No space left on device", "@/full"},
      {"track_save_model_full_device", T, track({"--points", "144", "--save-model", "@/full"}), "No space left on device",
       "@/out.csv"},
      // invjac-track: frames and numbering.
      {"track_start_frame_beyond_the_end", T, track({"--start-frame", "99"}), "has no frame 99", "@/out.csv"},
      {"track_pattern_absurd_width", T, track({"--init", kInit}, "@/notseq/%0999999999d.png"), "field width is above 32",
       "@/out.csv"},
      {"track_camera_index_not_a_number", T, track({"--init", kInit}, "-1"), "neither a file nor a camera index",
       "@/out.csv"},
      {"track_camera_index_out_of_range", T, track({"--init", kInit}, "99999999999"), "camera index 99999999999 is out of range",
       "@/out.csv"},
      {"track_frames_of_changing_depth", T, track({"--init", kInit, "--points", "144"}, "@/depths/%04d.png"),
       "frame 2 of", "@/out.csv", true},
      {"track_gt_duplicate_row", T, track({"--gt", "@/gt_duplicate.csv"}), "row 3: frame 1 appears twice", "@/out.csv"},
      {"track_gt_unordered_rows", T, track({"--gt", "@/gt_unordered.csv"}), "row 3: frame 1 comes after frame 2",
       "@/out.csv"},
      {"track_camera_size_mismatch", T, pose({}, "@/cam_small.json"), "the camera is 320x240 but the frames are 640x480",
       "@/out.csv"},
      {"track_samples_too_few", T, track({"--samples", "5"}), "cannot determine the 8 parameters", "@/out.csv"},
      // invjac-track: camera and target files of the pose warp.
      {"track_camera_malformed", T, pose({}, "@/cam_malformed.json"), "malformed JSON", "@/out.csv"},
      {"track_camera_truncated", T, pose({}, "@/cam_truncated.json"), "malformed JSON", "@/out.csv"},
      {"track_camera_unknown_field", T, pose({}, "@/cam_unknown.json"), "unknown field 'fz'", "@/out.csv"},
      {"track_camera_wrong_type", T, pose({}, "@/cam_type.json"), "field 'fx' must be a number", "@/out.csv"},
      {"track_camera_zero_focal", T, pose({}, "@/cam_zero_focal.json"), "fx must be a positive", "@/out.csv"},
      {"track_camera_negative_size", T, pose({}, "@/cam_negative_size.json"), "width and height must be positive",
       "@/out.csv"},
      {"track_camera_overflow", T, pose({}, "@/cam_overflow.json"), "number overflow", "@/out.csv"},
      {"track_target_size_negative", T,
       track({"--warp", "pose", "--camera", "@/seq/camera.json", "--target-size", "-1,0.5"}), "target size",
       "@/out.csv"},
      {"track_target_size_nan", T,
       track({"--warp", "pose", "--camera", "@/seq/camera.json", "--target-size", "nan,0.5"}), "target size",
       "@/out.csv"},
      {"track_target_size_one_number", T,
       track({"--warp", "pose", "--camera", "@/seq/camera.json", "--target-size", "0.5"}), "expects W_M,H_M",
       "@/out.csv"},
      {"track_target_json_unknown_field", T, track({"--warp", "pose"}, "@/badtarget_seq"), "unknown field 'depth_m'",
       "@/out.csv"},
      // invjac-track: model files.
      {"track_model_missing", T, track({"--model", "@/nope.bin"}), "cannot open the file", "@/out.csv"},
      {"track_model_truncated", T, track({"--model", "@/model_truncated.bin"}), "truncated file", "@/out.csv", false,
       true},
      {"track_model_garbage", T, track({"--model", "@/model_garbage.bin"}), "bad magic", "@/out.csv"},
      {"track_model_other_points", T, track({"--model", "@/model.bin", "--points", "400"}),
       "learned with 144 sample points, not 400", "@/out.csv", true, true},
      {"track_model_other_ranges", T, track({"--model", "@/model.bin", "--ranges", "0.2,0.1"}),
       "learned with cascade ranges 0.25,0.12,0.06,0.03,", "@/out.csv", false, true},
      {"track_model_other_normalization", T, track({"--model", "@/model.bin", "--no-normalize"}),
       "with normalised intensities", "@/out.csv", false, true},
      {"track_model_other_warp", T, pose({"--model", "@/model.bin"}, "@/seq/camera.json"), "homography warp, not pose",
       "@/out.csv", false, true},
      {"track_model_not_matching_the_first_frame", T,
       track({"--model", "@/model.bin", "--init", "263,154,529,157,540,425,264,436"}),
       "the model does not match the first frame: its template correlates 0.",
       "@/out.csv", false, true},
      {"track_model_with_a_baseline", T, track({"--model", "@/model.bin", "--method", "ecc"}),
       "apply to --method invjac only", "@/out.csv", false, true},

      // invjac-servo: scenario files and options.
      {"servo_missing_scenario_file", S, servo("@/nope.json"), "file not found", "@/servo"},
      {"servo_unknown_scenario_name", S, servo("paper-rot51"), "unknown scenario 'paper-rot51'", "@/servo"},
      {"servo_malformed_json", S, servo("@/sc_malformed.json"), "malformed JSON", "@/servo"},
      {"servo_truncated_json", S, servo("@/sc_truncated.json"), "malformed JSON", "@/servo"},
      {"servo_not_an_object", S, servo("@/sc_array.json"), "must be an object", "@/servo"},
      {"servo_unknown_field", S, servo("@/sc_unknown.json"), "unknown field 'lamda'", "@/servo"},
      {"servo_unknown_nested_field", S, servo("@/sc_unknown_nested.json"), "unknown field 'camera.fz'", "@/servo"},
      {"servo_wrong_type", S, servo("@/sc_type.json"), "field 'lambda' must be a number", "@/servo"},
      {"servo_wrong_integer_type", S, servo("@/sc_integer_type.json"), "'camera.width' must be an integer", "@/servo"},
      {"servo_nan_literal", S, servo("@/sc_nan.json"), "malformed JSON", "@/servo"},
      {"servo_number_overflow", S, servo("@/sc_overflow.json"), "number overflow", "@/servo"},
      {"servo_negative_image_size", S, servo("@/sc_negative_size.json"), "width and height must be positive", "@/servo"},
      {"servo_zero_focal_length", S, servo("@/sc_zero_focal.json"), "fx must be a positive", "@/servo"},
      {"servo_target_behind_the_camera", S, servo("@/sc_behind.json"), "behind the camera at the desired pose",
       "@/servo"},
      {"servo_initial_pose_behind_the_target", S, servo("@/sc_initial_behind.json"),
       "behind the camera at the initial pose", "@/servo"},
      {"servo_negative_target_size", S, servo("@/sc_negative_target.json"), "'target.width_m' must be positive",
       "@/servo"},
      {"servo_negative_lambda", S, servo("@/sc_lambda.json"), "lambda must be positive", "@/servo"},
      {"servo_zero_iterations", S, servo("@/sc_iterations.json"), "max_iterations must be in", "@/servo"},
      {"servo_absurd_samples", S, servo("@/sc_samples.json"), "learning.samples must be in", "@/servo"},
      {"servo_short_vector", S, servo("@/sc_vector.json"), "must be an array of 3 numbers", "@/servo"},
      {"servo_texture_missing", S, servo("@/sc_texture_missing.json"), "cannot read texture image", "@/servo"},
      {"servo_texture_corrupt", S, servo("@/sc_texture_corrupt.json"), "cannot read texture image", "@/servo"},
      {"servo_texture_one_pixel", S, servo("@/sc_texture_tiny.json"), "at least 8x8", "@/servo"},
      {"servo_unknown_method", S, {"--scenario", "paper-rot50", "--out", "@/servo", "--method", "jplus-magic"},
       "unknown servo method 'jplus-magic'", "@/servo"},
      {"servo_output_is_a_file", S, {"--scenario", "paper-rot50", "--out", "@/afile", "--method", "jplus-points"},
       "exists and is not a directory", "@/afile", true},
      {"servo_out_empty", S, {"--scenario", "paper-rot50", "--out", "", "--method", "jplus-points"}, "empty path", ""},
      {"servo_out_with_files_of_another_tool", S, {"--scenario", "paper-rot50", "--out", "@/servo_used", "--quiet", "--no-cache", "--method", "jplus-points"},
       "was not written by invjac-servo", "@/servo_used/jplus-points/notes.txt"},
      {"servo_study_bad_levels", S, servo("paper-rot50", {"--study", "--levels", "tilt:abc"}), "study level",
       "@/servo"},
      {"servo_study_zero_trials", S, servo("paper-rot50", {"--study", "--trials", "0"}), "--trials", "@/servo"},
      {"servo_unknown_option", S, servo("paper-rot50", {"--frobnicate"}), "frobnicate", "@/servo"},

      // invjac-make-dataset.
      {"dataset_texture_missing", D, dataset({"--texture", "@/nope.png"}), "File does not exist", "@/ds"},
      {"heldout_texture_missing", "invjac-make-heldout", dataset({"--texture", "@/nope.png"}), "cannot read texture", "@/ds"},
      {"heldout_texture_corrupt", "invjac-make-heldout", dataset({"--texture", "@/corrupt.png"}), "cannot read texture",
       "@/ds"},
      {"heldout_crop_outside", "invjac-make-heldout", dataset({"--texture", "text", "--crop", "600,0,100,100"}),
       "crop is not inside", "@/ds"},
      {"track_pose_output_bad_size", T, track({"--camera", "@/seq/camera.json", "--target-size", "0,1"}),
       "target size must be positive", "@/out.csv"},
      {"dataset_texture_corrupt", D, dataset({"--texture", "@/corrupt.png"}), "cannot read texture image", "@/ds"},
      {"dataset_texture_one_pixel", D, dataset({"--texture", "@/tiny.png"}), "at least 8x8", "@/ds"},
      {"dataset_one_frame", D, {"--out", "@/ds", "--frames", "1"}, "--frames", "@/ds"},
      {"dataset_negative_frames", D, {"--out", "@/ds", "--frames", "-5"}, "--frames", "@/ds"},
      {"dataset_noise_nan", D, dataset({"--noise", "nan"}), "noise sigma must be in", "@/ds"},
      {"dataset_noise_inf", D, dataset({"--noise", "inf"}), "--noise", "@/ds"},
      {"dataset_unknown_motion", D, dataset({"--motion", "teleport"}), "--motion", "@/ds"},
      {"dataset_seed_not_a_number", D, dataset({"--seed", "abc"}), "--seed", "@/ds"},
      {"dataset_seed_negative", D, dataset({"--seed", "-1"}), "'-1' is not a non-negative integer", "@/ds"},
      {"dataset_out_below_a_file", D, {"--out", "@/afile/ds", "--quiet", "--frames", "3"},
       "is not a directory", "@/afile", true},
      {"dataset_unknown_option", D, dataset({"--frobnicate"}), "frobnicate", "@/ds"},
      {"dataset_out_empty", D, {"--out", "", "--quiet", "--frames", "3"}, "empty path", ""},

      // invjac-paper (writes no file).
      {"paper_half_range_nan", P, {"--half-range", "nan"}, "'nan' must be a positive finite number", ""},
      {"paper_half_range_inf", P, {"--half-range", "inf"}, "'inf' must be a positive finite number", ""},
      {"paper_half_range_negative", P, {"--half-range", "-1"}, "'-1' must be a positive finite number", ""},
      {"paper_zero_features", P, {"--features", "0"}, "--features", ""},
      {"paper_probes_not_a_number", P, {"--probes", "abc"}, "--probes", ""},
      {"paper_seed_negative", P, {"--seed", "-1"}, "'-1' is not a non-negative integer", ""},
      {"paper_unknown_option", P, {"--frobnicate"}, "frobnicate", ""},
      {"paper_sizes_that_cannot_fit", P, {"--probes", "100000", "--perturbations", "100000"},
       "GB of learning matrices (limit 2 GB)", ""},

      // invjac-bench: every numeric option refuses NaN and negatives.
      {"bench_sigmas_nan", B, {"--convergence", "--sigmas", "2,nan", "--csv", "@/conv.csv"},
       "'nan' must be a positive finite number", "@/conv.csv"},
      {"bench_sigmas_negative", B, {"--convergence", "--sigmas", "-5", "--csv", "@/conv.csv"},
       "'-5' must be a positive finite number", "@/conv.csv"},
      {"bench_max_frames_negative", B, {"--max-frames", "-1"}, "--max-frames", ""},
      {"bench_trials_zero", B, {"--convergence", "--trials", "0", "--csv", "@/conv.csv"}, "--trials", "@/conv.csv"},
      {"bench_seed_negative", B, {"--convergence", "--seed", "-1", "--csv", "@/conv.csv"},
       "'-1' is not a non-negative integer", "@/conv.csv"},
      {"bench_csv_directory_missing", B, {"--convergence", "--csv", "@/nodir/conv.csv"}, "directory '", "@/nodir"},
      // invjac-bench --pot: the annotation and the plot are checked before any tracking.
      {"bench_pot_missing", B, {"--pot", "@/nopot", "--plot", "@/p.png"}, "not a directory", "@/p.png"},
      {"bench_pot_short_row", B, {"--pot", "@/pot_bad", "--plot", "@/p.png"}, "row 2: 8 numbers expected", "@/p.png"},
      {"bench_plot_extension", B, {"--pot", "@/pot", "--plot", "@/p.jpg"}, "unknown extension '.jpg'", "@/p.jpg"},
      {"bench_plot_in_frames_folder", B, {"--pot", "@/pot", "--plot", "@/pot/frames/p.png"},
       "an output never replaces an input", "@/pot/frames/p.png"},
      {"bench_pot_with_convergence", B, {"--pot", "@/pot", "--convergence", "--csv", "@/conv.csv"},
       "make a run of their own", "@/conv.csv"},

      // Data loss: an output never replaces an input, whatever
      // the spelling (pattern frames, links read as the kernel reads them,
      // hard links), a folder a tool fills holds only what it wrote, and two
      // outputs never share a file.
      {"track_output_onto_a_pattern_frame", T,
       {"--input", "@/pv/%04d.png", "--init", kInit, "--output", "@/pv/0000.png", "--quiet"},
       "is the input image pattern frame", "@/pv/0000.png", false, false, false, {"@/pv/0000.png"}},
      {"track_save_model_onto_a_pattern_frame", T, track({"--init", kInit, "--save-model", "@/pv/0003.png"}, "@/pv/%04d.png"),
       "is the input image pattern frame", "@/out.csv", false, false, false, {"@/pv/0003.png"}},
      {"track_output_named_like_a_later_pattern_frame", T,
       {"--input", "@/pv/%04d.png", "--init", kInit, "--output", "@/pv/0005.png", "--quiet"},
       "would be read as a frame of the input image pattern", "@/pv/0005.png"},
      {"track_overlay_into_the_pattern_folder", T, track({"--init", kInit, "--overlay", "@/pv"}, "@/pv/%04d.png"),
       "holds the input image pattern frame", "@/out.csv", false, false, false, {"@/pv/0001.png"}},
      {"track_output_through_a_link_in_a_linked_folder", T,
       {"--input", "@/seq", "--gt", "@/links/real/gt.csv", "--output", "@/links/ld/out.csv", "--quiet"},
       "is the ground truth (--gt)", "", false, false, false,
       {"@/links/real/gt.csv", "@/links/gt.csv", "@/links/ld", "@/links/real/sub/out.csv"}},
      {"track_output_a_hard_link_of_the_ground_truth", T,
       {"--input", "@/seq", "--gt", "@/hard/gt.csv", "--output", "@/hard/out.csv", "--quiet"},
       "is the ground truth (--gt)", "@/hard/out.csv", false, false, false, {"@/hard/gt.csv"}},
      {"track_overlay_into_another_sequences_frames", T, track({"--overlay", "@/seq2/frames"}),
       "which invjac-track did not write", "@/out.csv", false, false, false,
       {"@/seq2/frames/0000.png", "@/seq2/frames/0004.png"}},
      {"track_two_outputs_one_file_through_a_link", T,
       {"--input", "@/seq", "--output", "@/dupl/dup.csv", "--save-model", "@/dupl/link.csv", "--quiet"},
       "is also given to --output", "@/dupl/dup.csv", false, false, false, {"@/dupl/link.csv"}},
      {"track_model_inside_the_overlay_folder", T, track({"--save-model", "@/ovy/0001.png", "--overlay", "@/ovy"}),
       "lies in the folder --overlay fills", "@/ovy"},
      {"servo_out_holding_its_scenario", S, {"--scenario", "@/sv/summary.json", "--out", "@/sv", "--quiet", "--no-cache",
       "--method", "jplus-points"}, "is the scenario (--scenario)", "@/sv/summary.json", false, false, false,
       {"@/sv/summary.json"}},
      {"dataset_out_a_folder_of_other_files", D, {"--out", "@/userseq", "--quiet", "--frames", "3"},
       "userseq/notes.txt was not written by invjac-make-dataset", "@/userseq/meta.json", false, false, false,
       {"@/userseq/groundtruth.csv", "@/userseq/frames/0003.png", "@/userseq/notes.txt"}},
      {"dataset_out_a_sequence_it_did_not_generate", D, {"--out", "@/oldseq", "--quiet", "--frames", "3"},
       "holds a sequence that invjac-make-dataset or invjac-make-heldout did not generate", "@/oldseq/meta.json",
       false, false, false, {"@/oldseq/groundtruth.csv", "@/oldseq/frames/0004.png"}},
      {"dataset_texture_inside_the_out_folder", D, {"--out", "@/texdir", "--quiet", "--frames", "3", "--texture",
       "@/texdir/texture.png"}, "holds the texture (--texture)", "@/texdir/meta.json", false, false, false,
       {"@/texdir/texture.png"}},
      {"heldout_out_a_folder_of_other_files", H, {"--out", "@/userseq", "--quiet", "--frames", "3", "--texture", "text"},
       "userseq/notes.txt was not written by invjac-make-dataset", "@/userseq/meta.json", false, false, false,
       {"@/userseq/groundtruth.csv", "@/userseq/frames/0001.png"}},
      {"bench_csv_onto_the_ground_truth", B, {"--convergence", "--input", "@/seq", "--csv", "@/seq/groundtruth.csv"},
       "is the --input sequence's groundtruth.csv", "@/seq/groundtruth.csv", false, false, false,
       {"@/seq/groundtruth.csv"}},
      {"bench_csv_onto_a_frame", B, {"--convergence", "--input", "@/seq", "--csv", "@/seq/frames/0002.png"},
       "is the --input sequence's 0002.png", "@/seq/frames/0002.png", false, false, false,
       {"@/seq/frames/0002.png"}},
      {"learn_servo_json_onto_its_scenario", L, {"--scenario", "@/s.json", "--json", "@/s.json"},
       "is the scenario file", "@/s.json", false, false, false, {"@/s.json"}},

      // Hangs: a FIFO where a file is read is refused before any
      // open(2) (which would block until a writer comes); one taking an
      // output waits for a reader for 2 s, then fails.
      {"track_gt_a_fifo", T, track({"--gt", "@/fifo.csv"}), "ground truth (--gt) @/fifo.csv: is a FIFO (named pipe), not a regular file",
       "@/out.csv", false, false, false, {"@/fifo.csv"}},
      {"track_init_file_a_fifo", T, track({"--init-file", "@/fifo.csv"}), "is a FIFO (named pipe), not a regular file",
       "@/out.csv"},
      {"track_model_a_fifo", T, track({"--model", "@/fifo.bin"}), "model (--model) @/fifo.bin: is a FIFO", "@/out.csv"},
      {"track_input_a_fifo", T, track({"--init", kInit}, "@/fifo.mp4"), "input video @/fifo.mp4: is a FIFO", "@/out.csv"},
      {"track_camera_a_fifo", T, pose({}, "@/fifo.json"), "camera file (--camera) @/fifo.json: is a FIFO", "@/out.csv"},
      {"track_overlay_a_fifo", T, track({"--overlay", "@/fifo.mp4"}), "a video is written to a regular file", "@/out.csv"},
      {"track_model_a_folder", T, track({"--model", "@/notseq"}), "model (--model) @/notseq: is a directory, not a regular file",
       "@/out.csv"},
      {"track_overlay_through_a_link_to_a_device", T, track({"--overlay", "@/devlink.mp4"}),
       "is a character device; a video is written to a regular file", "@/out.csv", false, false, false, {"@/devlink.mp4"}},
      {"dataset_out_not_utf8", D, {"--out", "@/ds\xff", "--quiet", "--frames", "3"}, "the path is not valid UTF-8",
       "@/ds\xff"},
      {"track_output_a_fifo_nobody_reads", T,
       {"--input", "@/seq", "--output", "@/fifo.out", "--quiet", "--threads", "1", "--points", "144"},
       "no process opened the FIFO for reading", "@/fifo.out"},
      {"servo_scenario_a_fifo", S, servo("@/fifo.json"), "scenario (--scenario) @/fifo.json: is a FIFO", "@/servo"},
      {"dataset_texture_a_fifo", D, dataset({"--texture", "@/fifo.png"}), "texture (--texture) @/fifo.png: is a FIFO", "@/ds"},
      {"heldout_texture_a_fifo", H, dataset({"--texture", "@/fifo.png"}), "texture (--texture) @/fifo.png: is a FIFO", "@/ds"},
      {"learn_servo_scenario_a_fifo", L, {"--scenario", "@/fifo.json"}, "scenario file @/fifo.json: is a FIFO", ""},
      // Values refused up front, naming the field or option.
      {"track_init_empty", T, track({"--init", ""}), "--init \"\": empty value", "@/out.csv"},
      {"track_ranges_empty", T, track({"--ranges", ""}), "--ranges \"\": empty value", "@/out.csv"},
      {"track_ranges_trailing_comma", T, track({"--ranges", "0.2,"}), "--ranges \"0.2,\": an empty number", "@/out.csv"},
      {"track_ranges_900_levels", T, track({"--ranges", [] {
                                                std::string r;
                                                for (int i = 0; i < 900; ++i) r += (i ? "," : "") + std::string("0.1");
                                                return r;
                                              }()}),
       "at most 16 cascade levels, got 900", "@/out.csv"},
      {"track_camera_focal_huge", T, pose({}, "@/cam_focal_huge.json"), "fx = 1e+308 px is out of range", "@/out.csv"},
      {"track_camera_focal_denormal", T, pose({}, "@/cam_focal_denormal.json"), "fx = 4.94066e-324 px is out of range",
       "@/out.csv"},
      {"track_camera_principal_point_far", T, pose({}, "@/cam_centre_far.json"), "cx = 50000 px lies far outside the image",
       "@/out.csv"},
      {"track_camera_duplicate_field", T, pose({}, "@/cam_duplicate.json"), "duplicate field 'fx'", "@/out.csv"},
      {"track_gt_corner_huge", T, track({"--gt", "@/gt_huge_corner.csv"}), "x3: 1e308 lies beyond 1000000 px", "@/out.csv"},
      {"track_output_name_too_long", T, {"--input", "@/seq", "--output", "@/" + std::string(240, 'n') + ".csv", "--quiet"},
       "bytes long; at most 232 fit here", ""},
      {"track_overlay_video_name_on_a_folder", T, track({"--overlay", "@/notseq.mp4"}),
       "is a directory, but its extension names a video file", "@/out.csv"},
      {"track_frame_header_claims_60000_squared", T, track({"--init", kInit}, "@/giant_seq"),
       "claims 60000x60000 pixels, above the limit of 64 Mpx", "@/out.csv"},
      {"servo_camera_above_16_mpx", S, servo("@/sc_huge_camera.json"), "20000x20000 is 400 Mpx; a servo view may have at most 16 Mpx",
       "@/servo"},
      {"servo_lambda_huge", S, servo("@/sc_lambda_huge.json"), "lambda must be at most 10", "@/servo"},
      {"servo_target_huge", S, servo("@/sc_target_huge.json"), "target.width_m and target.height_m must lie in", "@/servo"},
      {"servo_target_far", S, servo("@/sc_far.json"), "desired_cMo.translation_m must lie within 10000 m", "@/servo"},
      {"servo_duplicate_field", S, servo("@/sc_duplicate.json"), "duplicate field 'camera.fx'", "@/servo"},
      {"servo_method_trailing_comma", S, {"--scenario", "paper-rot50", "--out", "@/servo", "--method", "jplus-points,"},
       "empty method name", "@/servo"},
      {"servo_study_levels_empty", S, servo("paper-rot50", {"--study", "--levels", ""}), "study levels: none given", "@/servo"},
      {"bench_methods_empty", B, {"--convergence", "--methods", "", "--csv", "@/conv.csv"}, "--methods \"\": an empty method",
       "@/conv.csv"},
      {"bench_ranges_above_one", B, {"--convergence", "--ranges", "2,3", "--csv", "@/conv.csv"},
       "cascade ranges must lie in (0, 1)", "@/conv.csv"},
      {"learn_servo_json_directory_missing", L, {"--json", "@/nodir/x.json"}, "directory '", "@/nodir"},
      {"learn_servo_threads_negative", L, {"--threads", "-4"}, "--threads", ""},
      // `ulimit -f`: the write fails with "File too large" (SIGXFSZ is
      // ignored), the temporary file goes, a generator's new folder too.
      limited({"track_save_model_too_large_for_ulimit", T, track({"--points", "144", "--save-model", "@/big.bin"}),
               "File too large", "@/big.bin"}, 8192),
      limited({"dataset_too_large_for_ulimit", D, dataset({"--threads", "1"}), "File too large", "@/ds"}, 8192),
      limited({"heldout_too_large_for_ulimit", H, dataset({"--threads", "1", "--texture", "text", "--supersampling", "1"}),
               "File too large", "@/ds"}, 4096),
  };
  return t;
}

std::string expand(const std::string& s, const std::string& dir) {
  std::string out;
  for (char c : s) out += c == '@' ? dir : std::string(1, c);
  return out;
}

// Runs one case in `dir` (shared by the cases of one app: inputs are made on
// first use and only read; the case's output is removed afterwards).
void runCase(const BadInput& c, const std::string& dir) {
  SCOPED_TRACE(c.name);
  if (c.needs_non_root && ::geteuid() == 0) {
    std::printf("[ skipped  ] %s: file permissions do not stop root\n", c.name.c_str());
    return;
  }
  std::vector<std::string> named = c.args;
  named.push_back(c.output);
  if (c.needs_model) named.push_back("@/seq");
  named.insert(named.end(), c.kept.begin(), c.kept.end());
  makeInputs(dir, named);
  if (c.needs_model && !fs::exists(dir + "/model.bin")) {
    const testing::AppResult m = testing::runApp(T,
                                                 {"--input", dir + "/seq", "--output", dir + "/learn.csv", "--quiet",
                                                  "--threads", "1", "--points", "144", "--save-model", dir + "/model.bin"},
                                                 dir, 60);
    ASSERT_EQ(m.exit_code, 0) << m.err;
    const std::string model = bytesOf(dir + "/model.bin");
    writeFile(dir + "/model_truncated.bin", model.substr(0, model.size() * 2 / 3));
  }
  const std::string output = expand(c.output, dir);
  if (c.existing) writeFile(output, kPrevious);
  const bool existed = !output.empty() && fs::exists(output);
  // What was there before stays as it was: the same bytes, the same kind of file.
  struct stat before {};
  const bool had = !output.empty() && ::lstat(output.c_str(), &before) == 0;
  const std::string bytes_before = had && S_ISREG(before.st_mode) ? bytesOf(output) : "";
  std::vector<std::string> args;
  for (const auto& a : c.args) args.push_back(expand(a, dir));
  // Each kept file as it was: its kind, its bytes or its link's target.
  const auto state = [](const std::string& p) {
    struct stat st {};
    if (::lstat(p.c_str(), &st) != 0) return std::string("missing");
    if (S_ISLNK(st.st_mode)) return "link to " + fs::read_symlink(p).string();
    if (S_ISREG(st.st_mode)) return "file " + bytesOf(p);
    return "kind " + std::to_string(st.st_mode & S_IFMT);
  };
  std::vector<std::string> kept_before;
  for (const auto& k : c.kept) {
    kept_before.push_back(state(expand(k, dir)));
    EXPECT_NE(kept_before.back(), "missing") << k << " is not made by any builder";
  }

  testing::SpawnOptions spawn;
  spawn.file_size_limit = c.file_size_limit;
  const testing::AppResult r = testing::runApp(c.app, args, dir, 60, spawn);
  std::string cmd = c.app;
  for (const auto& a : args) cmd += " " + a;
  SCOPED_TRACE(cmd);
  // The line that says what is wrong (logged: docs/hardening.md's table comes from it).
  std::string said;
  {
    std::istringstream lines(r.err);
    for (std::string l; std::getline(lines, l);)
      if (l.find(expand(c.expect, dir)) != std::string::npos) said = l;
  }
  std::printf("[ row      ] %-40s exit %3d in %.2f s: %s\n", c.name.c_str(), r.exit_code, r.seconds, said.c_str());
  EXPECT_FALSE(r.timed_out) << "hung for " << r.seconds << " s";
  ASSERT_TRUE(r.exited) << "killed by signal " << r.signal << "\n" << r.err;
  EXPECT_NE(r.exit_code, 0) << r.out;
  EXPECT_NE(r.err.find(expand(c.expect, dir)), std::string::npos) << "stderr:\n" << r.err;
  if (had) {
    struct stat after {};
    ASSERT_EQ(::lstat(output.c_str(), &after), 0) << output << " was removed";
    EXPECT_EQ(after.st_mode & S_IFMT, before.st_mode & S_IFMT) << output << " was replaced by another kind of file";
    if (S_ISREG(before.st_mode)) {
      EXPECT_EQ(bytesOf(output), bytes_before) << output << " was changed";
    }
  }
  if (!output.empty()) {
    if (c.existing) {
      ASSERT_TRUE(fs::exists(output));
      if (fs::is_regular_file(output)) {
        EXPECT_EQ(bytesOf(output), kPrevious);
      }
    } else {
      EXPECT_EQ(fs::exists(output), existed) << output << " was created";
    }
  }
  for (std::size_t i = 0; i < c.kept.size(); ++i)
    EXPECT_TRUE(state(expand(c.kept[i], dir)) == kept_before[i]) << c.kept[i] << " was changed or replaced";
  // No temporary file of an atomic write left behind anywhere.
  for (const auto& e : fs::recursive_directory_iterator(dir))
    EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << e.path();
  std::error_code ec;
  // An output the row made goes; an input named as an output stays for the next rows.
  if (!output.empty() && (!had || c.existing)) fs::remove_all(output, ec);
}

// One test per app (a process each under ctest, not one per row: app and
// test start-up dominate the cost; the tracker's rows are split in two to
// balance the cores); a failing row names itself.
void runTable(const std::string& label, const std::function<bool(const BadInput&)>& selected) {
  const testing::TempDir tmp("apps_" + label);
  int rows = 0;
  for (const BadInput& c : table()) {
    if (!selected(c)) continue;
    runCase(c, tmp.str());
    ++rows;
  }
  EXPECT_GT(rows, 2);
}
void runTable(const std::string& app) {
  runTable(app, [&](const BadInput& c) { return c.app == app; });
}
bool trackFileCase(const BadInput& c) {
  for (const char* prefix : {"track_model_", "track_camera_", "track_target_"})
    if (c.name.rfind(prefix, 0) == 0) return true;
  return false;
}

TEST(AppBadInputs, TrackSourcesCornersAndOptions) {
  runTable("track", [](const BadInput& c) { return c.app == T && !trackFileCase(c); });
}
TEST(AppBadInputs, TrackCameraTargetAndModelFiles) {
  runTable("track_files", [](const BadInput& c) { return c.app == T && trackFileCase(c); });
}
TEST(AppBadInputs, Servo) { runTable(S); }
TEST(AppBadInputs, MakeDataset) { runTable(D); }
TEST(AppBadInputs, Paper) { runTable(P); }
TEST(AppBadInputs, MakeHeldout) { runTable(H); }
TEST(AppBadInputs, Bench) {
  // The timing apps are not built in every configuration (not under the sanitizers).
  if (!fs::exists(testing::appPath(B))) GTEST_SKIP() << testing::appPath(B) << " is not built";
  runTable("bench", [](const BadInput& c) { return c.app == B || c.app == L; });
}

// The same harness on good inputs: every app succeeds and writes its outputs,
// so the failures above are the inputs' doing.
TEST(AppGoodInput, EveryAppSucceedsOnValidInput) {
  const testing::TempDir tmp("apps_good");
  const std::string d = tmp.str();
  makeInputs(d, {"@/seq", "@/pot"});
  struct Run {
    const char* app;
    std::vector<std::string> args;
    std::string output;
  };
  std::vector<Run> runs = {
      {T, {"--input", d + "/seq", "--output", d + "/out.csv", "--quiet", "--threads", "1", "--points", "144"},
       d + "/out.csv"},
      {S, {"--scenario", "paper-rot50", "--out", d + "/servo", "--quiet", "--no-cache", "--method", "jplus-points"},
       d + "/servo/summary.json"},
      {D, {"--out", d + "/ds", "--quiet", "--frames", "3", "--threads", "1"}, d + "/ds/meta.json"},
      {P, {"--json"}, ""},
  };
  if (fs::exists(testing::appPath(B)))  // not built in every configuration
    runs.push_back({B, {"--pot", d + "/pot", "--methods", "ecc", "--plot", d + "/precision.png", "--quiet"},
                    d + "/precision.png"});
  for (const Run& run : runs) {
    const testing::AppResult r = testing::runApp(run.app, run.args, d, 60);
    EXPECT_TRUE(r.exited && r.exit_code == 0) << run.app << ": " << r.err;
    if (!run.output.empty()) {
      EXPECT_TRUE(fs::exists(run.output)) << run.output;
    }
  }
  EXPECT_EQ(testing::slurp(d + "/out.csv").find("frame,x0"), 0u);
}

}  // namespace
}  // namespace invjac

namespace invjac {
namespace {

// Issue 14's good paths, through the real binaries: what must work.
TEST(AppOutputs, TrackToStdoutSymlinkDeviceAndFromAStartFrame) {
  const testing::TempDir tmp("apps_outputs");
  const std::string d = tmp.str();
  makeInputs(d, {"@/seq"});
  const std::vector<std::string> base = {"--input", d + "/seq", "--quiet", "--threads", "1", "--points", "144"};
  auto with = [&](std::vector<std::string> extra) {
    std::vector<std::string> a = base;
    a.insert(a.end(), extra.begin(), extra.end());
    return a;
  };
  // '-': the CSV alone on stdout, the summary on stderr.
  testing::AppResult r = testing::runApp(T, with({"--output", "-", "--json"}), d, 60);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out.rfind("frame,x0,y0", 0), 0u) << r.out;
  EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 6);  // header + 5 frames, written once
  EXPECT_NE(r.err.find("track written to the standard output"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("\"frames\": 5"), std::string::npos) << r.err;

  // A symlink is followed and kept; a null-like device is written through.
  fs::create_directories(d + "/real");
  writeFile(d + "/real/t.csv", "old\n");
  fs::create_symlink("real/t.csv", d + "/link.csv");
  r = testing::runApp(T, with({"--output", d + "/link.csv"}), d, 60);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(fs::is_symlink(fs::symlink_status(d + "/link.csv")));
  EXPECT_EQ(bytesOf(d + "/real/t.csv").rfind("frame,x0", 0), 0u);
  const std::string null_dev = d + "/null";
  if (::mknod(null_dev.c_str(), S_IFCHR | 0666, makedev(1, 3)) == 0) {
    r = testing::runApp(T, with({"--output", null_dev, "--save-model", null_dev}), d, 60);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    struct stat st {};
    ASSERT_EQ(::lstat(null_dev.c_str(), &st), 0);
    EXPECT_TRUE(S_ISCHR(st.st_mode)) << "the device node was replaced";
  }

  // --start-frame 2: learning and the first row at frame 2, numbers kept.
  r = testing::runApp(T, with({"--output", d + "/from2.csv", "--start-frame", "2"}), d, 60);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string csv = bytesOf(d + "/from2.csv");
  EXPECT_NE(csv.find("\n2,"), std::string::npos) << csv;
  EXPECT_EQ(csv.find("\n0,"), std::string::npos) << csv;
  EXPECT_NE(r.out.find("3 frames"), std::string::npos) << r.out;

  // A frame pattern numbered from 1 keeps its numbers.
  fs::create_directories(d + "/img");
  for (int i = 0; i < 3; ++i)
    fs::copy_file(d + "/seq/frames/000" + std::to_string(i) + ".png", d + "/img/img_000" + std::to_string(i + 1) + ".png");
  r = testing::runApp(T, {"--input", d + "/img/img_%04d.png", "--output", d + "/img.csv", "--init", kInit, "--quiet",
                          "--threads", "1", "--points", "144", "--overlay", d + "/ov"},
                      d, 60);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(bytesOf(d + "/img.csv").find("\n1,"), std::string::npos);
  EXPECT_TRUE(fs::exists(d + "/ov/0001.png"));
  EXPECT_TRUE(fs::exists(d + "/ov/0003.png"));
  EXPECT_FALSE(fs::exists(d + "/ov/0000.png"));
}

TEST(AppOutputs, InitWinsOverABrokenGroundTruthAndTheOverlayVideoIsAtomic) {
  const testing::TempDir tmp("apps_initwins");
  const std::string d = tmp.str();
  makeInputs(d, {"@/brokengt_seq"});
  testing::AppResult r = testing::runApp(
      T, {"--input", d + "/brokengt_seq", "--output", d + "/t.csv", "--init", kInit, "--quiet", "--threads", "1",
          "--points", "144"},
      d, 60);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("warning: " + d + "/brokengt_seq/groundtruth.csv row 2: frame 0 comes after frame 1"),
            std::string::npos)
      << r.err;
  // Without --init the broken file is an error.
  r = testing::runApp(T, {"--input", d + "/brokengt_seq", "--output", d + "/t2.csv", "--quiet"}, d, 60);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_FALSE(fs::exists(d + "/t2.csv"));

  // A failed run (bad initial corners) leaves the previous overlay video as it was.
  makeInputs(d, {"@/seq"});
  writeFile(d + "/o.mp4", kPrevious);
  r = testing::runApp(T, {"--input", d + "/seq", "--output", d + "/t3.csv", "--quiet", "--overlay", d + "/o.mp4",
                          "--init", "100,100,200,100,300,100,100,300"},
                      d, 60);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(bytesOf(d + "/o.mp4"), kPrevious);
  r = testing::runApp(T, {"--input", d + "/seq", "--output", d + "/t3.csv", "--quiet", "--threads", "1", "--points",
                          "144", "--overlay", d + "/o.mp4"},
                      d, 60);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(bytesOf(d + "/o.mp4"), kPrevious);
  for (const auto& e : fs::directory_iterator(d))
    EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << e.path();
}

TEST(AppOutputs, ServoReusedFolderIsClearedAndACacheFileDoesNotStopIt) {
  const testing::TempDir tmp("apps_servo_out");
  const std::string d = tmp.str();
  // A previous run's method folder that this run does not repeat is cleared.
  fs::create_directories(d + "/servo/ibvs-mean");
  writeFile(d + "/servo/ibvs-mean/trajectory.csv", "old\n");
  // The cache a file: a warning, the run goes on.
  writeFile(d + "/cachefile", "not a folder\n");
  ::setenv("XDG_CACHE_HOME", (d + "/cachefile").c_str(), 1);
  const testing::AppResult r = testing::runApp(
      S, {"--scenario", "paper-rot50", "--out", d + "/servo", "--quiet", "--method", "jplus-points"}, d, 60);
  ::unsetenv("XDG_CACHE_HOME");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_FALSE(fs::exists(d + "/servo/ibvs-mean"));
  EXPECT_TRUE(fs::exists(d + "/servo/jplus-points/trajectory.csv"));
  const std::string summary = bytesOf(d + "/servo/summary.json");
  EXPECT_NE(summary.find("jplus-points"), std::string::npos);
  EXPECT_EQ(summary.find("ibvs-mean"), std::string::npos);
}

// --json (or any result) on a standard output that cannot take it: the
// run fails with the reason instead of exiting 0 with the results lost. The
// device is made here (mknod 1,7: a full disk), never the machine's.
TEST(AppOutputs, AFullStandardOutputIsAnError) {
  const testing::TempDir tmp("apps_full_stdout");
  const std::string d = tmp.str();
  makeInputs(d, {"@/seq", "@/full"});
  testing::SpawnOptions full;
  full.stdout_path = d + "/full";
  struct Run {
    const char* app;
    std::vector<std::string> args;
  };
  const std::vector<Run> runs = {
      {T, {"--input", d + "/seq", "--output", d + "/out.csv", "--quiet", "--threads", "1", "--points", "144", "--json"}},
      {S, {"--scenario", "paper-rot50", "--out", d + "/servo", "--quiet", "--no-cache", "--method", "jplus-points",
           "--json"}},
      {D, {"--out", d + "/ds", "--quiet", "--frames", "3", "--threads", "1", "--json"}},
      {P, {"--json", "--probes", "20", "--perturbations", "40"}},
  };
  for (const Run& run : runs) {
    SCOPED_TRACE(run.app);
    const testing::AppResult r = testing::runApp(run.app, run.args, d, 60, full);
    ASSERT_TRUE(r.exited) << "killed by signal " << r.signal;
    EXPECT_EQ(r.exit_code, 1) << r.err;
    EXPECT_NE(r.err.find(std::string(run.app) + ": error: cannot write the standard output: "), std::string::npos)
        << r.err;
  }
  struct stat st {};
  ASSERT_EQ(::lstat((d + "/full").c_str(), &st), 0);
  EXPECT_TRUE(S_ISCHR(st.st_mode));
}

// Valid files that must be read: what spreadsheet programs write (a UTF-8
// byte-order mark, CRLF), and a ground truth that matches no tracked frame
// (no error to report: not 0 px). A held-out sequence regenerated shorter
// keeps none of the longer one's frames.
TEST(AppGoodInput, ByteOrderMarksAGroundTruthMatchingNothingAndAShorterRerun) {
  const testing::TempDir tmp("apps_good_files");
  const std::string d = tmp.str();
  makeInputs(d, {"@/seq"});
  writeFile(d + "/bom.csv", "\xEF\xBB\xBF" + bytesOf(d + "/seq/groundtruth.csv"));
  writeFile(d + "/init.txt", "\xEF\xBB\xBF" + kInit + "\r\n");
  writeFile(d + "/late.csv", "frame,x0,y0,x1,y1,x2,y2,x3,y3\n50,213,124,479,127,490,395,214,406\n");
  const std::vector<std::string> base = {"--input", d + "/seq", "--quiet", "--threads", "1", "--points", "144"};
  auto with = [&](std::vector<std::string> extra) {
    std::vector<std::string> a = base;
    a.insert(a.end(), extra.begin(), extra.end());
    return a;
  };
  testing::AppResult r = testing::runApp(T, with({"--output", d + "/a.csv", "--gt", d + "/bom.csv"}), d, 60);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("corner error: mean"), std::string::npos) << r.out;
  r = testing::runApp(T, with({"--output", d + "/b.csv", "--init-file", d + "/init.txt", "--gt", d + "/late.csv", "--json"}),
                      d, 60);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("no frame to compare"), std::string::npos) << r.out;
  const auto j = nlohmann::json::parse(r.out.substr(r.out.find('{')));
  EXPECT_TRUE(j.at("corner_error_mean_px").is_null());
  EXPECT_EQ(j.at("gt_frames").get<int>(), 0);

  const std::vector<std::string> heldout = {"--out", d + "/h", "--texture", "text", "--quiet", "--threads", "1",
                                            "--supersampling", "1"};
  auto frames = [&](const char* n) {
    std::vector<std::string> a = heldout;
    a.insert(a.end(), {"--frames", n});
    return a;
  };
  ASSERT_EQ(testing::runApp(H, frames("4"), d, 60).exit_code, 0);
  ASSERT_TRUE(fs::exists(d + "/h/frames/0003.png"));
  r = testing::runApp(H, frames("2"), d, 60);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(fs::exists(d + "/h/frames/0001.png"));
  EXPECT_FALSE(fs::exists(d + "/h/frames/0002.png"));
  EXPECT_FALSE(fs::exists(d + "/h/frames/0003.png"));
  const std::string gt = bytesOf(d + "/h/groundtruth.csv");
  EXPECT_EQ(std::count(gt.begin(), gt.end(), '\n'), 3);  // header and 2 rows
}

// What must still work once outputs are checked as the kernel
// resolves paths. A link inside a linked folder is written at its real
// target (never at the file its text seems to name); a symlinked servo
// method folder stays a link; an overlay folder is reused.
TEST(AppOutputs, LinksAreWrittenWhereTheKernelPointsAndKept) {
  const testing::TempDir tmp("apps_links");
  const std::string d = tmp.str();
  makeInputs(d, {"@/seq", "@/links"});
  const std::string gt_before = bytesOf(d + "/links/gt.csv");
  testing::AppResult r = testing::runApp(
      T, {"--input", d + "/seq", "--gt", d + "/links/gt.csv", "--output", d + "/links/ld/out.csv", "--quiet",
          "--threads", "1", "--points", "144", "--overlay", d + "/ov"},
      d, 60);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(bytesOf(d + "/links/gt.csv"), gt_before);  // the ground truth the lexical reading would have hit
  EXPECT_EQ(bytesOf(d + "/links/real/gt.csv").rfind("frame,x0", 0), 0u);
  EXPECT_TRUE(fs::is_symlink(fs::symlink_status(d + "/links/ld")));
  EXPECT_TRUE(fs::is_symlink(fs::symlink_status(d + "/links/real/sub/out.csv")));
  // The overlay folder is the writer's now: a second run replaces its frames.
  EXPECT_TRUE(fs::exists(d + "/ov/.invjac-overlay"));
  r = testing::runApp(T, {"--input", d + "/seq", "--output", d + "/t2.csv", "--quiet", "--threads", "1", "--points",
                          "144", "--overlay", d + "/ov", "--max-frames", "2"},
                      d, 60);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(fs::exists(d + "/ov/0001.png"));
  EXPECT_FALSE(fs::exists(d + "/ov/0002.png"));

  // A servo method folder that is a link to a folder elsewhere.
  fs::create_directories(d + "/elsewhere");
  fs::create_directories(d + "/servo");
  fs::create_directory_symlink("../elsewhere", d + "/servo/jplus-points");
  for (int run = 0; run < 2; ++run) {
    r = testing::runApp(
        S, {"--scenario", "paper-rot50", "--out", d + "/servo", "--quiet", "--no-cache", "--method", "jplus-points"}, d, 60);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_TRUE(fs::is_symlink(fs::symlink_status(d + "/servo/jplus-points"))) << "run " << run;
    EXPECT_TRUE(fs::exists(d + "/elsewhere/trajectory.csv")) << "run " << run;
  }
}

}  // namespace
}  // namespace invjac
