// awj/neighbour/cell_list/build.hpp: CellList::build (the grid and the counting sort of the
// particles by cell key), the sparse grid's occupied rows and their hash table, and the Morton
// order.
//
// Build: each particle gets a linear cell key (row-major, x fastest); the particles are sorted by
// key with a stable, parallel counting sort (dense grid: one pass over the cells; sparse grid: an
// LSD radix sort of the 64-bit keys, 16-bit digits; counting_sort.hpp). The positions are copied
// in sorted order into structure-of-arrays buffers, so queries stream contiguous memory. Dense
// grid: an array of cell starts (memory ~ number of cells in the bounding box). Sparse grid: only
// occupied rows are stored, in an open-addressing hash table row key -> range (memory ~ N).
#pragma once

#include "../cell_list.hpp"

namespace awj::neighbour {

/// Index the points with cells of at least cell_size (every later query radius must be <=
/// cell_size). The span must stay valid until the next build. Throws awj::invalid_argument on a
/// non-finite position (naming the first such particle), a non-positive cell size, or a grid
/// over the memory budget. O(N) and parallel.
template <int Dim>
inline void CellList<Dim>::build(std::span<const point> x, real cell_size) {
  require_positive("cell_size", cell_size);
  x_ = x;
  cell_size_ = cell_size;
  const index_t n = static_cast<index_t>(x.size());
  // Non-finite positions (lowest index reported) and the bounding box, in one parallel pass.
  index_t bad = n;
  std::array<real, Dim> lo, hi;
  lo.fill(std::numeric_limits<real>::infinity());
  hi.fill(-std::numeric_limits<real>::infinity());
  {
    real* lop = lo.data();
    real* hip = hi.data();
#ifdef _OPENMP
#pragma omp parallel for reduction(min : bad) reduction(min : lop[:Dim]) reduction(max : hip[:Dim]) if (n > 20000)
#endif
    for (index_t i = 0; i < n; ++i) {
      const point& p = x[static_cast<std::size_t>(i)];
      if (!p.allFinite()) {
        bad = std::min(bad, i);
        continue;
      }
      for (int d = 0; d < Dim; ++d) {
        lop[d] = std::min(lop[d], p[d]);
        hip[d] = std::max(hip[d], p[d]);
      }
    }
  }
  if (bad < n)
    throw invalid_argument("position of particle " + std::to_string(bad), "non-finite", "finite coordinates");
  order_.resize(static_cast<std::size_t>(n));
  for (int d = 0; d < Dim; ++d) xs_[static_cast<std::size_t>(d)].resize(static_cast<std::size_t>(n));
  if (n == 0) {
    dense_ = true;
    ncell_.fill(1);
    cell_start_.assign(2, 0);
    rows_.clear();
    row_cells_.clear();
    return;
  }
  // Grid geometry. The coarse cell H is a hair wider than cell_size so that a window of
  // radius + rounding slack (tol_) around a cell never reaches beyond the next row of cells:
  // the neighbours of a particle are always in the 3 (3x3) rows around its own and within
  // x_subdivision fine cells along x.
  real maxabs = 0;
  for (int d = 0; d < Dim; ++d)
    maxabs = std::max({maxabs, std::abs(lo[static_cast<std::size_t>(d)]), std::abs(hi[static_cast<std::size_t>(d)])});
  // Rounding slack for the window computations: far below any physical length, far above the
  // rounding error of coordinate arithmetic at this magnitude.
  tol_ = 1e-9 * cell_size + 64 * std::numeric_limits<real>::epsilon() * (maxabs + cell_size);
  const real H = cell_size * (1 + 1e-6) + 2 * tol_;
  for (int d = 0; d < Dim; ++d) {
    lo_[static_cast<std::size_t>(d)] = lo[static_cast<std::size_t>(d)];
    const real h = d == 0 ? H / opt_.x_subdivision : H;
    h_[static_cast<std::size_t>(d)] = h;
    inv_h_[static_cast<std::size_t>(d)] = 1 / h;
    const real cells = std::floor((hi[static_cast<std::size_t>(d)] - lo[static_cast<std::size_t>(d)]) * inv_h_[static_cast<std::size_t>(d)]) + 1;
    if (!(cells < 2147483647.0))
      throw invalid_argument("cell_size", cell_size,
                             "large enough for < 2^31 cells along each axis (extent along axis " + std::to_string(d) +
                                 " is " + awj::detail::to_text(hi[static_cast<std::size_t>(d)] - lo[static_cast<std::size_t>(d)]) + " m)");
    ncell_[static_cast<std::size_t>(d)] = static_cast<std::int64_t>(cells);
  }
  long double total = 1;
  for (int d = 0; d < Dim; ++d) total *= static_cast<long double>(ncell_[static_cast<std::size_t>(d)]);
  if (!(total < 4.0e18L))
    throw invalid_argument("cell_size", cell_size, "large enough that the bounding box holds < 4e18 cells");
  const std::uint64_t ncells = static_cast<std::uint64_t>(total);

  // Dense or sparse.
  const int T = detail::thread_count();
  const long double dense_bytes = (static_cast<long double>(ncells) + 1) * sizeof(index_t) * (1 + T);
  const bool fits = dense_bytes <= static_cast<long double>(opt_.memory_budget_bytes);
  if (opt_.layout == grid_layout::dense && !fits)
    throw invalid_argument("dense grid memory (bytes)", awj::detail::to_text(static_cast<double>(dense_bytes)),
                           "<= grid_options.memory_budget_bytes = " + std::to_string(opt_.memory_budget_bytes) +
                               " (use grid_layout::sparse or a larger cell size)");
  const bool wasteful = static_cast<long double>(ncells) > opt_.dense_cells_per_particle * static_cast<long double>(n) + 65536.0L;
  dense_ = opt_.layout == grid_layout::dense || (opt_.layout == grid_layout::automatic && fits && !wasteful);

  // Cell keys.
  keys_.resize(static_cast<std::size_t>(n));
#ifdef _OPENMP
#pragma omp parallel for schedule(static) if (n > 20000)
#endif
  for (index_t i = 0; i < n; ++i) keys_[static_cast<std::size_t>(i)] = key_of(x[static_cast<std::size_t>(i)]);

  // Sort.
  tmp_.resize(static_cast<std::size_t>(n));
#ifdef _OPENMP
#pragma omp parallel for schedule(static) if (n > 20000)
#endif
  for (index_t i = 0; i < n; ++i) tmp_[static_cast<std::size_t>(i)] = i;
  if (dense_) {
    const std::uint64_t* kp = keys_.data();
    detail::counting_sort(std::span<const index_t>(tmp_), std::span<index_t>(order_), static_cast<std::size_t>(ncells),
                          [kp](index_t i) { return static_cast<std::size_t>(kp[i]); }, hist_, &cell_start_);
    rows_.clear();
    row_cells_.clear();
  } else {
    int bits = 0;
    while (bits < 64 && (ncells - 1) >> bits) ++bits;
    const int passes = std::max(1, (bits + 15) / 16);
    const std::uint64_t* kp = keys_.data();
    std::vector<index_t>* src = &tmp_;
    std::vector<index_t>* dst = &order_;
    for (int p = 0; p < passes; ++p) {
      const int shift = 16 * p;
      detail::counting_sort(std::span<const index_t>(*src), std::span<index_t>(*dst), 65536,
                            [kp, shift](index_t i) { return static_cast<std::size_t>((kp[i] >> shift) & 0xFFFFu); }, hist_,
                            nullptr);
      std::swap(src, dst);
    }
    if (src != &order_) order_.swap(*src);
    cell_start_.clear();
  }
  // Sorted structure-of-arrays copy of the positions (and, for the sparse grid, the cell x-index).
  if (!dense_) sorted_cx_.resize(static_cast<std::size_t>(n));
  sorted_key_.resize(static_cast<std::size_t>(n));
#ifdef _OPENMP
#pragma omp parallel for schedule(static) if (n > 20000)
#endif
  for (index_t k = 0; k < n; ++k) {
    const index_t i = order_[static_cast<std::size_t>(k)];
    const point& p = x[static_cast<std::size_t>(i)];
    for (int d = 0; d < Dim; ++d) xs_[static_cast<std::size_t>(d)][static_cast<std::size_t>(k)] = p[d];
    sorted_key_[static_cast<std::size_t>(k)] = keys_[static_cast<std::size_t>(i)];
    if (!dense_)
      sorted_cx_[static_cast<std::size_t>(k)] =
          static_cast<std::int32_t>(keys_[static_cast<std::size_t>(i)] % static_cast<std::uint64_t>(ncell_[0]));
  }
  if (!dense_) build_rows();
}

/// A Morton (Z-order) permutation of the particles: new_to_old[k] is the index (in the span
/// given to build) of the k-th particle when sorted by the Morton code of its cell of size
/// cell_size (ties in cell order). O(N): LSD radix sort, parallel. Use with SoA::permute (then
/// rebuild): neighbours in space become neighbours in memory along all axes, not only x.
template <int Dim>
inline void CellList<Dim>::morton_order(std::vector<index_t>& new_to_old) const {
  const index_t n = size();
  const int bits_per_axis = Dim == 3 ? 21 : 31;
  std::array<std::int64_t, Dim> coarse{};
  for (int d = 0; d < Dim; ++d) {
    coarse[static_cast<std::size_t>(d)] = d == 0 ? (ncell_[0] + opt_.x_subdivision - 1) / opt_.x_subdivision : ncell_[static_cast<std::size_t>(d)];
    if (n > 0 && coarse[static_cast<std::size_t>(d)] > (std::int64_t{1} << bits_per_axis))
      throw invalid_argument("cells along axis " + std::to_string(d) + " for a Morton order", coarse[static_cast<std::size_t>(d)],
                             "<= 2^" + std::to_string(bits_per_axis));
  }
  std::vector<std::uint64_t> code(static_cast<std::size_t>(n));
#ifdef _OPENMP
#pragma omp parallel for schedule(static) if (n > 20000)
#endif
  for (index_t k = 0; k < n; ++k) {
    const point p = sorted_point(k);
    std::uint64_t c = 0;
    for (int d = 0; d < Dim; ++d) {
      std::uint64_t v = static_cast<std::uint64_t>(cell_coord(d, p[d]));
      if (d == 0) v /= static_cast<std::uint64_t>(opt_.x_subdivision);
      c |= spread_bits(v) << d;
    }
    code[static_cast<std::size_t>(order_[static_cast<std::size_t>(k)])] = c;
  }
  std::uint64_t maxcode = 0;
  for (int d = 0; d < Dim; ++d) maxcode |= spread_bits(static_cast<std::uint64_t>(std::max<std::int64_t>(coarse[static_cast<std::size_t>(d)] - 1, 0))) << d;
  int bits = 0;
  while (bits < 64 && (maxcode >> bits)) ++bits;
  const int passes = std::max(1, (bits + 15) / 16);
  std::vector<index_t> a(order_.begin(), order_.end()), b(static_cast<std::size_t>(n)), hist;
  const std::uint64_t* cp = code.data();
  for (int pass = 0; pass < passes; ++pass) {
    const int shift = 16 * pass;
    detail::counting_sort(std::span<const index_t>(a), std::span<index_t>(b), 65536,
                          [cp, shift](index_t i) { return static_cast<std::size_t>((cp[i] >> shift) & 0xFFFFu); }, hist, nullptr);
    a.swap(b);
  }
  new_to_old.swap(a);
}

/// The sparse grid: the occupied rows of the sorted keys and their hash table.
template <int Dim>
inline void CellList<Dim>::build_rows() {
  rows_.clear();
  row_cells_.clear();
  const index_t n = size();
  const std::uint64_t nx = static_cast<std::uint64_t>(ncell_[0]);
  index_t k = 0;
  while (k < n) {
    const std::uint64_t r = keys_[static_cast<std::size_t>(order_[static_cast<std::size_t>(k)])] / nx;
    index_t e = k + 1;
    while (e < n && keys_[static_cast<std::size_t>(order_[static_cast<std::size_t>(e)])] / nx == r) ++e;
    row_entry re{r, k, e};
    re.cx0 = sorted_cx_[static_cast<std::size_t>(k)];
    re.cx1 = sorted_cx_[static_cast<std::size_t>(e - 1)];
    // A row whose occupied x-extent is short compared with its particles gets an array of cell
    // starts over that extent (O(1) windows); a row with far-apart particles keeps the binary
    // search. Either way the memory stays O(N): at most 8 entries per particle + 17 per row.
    if (re.cx1 - re.cx0 + 1 <= 8 * (e - k) + 16) {
      re.cells = static_cast<std::int64_t>(row_cells_.size());
      index_t q = k;
      for (std::int64_t c = re.cx0; c <= re.cx1 + 1; ++c) {
        while (q < e && sorted_cx_[static_cast<std::size_t>(q)] < c) ++q;
        row_cells_.push_back(q);
      }
    }
    rows_.push_back(re);
    k = e;
  }
  std::size_t cap = 16;
  while (cap < 2 * rows_.size()) cap *= 2;
  table_.assign(cap, -1);
  mask_ = cap - 1;
  for (std::size_t i = 0; i < rows_.size(); ++i) {
    std::size_t s = hash(rows_[i].row) & mask_;
    while (table_[s] >= 0) s = (s + 1) & mask_;
    table_[s] = static_cast<std::int64_t>(i);
  }
}

}  // namespace awj::neighbour
