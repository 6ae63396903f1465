#include "avx2.hpp"

#include <atomic>

namespace invjac {

#ifdef INVJAC_AVX2

namespace {
// (libgcc's test also asks the system whether it saves the AVX registers.)
const bool kHaveAvx2 = [] {
  __builtin_cpu_init();  // this may run before libgcc's own constructor
  return __builtin_cpu_supports("avx2") != 0;
}();
std::atomic<bool> use_avx2{kHaveAvx2};
}  // namespace

bool useAvx2() { return use_avx2.load(std::memory_order_relaxed); }
void setUseAvx2(bool on) { use_avx2.store(on && kHaveAvx2, std::memory_order_relaxed); }

#else

bool useAvx2() { return false; }
void setUseAvx2(bool) {}

#endif

}  // namespace invjac
