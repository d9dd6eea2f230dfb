// awj/neighbour/cell_list/lists.hpp: the neighbour lists of a CellList in CSR form (full and half
// lists, fixed or per-particle radii) and the layers of the cell order.
//
// Two passes over blocks of kBlock sorted particles (sizes, prefix sum, fill), parallel over the
// blocks; the lists are in the cell order of the neighbours, identical for any thread count. With
// AVX-512 the passes run the kernels of lists_avx512.hpp, else the portable lists_generic.
#pragma once

#include "../cell_list.hpp"

namespace awj::neighbour {

/// out[L] = first position in cell_order() of layer L (L = 0..layer_count(); out[layers] = size()).
/// Each layer is at least cell_size thick.
template <int Dim>
inline void CellList<Dim>::layer_starts(std::vector<index_t>& out) const {
  const index_t nl = layer_count();
  out.resize(static_cast<std::size_t>(nl) + 1);
  std::uint64_t per_layer = 1;
  for (int d = 0; d < Dim - 1; ++d) per_layer *= static_cast<std::uint64_t>(ncell_[static_cast<std::size_t>(d)]);
  const std::uint64_t* key = sorted_key_.data();
  const index_t n = size();
  index_t k = 0;
  for (index_t L = 0; L <= nl; ++L) {
    const std::uint64_t first = static_cast<std::uint64_t>(L) * per_layer;
    while (k < n && key[k] < first) ++k;
    out[static_cast<std::size_t>(L)] = k;
  }
  out[static_cast<std::size_t>(nl)] = n;
}

/// Full (Half = false) or half lists (only partners later in cell order) within radius:
/// two passes over blocks of kBlock sorted particles, sizes then fill.
template <int Dim>
template <bool Half, class Index>
inline void CellList<Dim>::lists_impl(real radius, BasicCSR<Index>& out) const {
  const real r2max = check_radius(radius);
  check_index_width<Index>();
  const index_t n = size();
  out.offsets.resize(static_cast<std::size_t>(n) + 1);
  out.offsets[0] = 0;
  if (!simd_enabled()) return lists_generic<Half>(uniform_cut{r2max}, out);
#if AWJ_NEIGHBOUR_AVX512
  index_t* off = out.offsets.data();
  const index_t nblk = (n + kBlock - 1) / kBlock;
  const std::size_t T = static_cast<std::size_t>(detail::thread_count());
  if (mask_buf_.size() < T) mask_buf_.resize(T);
  mask_at_.resize(static_cast<std::size_t>(nblk));
  for (auto& b : mask_used_) b = 0;
  mask_used_.resize(T, 0);
  // Pass 1: list sizes (and hit masks).
#ifdef _OPENMP
#pragma omp parallel for schedule(dynamic, 1) if (nblk > 1)
#endif
  for (index_t blk = 0; blk < nblk; ++blk) count_block_avx512<Half>(blk, blk * kBlock, std::min(n, (blk + 1) * kBlock), r2max, off);
  for (index_t i = 0; i < n; ++i) off[i + 1] += off[i];
  out.indices.resize(static_cast<std::size_t>(off[n]));
  Index* idx = out.indices.data();
  const Index* ord = sorted_order<Index>();
  // Pass 2: fill each list at its place.
#ifdef _OPENMP
#pragma omp parallel for schedule(dynamic, 1) if (nblk > 1)
#endif
  for (index_t blk = 0; blk < nblk; ++blk) fill_block_avx512<Half>(blk, blk * kBlock, std::min(n, (blk + 1) * kBlock), off, ord, idx);
#endif
}

/// The cell order as Index values (the 32-bit copy is made on demand, O(N) and parallel).
template <int Dim>
template <class Index>
inline const Index* CellList<Dim>::sorted_order() const {
  if constexpr (sizeof(Index) == sizeof(index_t)) {
    return order_.data();
  } else {
    const index_t n = size();
    order32_.resize(static_cast<std::size_t>(n));
#ifdef _OPENMP
#pragma omp parallel for schedule(static) if (n > 20000)
#endif
    for (index_t k = 0; k < n; ++k) order32_[static_cast<std::size_t>(k)] = static_cast<std::int32_t>(order_[static_cast<std::size_t>(k)]);
    return order32_.data();
  }
}

/// Two-pass CSR (sizes, prefix sum, fill), parallel over blocks of cells: the portable path.
/// Half: for sorted point k only the candidates m > k (the ranges are in cell order: those
/// before k's own row are skipped whole, its own row from k + 1).
template <int Dim>
template <bool Half, class Cut2, class Index>
inline void CellList<Dim>::lists_generic(Cut2 cut2, BasicCSR<Index>& out) const {
  const index_t n = size();
  out.offsets.resize(static_cast<std::size_t>(n) + 1);
  out.offsets[0] = 0;
  index_t* off = out.offsets.data();
  const index_t nblk = (n + kBlock - 1) / kBlock;
#ifdef _OPENMP
#pragma omp parallel for schedule(dynamic, 1) if (nblk > 1)
#endif
  for (index_t blk = 0; blk < nblk; ++blk)
    for_each_cell(blk * kBlock, std::min(n, (blk + 1) * kBlock), [&](index_t cb, index_t ce, const index_t* be, int nr) {
      for (index_t k = cb; k < ce; ++k) {
        const point q = sorted_point(k);
        index_t c = 0;
        for (int r = 0; r < nr; ++r)
          for (index_t m = Half ? std::max(be[2 * r], k + 1) : be[2 * r]; m < be[2 * r + 1]; ++m)
            c += squared_distance<Dim>(q, sorted_point(m)) < cut2(k, m);
        off[order_[static_cast<std::size_t>(k)] + 1] = Half ? c : c - 1;  // full: minus itself (distance 0 < cut)
      }
    });
  for (index_t i = 0; i < n; ++i) off[i + 1] += off[i];
  out.indices.resize(static_cast<std::size_t>(off[n]));
  Index* idx = out.indices.data();
#ifdef _OPENMP
#pragma omp parallel for schedule(dynamic, 1) if (nblk > 1)
#endif
  for (index_t blk = 0; blk < nblk; ++blk)
    for_each_cell(blk * kBlock, std::min(n, (blk + 1) * kBlock), [&](index_t cb, index_t ce, const index_t* be, int nr) {
      for (index_t k = cb; k < ce; ++k) {
        const point q = sorted_point(k);
        Index* dst = idx + off[order_[static_cast<std::size_t>(k)]];
        for (int r = 0; r < nr; ++r)
          for (index_t m = Half ? std::max(be[2 * r], k + 1) : be[2 * r]; m < be[2 * r + 1]; ++m)
            if (m != k && squared_distance<Dim>(q, sorted_point(m)) < cut2(k, m))
              *dst++ = static_cast<Index>(order_[static_cast<std::size_t>(m)]);
      }
    });
}

}  // namespace awj::neighbour
