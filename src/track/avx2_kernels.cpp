#include "avx2_kernels.hpp"

#include <cstdint>
#include <cstring>

#ifdef INVJAC_AVX2
#include <immintrin.h>
#endif

namespace invjac {

#ifdef INVJAC_AVX2

namespace {

// The eight points' homogeneous mapping, four points per register.
struct Mapped {
  __m256d x[2], y[2], iw[2];
};

// Entry i of the homography (row by row) in every lane.
INVJAC_AVX2 inline __m256d entry(const double* h, int i) { return _mm256_set1_pd(h[i]); }

// Row r of H times (px, py, 1), summed as the one-point path sums it.
INVJAC_AVX2 inline __m256d homogeneousRow(const double* h, int r, __m256d px, __m256d py) {
  return _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(entry(h, 3 * r), px), _mm256_mul_pd(entry(h, 3 * r + 1), py)),
                       entry(h, 3 * r + 2));
}

// False when any point falls outside [lo, xmax] x [lo, ymax] or behind.
INVJAC_AVX2 bool mapEight(const double* h, const double* p, double lo, double xmax, double ymax, Mapped& m) {
  const __m256d one = _mm256_set1_pd(1.0), zero = _mm256_setzero_pd(), vlo = _mm256_set1_pd(lo);
  const __m256d vxmax = _mm256_set1_pd(xmax), vymax = _mm256_set1_pd(ymax);
  for (int i = 0; i < 2; ++i) {
    // x0 y0 x1 y1 | x2 y2 x3 y3: unpacking gives x0 x2 x1 x3, put in order.
    const __m256d a = _mm256_loadu_pd(p + 8 * i), b = _mm256_loadu_pd(p + 8 * i + 4);
    const __m256d px = _mm256_permute4x64_pd(_mm256_unpacklo_pd(a, b), 0xD8);
    const __m256d py = _mm256_permute4x64_pd(_mm256_unpackhi_pd(a, b), 0xD8);
    const __m256d w = homogeneousRow(h, 2, px, py);
    m.iw[i] = _mm256_div_pd(one, w);
    m.x[i] = _mm256_mul_pd(homogeneousRow(h, 0, px, py), m.iw[i]);
    m.y[i] = _mm256_mul_pd(homogeneousRow(h, 1, px, py), m.iw[i]);
    const __m256d ok = _mm256_and_pd(
        _mm256_and_pd(_mm256_cmp_pd(w, zero, _CMP_GT_OQ), _mm256_cmp_pd(m.x[i], vlo, _CMP_GE_OQ)),
        _mm256_and_pd(_mm256_cmp_pd(m.y[i], vlo, _CMP_GE_OQ), _mm256_and_pd(_mm256_cmp_pd(m.x[i], vxmax, _CMP_LE_OQ),
                                                                            _mm256_cmp_pd(m.y[i], vymax, _CMP_LE_OQ))));
    if (_mm256_movemask_pd(ok) != 0xF) return false;
  }
  return true;
}

// The top-left pixel (x0, y0) of each point, capped as the one-point path
// caps it, its byte offset, and the bilinear weights in float.
struct Cell {
  alignas(32) int offset[8];
  __m256i x0;
  __m256 ax, ay;
};

INVJAC_AVX2 void cellOf(const Mapped& m, int step, int x0max, int y0max, Cell& c) {
  const __m128i xi[2] = {_mm_min_epi32(_mm256_cvttpd_epi32(m.x[0]), _mm_set1_epi32(x0max)),
                         _mm_min_epi32(_mm256_cvttpd_epi32(m.x[1]), _mm_set1_epi32(x0max))};
  const __m128i yi[2] = {_mm_min_epi32(_mm256_cvttpd_epi32(m.y[0]), _mm_set1_epi32(y0max)),
                         _mm_min_epi32(_mm256_cvttpd_epi32(m.y[1]), _mm_set1_epi32(y0max))};
  __m128 ax[2], ay[2];
  for (int i = 0; i < 2; ++i) {
    ax[i] = _mm256_cvtpd_ps(_mm256_sub_pd(m.x[i], _mm256_cvtepi32_pd(xi[i])));
    ay[i] = _mm256_cvtpd_ps(_mm256_sub_pd(m.y[i], _mm256_cvtepi32_pd(yi[i])));
  }
  c.ax = _mm256_set_m128(ax[1], ax[0]);
  c.ay = _mm256_set_m128(ay[1], ay[0]);
  const __m256i x = _mm256_set_m128i(xi[1], xi[0]), y = _mm256_set_m128i(yi[1], yi[0]);
  c.x0 = x;
  _mm256_store_si256(reinterpret_cast<__m256i*>(c.offset),
                     _mm256_add_epi32(_mm256_mullo_epi32(y, _mm256_set1_epi32(step)), x));
}

INVJAC_AVX2 inline __m256 lerp(__m256 a, __m256 b, __m256 t) {
  return _mm256_add_ps(a, _mm256_mul_ps(t, _mm256_sub_ps(b, a)));
}

// Byte `byte` of each 32-bit lane, as float.
INVJAC_AVX2 inline __m256 grayByte(__m256i words, int byte) {
  return _mm256_cvtepi32_ps(_mm256_and_si256(_mm256_srli_epi32(words, 8 * byte), _mm256_set1_epi32(255)));
}

// The one-point path's lookup(r, c) of gradientPoint: column c + 1 of g
// for its c.
INVJAC_AVX2 inline __m256 lookup(const __m256 (&g)[4][4], int r, int col, const Cell& c) {
  return lerp(lerp(g[r][col + 1], g[r][col + 2], c.ax), lerp(g[r + 1][col + 1], g[r + 1][col + 2], c.ax), c.ay);
}

// (gx (a - x c) + gy (b - y c)) / w, the chain rule through H for one
// reference coordinate (a, b, c: H's entries in its column).
INVJAC_AVX2 inline __m256d chainRule(__m256d gx, __m256d gy, __m256d x, __m256d y, __m256d iw, __m256d a, __m256d b,
                                     __m256d c) {
  return _mm256_mul_pd(_mm256_add_pd(_mm256_mul_pd(gx, _mm256_sub_pd(a, _mm256_mul_pd(x, c))),
                                     _mm256_mul_pd(gy, _mm256_sub_pd(b, _mm256_mul_pd(y, c)))),
                       iw);
}

INVJAC_AVX2 inline int pairAt(const unsigned char* data, int at) {
  std::uint16_t v;
  std::memcpy(&v, data + at, 2);
  return v;
}

}  // namespace

INVJAC_AVX2 bool sampleEightAvx2(const unsigned char* data, int step, const double* h, double xmax, double ymax,
                                 int x0max, int y0max, const double* p, float* out) {
  Mapped m;
  if (!mapEight(h, p, 0.0, xmax, ymax, m)) return false;
  Cell c;
  cellOf(m, step, x0max, y0max, c);
  // The pixel pairs (x0, x0 + 1) of rows y0 and y0 + 1. Away from the
  // image's left and right columns, gathered as the 32-bit words from
  // x0 - 1 on (the pair in their middle bytes); beside them (a word could
  // reach past the image) as 16-bit loads one by one.
  __m256i top, bottom;
  const __m256i base = _mm256_load_si256(reinterpret_cast<const __m256i*>(c.offset));
  const __m256i off_left = _mm256_cmpgt_epi32(_mm256_set1_epi32(1), c.x0);
  const __m256i off_right = _mm256_cmpgt_epi32(c.x0, _mm256_set1_epi32(x0max - 1));
  if (_mm256_testz_si256(_mm256_or_si256(off_left, off_right), _mm256_or_si256(off_left, off_right))) {
    const int* words = reinterpret_cast<const int*>(data);
    const __m256i left = _mm256_sub_epi32(base, _mm256_set1_epi32(1));
    top = _mm256_srli_epi32(_mm256_i32gather_epi32(words, left, 1), 8);
    bottom = _mm256_srli_epi32(_mm256_i32gather_epi32(words, _mm256_add_epi32(left, _mm256_set1_epi32(step)), 1), 8);
  } else {
    const int* o = c.offset;
    top = _mm256_setr_epi32(pairAt(data, o[0]), pairAt(data, o[1]), pairAt(data, o[2]), pairAt(data, o[3]),
                            pairAt(data, o[4]), pairAt(data, o[5]), pairAt(data, o[6]), pairAt(data, o[7]));
    bottom = _mm256_setr_epi32(pairAt(data, o[0] + step), pairAt(data, o[1] + step), pairAt(data, o[2] + step),
                               pairAt(data, o[3] + step), pairAt(data, o[4] + step), pairAt(data, o[5] + step),
                               pairAt(data, o[6] + step), pairAt(data, o[7] + step));
  }
  const __m256 t = lerp(grayByte(top, 0), grayByte(top, 1), c.ax);
  const __m256 b = lerp(grayByte(bottom, 0), grayByte(bottom, 1), c.ax);
  _mm256_storeu_ps(out, lerp(t, b, c.ay));
  return true;
}

INVJAC_AVX2 bool gradientEightAvx2(const unsigned char* data, int step, const double* h, double xmax, double ymax,
                                   int x0max, int y0max, const double* p, float* value, float* dx, float* dy) {
  Mapped m;
  if (!mapEight(h, p, 1.0, xmax, ymax, m)) return false;
  Cell c;
  cellOf(m, step, x0max, y0max, c);
  // Rows y0 - 1 .. y0 + 2, columns x0 - 1 .. x0 + 2: one 32-bit word per
  // point and row, inside the image since x0 >= 1 and x0 + 2 <= cols - 1.
  const __m256i base = _mm256_load_si256(reinterpret_cast<const __m256i*>(c.offset));
  __m256 g[4][4];
  for (int r = 0; r < 4; ++r) {
    const __m256i at = _mm256_add_epi32(base, _mm256_set1_epi32((r - 1) * step - 1));
    const __m256i words = _mm256_i32gather_epi32(reinterpret_cast<const int*>(data), at, 1);
    for (int col = 0; col < 4; ++col) g[r][col] = grayByte(words, col);
  }
  _mm256_storeu_ps(value, lookup(g, 1, 0, c));
  const __m256 across = _mm256_sub_ps(lookup(g, 1, 1, c), lookup(g, 1, -1, c));
  const __m256 down = _mm256_sub_ps(lookup(g, 2, 0, c), lookup(g, 0, 0, c));
  const __m256d half = _mm256_set1_pd(0.5);
  __m128 out_dx[2], out_dy[2];
  for (int i = 0; i < 2; ++i) {
    const __m256d gx = _mm256_mul_pd(
        half, _mm256_cvtps_pd(i == 0 ? _mm256_castps256_ps128(across) : _mm256_extractf128_ps(across, 1)));
    const __m256d gy =
        _mm256_mul_pd(half, _mm256_cvtps_pd(i == 0 ? _mm256_castps256_ps128(down) : _mm256_extractf128_ps(down, 1)));
    out_dx[i] = _mm256_cvtpd_ps(chainRule(gx, gy, m.x[i], m.y[i], m.iw[i], entry(h, 0), entry(h, 3), entry(h, 6)));
    out_dy[i] = _mm256_cvtpd_ps(chainRule(gx, gy, m.x[i], m.y[i], m.iw[i], entry(h, 1), entry(h, 4), entry(h, 7)));
  }
  _mm256_storeu_ps(dx, _mm256_set_m128(out_dx[1], out_dx[0]));
  _mm256_storeu_ps(dy, _mm256_set_m128(out_dy[1], out_dy[0]));
  return true;
}

INVJAC_AVX2 int halveRowAvx2(const unsigned char* a, const unsigned char* b, unsigned char* o, int n) {
  // maddubs with ones sums each pixel pair into a 16-bit lane.
  const __m256i ones = _mm256_set1_epi8(1), two = _mm256_set1_epi16(2);
  const auto pairs = [ones](const unsigned char* row) INVJAC_AVX2 {
    return _mm256_maddubs_epi16(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(row)), ones);
  };
  int x = 0;
  for (; x + 32 <= n; x += 32) {
    const __m256i left =
        _mm256_srli_epi16(_mm256_add_epi16(_mm256_add_epi16(pairs(a + 2 * x), pairs(b + 2 * x)), two), 2);
    const __m256i right =
        _mm256_srli_epi16(_mm256_add_epi16(_mm256_add_epi16(pairs(a + 2 * x + 32), pairs(b + 2 * x + 32)), two), 2);
    // packus packs within 128-bit lanes: put the four quarters in order.
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(o + x),
                        _mm256_permute4x64_epi64(_mm256_packus_epi16(left, right), 0xD8));
  }
  return x;
}

#else

int halveRowAvx2(const unsigned char*, const unsigned char*, unsigned char*, int) { return 0; }
bool sampleEightAvx2(const unsigned char*, int, const double*, double, double, int, int, const double*, float*) {
  return false;
}
bool gradientEightAvx2(const unsigned char*, int, const double*, double, double, int, int, const double*, float*,
                       float*, float*) {
  return false;
}

#endif

}  // namespace invjac
