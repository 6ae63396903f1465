// runInterruptible (core/interrupt): a step with no place to poll
// runs on a helper thread; an interrupt returns at once while the helper is
// still busy, and the helper's own errors come back to the caller.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <memory>
#include <stdexcept>
#include <thread>

#include "invjac/core/interrupt.hpp"

namespace invjac {
namespace {

TEST(RunInterruptible, ReturnsTheWorkAndItsErrors) {
  clearInterrupt();
  auto v = std::make_shared<int>(0);
  runInterruptible([v] { *v = 42; }, "a test step");
  EXPECT_EQ(*v, 42);
  EXPECT_THROW(runInterruptible([] { throw std::domain_error("inside"); }, "a failing step"), std::domain_error);
}

TEST(RunInterruptible, AnInterruptReturnsWhileTheWorkIsStillRunning) {
  clearInterrupt();
  // The work waits until released: it cannot have finished when the caller returns.
  auto release = std::make_shared<std::atomic<bool>>(false);
  auto finished = std::make_shared<std::atomic<bool>>(false);
  std::thread signaller([] {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    requestInterrupt(2);
  });
  try {
    runInterruptible(
        [release, finished] {
          while (!*release) std::this_thread::sleep_for(std::chrono::milliseconds(5));
          *finished = true;
        },
        "a long step");
    ADD_FAILURE() << "no Interrupted";
  } catch (const Interrupted& e) {
    EXPECT_STREQ(e.what(), "interrupted during a long step");
  }
  signaller.join();
  EXPECT_FALSE(*finished);
  *release = true;  // the helper owns `release` and `finished`: it ends on its own
  clearInterrupt();
  EXPECT_THROW(([] {
                 requestInterrupt(15);
                 runInterruptible([] {}, "a step");
               }()),
               Interrupted);
  clearInterrupt();
}

}  // namespace
}  // namespace invjac
