// awj/neighbour/cell_list/queries.hpp: the pair and point queries of a CellList: for_each_pair,
// reduce_pairs (blocks of kBlock sorted particles, combined in block order), for_each_neighbour
// (a gather), for_each_neighbour_of_point.
//
// Query around a point q with radius r: for each row of cells (fixed cell coordinates on axes
// 1..Dim-1) that intersects the ball, the x-window is clipped to the chord of the ball through
// that row, and the particles of the cells of that window are one contiguous range of the sorted
// arrays (visit_ranges; sparse grid: the x-window found by binary search in the row). Each
// candidate is tested with squared_distance(q, x_j) < r^2 (open boundary).
#pragma once

#include "../cell_list.hpp"

namespace awj::neighbour {

/// For every particle i and each of its neighbours j (both directions): f(i, j, x_i - x_j, r^2).
/// Parallel over i (a gather: f may write to particle i's data only); for each i the
/// neighbours come in the same order as in neighbour_lists, for any thread count.
template <int Dim>
template <class F>
inline void CellList<Dim>::for_each_neighbour(real radius, F&& f) const {
  const real r2max = check_radius(radius);
  const index_t n = size();
  const index_t nblk = (n + kBlock - 1) / kBlock;
#ifdef _OPENMP
#pragma omp parallel for schedule(dynamic, 1) if (nblk > 1)
#endif
  for (index_t blk = 0; blk < nblk; ++blk) {
    const index_t kb = blk * kBlock, ke = std::min(n, kb + kBlock);
    for_each_cell(kb, ke, [&](index_t cb, index_t ce, const index_t* be, int nr) {
      for (index_t k = cb; k < ce; ++k) {
        const point q = sorted_point(k);
        const index_t i = order_[static_cast<std::size_t>(k)];
        for (int r = 0; r < nr; ++r)
          for (index_t m = be[2 * r]; m < be[2 * r + 1]; ++m) {
            const point p = sorted_point(m);
            const real r2 = squared_distance<Dim>(q, p);
            if (r2 < r2max && m != k) f(i, order_[static_cast<std::size_t>(m)], point(q - p), r2);
          }
      }
    });
  }
}

/// Visit every indexed point j with |q - x_j| < radius: f(j, q - x_j, r^2). q may be anywhere,
/// also outside the indexed bounding box.
template <int Dim>
template <class F>
inline void CellList<Dim>::for_each_neighbour_of_point(const point& q, real radius, F&& f) const {
  const real r2max = check_radius(radius);
  if (!q.allFinite()) throw invalid_argument("query point", "non-finite", "finite coordinates");
  visit_ranges(q, radius, [&](index_t b, index_t e) {
    for (index_t m = b; m < e; ++m) {
      const point p = sorted_point(m);
      const real r2 = squared_distance<Dim>(q, p);
      if (r2 < r2max) f(order_[static_cast<std::size_t>(m)], point(q - p), r2);
    }
  });
}

/// A query point of radius rq against per-particle radii: every j with |q - x_j| <
/// combine(rq, r_j) + skin. The search window is the cell size; a candidate whose cut-off
/// exceeds it is reported as an error (the radii themselves are validated by the pair and list
/// queries, which are O(N) anyway; call v.validate(size()) once if only point queries are used).
template <int Dim>
template <class F>
inline void CellList<Dim>::for_each_neighbour_of_point(const point& q, real rq, const variable_radius& v, F&& f) const {
  check_radius(rq);
  if (v.radius.size() != order_.size())
    throw invalid_argument("number of radii", v.radius.size(), "equal to the number of particles " + std::to_string(order_.size()));
  if (!q.allFinite()) throw invalid_argument("query point", "non-finite", "finite coordinates");
  const real c2max = cell_size_ * cell_size_;
  visit_ranges(q, cell_size_, [&](index_t b, index_t e) {
    for (index_t m = b; m < e; ++m) {
      const point p = sorted_point(m);
      const real r2 = squared_distance<Dim>(q, p);
      const index_t j = order_[static_cast<std::size_t>(m)];
      const real c2 = v.cut2(rq, v.radius[static_cast<std::size_t>(j)]);
      if (!(c2 <= c2max))
        throw invalid_argument("pair cut-off of the query and particle " + std::to_string(j), std::sqrt(c2),
                               "(0, cell_size = " + awj::detail::to_text(cell_size_) + "]");
      if (r2 < c2) f(j, point(q - p), r2);
    }
  });
}

/// The pairs of for_each_pair, serial, in cell order.
template <int Dim>
template <class Cut2, class F>
inline void CellList<Dim>::pairs_impl(Cut2 cut2, F& f) const {
  for_each_cell(0, size(), [&](index_t cb, index_t ce, const index_t* be, int nr) {
    for (index_t k = cb; k < ce; ++k) {
      const point q = sorted_point(k);
      const index_t ik = order_[static_cast<std::size_t>(k)];
      for (int r = 0; r < nr; ++r)
        for (index_t m = std::max(be[2 * r], k + 1); m < be[2 * r + 1]; ++m) {
          const point p = sorted_point(m);
          const real r2 = squared_distance<Dim>(q, p);
          if (r2 < cut2(k, m)) {
            const index_t im = order_[static_cast<std::size_t>(m)];
            if (ik < im)
              f(ik, im, point(q - p), r2);
            else
              f(im, ik, point(p - q), r2);
          }
        }
    }
  });
}

/// The pairs of reduce_pairs: one accumulator per block of kBlock sorted particles, in parallel,
/// combined in block order.
template <int Dim>
template <class Cut2, class T, class F, class Combine>
inline T CellList<Dim>::reduce_pairs_impl(Cut2 cut2, T init, F& f, Combine& combine) const {
  const index_t n = size();
  const index_t nblk = (n + kBlock - 1) / kBlock;
  std::vector<T> part(static_cast<std::size_t>(nblk), init);
#ifdef _OPENMP
#pragma omp parallel for schedule(dynamic, 1) if (nblk > 1)
#endif
  for (index_t blk = 0; blk < nblk; ++blk) {
    // Locals, not references into shared data: the outlined parallel body keeps them in registers.
    T acc = init;
    const Cut2 cut = cut2;
    for_each_cell(blk * kBlock, std::min(n, (blk + 1) * kBlock), [&](index_t cb, index_t ce, const index_t* be, int nr) {
      for (index_t k = cb; k < ce; ++k) {
        const point q = sorted_point(k);
        const index_t ik = order_[static_cast<std::size_t>(k)];
        for (int r = 0; r < nr; ++r)
          for (index_t m = std::max(be[2 * r], k + 1); m < be[2 * r + 1]; ++m) {
            const point p = sorted_point(m);
            const real r2 = squared_distance<Dim>(q, p);
            if (r2 < cut(k, m)) {
              const index_t im = order_[static_cast<std::size_t>(m)];
              if (ik < im)
                f(acc, ik, im, point(q - p), r2);
              else
                f(acc, im, ik, point(p - q), r2);
            }
          }
      }
    });
    part[static_cast<std::size_t>(blk)] = std::move(acc);
  }
  T total = std::move(init);
  for (auto& b : part) total = combine(std::move(total), b);
  return total;
}

}  // namespace awj::neighbour
