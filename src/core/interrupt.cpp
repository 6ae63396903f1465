#include "invjac/core/interrupt.hpp"

#include <atomic>
#include <signal.h>

#include <chrono>
#include <condition_variable>
#include <csignal>
#include <exception>
#include <memory>
#include <mutex>
#include <thread>

#include "invjac/core/progress.hpp"

namespace invjac {
namespace {

// Lock-free atomics are async-signal-safe; the handler does nothing else.
std::atomic<int> g_signal{0};
static_assert(std::atomic<int>::is_always_lock_free, "the interrupt flag must be lock-free");

// The first signal of either kind re-arms both to their default action
// (signal() is async-signal-safe): a SIGTERM after a Ctrl-C kills at once too.
extern "C" void onInterrupt(int sig) {
  g_signal.store(sig, std::memory_order_relaxed);
  std::signal(SIGINT, SIG_DFL);
  std::signal(SIGTERM, SIG_DFL);
}

}  // namespace

void ignoreFileSizeSignal() { std::signal(SIGXFSZ, SIG_IGN); }

void installInterruptHandler() {
  ignoreFileSizeSignal();
  struct sigaction sa {};
  sa.sa_handler = onInterrupt;
  sigemptyset(&sa.sa_mask);
  // SA_RESETHAND (and onInterrupt for the other signal): the second signal kills at once.
  sa.sa_flags = SA_RESETHAND | SA_RESTART;
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

bool interrupted() { return g_signal.load(std::memory_order_relaxed) != 0; }

int interruptSignal() { return g_signal.load(std::memory_order_relaxed); }

int interruptExitCode() { return 128 + (interrupted() ? interruptSignal() : SIGINT); }

void runInterruptible(const std::function<void()>& work, const std::string& what, const std::string& progress_label) {
  if (interrupted()) throw Interrupted("interrupted before " + what);
  struct Shared {
    std::mutex m;
    std::condition_variable cv;
    bool done = false;
    std::exception_ptr error;
    std::function<void()> work;
  };
  auto shared = std::make_shared<Shared>();
  shared->work = work;  // the helper owns its copy of the callable
  std::thread([shared] {
    try {
      shared->work();
    } catch (...) {
      shared->error = std::current_exception();
    }
    std::lock_guard<std::mutex> lock(shared->m);
    shared->done = true;
    shared->cv.notify_all();
  }).detach();
  Progress progress(progress_label, 0, !progress_label.empty());
  const auto start = std::chrono::steady_clock::now();
  std::size_t shown = 0;
  std::unique_lock<std::mutex> lock(shared->m);
  while (!shared->cv.wait_for(lock, std::chrono::milliseconds(20), [&] { return shared->done; })) {
    if (interrupted()) throw Interrupted("interrupted during " + what);
    const auto secs = static_cast<std::size_t>(
        std::chrono::duration_cast<std::chrono::seconds>(std::chrono::steady_clock::now() - start).count());
    if (secs > shown) progress.tick(secs - shown), shown = secs;
  }
  lock.unlock();
  progress.finish();
  if (shared->error) std::rethrow_exception(shared->error);
}

void requestInterrupt(int signal_number) { g_signal.store(signal_number, std::memory_order_relaxed); }

void clearInterrupt() { g_signal.store(0, std::memory_order_relaxed); }

}  // namespace invjac
