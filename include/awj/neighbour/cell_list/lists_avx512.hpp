// awj/neighbour/cell_list/lists_avx512.hpp: the AVX-512 kernels of the two passes of the
// neighbour lists (chosen at run time when the CPU has AVX-512F and VL, grid_options::use_simd):
// 8 candidates per step, masked tails, hit masks compressed into the list. The squared distance
// is formed with the same operations in the same order as squared_distance (the empty asm keeps
// the compiler from fusing them into FMAs), so both paths give identical sets.
#pragma once

#include "../cell_list.hpp"

namespace awj::neighbour {

#if AWJ_NEIGHBOUR_AVX512

/// Pass 1: the size of each list, and the hit mask of every 8-candidate step, stored in the
/// calling thread's mask buffer so that pass 2 does not recompute distances. Half: only the
/// candidates m > k (pass 2 recomputes the same per-particle range starts).
template <int Dim>
template <bool Half>
AWJ_NEIGHBOUR_AVX512_TARGET inline void CellList<Dim>::count_block_avx512(index_t blk, index_t kb, index_t ke, real r2max, index_t* off) const {
  const __m512d r2v = _mm512_set1_pd(r2max);
  const real* X[Dim];
  for (int d = 0; d < Dim; ++d) X[d] = xs_[static_cast<std::size_t>(d)].data();
  const index_t* ord = order_.data();
  const std::size_t t = static_cast<std::size_t>(detail::thread_id());
  std::vector<std::uint8_t>& buf = mask_buf_[t];
  std::size_t pos = mask_used_[t];
  mask_at_[static_cast<std::size_t>(blk)] = {t, pos};
  // (no lambda here: a lambda would not inherit the target attribute)
  index_t be[2 * kMaxRanges];
  const std::uint64_t* key = sorted_key_.data();
  for (index_t cb = kb, ce; cb < ke; cb = ce) {
    ce = cb + 1;
    while (ce < ke && key[ce] == key[cb]) ++ce;
    const int nr = cell_ranges(cb, be);
    std::size_t steps = 0;
    for (int r = 0; r < nr; ++r) steps += static_cast<std::size_t>((be[2 * r + 1] - be[2 * r] + 7) / 8);
    // Record of the cell for pass 2: [cell end, nr, ranges], then the masks.
    const std::size_t head = sizeof(index_t) * (2 + 2 * static_cast<std::size_t>(nr));
    const std::size_t need = pos + head + steps * static_cast<std::size_t>(ce - cb);
    if (buf.size() < need) buf.resize(std::max(need, 2 * buf.size()));
    {
      const index_t h2[2] = {ce, nr};
      std::memcpy(buf.data() + pos, h2, sizeof h2);
      std::memcpy(buf.data() + pos + sizeof h2, be, sizeof(index_t) * 2 * static_cast<std::size_t>(nr));
    }
    std::uint8_t* mk = buf.data() + pos + head;
    // Full lists: the cell's own particles are all in one range rs; its masks start at step
    // s0 of each particle's mask sequence. Each particle's own bit is cleared after the loop
    // (it is always a hit: distance 0 < radius), which keeps the inner loop free of that test.
    // Half lists start after the particle and never meet it.
    int rs = 0;
    std::size_t s0 = 0;
    if constexpr (!Half)
      while (rs < nr && !(be[2 * rs] <= cb && cb < be[2 * rs + 1])) s0 += static_cast<std::size_t>((be[2 * rs + 1] - be[2 * rs] + 7) / 8), ++rs;
    for (index_t k = cb; k < ce; ++k) {
      __m512d qv[Dim];
      for (int d = 0; d < Dim; ++d) qv[d] = _mm512_set1_pd(X[d][k]);
      std::uint8_t* const mine = mk;
      int c = 0;
      for (int r = 0; r < nr; ++r) {
        const index_t e = be[2 * r + 1];
        index_t m = Half ? std::max(be[2 * r], k + 1) : be[2 * r];
        for (; m + 8 <= e; m += 8) {
          const __mmask8 hit = _mm512_cmp_pd_mask(d2_8(qv, X, m), r2v, _CMP_LT_OQ);
          *mk++ = static_cast<std::uint8_t>(hit);
          c += __builtin_popcount(static_cast<unsigned>(hit));
        }
        if (m < e) {
          const __mmask8 lm = static_cast<__mmask8>((1u << (e - m)) - 1u);
          const __mmask8 hit = _mm512_mask_cmp_pd_mask(lm, d2_8(qv, X, m, lm), r2v, _CMP_LT_OQ);
          *mk++ = static_cast<std::uint8_t>(hit);
          c += __builtin_popcount(static_cast<unsigned>(hit));
        }
      }
      if constexpr (Half) {
        (void)mine;
        off[ord[k] + 1] = c;
      } else {
        const index_t o = k - be[2 * rs];
        mine[s0 + static_cast<std::size_t>(o / 8)] &= static_cast<std::uint8_t>(~(1u << (o % 8)));
        off[ord[k] + 1] = c - 1;  // minus itself
      }
    }
    pos = static_cast<std::size_t>(mk - buf.data());  // = need for full lists; need is an upper bound for half ones
  }
  mask_used_[t] = pos;
}

/// Pass 2: each list written at its place from the stored hit masks.
template <int Dim>
template <bool Half, class Index>
AWJ_NEIGHBOUR_AVX512_TARGET inline void CellList<Dim>::fill_block_avx512(index_t blk, index_t kb, index_t ke, const index_t* off,
                                                                      const Index* ord, Index* idx) const {
  const auto at = mask_at_[static_cast<std::size_t>(blk)];
  const std::uint8_t* mk = mask_buf_[at.first].data() + at.second;
  index_t be[2 * kMaxRanges];
  for (index_t cb = kb, ce; cb < ke; cb = ce) {
    index_t h2[2];
    std::memcpy(h2, mk, sizeof h2);
    ce = h2[0];
    const int nr = static_cast<int>(h2[1]);
    std::memcpy(be, mk + sizeof h2, sizeof(index_t) * 2 * static_cast<std::size_t>(nr));
    mk += sizeof h2 + sizeof(index_t) * 2 * static_cast<std::size_t>(nr);
    for (index_t k = cb; k < ce; ++k) {
      const index_t i = order_[static_cast<std::size_t>(k)];
      Index* dst = idx + off[i];
      Index* const end = idx + off[i + 1];
      for (int r = 0; r < nr; ++r) {
        const index_t e = be[2 * r + 1];
        for (index_t m = Half ? std::max(be[2 * r], k + 1) : be[2 * r]; m < e; m += 8) {
          const __mmask8 hit = static_cast<__mmask8>(*mk++);
          const int p = __builtin_popcount(static_cast<unsigned>(hit));
          if constexpr (sizeof(Index) == 8) {
            const __m512i packed = _mm512_maskz_compress_epi64(hit, _mm512_maskz_loadu_epi64(hit, ord + m));
            if (end - dst >= 8)  // a full store stays inside this list (the tail is rewritten)
              _mm512_storeu_si512(static_cast<void*>(dst), packed);
            else
              _mm512_mask_storeu_epi64(dst, static_cast<__mmask8>((1u << p) - 1u), packed);
          } else {
            const __m256i packed = _mm256_maskz_compress_epi32(hit, _mm256_maskz_loadu_epi32(hit, ord + m));
            if (end - dst >= 8)
              _mm256_storeu_si256(reinterpret_cast<__m256i*>(dst), packed);
            else
              _mm256_mask_storeu_epi32(dst, static_cast<__mmask8>((1u << p) - 1u), packed);
          }
          dst += p;
        }
      }
    }
  }
}

#endif

}  // namespace awj::neighbour
