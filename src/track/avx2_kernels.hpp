#pragma once
// Private: the tracker's inner loops on 8-bit frames for x86 processors
// with AVX2, chosen at run time (the build targets the baseline x86-64):
// the samplers' kernels for eight points at once and the pyramid's halving
// of a row. They compute what the portable paths compute, with the same
// operations in the same order (no fused multiply-add), so their values
// are the same to the bit.
//
// The sampler kernels return false, with nothing written, when any of the
// eight points falls outside (or near the border, for the gradient): the
// caller takes them one by one.
//
// h: the homography's entries row by row; p: x, y of the eight points;
// step: the image's row step in bytes (every offset must fit an int);
// xmax, ymax, x0max, y0max: the bounds the one-point path uses.

#include "core/avx2.hpp"

namespace invjac {

// The kernels below are used where useAvx2() (core/avx2.hpp) says so;
// otherwise the samplers take four points at a time and the halving 16
// pixels (SSE2 / NEON) as on other processors.

bool sampleEightAvx2(const unsigned char* data, int step, const double* h, double xmax, double ymax, int x0max,
                     int y0max, const double* p, float* out);

bool gradientEightAvx2(const unsigned char* data, int step, const double* h, double xmax, double ymax, int x0max,
                       int y0max, const double* p, float* value, float* dx, float* dy);

// The 2 x 2 box average of 8-bit rows a and b into o, rounded to nearest,
// 32 outputs at a time: returns how many of the n outputs it wrote (a
// multiple of 32), the caller does the rest.
int halveRowAvx2(const unsigned char* a, const unsigned char* b, unsigned char* o, int n);

}  // namespace invjac
