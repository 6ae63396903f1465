#pragma once
// Progress of long work (learning, studies) on stderr, safe to tick from
// worker threads. Prints at most a few updates per second; silent when
// disabled (tests, --quiet). A total of 0 means unknown length (count only).
#include <atomic>
#include <chrono>
#include <cstddef>
#include <mutex>
#include <string>

namespace invjac {

class Progress {
 public:
  Progress(std::string label, std::size_t total, bool enabled = true);
  ~Progress();
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;

  void tick(std::size_t n = 1);
  void finish();

  // Global switch, e.g. for --quiet; Progress objects created while disabled stay silent.
  static void setEnabled(bool enabled);
  static bool enabled();

 private:
  void print(std::size_t done, bool final);

  std::string label_;
  std::size_t total_;
  bool enabled_;
  bool finished_ = false;
  std::atomic<std::size_t> done_{0};
  std::mutex mutex_;
  std::chrono::steady_clock::time_point start_, last_;
};

}  // namespace invjac
