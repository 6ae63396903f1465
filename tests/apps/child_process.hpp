#pragma once
// Runs a built app as a child process (posix_spawn) with stdout and stderr
// captured in files, a deadline, and a way to signal it while it runs: what
// the bad-input table and the interrupt tests need to see an app as a user
// does (exit status, messages, files left behind).
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

extern char** environ;

namespace invjac::testing {

// NAME under INVJAC_BINARY_DIR/apps; "../bench/NAME" reaches the timing apps.
inline std::string appPath(const std::string& name) { return std::string(INVJAC_BINARY_DIR) + "/apps/" + name; }

inline std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

struct AppResult {
  bool exited = false;    // normal exit (not killed by a signal)
  int exit_code = -1;     // when exited
  int signal = 0;         // the signal that killed it, when not exited
  bool timed_out = false; // killed by us at the deadline
  std::string out, err;
  double seconds = 0;
};

// How the child runs, beyond its arguments.
struct SpawnOptions {
  std::string stdout_path;         // its standard output goes there (e.g. a device node made by the test)
  long long file_size_limit = 0;   // RLIMIT_FSIZE in bytes, as `ulimit -f` sets it (0: none)
};

class ChildProcess {
 public:
  // Starts `app` (a name under INVJAC_BINARY_DIR/apps) with `args`; its
  // stdout/stderr go to files under `capture_dir`.
  ChildProcess(const std::string& app, const std::vector<std::string>& args, const std::string& capture_dir,
               const SpawnOptions& options = {})
      : out_path_(capture_dir + "/" + std::filesystem::path(app).filename().string() + ".stdout"),
        err_path_(capture_dir + "/" + std::filesystem::path(app).filename().string() + ".stderr") {
    std::vector<std::string> argv_s = {appPath(app)};
    argv_s.insert(argv_s.end(), args.begin(), args.end());
    std::vector<char*> argv;
    for (auto& a : argv_s) argv.push_back(a.data());
    argv.push_back(nullptr);
    // Standard input: an empty file of ours (never the machine's /dev/null).
    const std::string in_path = capture_dir + "/.stdin";
    { std::ofstream touch(in_path, std::ios::app); }
    const std::string& stdout_path = options.stdout_path.empty() ? out_path_ : options.stdout_path;
    if (!options.stdout_path.empty()) std::ofstream(out_path_, std::ios::trunc).flush();
    start_ = std::chrono::steady_clock::now();
    if (options.file_size_limit > 0) {
      // A limit only the child gets: fork, limit, exec (posix_spawn cannot set one).
      pid_ = ::fork();
      if (pid_ < 0) throw std::runtime_error("cannot fork");
      if (pid_ == 0) {
        const rlimit lim{static_cast<rlim_t>(options.file_size_limit), static_cast<rlim_t>(options.file_size_limit)};
        ::setrlimit(RLIMIT_FSIZE, &lim);
        const int in = ::open(in_path.c_str(), O_RDONLY), out = ::open(stdout_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644),
                  err = ::open(err_path_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
        ::dup2(in, 0), ::dup2(out, 1), ::dup2(err, 2);
        ::execve(argv[0], argv.data(), environ);
        ::_exit(127);
      }
      return;
    }
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 0, in_path.c_str(), O_RDONLY, 0);
    posix_spawn_file_actions_addopen(&fa, 1, stdout_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_addopen(&fa, 2, err_path_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int rc = posix_spawn(&pid_, argv[0], &fa, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&fa);
    if (rc != 0) throw std::runtime_error("cannot start " + argv_s[0] + ": " + std::to_string(rc));
  }
  ~ChildProcess() {
    if (pid_ > 0 && !reaped_) {
      ::kill(pid_, SIGKILL);
      int st = 0;
      ::waitpid(pid_, &st, 0);
    }
  }
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  std::string stderrSoFar() const { return slurp(err_path_); }
  std::string stdoutSoFar() const { return slurp(out_path_); }

  // Polls `ready` until it holds (true), or the child ends or the deadline
  // passes (false, unless `ready` holds at the end).
  bool waitUntil(const std::function<bool()>& ready, double timeout_s) {
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    while (std::chrono::steady_clock::now() < end) {
      if (ready()) return true;
      int st = 0;
      if (!reaped_ && ::waitpid(pid_, &st, WNOHANG) == pid_) {
        reaped_ = true, status_ = st;
        return ready();
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    return false;
  }
  bool waitForStderr(const std::string& marker, double timeout_s) {
    return waitUntil([&] { return stderrSoFar().find(marker) != std::string::npos; }, timeout_s);
  }
  bool running() const { return !reaped_; }

  void signal(int sig) {
    if (!reaped_) ::kill(pid_, sig);
  }

  // Waits for the end; past the deadline kills the child and reports a timeout.
  AppResult wait(double timeout_s) {
    AppResult r;
    const auto end = start_ + std::chrono::duration<double>(timeout_s);
    while (!reaped_) {
      int st = 0;
      if (::waitpid(pid_, &st, WNOHANG) == pid_) {
        reaped_ = true, status_ = st;
        break;
      }
      if (std::chrono::steady_clock::now() > end) {
        r.timed_out = true;
        ::kill(pid_, SIGKILL);
        ::waitpid(pid_, &st, 0);
        reaped_ = true, status_ = st;
        break;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    r.exited = WIFEXITED(status_);
    if (r.exited) r.exit_code = WEXITSTATUS(status_);
    if (WIFSIGNALED(status_)) r.signal = WTERMSIG(status_);
    r.out = slurp(out_path_);
    r.err = slurp(err_path_);
    return r;
  }

 private:
  std::string out_path_, err_path_;
  pid_t pid_ = -1;
  bool reaped_ = false;
  int status_ = 0;
  std::chrono::steady_clock::time_point start_;
};

inline AppResult runApp(const std::string& app, const std::vector<std::string>& args, const std::string& capture_dir,
                        double timeout_s, const SpawnOptions& options = {}) {
  ChildProcess p(app, args, capture_dir, options);
  return p.wait(timeout_s);
}

}  // namespace invjac::testing
