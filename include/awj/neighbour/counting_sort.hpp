// awj/neighbour/counting_sort.hpp: the stable, deterministic, parallel counting sort that orders
// the particles by cell key in CellList::build (and sorts 16-bit digits in its radix sorts).
// Per-thread histograms over contiguous chunks, an exclusive scan over (bin, thread), then each
// thread scatters its chunk in order: the result does not depend on the number of threads.
#pragma once
#include <algorithm>
#include <cstddef>
#include <span>
#include <vector>

#ifdef _OPENMP
#include <omp.h>
#endif

#include "../core/openmp.hpp"
#include "../core/types.hpp"

namespace awj::neighbour::detail {

using awj::detail::team_size;
using awj::detail::thread_count;
using awj::detail::thread_id;

/// Stable, deterministic, parallel counting sort of the permutation `in` by digit(in[k]) in
/// [0, bins): out receives the sorted permutation; if start is non-null, start[b] is the first
/// position of bin b (size bins + 1). hist is scratch (resized to threads * bins).
template <class Digit>
void counting_sort(std::span<const index_t> in, std::span<index_t> out, std::size_t bins, Digit digit,
                   std::vector<index_t>& hist, std::vector<index_t>* start) {
  const index_t n = static_cast<index_t>(in.size());
  const int T = std::max(1, std::min(thread_count(), static_cast<int>(n / 4096) + 1));
  hist.assign(static_cast<std::size_t>(T) * bins, 0);
  std::vector<index_t> block_sum(static_cast<std::size_t>(T) + 1, 0);
  if (start) start->assign(bins + 1, 0);
#ifdef _OPENMP
#pragma omp parallel num_threads(T)
#endif
  {
    const int nt = team_size();
    const int t = thread_id();
    const index_t lo = n * t / nt, hi = n * (t + 1) / nt;
    index_t* h = hist.data() + static_cast<std::size_t>(t) * bins;
    for (index_t k = lo; k < hi; ++k) ++h[digit(in[static_cast<std::size_t>(k)])];
#ifdef _OPENMP
#pragma omp barrier
#endif
    // Exclusive scan over (bin, thread), bins split into nt blocks.
    const std::size_t b0 = bins * static_cast<std::size_t>(t) / static_cast<std::size_t>(nt);
    const std::size_t b1 = bins * static_cast<std::size_t>(t + 1) / static_cast<std::size_t>(nt);
    index_t s = 0;
    for (std::size_t b = b0; b < b1; ++b)
      for (int u = 0; u < nt; ++u) s += hist[static_cast<std::size_t>(u) * bins + b];
    block_sum[static_cast<std::size_t>(t) + 1] = s;
#ifdef _OPENMP
#pragma omp barrier
#pragma omp single
#endif
    for (int u = 0; u < nt; ++u) block_sum[static_cast<std::size_t>(u) + 1] += block_sum[static_cast<std::size_t>(u)];
    // (implicit barrier after single)
    s = block_sum[static_cast<std::size_t>(t)];
    for (std::size_t b = b0; b < b1; ++b) {
      if (start) (*start)[b] = s;
      for (int u = 0; u < nt; ++u) {
        index_t& c = hist[static_cast<std::size_t>(u) * bins + b];
        const index_t cnt = c;
        c = s;
        s += cnt;
      }
    }
#ifdef _OPENMP
#pragma omp barrier
#endif
    for (index_t k = lo; k < hi; ++k) {
      const index_t v = in[static_cast<std::size_t>(k)];
      out[static_cast<std::size_t>(h[digit(v)]++)] = v;
    }
  }
  if (start) (*start)[bins] = n;
}

}  // namespace awj::neighbour::detail
