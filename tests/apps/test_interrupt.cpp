// Ctrl-C (SIGINT) or SIGTERM sent to a running app: it stops at the next
// step with status 128 + signal, and what it leaves behind is complete
// (parseable, consistent) or absent — never a half-written file.
#include <gtest/gtest.h>

#include <sys/stat.h>

#include <chrono>
#include <thread>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "../common/temp_dir.hpp"
#include "child_process.hpp"
#include "invjac/io/csv.hpp"
#include "invjac/track/track_file.hpp"
#include "../common/datasets.hpp"

namespace fs = std::filesystem;

namespace invjac {
namespace {


// No temporary file of an atomic write is left anywhere under `dir`.
void expectNoTemporaries(const std::string& dir) {
  for (const auto& e : fs::recursive_directory_iterator(dir))
    EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << e.path();
}

TEST(Interrupt, TrackerStopsWithACompleteTrackFile) {
  const testing::TempDir tmp("interrupt_track");
  const std::string d = tmp.str();
  // 20000 frames without 20000 files' worth of disk: links to datasets/slow
  // played back and forth, so the motion stays smooth.
  const int n = 20000;
  fs::create_directories(d + "/long/frames");
  for (int i = 0; i < n; ++i) {
    const int k = i % 198, src = k < 100 ? k : 198 - k;
    char from[16], to[16];
    std::snprintf(from, sizeof from, "%04d.png", src);
    std::snprintf(to, sizeof to, "%05d.png", i);
    fs::create_symlink(testing::datasetDir("slow") / "frames" / from, fs::path(d) / "long" / "frames" / to);
  }
  testing::ChildProcess p("invjac-track",
                          {"--input", d + "/long/frames/%05d.png", "--output", d + "/track.csv", "--init",
                           "213.27,124.74,479.67,127.96,490.27,395.01,214.12,406.93", "--points", "144", "--threads",
                           "1", "--json"},
                          d);
  // Progress shows once tracking has gone on for a while, with the image
  // sequence's total and an estimate of the time left.
  ASSERT_TRUE(p.waitForStderr("tracking (invjac)", 60)) << p.stderrSoFar();
  ASSERT_TRUE(p.waitForStderr("/" + std::to_string(n) + ") ", 30)) << p.stderrSoFar();
  EXPECT_TRUE(p.waitForStderr("s left", 30)) << p.stderrSoFar();
  p.signal(SIGINT);
  const testing::AppResult r = p.wait(60);
  ASSERT_TRUE(r.exited) << "killed by signal " << r.signal;
  EXPECT_EQ(r.exit_code, 128 + SIGINT) << r.err;
  EXPECT_NE(r.err.find("interrupted after"), std::string::npos) << r.err;
  // The summary is still printed, last on stdout, and matches the file.
  const auto j = nlohmann::json::parse(r.out.substr(r.out.find('{')));
  EXPECT_TRUE(j.at("interrupted").get<bool>());
  const int frames = j.at("frames").get<int>();
  EXPECT_GT(frames, 1);
  EXPECT_LT(frames, n);
  const auto rows = readCornerTrack(d + "/track.csv");
  ASSERT_EQ(static_cast<int>(rows.size()), frames);
  for (int i = 0; i < frames; ++i) ASSERT_EQ(rows[static_cast<std::size_t>(i)].frame, i);
  EXPECT_EQ(j.at("lost_frames").get<int>(), 0);
  expectNoTemporaries(d);
}

TEST(Interrupt, ServoWritesTheMethodsRunSoFar) {
  const testing::TempDir tmp("interrupt_servo");
  const std::string d = tmp.str();
  const std::string out = d + "/servo";
  // Points J⊕ and IBVS take well under a second; photometric servoing runs
  // for seconds (about 190 rendered iterations from paper-complex): the
  // signal lands during it.
  testing::ChildProcess p("invjac-servo",
                          {"--scenario", "paper-complex", "--method", "jplus-points,ibvs-current,photometric", "--out",
                           out, "--no-cache", "--quiet"},
                          d);
  ASSERT_TRUE(p.waitUntil([&] { return p.stdoutSoFar().find("\nibvs-current") != std::string::npos; }, 60))
      << p.stdoutSoFar() << p.stderrSoFar();
  p.signal(SIGINT);
  const testing::AppResult r = p.wait(60);
  ASSERT_TRUE(r.exited) << "killed by signal " << r.signal;
  EXPECT_EQ(r.exit_code, 128 + SIGINT) << r.out << r.err;
  EXPECT_NE(r.err.find("interrupted"), std::string::npos) << r.err;
  const auto summary = nlohmann::json::parse(testing::slurp(out + "/summary.json"));
  EXPECT_TRUE(summary.at("interrupted").get<bool>());
  const auto& methods = summary.at("methods");
  ASSERT_EQ(methods.size(), 3u) << summary.dump(2);
  EXPECT_TRUE(methods.at("jplus-points").at("converged").get<bool>());
  EXPECT_TRUE(methods.at("ibvs-current").at("converged").get<bool>());
  const auto& photo = methods.at("photometric");
  EXPECT_EQ(photo.at("stop_reason").get<std::string>(), "interrupted");
  EXPECT_LT(photo.at("iterations").get<int>(), 1000);
  // Every trajectory is a whole CSV with one row per iteration plus the last pose.
  for (const auto& m : {"jplus-points", "ibvs-current", "photometric"}) {
    const CsvTable t = readCsv(out + "/" + m + "/trajectory.csv");
    EXPECT_EQ(static_cast<int>(t.rows.size()), methods.at(m).at("iterations").get<int>() + 1) << m;
    EXPECT_TRUE(fs::exists(out + "/" + m + "/image_trajectories.png")) << m;
  }
  expectNoTemporaries(d);
}

TEST(Interrupt, ServoInterruptedWhileLearningLeavesAnEmptySummary) {
  const testing::TempDir tmp("interrupt_servo_learning");
  const std::string d = tmp.str();
  const std::string out = d + "/servo";
  // Learning the intensity J⊕ (2500 rendered perturbations) takes seconds.
  testing::ChildProcess p("invjac-servo",
                          {"--scenario", "paper-rot50", "--method", "jplus-intensity", "--out", out, "--no-cache"}, d);
  ASSERT_TRUE(p.waitForStderr("learning J", 60)) << p.stderrSoFar();
  p.signal(SIGINT);
  const testing::AppResult r = p.wait(30);
  ASSERT_TRUE(r.exited) << "killed by signal " << r.signal;
  EXPECT_EQ(r.exit_code, 128 + SIGINT) << r.err;
  // Stopped within the learning stage, not after it.
  EXPECT_LT(r.seconds, 15.0);
  const auto summary = nlohmann::json::parse(testing::slurp(out + "/summary.json"));
  EXPECT_TRUE(summary.at("interrupted").get<bool>());
  EXPECT_TRUE(summary.at("methods").empty());
  EXPECT_FALSE(fs::exists(out + "/jplus-intensity"));
  expectNoTemporaries(d);
}

TEST(Interrupt, DatasetStopsWithCompleteFramesAndNoGroundTruth) {
  const testing::TempDir tmp("interrupt_dataset");
  const std::string d = tmp.str();
  const std::string out = d + "/ds";
  testing::ChildProcess p("invjac-make-dataset", {"--out", out, "--frames", "5000", "--threads", "2"}, d);
  ASSERT_TRUE(p.waitForStderr("rendering", 60)) << p.stderrSoFar();
  p.signal(SIGTERM);
  const testing::AppResult r = p.wait(60);
  ASSERT_TRUE(r.exited) << "killed by signal " << r.signal;
  EXPECT_EQ(r.exit_code, 128 + SIGTERM) << r.err;
  EXPECT_NE(r.err.find("incomplete"), std::string::npos) << r.err;
  // Not marked complete: no ground truth, poses or meta.json.
  for (const char* f : {"groundtruth.csv", "poses.csv", "meta.json"}) EXPECT_FALSE(fs::exists(out + "/" + f)) << f;
  // Every frame written decodes whole.
  int frames = 0;
  for (const auto& e : fs::directory_iterator(out + "/frames")) {
    const cv::Mat f = cv::imread(e.path().string(), cv::IMREAD_UNCHANGED);
    EXPECT_FALSE(f.empty()) << e.path();
    EXPECT_EQ(f.size(), cv::Size(640, 480)) << e.path();
    ++frames;
  }
  EXPECT_GT(frames, 0);
  EXPECT_LT(frames, 5000);
  expectNoTemporaries(d);
}

// A dense solve (thousands of points: a Gram matrix and its
// eigen-decomposition of tens of seconds) stops at Ctrl-C too: the Gram
// product by blocks, the decomposition on a helper thread. The
// solve would take far longer than the deadline below.
TEST(Interrupt, TrackerStopsDuringADenseSolve) {
  const testing::TempDir tmp("interrupt_dense");
  const std::string d = tmp.str();
  testing::ChildProcess p("invjac-track",
                          {"--input", testing::datasetDir("slow").string(), "--output", d + "/track.csv",
                           "--points", "3000", "--threads", "2", "--max-frames", "2", "--json"},
                          d);
  ASSERT_TRUE(p.waitForStderr("learner: Gram matrix", 120)) << p.stderrSoFar();
  const auto sent = std::chrono::steady_clock::now();
  p.signal(SIGINT);
  const testing::AppResult r = p.wait(120);
  const double after = std::chrono::duration<double>(std::chrono::steady_clock::now() - sent).count();
  std::printf("stopped %.2f s after SIGINT during the Gram product\n", after);
  ASSERT_FALSE(r.timed_out);
  ASSERT_TRUE(r.exited) << "killed by signal " << r.signal;
  EXPECT_EQ(r.exit_code, 128 + SIGINT) << r.err;
  EXPECT_NE(r.err.find("nothing written"), std::string::npos) << r.err;
  // The summary is still printed: no frame, interrupted.
  ASSERT_NE(r.out.find('{'), std::string::npos) << r.out;
  const auto j = nlohmann::json::parse(r.out.substr(r.out.find('{')));
  EXPECT_TRUE(j.at("interrupted").get<bool>());
  EXPECT_EQ(j.at("frames").get<int>(), 0);
  EXPECT_FALSE(fs::exists(d + "/track.csv"));
  expectNoTemporaries(d);
}

// Ray casting a held-out frame takes seconds (many rays per pixel
// and instants per exposure); the first SIGINT stops it within a row, and
// the message says the folder is incomplete.
TEST(Interrupt, HeldoutStopsWithinASecondSayingTheFolderIsIncomplete) {
  const testing::TempDir tmp("interrupt_heldout");
  const std::string d = tmp.str();
  testing::ChildProcess p("invjac-make-heldout",
                          {"--out", d + "/h", "--texture", "text", "--frames", "20", "--supersampling", "6",
                           "--exposure", "0.8", "--threads", "2"},
                          d);
  ASSERT_TRUE(p.waitForStderr("ray casting", 60)) << p.stderrSoFar();
  const auto sent = std::chrono::steady_clock::now();
  p.signal(SIGINT);
  const testing::AppResult r = p.wait(60);
  const double after = std::chrono::duration<double>(std::chrono::steady_clock::now() - sent).count();
  std::printf("stopped %.2f s after SIGINT while ray casting\n", after);
  ASSERT_TRUE(r.exited) << "killed by signal " << r.signal;
  EXPECT_EQ(r.exit_code, 128 + SIGINT) << r.err;
  EXPECT_LT(after, 1.0);
  EXPECT_NE(r.err.find("is incomplete"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(d + "/h/groundtruth.csv"));
  expectNoTemporaries(d);
}

// A FIFO output nobody reads yet: the app waits for a reader (2 s at most)
// but the first SIGINT ends the wait at once.
TEST(Interrupt, AWaitForAFifoReaderStopsAtTheFirstSignal) {
  const testing::TempDir tmp("interrupt_fifo");
  const std::string d = tmp.str();
  ASSERT_EQ(::mkfifo((d + "/out.fifo").c_str(), 0600), 0);
  testing::ChildProcess t("invjac-track",
                          {"--input", testing::datasetDir("slow").string(), "--output", d + "/out.fifo", "--points",
                           "144", "--threads", "1", "--max-frames", "3"},
                          d);
  ASSERT_TRUE(t.waitForStderr("for a process to open the FIFO", 60)) << t.stderrSoFar();
  const auto sent = std::chrono::steady_clock::now();
  t.signal(SIGINT);
  const testing::AppResult r = t.wait(60);
  const double after = std::chrono::duration<double>(std::chrono::steady_clock::now() - sent).count();
  ASSERT_TRUE(r.exited) << "killed by signal " << r.signal;
  EXPECT_EQ(r.exit_code, 128 + SIGINT) << r.err;
  EXPECT_LT(after, 1.0);
  EXPECT_NE(r.err.find("interrupted while waiting for a reader of " + d + "/out.fifo"), std::string::npos) << r.err;
  struct stat st {};
  ASSERT_EQ(::stat((d + "/out.fifo").c_str(), &st), 0);
  EXPECT_TRUE(S_ISFIFO(st.st_mode));
}

}  // namespace
}  // namespace invjac
