// awj/dem/contact/hertz_mindlin_avx512.hpp: the Hertz-Mindlin contact loop over the solver's half
// lists, eight contacts per instruction (AVX-512F).
//
// The same arithmetic as HertzMindlin::force() and the solver's scalar loop (see there for the
// model and its sources), lane by lane: minimum image, touch test, normal, R* and m*, relative
// velocity of the contact points, Hertz normal force with Tsuji damping clamped at zero, the
// tangential spring rotated into the tangent plane (rescaled only when the normal has turned),
// the Coulomb limit with the spring reset to it. Non-touching lanes produce zero force and keep
// their history; a contact that opens starts from zero history. The results equal the scalar
// path's to round-off (the sums over a grain's contacts are taken in another order); the test
// "dem: the AVX-512 contact loop agrees with the scalar one" checks it. Selected at run time
// (__builtin_cpu_supports), so the library still builds without -march.
//
// Flat loop: the lanes run over consecutive half-list contacts whatever their owner
// (full batches: the bed's 6 contacts per owner filled 6 of 8 lanes in the per-grain loop), and
// both grains of each lane are read as eight 96-byte records transposed in registers
// (load_grains8) instead of 22 gathers: on the Zen 4 machine of docs/performance.md the gathers
// were half of the loop's time. The owners' sums are the solver's (in contact order).
//
// Data: grain state packed 12 doubles per grain (x, r, v, m, w, pad); the tangential spring, the
// force on the owner and n x F stored 3 doubles per contact (array of structures), loaded and
// stored as three 8-double vectors and (de)interleaved with two-source permutes.
#pragma once
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <limits>

#include "../../core/types.hpp"
#include "hertz_mindlin.hpp"

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__)) && !defined(AWJ_DEM_NO_SIMD)
#include <immintrin.h>
#define AWJ_DEM_AVX512 1
#define AWJ_DEM_AVX512_TARGET __attribute__((target("avx512f")))
#else
#define AWJ_DEM_AVX512 0
#endif

namespace awj::dem::detail {

/// Inputs of the vector contact loop (pointers into the solver's arrays).
struct hm_batch_input {
  const double* packed;    ///< 12 doubles per grain: x(3), r, v(3), m, w(3), pad
  const std::int32_t* nb;  ///< half-list neighbours (32-bit copies of the solver's lists)
  const std::int32_t* own; ///< owner (grain index) of each half-list contact
  double* hist;            ///< tangential spring, 3 doubles per contact
  char* touch;             ///< 1 while the contact is closed
  double* out;             ///< per contact, 8 doubles (one 64-byte line): force on the owner, n x F, 0, 0
  double* acc;             ///< per grain, 8 doubles (64-byte aligned): the sums of force and n x F so far
  const char* local;       ///< per grain: 1 when its contacts all go to acc (else to out)
  double half[3];          ///< minimum image: half box lengths (infinite on open axes)
  double length[3];
  index_t contacts;        ///< entries of the half lists (the prefetch stays inside them)
  double dt;
  double max_frac;         ///< overlap / min radius above this is too deep
  HertzMindlin::kernel_constants law;
};

#if AWJ_DEM_AVX512
inline bool dem_cpu_has_avx512() noexcept {
  static const bool v = __builtin_cpu_supports("avx512f");
  return v;
}

[[gnu::always_inline]] AWJ_DEM_AVX512_TARGET inline __m512d sub(__m512d a, __m512d c) noexcept { return _mm512_sub_pd(a, c); }
[[gnu::always_inline]] AWJ_DEM_AVX512_TARGET inline __m512d add(__m512d a, __m512d c) noexcept { return _mm512_add_pd(a, c); }
[[gnu::always_inline]] AWJ_DEM_AVX512_TARGET inline __m512d mul(__m512d a, __m512d c) noexcept { return _mm512_mul_pd(a, c); }

// The unmasked forms of these intrinsics start from _mm512_undefined_pd(), which GCC 12 reports
// as maybe-uninitialized; the zero-masked forms with a full mask are the same instruction.
[[gnu::always_inline]] AWJ_DEM_AVX512_TARGET inline __m512d sqrt8(__m512d a) noexcept { return _mm512_maskz_sqrt_pd(0xFF, a); }
[[gnu::always_inline]] AWJ_DEM_AVX512_TARGET inline __m512d min8(__m512d a, __m512d c) noexcept { return _mm512_maskz_min_pd(0xFF, a, c); }
[[gnu::always_inline]] AWJ_DEM_AVX512_TARGET inline __m512d max8(__m512d a, __m512d c) noexcept { return _mm512_maskz_max_pd(0xFF, a, c); }

/// Loads 8 vec3 (24 doubles from p, the first 3*cnt valid) as x, y, z vectors.
AWJ_DEM_AVX512_TARGET inline void load_aos3(const double* p, int cnt, __m512d& x, __m512d& y, __m512d& z) noexcept {
  const int total = 3 * cnt;
  const __mmask8 ma = static_cast<__mmask8>(total >= 8 ? 0xFF : (1u << total) - 1);
  const __mmask8 mb = static_cast<__mmask8>(total >= 16 ? 0xFF : total > 8 ? (1u << (total - 8)) - 1 : 0);
  const __mmask8 mc = static_cast<__mmask8>(total >= 24 ? 0xFF : total > 16 ? (1u << (total - 16)) - 1 : 0);
  const __m512d a = _mm512_maskz_loadu_pd(ma, p), b = _mm512_maskz_loadu_pd(mb, p + 8), c = _mm512_maskz_loadu_pd(mc, p + 16);
  alignas(64) static constexpr std::int64_t ix1[8] = {0, 3, 6, 9, 12, 15, 0, 0}, ix2[8] = {0, 1, 2, 3, 4, 5, 10, 13};
  alignas(64) static constexpr std::int64_t iy1[8] = {1, 4, 7, 10, 13, 0, 0, 0}, iy2[8] = {0, 1, 2, 3, 4, 8, 11, 14};
  alignas(64) static constexpr std::int64_t iz1[8] = {2, 5, 8, 11, 14, 0, 0, 0}, iz2[8] = {0, 1, 2, 3, 4, 9, 12, 15};
  x = _mm512_permutex2var_pd(_mm512_permutex2var_pd(a, _mm512_load_si512(ix1), b), _mm512_load_si512(ix2), c);
  y = _mm512_permutex2var_pd(_mm512_permutex2var_pd(a, _mm512_load_si512(iy1), b), _mm512_load_si512(iy2), c);
  z = _mm512_permutex2var_pd(_mm512_permutex2var_pd(a, _mm512_load_si512(iz1), b), _mm512_load_si512(iz2), c);
}

/// Stores x, y, z vectors as 8 vec3 (the first cnt).
AWJ_DEM_AVX512_TARGET inline void store_aos3(double* p, int cnt, __m512d x, __m512d y, __m512d z) noexcept {
  alignas(64) static constexpr std::int64_t a1[8] = {0, 8, 0, 1, 9, 0, 2, 10}, a2[8] = {0, 1, 8, 3, 4, 9, 6, 7};
  alignas(64) static constexpr std::int64_t b1[8] = {0, 3, 11, 0, 4, 12, 0, 5}, b2[8] = {10, 1, 2, 11, 4, 5, 12, 7};
  alignas(64) static constexpr std::int64_t c1[8] = {13, 0, 6, 14, 0, 7, 15, 0}, c2[8] = {0, 13, 2, 3, 14, 5, 6, 15};
  const __m512d a = _mm512_permutex2var_pd(_mm512_permutex2var_pd(x, _mm512_load_si512(a1), y), _mm512_load_si512(a2), z);
  const __m512d b = _mm512_permutex2var_pd(_mm512_permutex2var_pd(x, _mm512_load_si512(b1), y), _mm512_load_si512(b2), z);
  const __m512d c = _mm512_permutex2var_pd(_mm512_permutex2var_pd(x, _mm512_load_si512(c1), y), _mm512_load_si512(c2), z);
  const int total = 3 * cnt;
  const __mmask8 ma = static_cast<__mmask8>(total >= 8 ? 0xFF : (1u << total) - 1);
  const __mmask8 mb = static_cast<__mmask8>(total >= 16 ? 0xFF : total > 8 ? (1u << (total - 8)) - 1 : 0);
  const __mmask8 mc = static_cast<__mmask8>(total >= 24 ? 0xFF : total > 16 ? (1u << (total - 16)) - 1 : 0);
  _mm512_mask_storeu_pd(p, ma, a);
  _mm512_mask_storeu_pd(p + 8, mb, b);
  _mm512_mask_storeu_pd(p + 16, mc, c);
}

/// 8 x 8 transpose: out[c] holds element c of a0..a7 (a 3-stage unpack / 128-bit shuffle network).
[[gnu::always_inline]] AWJ_DEM_AVX512_TARGET inline void transpose8(__m512d a0, __m512d a1, __m512d a2, __m512d a3, __m512d a4, __m512d a5,
                                                                 __m512d a6, __m512d a7, __m512d* out) noexcept {
  const __m512d t0 = _mm512_maskz_unpacklo_pd(0xFF, a0, a1), t1 = _mm512_maskz_unpackhi_pd(0xFF, a0, a1);
  const __m512d t2 = _mm512_maskz_unpacklo_pd(0xFF, a2, a3), t3 = _mm512_maskz_unpackhi_pd(0xFF, a2, a3);
  const __m512d t4 = _mm512_maskz_unpacklo_pd(0xFF, a4, a5), t5 = _mm512_maskz_unpackhi_pd(0xFF, a4, a5);
  const __m512d t6 = _mm512_maskz_unpacklo_pd(0xFF, a6, a7), t7 = _mm512_maskz_unpackhi_pd(0xFF, a6, a7);
  const __m512d u0 = _mm512_maskz_shuffle_f64x2(0xFF, t0, t2, 0x88), u1 = _mm512_maskz_shuffle_f64x2(0xFF, t0, t2, 0xDD);
  const __m512d u2 = _mm512_maskz_shuffle_f64x2(0xFF, t1, t3, 0x88), u3 = _mm512_maskz_shuffle_f64x2(0xFF, t1, t3, 0xDD);
  const __m512d u4 = _mm512_maskz_shuffle_f64x2(0xFF, t4, t6, 0x88), u5 = _mm512_maskz_shuffle_f64x2(0xFF, t4, t6, 0xDD);
  const __m512d u6 = _mm512_maskz_shuffle_f64x2(0xFF, t5, t7, 0x88), u7 = _mm512_maskz_shuffle_f64x2(0xFF, t5, t7, 0xDD);
  out[0] = _mm512_maskz_shuffle_f64x2(0xFF, u0, u4, 0x88);
  out[4] = _mm512_maskz_shuffle_f64x2(0xFF, u0, u4, 0xDD);
  out[2] = _mm512_maskz_shuffle_f64x2(0xFF, u1, u5, 0x88);
  out[6] = _mm512_maskz_shuffle_f64x2(0xFF, u1, u5, 0xDD);
  out[1] = _mm512_maskz_shuffle_f64x2(0xFF, u2, u6, 0x88);
  out[5] = _mm512_maskz_shuffle_f64x2(0xFF, u2, u6, 0xDD);
  out[3] = _mm512_maskz_shuffle_f64x2(0xFF, u3, u7, 0x88);
  out[7] = _mm512_maskz_shuffle_f64x2(0xFF, u3, u7, 0xDD);
}

/// The state of eight grains (packed records of 12 doubles: x(3), r, v(3), m, w(3), pad) at
/// indices g[0..7], transposed to one vector per field: eight record loads and a 3-stage 8 x 8
/// transpose (plus a 4-wide one for w) instead of eleven gathers (a gather of eight doubles costs
/// about as much as the whole transpose on the machines measured, docs/performance.md).
struct grains8 {
  __m512d x0, x1, x2, r, v0, v1, v2, m, w0, w1, w2;
};
AWJ_DEM_AVX512_TARGET inline grains8 load_grains8(const double* P, const std::int32_t* g) noexcept {
  const double* R[8];  // the eight records (64-bit offsets: 12 * g overflows 32 bits above 178 M grains)
  for (int q = 0; q < 8; ++q) R[q] = P + 12 * static_cast<std::ptrdiff_t>(g[q]);
  const __m512d A0 = _mm512_loadu_pd(R[0]), A1 = _mm512_loadu_pd(R[1]);
  const __m512d A2 = _mm512_loadu_pd(R[2]), A3 = _mm512_loadu_pd(R[3]);
  const __m512d A4 = _mm512_loadu_pd(R[4]), A5 = _mm512_loadu_pd(R[5]);
  const __m512d A6 = _mm512_loadu_pd(R[6]), A7 = _mm512_loadu_pd(R[7]);
  __m512d c[8];
  transpose8(A0, A1, A2, A3, A4, A5, A6, A7, c);
  grains8 o;
  o.x0 = c[0], o.x1 = c[1], o.x2 = c[2], o.r = c[3], o.v0 = c[4], o.v1 = c[5], o.v2 = c[6], o.m = c[7];
  // w: fields 8..10, four doubles per record (w and the pad)
  const __m512d B04 = _mm512_maskz_insertf64x4(0xFF, _mm512_castpd256_pd512(_mm256_loadu_pd(R[0] + 8)), _mm256_loadu_pd(R[4] + 8), 1);
  const __m512d B15 = _mm512_maskz_insertf64x4(0xFF, _mm512_castpd256_pd512(_mm256_loadu_pd(R[1] + 8)), _mm256_loadu_pd(R[5] + 8), 1);
  const __m512d B26 = _mm512_maskz_insertf64x4(0xFF, _mm512_castpd256_pd512(_mm256_loadu_pd(R[2] + 8)), _mm256_loadu_pd(R[6] + 8), 1);
  const __m512d B37 = _mm512_maskz_insertf64x4(0xFF, _mm512_castpd256_pd512(_mm256_loadu_pd(R[3] + 8)), _mm256_loadu_pd(R[7] + 8), 1);
  const __m512d lo1 = _mm512_maskz_unpacklo_pd(0xFF, B04, B15), hi1 = _mm512_maskz_unpackhi_pd(0xFF, B04, B15);
  const __m512d lo2 = _mm512_maskz_unpacklo_pd(0xFF, B26, B37), hi2 = _mm512_maskz_unpackhi_pd(0xFF, B26, B37);
  alignas(64) static constexpr std::int64_t even[8] = {0, 1, 8, 9, 4, 5, 12, 13}, odd[8] = {2, 3, 10, 11, 6, 7, 14, 15};
  const __m512i ie = _mm512_load_si512(even), io = _mm512_load_si512(odd);
  o.w0 = _mm512_permutex2var_pd(lo1, ie, lo2);
  o.w2 = _mm512_permutex2var_pd(lo1, io, lo2);
  o.w1 = _mm512_permutex2var_pd(hi1, ie, hi2);
  return o;
}

/// Contacts [b, e) of the half lists, any owners (flat: lanes are filled across grains), U
/// batches of eight per iteration written phase by phase (U batches' gathers issue before any of
/// their arithmetic, so their memory latencies and their sqrt/div chains overlap instead of
/// following one another). Adds per contact the force on the owner and n x F to the accumulators
/// of its local grains (the other side: -F, n x F), and stores them in out (one 64-byte record)
/// when a grain is not local (the solver's evaluate_forces explains which are). Returns the lowest owner index with a contact
/// deeper than max_frac of the smaller radius (index_t max when none).
/// U = 2 (two batches interleaved) measured no faster than U = 1: the loop is bound by
/// instruction throughput, not by latency.
/// Prefetch distance of the neighbours' records in the vector contact loop (contacts).
inline constexpr index_t neighbour_prefetch = 32;

template <int U>
AWJ_DEM_AVX512_TARGET inline index_t hm_contacts_avx512(const hm_batch_input& in, index_t b, index_t e) noexcept {
#define AWJ_DEM_FOR_U _Pragma("GCC unroll 4") for (int u = 0; u < U; ++u)
  const __m512d h0 = _mm512_set1_pd(in.half[0]), h1 = _mm512_set1_pd(in.half[1]), h2 = _mm512_set1_pd(in.half[2]);
  const __m512d nh0 = _mm512_set1_pd(-in.half[0]), nh1 = _mm512_set1_pd(-in.half[1]), nh2 = _mm512_set1_pd(-in.half[2]);
  const __m512d L0 = _mm512_set1_pd(in.length[0]), L1 = _mm512_set1_pd(in.length[1]), L2 = _mm512_set1_pd(in.length[2]);
  const __m512d zero = _mm512_setzero_pd(), one = _mm512_set1_pd(1.0);
  const __m512d dt = _mm512_set1_pd(in.dt), frac = _mm512_set1_pd(in.max_frac);
  const __m512d two_e = _mm512_set1_pd(in.law.two_e), kt_kn = _mm512_set1_pd(in.law.kt_over_kn);
  const __m512d damp_n = _mm512_set1_pd(in.law.damp_n), damp_t = _mm512_set1_pd(in.law.damp_t), mu = _mm512_set1_pd(in.law.friction);
  const __m512d two_thirds = _mm512_set1_pd(2.0 / 3.0), tiny = _mm512_set1_pd(1e-12);
  const __m512i one_i = _mm512_set1_epi64(1);
  const double* P = in.packed;
  index_t bad = std::numeric_limits<index_t>::max();
  for (index_t k0 = b; k0 < e; k0 += 8 * U) {
    int cnt[U];
    __mmask8 m[U], on[U], was[U];
    __m512d d0[U], d1[U], d2[U], ri[U], rj[U], mi[U], mj[U], vi0[U], vi1[U], vi2[U], vj0[U], vj1[U], vj2[U];
    __m512d wi0[U], wi1[U], wi2[U], wj0[U], wj1[U], wj2[U], r2[U], rs[U];
    // loads: both grains' state of every lane (the owner's is in L1: its contacts are adjacent)
    AWJ_DEM_FOR_U {
      const index_t k = k0 + 8 * u;
      cnt[u] = static_cast<int>(std::clamp<index_t>(e - k, 0, 8));
      m[u] = static_cast<__mmask8>(cnt[u] == 8 ? 0xFF : (1u << cnt[u]) - 1);
      // record indices of the eight lanes; lanes past the end repeat a valid one (masked below)
      // (a full batch reads the lists in place)
      std::int32_t pj[8], pi[8];
      const std::int32_t* gj = in.nb + k;
      const std::int32_t* gi = in.own + k;
      if (cnt[u] < 8) {
        for (int q = 0; q < 8; ++q) {
          pj[q] = q < cnt[u] ? in.nb[k + q] : q > 0 ? pj[0] : 0;  // an empty batch reads grain 0
          pi[q] = q < cnt[u] ? in.own[k + q] : q > 0 ? pi[0] : 0;
        }
        gj = pj;
        gi = pi;
      }
      // the neighbours' records of the batch four ahead (both lines of each 96-byte record): the
      // profile (perf, one thread) put a fifth of the loop's samples on these loads, which no
      // hardware prefetcher predicts; measured (alternated runs, 2 threads, the bed of
      // docs/performance.md): 8.7-11.0 -> 6.6-9.4 ms per step; 16 ahead gave the same, 64 and
      // 128 less
      if (k + 8 + neighbour_prefetch <= in.contacts)
        for (int q = 0; q < 8; ++q) {
          const double* rp = P + 12 * static_cast<std::ptrdiff_t>(in.nb[k + neighbour_prefetch + q]);
          __builtin_prefetch(rp);
          __builtin_prefetch(rp + 11);
        }
      const grains8 J = load_grains8(P, gj), I = load_grains8(P, gi);
      d0[u] = sub(I.x0, J.x0);
      d1[u] = sub(I.x1, J.x1);
      d2[u] = sub(I.x2, J.x2);
      ri[u] = I.r;
      rj[u] = J.r;
      mi[u] = I.m;
      mj[u] = J.m;
      vi0[u] = I.v0, vi1[u] = I.v1, vi2[u] = I.v2;
      vj0[u] = J.v0, vj1[u] = J.v1, vj2[u] = J.v2;
      wi0[u] = I.w0, wi1[u] = I.w1, wi2[u] = I.w2;
      wj0[u] = J.w0, wj1[u] = J.w1, wj2[u] = J.w2;
    }
    // minimum image, touch test, touch flags
    AWJ_DEM_FOR_U {
      d0[u] = _mm512_mask_sub_pd(d0[u], _mm512_cmp_pd_mask(d0[u], h0, _CMP_GT_OQ), d0[u], L0);
      d0[u] = _mm512_mask_add_pd(d0[u], _mm512_cmp_pd_mask(d0[u], nh0, _CMP_LT_OQ), d0[u], L0);
      d1[u] = _mm512_mask_sub_pd(d1[u], _mm512_cmp_pd_mask(d1[u], h1, _CMP_GT_OQ), d1[u], L1);
      d1[u] = _mm512_mask_add_pd(d1[u], _mm512_cmp_pd_mask(d1[u], nh1, _CMP_LT_OQ), d1[u], L1);
      d2[u] = _mm512_mask_sub_pd(d2[u], _mm512_cmp_pd_mask(d2[u], h2, _CMP_GT_OQ), d2[u], L2);
      d2[u] = _mm512_mask_add_pd(d2[u], _mm512_cmp_pd_mask(d2[u], nh2, _CMP_LT_OQ), d2[u], L2);
      r2[u] = add(add(mul(d0[u], d0[u]), mul(d1[u], d1[u])), mul(d2[u], d2[u]));
      rs[u] = add(ri[u], rj[u]);
      on[u] = static_cast<__mmask8>(_mm512_cmp_pd_mask(r2[u], mul(rs[u], rs[u]), _CMP_LT_OQ) & m[u]);
      char* const t = in.touch + k0 + 8 * u;
      if (cnt[u] == 8) {
        const __m512i tw = _mm512_maskz_cvtepu8_epi64(0xFF, _mm_loadl_epi64(reinterpret_cast<const __m128i*>(t)));
        was[u] = _mm512_test_epi64_mask(tw, tw);
      } else {
        was[u] = 0;
        for (int q = 0; q < cnt[u]; ++q) was[u] = static_cast<__mmask8>(was[u] | ((t[q] != 0 ? 1u : 0u) << q));
      }
      _mm512_mask_cvtepi64_storeu_epi8(t, m[u], _mm512_maskz_mov_epi64(on[u], one_i));
    }
    __m512d n0[U], n1[U], n2[U], fn[U], vt0[U], vt1[U], vt2[U], kt[U], gt[U];
    // kinematics and the Hertz normal force with Tsuji damping (lanes not touching may give NaN
    // here; masked below)
    AWJ_DEM_FOR_U {
      const __m512d dist = sqrt8(r2[u]);
      const __m512d invd = _mm512_div_pd(one, dist);
      const __mmask8 same = _mm512_cmp_pd_mask(dist, zero, _CMP_EQ_OQ);
      n0[u] = _mm512_mask_mov_pd(mul(d0[u], invd), same, one);
      n1[u] = _mm512_mask_mov_pd(mul(d1[u], invd), same, zero);
      n2[u] = _mm512_mask_mov_pd(mul(d2[u], invd), same, zero);
      const __m512d overlap = sub(rs[u], dist);
      const __mmask8 deep = static_cast<__mmask8>(on[u] & _mm512_cmp_pd_mask(overlap, mul(frac, min8(ri[u], rj[u])), _CMP_GT_OQ));
      if (deep) {  // rare: the lowest owner of a deep lane, scalar (deep lanes are below cnt)
        const index_t k = k0 + 8 * u;
        for (int q = 0; q < 8; ++q)
          if ((deep >> q) & 1) bad = std::min<index_t>(bad, in.own[k + q]);
      }
      const __m512d ms = add(mi[u], mj[u]);
      const __m512d inv = _mm512_div_pd(one, mul(rs[u], ms));
      const __m512d reff = mul(mul(mul(ri[u], rj[u]), ms), inv);
      const __m512d meff = mul(mul(mul(mi[u], mj[u]), rs[u]), inv);
      const __m512d a0 = add(mul(ri[u], wi0[u]), mul(rj[u], wj0[u]));
      const __m512d a1 = add(mul(ri[u], wi1[u]), mul(rj[u], wj1[u]));
      const __m512d a2 = add(mul(ri[u], wi2[u]), mul(rj[u], wj2[u]));
      const __m512d u0 = sub(sub(vi0[u], vj0[u]), sub(mul(a1, n2[u]), mul(a2, n1[u])));
      const __m512d u1 = sub(sub(vi1[u], vj1[u]), sub(mul(a2, n0[u]), mul(a0, n2[u])));
      const __m512d u2 = sub(sub(vi2[u], vj2[u]), sub(mul(a0, n1[u]), mul(a1, n0[u])));
      const __m512d srd = sqrt8(mul(reff, max8(overlap, zero)));
      const __m512d kn = mul(two_e, srd);
      kt[u] = mul(kn, kt_kn);
      const __m512d qq = sqrt8(mul(meff, srd));
      const __m512d gn = mul(damp_n, qq);
      gt[u] = mul(damp_t, qq);
      const __m512d vn = add(add(mul(u0, n0[u]), mul(u1, n1[u])), mul(u2, n2[u]));
      fn[u] = max8(sub(mul(mul(kn, overlap), two_thirds), mul(gn, vn)), zero);
      vt0[u] = sub(u0, mul(vn, n0[u]));
      vt1[u] = sub(u1, mul(vn, n1[u]));
      vt2[u] = sub(u2, mul(vn, n2[u]));
    }
    // tangential spring: into the tangent plane, advanced, Coulomb limit; outputs
    AWJ_DEM_FOR_U {
      const index_t k = k0 + 8 * u;
      // the springs of the batch eight ahead (3 lines): the profile (perf, one thread) put a sixth
      // of the loop's samples on the spring load, a stream the hardware prefetcher did not keep
      // ahead of (measured: 15.1-17.0 -> 13.4-13.7 ms CPU per step of the bed, docs/performance.md)
      if (k + 72 <= in.contacts) {
        __builtin_prefetch(in.hist + 3 * (k + 64));
        __builtin_prefetch(in.hist + 3 * (k + 64) + 8);
        __builtin_prefetch(in.hist + 3 * (k + 64) + 16);
        for (int q = 0; q < 8; ++q) __builtin_prefetch(in.acc + 8 * static_cast<std::ptrdiff_t>(in.nb[k + 64 + q]), 1);
      }
      const __mmask8 fresh = static_cast<__mmask8>(on[u] & ~was[u]);
      __m512d s0, s1, s2;
      load_aos3(in.hist + 3 * k, cnt[u], s0, s1, s2);
      const __m512d old0 = s0, old1 = s1, old2 = s2;
      s0 = _mm512_mask_mov_pd(s0, fresh, zero);
      s1 = _mm512_mask_mov_pd(s1, fresh, zero);
      s2 = _mm512_mask_mov_pd(s2, fresh, zero);
      const __m512d sn = add(add(mul(s0, n0[u]), mul(s1, n1[u])), mul(s2, n2[u]));
      const __m512d before2 = add(add(mul(s0, s0), mul(s1, s1)), mul(s2, s2));
      s0 = sub(s0, mul(sn, n0[u]));
      s1 = sub(s1, mul(sn, n1[u]));
      s2 = sub(s2, mul(sn, n2[u]));
      const __mmask8 turned = _mm512_cmp_pd_mask(mul(sn, sn), mul(tiny, before2), _CMP_GT_OQ);
      if (turned & on[u]) {
        // the spring keeps its length: s *= sqrt(before2 / after2) = sqrt(1 + y), y = sn^2 / after2
        // (before2 - after2 = sn^2 for a unit normal, to round-off). The normal turns little per
        // step (y ~ 1e-10 on the bed of docs/performance.md), so for y <= 1e-7 the factor is
        // 1 + y/2 - y^2/8 (truncation y^3/16 < 1e-22) with y from the 14-bit reciprocal and one
        // Newton step (relative error ~2^-28, so an error ~4e-16 in the factor: round-off) instead
        // of a division and a square root per batch; larger turns take the exact form.
        const __m512d after2 = add(add(mul(s0, s0), mul(s1, s1)), mul(s2, s2));
        const __mmask8 rescale = static_cast<__mmask8>(turned & on[u] & _mm512_cmp_pd_mask(after2, zero, _CMP_GT_OQ));
        const __m512d a2 = _mm512_mask_mov_pd(one, rescale, after2);
        const __m512d r0 = _mm512_maskz_rcp14_pd(0xFF, a2);
        const __m512d r1 = mul(r0, _mm512_fnmadd_pd(a2, r0, _mm512_set1_pd(2.0)));
        const __m512d y = mul(mul(sn, sn), r1);
        // (0 <= y: a denormal after2 has an infinite reciprocal estimate, y = -inf or NaN: exact form)
        const __mmask8 small = static_cast<__mmask8>(rescale & _mm512_cmp_pd_mask(y, _mm512_set1_pd(1e-7), _CMP_LE_OQ) &
                                                     _mm512_cmp_pd_mask(y, zero, _CMP_GE_OQ));
        __m512d sc = _mm512_fmadd_pd(y, _mm512_fnmadd_pd(y, _mm512_set1_pd(0.125), _mm512_set1_pd(0.5)), one);
        const __mmask8 large = static_cast<__mmask8>(rescale & ~small);
        if (large) sc = _mm512_mask_mov_pd(sc, large, sqrt8(_mm512_div_pd(before2, a2)));
        s0 = _mm512_mask_mul_pd(s0, rescale, s0, sc);
        s1 = _mm512_mask_mul_pd(s1, rescale, s1, sc);
        s2 = _mm512_mask_mul_pd(s2, rescale, s2, sc);
      }
      s0 = add(s0, mul(vt0[u], dt));
      s1 = add(s1, mul(vt1[u], dt));
      s2 = add(s2, mul(vt2[u], dt));
      __m512d ft0 = sub(sub(zero, mul(kt[u], s0)), mul(gt[u], vt0[u]));
      __m512d ft1 = sub(sub(zero, mul(kt[u], s1)), mul(gt[u], vt1[u]));
      __m512d ft2 = sub(sub(zero, mul(kt[u], s2)), mul(gt[u], vt2[u]));
      const __m512d f2 = add(add(mul(ft0, ft0), mul(ft1, ft1)), mul(ft2, ft2));
      const __m512d lim = mul(mu, fn[u]);
      const __mmask8 slip = static_cast<__mmask8>(on[u] & _mm512_cmp_pd_mask(f2, mul(lim, lim), _CMP_GT_OQ));
      if (slip) {
        const __m512d sc = _mm512_div_pd(lim, sqrt8(_mm512_mask_mov_pd(one, slip, f2)));
        ft0 = _mm512_mask_mul_pd(ft0, slip, ft0, sc);
        ft1 = _mm512_mask_mul_pd(ft1, slip, ft1, sc);
        ft2 = _mm512_mask_mul_pd(ft2, slip, ft2, sc);
        const __m512d ikt = _mm512_div_pd(one, _mm512_mask_mov_pd(one, slip, kt[u]));
        s0 = _mm512_mask_mov_pd(s0, slip, sub(zero, mul(add(ft0, mul(gt[u], vt0[u])), ikt)));
        s1 = _mm512_mask_mov_pd(s1, slip, sub(zero, mul(add(ft1, mul(gt[u], vt1[u])), ikt)));
        s2 = _mm512_mask_mov_pd(s2, slip, sub(zero, mul(add(ft2, mul(gt[u], vt2[u])), ikt)));
      }
      store_aos3(in.hist + 3 * k, cnt[u], _mm512_mask_mov_pd(old0, on[u], s0), _mm512_mask_mov_pd(old1, on[u], s1),
                 _mm512_mask_mov_pd(old2, on[u], s2));
      // force on the owner and n x F; zero where not touching
      const __m512d F0 = _mm512_maskz_mov_pd(on[u], add(mul(fn[u], n0[u]), ft0));
      const __m512d F1 = _mm512_maskz_mov_pd(on[u], add(mul(fn[u], n1[u]), ft1));
      const __m512d F2 = _mm512_maskz_mov_pd(on[u], add(mul(fn[u], n2[u]), ft2));
      const __m512d l0 = _mm512_maskz_mov_pd(on[u], sub(mul(n1[u], F2), mul(n2[u], F1)));
      const __m512d l1 = _mm512_maskz_mov_pd(on[u], sub(mul(n2[u], F0), mul(n0[u], F2)));
      const __m512d l2 = _mm512_maskz_mov_pd(on[u], sub(mul(n0[u], F1), mul(n1[u], F0)));
      __m512d rec[8];
      transpose8(F0, F1, F2, l0, l1, l2, zero, zero, rec);
      // to the accumulators of the lane's local grains (the other side gets -F and the same n x F),
      // and to out when either grain is not local; lane by lane, in contact order
      for (int q = 0; q < cnt[u]; ++q) {
        const std::int32_t i = in.own[k + q], j = in.nb[k + q];
        const bool li = in.local[i] != 0, lj = in.local[j] != 0;
        if (li) {
          double* a = in.acc + 8 * static_cast<std::ptrdiff_t>(i);
          _mm512_store_pd(a, add(_mm512_load_pd(a), rec[q]));
        }
        if (lj) {
          double* a = in.acc + 8 * static_cast<std::ptrdiff_t>(j);
          _mm512_store_pd(a, add(_mm512_load_pd(a), _mm512_mask_sub_pd(rec[q], 0x07, zero, rec[q])));
        }
        if (!(li && lj)) _mm512_store_pd(in.out + 8 * (k + q), rec[q]);
      }
    }
  }
  return bad;
#undef AWJ_DEM_FOR_U
}
#endif

}  // namespace awj::dem::detail
