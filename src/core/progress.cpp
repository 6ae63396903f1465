#include "invjac/core/progress.hpp"

#include <cstdio>

namespace invjac {
namespace {
std::atomic<bool> g_enabled{true};
}

void Progress::setEnabled(bool enabled) { g_enabled = enabled; }
bool Progress::enabled() { return g_enabled; }

Progress::Progress(std::string label, std::size_t total, bool enabled)
    : label_(std::move(label)), total_(total), enabled_(enabled && g_enabled) {
  start_ = last_ = std::chrono::steady_clock::now();
}

Progress::~Progress() { finish(); }

void Progress::tick(std::size_t n) {
  const std::size_t done = done_.fetch_add(n) + n;
  if (!enabled_) return;
  const auto now = std::chrono::steady_clock::now();
  std::unique_lock<std::mutex> lock(mutex_, std::try_to_lock);
  if (!lock.owns_lock() || finished_) return;
  if (now - last_ < std::chrono::milliseconds(200)) return;
  last_ = now;
  print(done, false);
}

void Progress::finish() {
  std::lock_guard<std::mutex> lock(mutex_);
  if (finished_) return;
  finished_ = true;
  if (enabled_) print(done_.load(), true);
}

void Progress::print(std::size_t done, bool final) {
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  if (total_ == 0) {  // unknown length (a video or camera): count only
    std::fprintf(stderr, "\r%s: %zu %.1fs%s", label_.c_str(), done, secs, final ? "\n" : "");
  } else {
    const double pct = 100.0 * static_cast<double>(done) / static_cast<double>(total_);
    // An estimate of the time left at the rate so far; blanks clear what a
    // longer previous update left on the line.
    char left[48] = "";
    if (!final && done > 0 && done < total_)
      std::snprintf(left, sizeof left, ", ~%.0fs left", secs * static_cast<double>(total_ - done) / static_cast<double>(done));
    std::fprintf(stderr, "\r%s: %5.1f%% (%zu/%zu) %.1fs%s%s", label_.c_str(), pct, done, total_, secs, left,
                 final ? "            \n" : "   ");
  }
  std::fflush(stderr);
}

}  // namespace invjac
