#pragma once
// Private: the 8-bit samplers' kernels for eight points at once on x86
// processors with AVX2, chosen at run time (the build targets the
// baseline x86-64). They compute what the one-point path of sampleWarped
// and sampleWarpedGradient computes, with the same operations in the same
// order (no fused multiply-add), so their values are the same to the bit.
// Each returns false, with nothing written, when any of the eight points
// falls outside (or near the border, for the gradient): the caller takes
// them one by one.
//
// h: the homography's entries row by row; p: x, y of the eight points;
// step: the image's row step in bytes (every offset must fit an int);
// xmax, ymax, x0max, y0max: the bounds the one-point path uses.

namespace invjac {

// Whether the samplers use the kernels below: by default where the
// processor runs them. setUseAvx2(false) makes them take four points at a
// time (SSE2 / NEON) as on other processors, for tests; true is ignored
// where the processor lacks AVX2.
bool useAvx2();
void setUseAvx2(bool on);

bool sampleEightAvx2(const unsigned char* data, int step, const double* h, double xmax, double ymax, int x0max,
                     int y0max, const double* p, float* out);

bool gradientEightAvx2(const unsigned char* data, int step, const double* h, double xmax, double ymax, int x0max,
                       int y0max, const double* p, float* value, float* dx, float* dy);

}  // namespace invjac
