#include "invjac/core/interrupt.hpp"

#include <atomic>
#include <signal.h>

#include <csignal>

namespace invjac {
namespace {

// Lock-free atomics are async-signal-safe; the handler does nothing else.
std::atomic<int> g_signal{0};
static_assert(std::atomic<int>::is_always_lock_free, "the interrupt flag must be lock-free");

extern "C" void onInterrupt(int sig) { g_signal.store(sig, std::memory_order_relaxed); }

}  // namespace

void installInterruptHandler() {
  struct sigaction sa {};
  sa.sa_handler = onInterrupt;
  sigemptyset(&sa.sa_mask);
  // SA_RESETHAND: the second Ctrl-C kills at once (for a stop stuck in a long step).
  sa.sa_flags = SA_RESETHAND | SA_RESTART;
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

bool interrupted() { return g_signal.load(std::memory_order_relaxed) != 0; }

int interruptSignal() { return g_signal.load(std::memory_order_relaxed); }

int interruptExitCode() { return 128 + (interrupted() ? interruptSignal() : SIGINT); }

void requestInterrupt(int signal_number) { g_signal.store(signal_number, std::memory_order_relaxed); }

void clearInterrupt() { g_signal.store(0, std::memory_order_relaxed); }

}  // namespace invjac
