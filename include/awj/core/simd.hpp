// awj/core/simd.hpp: the pieces of a vectorised pair loop that do not depend on the method: the
// AVX-512 target and CPU check, 64-byte records of 8 doubles, and the copy of the records of 8
// neighbours into lanes (record transposes). Used by the SPH pair loops (sph/pair_loops.hpp).
//
//   simd::group_t<Avx> a, b;                        // one record slot per lane: a(slot, lane)
//   simd::load_group<Avx>(A, B, nb, k, k1, dummy, a, b);
//   for (int l = 0; l < 8; ++l) ... a(0, l) ...     // unit stride: the loop vectorises
//
// AWJ_SIMD_AVX512 is 1 on x86-64 with GCC or clang (the AVX-512 code is compiled for that target
// with the attribute AWJ_AVX512_TARGET and runs only where cpu_has_avx512() says so), 0 elsewhere
// or when AWJ_NO_SIMD is defined. A method may add its own switch (AWJ_SPH_NO_SIMD).
#pragma once
#include <algorithm>
#include <cstdint>
#include <type_traits>

#include "types.hpp"

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__)) && !defined(AWJ_NO_SIMD)
#define AWJ_SIMD_AVX512 1
#define AWJ_AVX512_TARGET __attribute__((target("avx512f,avx512dq,avx512vl,avx2,fma")))
#else
#define AWJ_SIMD_AVX512 0
#endif
#if AWJ_SIMD_AVX512
#include <immintrin.h>
#endif
#if defined(__GNUC__) || defined(__clang__)
#define AWJ_ALWAYS_INLINE [[gnu::always_inline]] inline
#else
#define AWJ_ALWAYS_INLINE inline
#endif

namespace awj::simd {

/// 8 doubles on one cache line: the per-particle record a pair loop reads of each neighbour.
struct alignas(64) rec8 {
  real s[8];
};

/// Whether this CPU runs AVX-512 code (checked once).
inline bool cpu_has_avx512() noexcept {
#if AWJ_SIMD_AVX512
  static const bool v = __builtin_cpu_supports("avx512f");
  return v;
#else
  return false;
#endif
}

// The records of the neighbours nb[k, k + 8) (the dummy n past k1), read as g(slot, lane).
// AVX-512: 8 row loads and an 8 x 8 transpose into lanes, 24 shuffles per record (soa_group;
// GCC does not form it from a scalar copy, and from a copy of whole records its cost model
// chose 4-lane vectors). Portable: the whole records copied (aos_group), which GCC turns into
// loads and shuffles for the vector width it has; a scalar transpose cost 6-9 s more compile
// time per translation unit.
struct soa_group {
  alignas(64) real v[8][8];
  AWJ_ALWAYS_INLINE real operator()(int c, int l) const noexcept { return v[c][l]; }
};
struct aos_group {
  rec8 r[8];
  AWJ_ALWAYS_INLINE real operator()(int c, int l) const noexcept { return r[l].s[c]; }
};
template <bool Avx>
using group_t = std::conditional_t<Avx, soa_group, aos_group>;
using group = real[8][8];

#if AWJ_SIMD_AVX512
/// t[c][l] = R[js[l]].s[c]: the records of 8 particles transposed into lanes.
AWJ_AVX512_TARGET inline void transpose8(const rec8* R, const std::int32_t (&js)[8], group& t) noexcept {
  // (the maskz forms with a full mask: the plain ones pass an undefined source that GCC 12
  // reports as maybe-uninitialized)
  const __mmask8 all = 0xFF;
  __m512d r[8], u[8], w[8];
  for (int l = 0; l < 8; ++l) r[l] = _mm512_load_pd(R[js[l]].s);
  // (1) pairs of rows interleaved within 128-bit lanes: u[2p] = slots 0,2,4,6 of rows 2p, 2p+1;
  // (2) pairs of those: w = slots {0,4}, {2,6} (from u even) and {1,5}, {3,7} (u odd) of 4 rows;
  // (3) 256-bit halves of rows 0-3 and 4-7 joined
  for (int p = 0; p < 4; ++p) {
    u[2 * p] = _mm512_maskz_unpacklo_pd(all, r[2 * p], r[2 * p + 1]);
    u[2 * p + 1] = _mm512_maskz_unpackhi_pd(all, r[2 * p], r[2 * p + 1]);
  }
  const __m512i lo = _mm512_set_epi64(13, 12, 5, 4, 9, 8, 1, 0), hi = _mm512_set_epi64(15, 14, 7, 6, 11, 10, 3, 2);
  for (int q = 0; q < 2; ++q) {  // rows 4q .. 4q + 3
    w[4 * q + 0] = _mm512_permutex2var_pd(u[4 * q], lo, u[4 * q + 2]);      // slots 0, 4
    w[4 * q + 1] = _mm512_permutex2var_pd(u[4 * q + 1], lo, u[4 * q + 3]);  // slots 1, 5
    w[4 * q + 2] = _mm512_permutex2var_pd(u[4 * q], hi, u[4 * q + 2]);      // slots 2, 6
    w[4 * q + 3] = _mm512_permutex2var_pd(u[4 * q + 1], hi, u[4 * q + 3]);  // slots 3, 7
  }
  for (int c = 0; c < 4; ++c) {
    _mm512_store_pd(t[c], _mm512_maskz_shuffle_f64x2(all, w[c], w[4 + c], 0x44));
    _mm512_store_pd(t[c + 4], _mm512_maskz_shuffle_f64x2(all, w[c], w[4 + c], 0xEE));
  }
}
#endif

/// The A and B records of the neighbours nb[k, min(k + 8, k1)) into ta and tb, the lanes past k1
/// filled with the record `dummy`; returns the number of real neighbours. Avx needs
/// AWJ_SIMD_AVX512 and a caller compiled for AWJ_AVX512_TARGET.
template <bool Avx>
AWJ_ALWAYS_INLINE int load_group(const rec8* A, const rec8* B, const std::int32_t* nb, index_t k, index_t k1, std::int32_t dummy,
                                 group_t<Avx>& ta, group_t<Avx>& tb) noexcept {
  const int cnt = static_cast<int>(std::min<index_t>(8, k1 - k));
  std::int32_t js[8];
  for (int l = 0; l < 8; ++l) js[l] = l < cnt ? nb[k + l] : dummy;
  if constexpr (Avx) {
#if AWJ_SIMD_AVX512
    transpose8(A, js, ta.v);
    transpose8(B, js, tb.v);
#endif
  } else {
    for (int l = 0; l < 8; ++l) {
      ta.r[l] = A[js[l]];
      tb.r[l] = B[js[l]];
    }
  }
  return cnt;
}

/// The sum of 8 lanes in a fixed order (pairwise): the same for any vector width.
inline real lane_sum(const real (&s)[8]) noexcept {
  return ((s[0] + s[1]) + (s[2] + s[3])) + ((s[4] + s[5]) + (s[6] + s[7]));
}

}  // namespace awj::simd
