#pragma once
// Clean stops on Ctrl-C: a SIGINT/SIGTERM handler that only sets a flag.
// Long loops (tracking, servoing, dataset rendering, studies) poll it, stop
// at the next step and write what they have atomically, so an interrupted
// app leaves complete files behind or none. A second signal (of either kind)
// takes the default action (terminates at once; atomic writes still leave no
// half-written file).
#include <functional>
#include <stdexcept>
#include <string>

namespace invjac {

// Thrown by work that cannot stop halfway with a meaningful partial result
// (a convergence study, a dataset): the caller writes nothing more.
class Interrupted : public std::runtime_error {
 public:
  explicit Interrupted(const std::string& what) : std::runtime_error(what) {}
};

// Installs the handlers (idempotent) and ignoreFileSizeSignal(). Apps call
// it first thing in main.
void installInterruptHandler();

// Ignores SIGXFSZ: a write beyond `ulimit -f` then fails with EFBIG ("File
// too large"), which the atomic writes report and clean up after, instead of
// killing the process with a hidden temporary file left behind. Tools that
// keep the default Ctrl-C (they have no loop that polls interrupted()) call
// this alone.
void ignoreFileSizeSignal();

// True once SIGINT or SIGTERM has arrived (or requestInterrupt was called).
bool interrupted();

// The signal that arrived (SIGINT, SIGTERM), 0 if none; exit status 128 + it
// is the shell's convention for a process stopped by a signal.
int interruptSignal();

// Exit status for an interrupted app: 128 + the signal (130 for SIGINT).
int interruptExitCode();

// Runs `work` on a helper thread while the calling thread waits, polling
// interrupted() every 20 ms: for a long step that has no place to poll
// (a dense eigen-decomposition or SVD). Rethrows what `work` throws. On an
// interrupt it throws Interrupted("interrupted during <what>") at once and
// leaves the helper to finish on its own: `work` must own everything it
// touches (capture shared_ptrs or values, never references to the caller's
// locals). `progress_label` non-empty shows the elapsed seconds on stderr.
void runInterruptible(const std::function<void()>& work, const std::string& what,
                      const std::string& progress_label = "");

// For tests and embedding code: raise or clear the flag by hand.
void requestInterrupt(int signal_number);
void clearInterrupt();

}  // namespace invjac
