#pragma once
// Private: whether the AVX2 inner loops run. The build targets the baseline
// x86-64; the tracker's samplers and pyramid and the renderer's filter each
// have a path compiled for AVX2 (INVJAC_AVX2 on the function), taken where
// the processor has it. Every such path computes what the portable one
// computes, with the same operations in the same order (no fused
// multiply-add), so its values are the same to the bit.

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#define INVJAC_AVX2 __attribute__((target("avx2")))
#endif

namespace invjac {

// By default true where the processor runs AVX2. setUseAvx2(false) makes
// every caller take its portable path, for tests; true is ignored where the
// processor lacks AVX2.
bool useAvx2();
void setUseAvx2(bool on);

}  // namespace invjac
