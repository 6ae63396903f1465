#pragma once
// Runs a check on each path of the inner loops that have an AVX2 twin (the
// tracker's 8-bit samplers and pyramid, the renderer's filter): the
// portable kernels, then the AVX2 ones (the same again where the processor
// lacks AVX2), each under a trace naming it; the setting is restored
// afterwards.
#include <gtest/gtest.h>

#include "core/avx2.hpp"

namespace invjac {

template <class Check>
void onEveryKernelPath(const Check& check) {
  const bool avx2 = useAvx2();
  for (const bool on : {false, true}) {
    SCOPED_TRACE(on ? "AVX2 kernels where the processor has them" : "portable kernels");
    setUseAvx2(on);
    check();
  }
  setUseAvx2(avx2);
}

}  // namespace invjac
