#pragma once
// A minimal parallel for-loop over [0, n) on std::thread.
//
// Work is split into contiguous chunks; each index is processed exactly once,
// so a body that writes only to slot i gives results independent of the
// thread count. The first exception thrown by any body is rethrown.
// Long loops (learning, rendering, studies) stop at the next chunk once
// interrupted() (core/interrupt.hpp) is set and throw invjac::Interrupted,
// so Ctrl-C never waits for a whole learning stage nor yields partial results.
#include <cstddef>
#include <functional>

namespace invjac {

// Number of worker threads to use for `requested` (0 = all hardware threads).
int resolveThreads(int requested);

void parallelFor(std::size_t n, const std::function<void(std::size_t)>& body, int threads = 0);

}  // namespace invjac
