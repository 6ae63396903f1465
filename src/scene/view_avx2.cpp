// The renderer's continuous anisotropic filter for four pixels of a row at
// once (doubles four to a register, texels gathered as floats): each lane
// runs ViewMap::shade's operations in its order, so the values are the
// same to the bit. std::log2 stays scalar, lane by lane, for the same reason.
#include "view_map.hpp"

#include "core/avx2.hpp"

#ifdef INVJAC_AVX2
#include <immintrin.h>
#endif

namespace invjac::scene_detail {

#ifdef INVJAC_AVX2

namespace {

INVJAC_AVX2 inline __m256d all(double v) { return _mm256_set1_pd(v); }
INVJAC_AVX2 inline __m256d add(__m256d a, __m256d b) { return _mm256_add_pd(a, b); }
INVJAC_AVX2 inline __m256d sub(__m256d a, __m256d b) { return _mm256_sub_pd(a, b); }
INVJAC_AVX2 inline __m256d mul(__m256d a, __m256d b) { return _mm256_mul_pd(a, b); }
INVJAC_AVX2 inline __m256d div(__m256d a, __m256d b) { return _mm256_div_pd(a, b); }
INVJAC_AVX2 inline __m256d less(__m256d a, __m256d b) { return _mm256_cmp_pd(a, b, _CMP_LT_OQ); }
INVJAC_AVX2 inline __m256d pick(__m256d if_false, __m256d if_true, __m256d mask) {
  return _mm256_blendv_pd(if_false, if_true, mask);
}
INVJAC_AVX2 inline bool every(__m256d mask) { return _mm256_movemask_pd(mask) == 0xF; }

// table[l[i]] in lane i. (The masked gathers: GCC 12 warns that the plain
// ones read an uninitialized source.)
INVJAC_AVX2 inline __m256d tableAt(const double* table, __m128i l) {
  return _mm256_mask_i32gather_pd(_mm256_setzero_pd(), table, l, _mm256_castsi256_pd(_mm256_set1_epi64x(-1)), 8);
}

// The floats at byte offsets `at` from base.
INVJAC_AVX2 inline __m128 texels(const float* base, __m256i at) {
  return _mm256_mask_i64gather_ps(_mm_setzero_ps(), base, at, _mm_castsi128_ps(_mm_set1_epi32(-1)), 1);
}

// The floats at byte offsets `at` from base (left) and the ones after them (right).
INVJAC_AVX2 inline void pairsOfRow(const float* base, __m256i at, __m128& left, __m128& right) {
  alignas(32) std::int64_t o[4];
  _mm256_store_si256(reinterpret_cast<__m256i*>(o), at);
  const char* b = reinterpret_cast<const char*>(base);
  const auto pair = [b](std::int64_t k) { return _mm_loadl_epi64(reinterpret_cast<const __m128i*>(b + k)); };
  const __m128 q0 = _mm_castsi128_ps(_mm_unpacklo_epi64(pair(o[0]), pair(o[1])));  // l0 r0 l1 r1
  const __m128 q1 = _mm_castsi128_ps(_mm_unpacklo_epi64(pair(o[2]), pair(o[3])));  // l2 r2 l3 r3
  left = _mm_shuffle_ps(q0, q1, _MM_SHUFFLE(2, 0, 2, 0));
  right = _mm_shuffle_ps(q0, q1, _MM_SHUFFLE(3, 1, 3, 1));
}

// std::clamp(v, lo, hi) lane by lane: v < lo ? lo : (hi < v ? hi : v).
INVJAC_AVX2 inline __m256d clampLanes(__m256d v, __m256d lo, __m256d hi) {
  return pick(pick(v, hi, less(hi, v)), lo, less(v, lo));
}

// What the lookups need of each lane's mip-map level.
struct LevelLanes {
  __m256d sx, sy, last_x, last_y;
  __m128i last_col, last_row;
  __m256i origin, step;  // in bytes from level 0's first texel
};

INVJAC_AVX2 LevelLanes levelLanes(const ViewMap& m, __m128i l) {
  const int first = _mm_cvtsi128_si32(l);
  if (_mm_movemask_epi8(_mm_cmpeq_epi32(l, _mm_set1_epi32(first))) == 0xFFFF)  // the usual case: one level
    return {all(m.sx[first]),
            all(m.sy[first]),
            all(m.last_x[first]),
            all(m.last_y[first]),
            _mm_set1_epi32(m.last_col[first]),
            _mm_set1_epi32(m.last_row[first]),
            _mm256_set1_epi64x(m.offset[first]),
            _mm256_set1_epi64x(m.step[first])};
  return {tableAt(m.sx, l),
          tableAt(m.sy, l),
          tableAt(m.last_x, l),
          tableAt(m.last_y, l),
          _mm_i32gather_epi32(m.last_col, l, 4),
          _mm_i32gather_epi32(m.last_row, l, 4),
          _mm256_i32gather_epi64(reinterpret_cast<const long long*>(m.offset), l, 8),
          _mm256_i32gather_epi64(reinterpret_cast<const long long*>(m.step), l, 8)};
}

// bilinearClamped on each lane's level at (x[i], y[i]).
INVJAC_AVX2 __m128 bilinearFour(const float* base, const LevelLanes& lv, __m256d x, __m256d y) {
  x = clampLanes(x, _mm256_setzero_pd(), lv.last_x);
  y = clampLanes(y, _mm256_setzero_pd(), lv.last_y);
  const __m128i x0 = _mm256_cvttpd_epi32(x), y0 = _mm256_cvttpd_epi32(y);  // non-negative: truncation is floor
  const __m128i one = _mm_set1_epi32(1);
  const __m128i x1 = _mm_min_epi32(_mm_add_epi32(x0, one), lv.last_col);
  const __m128i y1 = _mm_min_epi32(_mm_add_epi32(y0, one), lv.last_row);
  const __m128 fx = _mm256_cvtpd_ps(sub(x, _mm256_cvtepi32_pd(x0)));
  const __m128 fy = _mm256_cvtpd_ps(sub(y, _mm256_cvtepi32_pd(y0)));
  const __m256i row0 = _mm256_add_epi64(lv.origin, _mm256_mul_epi32(_mm256_cvtepi32_epi64(y0), lv.step));
  const __m256i row1 = _mm256_add_epi64(lv.origin, _mm256_mul_epi32(_mm256_cvtepi32_epi64(y1), lv.step));
  const __m256i col0 = _mm256_slli_epi64(_mm256_cvtepi32_epi64(x0), 2);
  __m128 p00, p01, p10, p11;
  if (_mm_movemask_epi8(_mm_cmpeq_epi32(x1, _mm_add_epi32(x0, one))) == 0xFFFF) {
    // No lane at a level's last column: each lane's two texels of a row
    // are adjacent, one 8-byte load (gathers are slow on some processors).
    pairsOfRow(base, _mm256_add_epi64(row0, col0), p00, p01);
    pairsOfRow(base, _mm256_add_epi64(row1, col0), p10, p11);
  } else {
    const __m256i col1 = _mm256_slli_epi64(_mm256_cvtepi32_epi64(x1), 2);
    p00 = texels(base, _mm256_add_epi64(row0, col0));
    p01 = texels(base, _mm256_add_epi64(row0, col1));
    p10 = texels(base, _mm256_add_epi64(row1, col0));
    p11 = texels(base, _mm256_add_epi64(row1, col1));
  }
  const __m128 top = _mm_add_ps(p00, _mm_mul_ps(fx, _mm_sub_ps(p01, p00)));
  const __m128 bottom = _mm_add_ps(p10, _mm_mul_ps(fx, _mm_sub_ps(p11, p10)));
  return _mm_add_ps(top, _mm_mul_ps(fy, _mm_sub_ps(bottom, top)));
}

// ViewMap::trilinear at one lambda per lane, split in what depends on the
// lambda alone (the levels, shared by every tap of a footprint) and the tap.
struct Trilinear {
  __m256d finest;  // lambda <= 0: level 0 at (u, v) itself
  __m128 f, flat;  // the blend weight of the coarser level, and where it is 0
  bool blend;      // some lane blends two levels
  LevelLanes l0, l1;

  INVJAC_AVX2 Trilinear(const ViewMap& m, __m256d lambda) {
    finest = _mm256_cmp_pd(lambda, _mm256_setzero_pd(), _CMP_LE_OQ);
    const __m256d coarsest = all(static_cast<double>(m.level_count - 1));
    lambda = pick(pick(lambda, coarsest, less(coarsest, lambda)), _mm256_setzero_pd(), finest);
    const __m128i i0 = _mm256_cvttpd_epi32(lambda);
    f = _mm256_cvtpd_ps(sub(lambda, _mm256_cvtepi32_pd(i0)));  // 0 on the finest lanes
    flat = _mm_cmpeq_ps(f, _mm_setzero_ps());
    blend = _mm_movemask_ps(flat) != 0xF;
    l0 = levelLanes(m, i0);
    if (blend) l1 = levelLanes(m, _mm_min_epi32(_mm_add_epi32(i0, _mm_set1_epi32(1)), _mm_set1_epi32(m.level_count - 1)));
  }

  // ViewMap::sampleLevel's coordinate: (t + 0.5) * scale - 0.5.
  INVJAC_AVX2 static __m256d onLevel(__m256d t, __m256d scale) { return sub(mul(add(t, all(0.5)), scale), all(0.5)); }

  INVJAC_AVX2 __m128 at(const float* base, __m256d u, __m256d v) const {
    const __m128 s0 = bilinearFour(base, l0, pick(onLevel(u, l0.sx), u, finest), pick(onLevel(v, l0.sy), v, finest));
    if (!blend) return s0;
    const __m128 s1 = bilinearFour(base, l1, onLevel(u, l1.sx), onLevel(v, l1.sy));
    return _mm_blendv_ps(_mm_add_ps(s0, _mm_mul_ps(f, _mm_sub_ps(s1, s0))), s0, flat);
  }
};

// ViewMap::alongMajorAxis with the same tap count in every lane.
INVJAC_AVX2 __m128 alongFour(const ViewMap& m, const float* base, int taps, __m256d major2, __m256d u, __m256d v,
                             __m256d au, __m256d av) {
  alignas(32) double tap2[4];
  _mm256_store_pd(tap2, div(major2, all(static_cast<double>(taps) * taps)));
  for (double& t : tap2) t = std::log2(t);
  const Trilinear tri(m, add(mul(all(0.5), _mm256_load_pd(tap2)), all(kLodBias)));
  if (taps == 1) return tri.at(base, u, v);
  __m128 acc = _mm_setzero_ps();
  for (int i = 0; i < taps; ++i) {
    const __m256d s = all((i + 0.5) / taps - 0.5);
    acc = _mm_add_ps(acc, tri.at(base, add(u, mul(s, au)), add(v, mul(s, av))));
  }
  return _mm_div_ps(acc, _mm_set1_ps(static_cast<float>(taps)));
}

// std::clamp(0.5 + d, 0.0, 1.0): ViewMap::shade's cover term.
INVJAC_AVX2 inline __m256d cover(__m256d d) { return clampLanes(add(all(0.5), d), _mm256_setzero_pd(), all(1.0)); }

// Lane k of v in every lane.
INVJAC_AVX2 inline __m256d laneOf(__m256d v, int k) {
  const __m256i at = _mm256_setr_epi32(2 * k, 2 * k + 1, 2 * k, 2 * k + 1, 2 * k, 2 * k + 1, 2 * k, 2 * k + 1);
  return _mm256_castps_pd(_mm256_permutevar8x32_ps(_mm256_castpd_ps(v), at));
}

// ViewMap::filtered with the continuous filter; false when the lanes take
// different numbers of taps.
INVJAC_AVX2 bool filteredFour(const ViewMap& m, __m256d u, __m256d v, __m256d dudx, __m256d dvdx, __m256d dudy,
                              __m256d dvdy, __m128& out) {
  const __m256d lx2 = add(mul(dudx, dudx), mul(dvdx, dvdx)), ly2 = add(mul(dudy, dudy), mul(dvdy, dvdy));
  const __m256d major2 = pick(lx2, ly2, less(lx2, ly2));
  const __m256d smaller = pick(lx2, ly2, less(ly2, lx2));
  const __m256d minor2 = pick(smaller, all(1e-300), less(smaller, all(1e-300)));
  const __m256d along_x = _mm256_cmp_pd(lx2, ly2, _CMP_GE_OQ);
  const __m256d au = pick(dudy, dudx, along_x), av = pick(dvdy, dvdx, along_x);
  const __m256d r = _mm256_sqrt_pd(div(major2, minor2));
  const float* base = m.levels->front().ptr<float>();
  const __m256d most = all(kMaxAnisotropicTaps);
  if (every(_mm256_cmp_pd(r, most, _CMP_GE_OQ))) {
    out = alongFour(m, base, kMaxAnisotropicTaps, major2, u, v, au, av);
    return true;
  }
  if (!every(less(r, most))) return false;
  alignas(16) int count[4];
  _mm_store_si128(reinterpret_cast<__m128i*>(count), _mm256_cvttpd_epi32(r));
  const int n = std::max(1, count[0]);
  for (int k = 1; k < 4; ++k)
    if (std::max(1, count[k]) != n) return false;
  const __m128 w = _mm256_cvtpd_ps(sub(r, all(n)));
  const __m128 lo = alongFour(m, base, n, major2, u, v, au, av);
  const __m128 flat = _mm_cmpeq_ps(w, _mm_setzero_ps());
  if (_mm_movemask_ps(flat) == 0xF) {
    out = lo;
    return true;
  }
  const __m128 hi = alongFour(m, base, n + 1, major2, u, v, au, av);
  out = _mm_blendv_ps(_mm_add_ps(lo, _mm_mul_ps(w, _mm_sub_ps(hi, lo))), lo, flat);
  return true;
}

}  // namespace

INVJAC_AVX2 bool shadeFourAvx2(const ViewMap& m, int x, int y, float* out) {
  const double* g = m.g;
  const __m256d px = _mm256_setr_pd(x, x + 1.0, x + 2.0, x + 3.0);
  const __m256d a = add(mul(all(g[0]), px), all(g[1] * y + g[2]));
  const __m256d b = add(mul(all(g[3]), px), all(g[4] * y + g[5]));
  const __m256d c = add(mul(all(g[6]), px), all(g[7] * y + g[8]));
  if (!every(_mm256_cmp_pd(c, _mm256_setzero_pd(), _CMP_GT_OQ))) return false;
  const __m256d inv = div(all(1.0), c);
  __m256d u = mul(a, inv), v = mul(b, inv);
  __m256d dudx = mul(sub(all(g[0]), mul(u, all(g[6]))), inv);
  __m256d dvdx = mul(sub(all(g[3]), mul(v, all(g[6]))), inv);
  __m256d dudy = mul(sub(all(g[1]), mul(u, all(g[7]))), inv);
  __m256d dvdy = mul(sub(all(g[4]), mul(v, all(g[7]))), inv);
  // The pixel's share of the target, as ViewMap::shade forms it.
  const __m256d pu = _mm256_sqrt_pd(add(mul(dudx, dudx), mul(dudy, dudy)));
  const __m256d pv = _mm256_sqrt_pd(add(mul(dvdx, dvdx), mul(dvdy, dvdy)));
  const __m256d half = all(0.5);
  const __m256d share =
      mul(mul(mul(cover(div(add(u, half), pu)), cover(div(sub(all(m.tex_w - 0.5), u), pu))), cover(div(add(v, half), pv))),
          cover(div(sub(all(m.tex_h - 0.5), v), pv)));
  const int on = _mm256_movemask_pd(_mm256_cmp_pd(share, _mm256_setzero_pd(), _CMP_GT_OQ));
  const int whole = _mm256_movemask_pd(_mm256_cmp_pd(share, all(1.0), _CMP_GE_OQ));
  const __m128 background = _mm_set1_ps(m.background);
  if (whole != 0xF && !m.background_image->empty()) return false;  // a background image: one by one
  if (on == 0) {
    _mm_storeu_ps(out, background);
    return true;
  }
  if (on != 0xF) {
    // Off-target lanes: filter lane k's footprint again, and drop it.
    const int k = __builtin_ctz(static_cast<unsigned>(on));
    const __m256d keep = _mm256_cmp_pd(share, _mm256_setzero_pd(), _CMP_GT_OQ);
    u = pick(laneOf(u, k), u, keep), v = pick(laneOf(v, k), v, keep);
    dudx = pick(laneOf(dudx, k), dudx, keep), dvdx = pick(laneOf(dvdx, k), dvdx, keep);
    dudy = pick(laneOf(dudy, k), dudy, keep), dvdy = pick(laneOf(dvdy, k), dvdy, keep);
  }
  __m128 inside;
  if (!filteredFour(m, u, v, dudx, dvdx, dudy, dvdy, inside)) return false;
  if (whole != 0xF) {
    // bg + share * (inside - bg) on the edge, bg off the target.
    const __m128 edge = _mm_add_ps(background, _mm_mul_ps(_mm256_cvtpd_ps(share), _mm_sub_ps(inside, background)));
    const __m128i on_lanes = _mm_setr_epi32(-(on & 1), -((on >> 1) & 1), -((on >> 2) & 1), -((on >> 3) & 1));
    const __m128i whole_lanes = _mm_setr_epi32(-(whole & 1), -((whole >> 1) & 1), -((whole >> 2) & 1), -((whole >> 3) & 1));
    inside = _mm_blendv_ps(_mm_blendv_ps(background, edge, _mm_castsi128_ps(on_lanes)), inside,
                           _mm_castsi128_ps(whole_lanes));
  }
  _mm_storeu_ps(out, inside);
  return true;
}

#else

bool shadeFourAvx2(const ViewMap&, int, int, float*) { return false; }

#endif

}  // namespace invjac::scene_detail
