// Progress on stderr: what the final line says for known and unknown totals,
// silence when disabled, and exact counts when workers tick concurrently.
#include <gtest/gtest.h>

#include <chrono>
#include <string>
#include <thread>
#include <vector>

#include "invjac/core/progress.hpp"

namespace invjac {
namespace {

std::string lastLine(const std::string& out) {
  const std::size_t end = out.find_last_not_of('\n');
  if (end == std::string::npos) return "";
  const std::size_t start = out.find_last_of('\r', end);
  return out.substr(start == std::string::npos ? 0 : start + 1, end + 1 - (start == std::string::npos ? 0 : start + 1));
}

TEST(Progress, KnownTotalEndsWithPercentAndCount) {
  ::testing::internal::CaptureStderr();
  {
    Progress p("learning", 40);
    for (int i = 0; i < 40; ++i) p.tick();
  }
  const std::string line = lastLine(::testing::internal::GetCapturedStderr());
  EXPECT_EQ(line.rfind("learning: 100.0% (40/40) ", 0), 0u) << line;
}

// Known totals: the time left at the rate so far, on the updates before the end.
TEST(Progress, KnownTotalEstimatesTheTimeLeft) {
  ::testing::internal::CaptureStderr();
  {
    Progress p("tracking", 100);
    p.tick(10);
    std::this_thread::sleep_for(std::chrono::milliseconds(250));
    p.tick(40);  // half done after ~0.25 s: about as long left
  }
  const std::string out = ::testing::internal::GetCapturedStderr();
  EXPECT_NE(out.find("tracking:  50.0% (50/100) 0."), std::string::npos) << out;
  EXPECT_NE(out.find("s left"), std::string::npos) << out;
  EXPECT_EQ(lastLine(out).find("left"), std::string::npos) << out;  // the final line has none
}

// Videos and cameras have no known length: the count alone, no percentage.
TEST(Progress, UnknownTotalPrintsTheCountOnly) {
  ::testing::internal::CaptureStderr();
  Progress p("tracking", 0);
  p.tick(37);
  p.finish();
  p.finish();  // idempotent: one final line
  const std::string out = ::testing::internal::GetCapturedStderr();
  const std::string line = lastLine(out);
  EXPECT_EQ(line.rfind("tracking: 37 ", 0), 0u) << line;
  EXPECT_EQ(line.find('%'), std::string::npos) << line;
  EXPECT_EQ(out.find('\n'), out.size() - 1) << out;
}

TEST(Progress, DisabledIsSilent) {
  ::testing::internal::CaptureStderr();
  {
    Progress p("quiet", 10, false);
    p.tick(10);
  }
  Progress::setEnabled(false);
  {
    Progress p("globally quiet", 10);
    p.tick(10);
  }
  Progress::setEnabled(true);
  EXPECT_EQ(::testing::internal::GetCapturedStderr(), "");
}

TEST(Progress, ConcurrentTicksAreAllCounted) {
  ::testing::internal::CaptureStderr();
  {
    Progress p("parallel", 4000);
    std::vector<std::thread> workers;
    for (int t = 0; t < 4; ++t)
      workers.emplace_back([&p] {
        for (int i = 0; i < 1000; ++i) p.tick();
      });
    for (auto& w : workers) w.join();
  }
  const std::string line = lastLine(::testing::internal::GetCapturedStderr());
  EXPECT_EQ(line.rfind("parallel: 100.0% (4000/4000) ", 0), 0u) << line;
}

}  // namespace
}  // namespace invjac
