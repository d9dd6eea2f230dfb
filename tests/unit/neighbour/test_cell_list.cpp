// Property tests of the cell list against the O(N^2) reference (BruteForce): the neighbour sets
// must be identical (not merely close), on random, clustered, degenerate and adversarial sets.
#include <doctest/doctest.h>

#include <algorithm>
#include <awj/neighbour/brute_force.hpp>
#include <awj/neighbour/cell_list.hpp>
#include <random>
#include <set>
#include <tuple>
#include <type_traits>
#include <vector>
#ifdef _OPENMP
#include <omp.h>
#endif

using namespace awj;
using namespace awj::neighbour;

namespace {

template <int Dim>
using pts = std::vector<vec<Dim>>;

template <int Dim>
pts<Dim> random_box(std::size_t n, real lo, real hi, unsigned seed) {
  std::mt19937_64 g(seed);
  std::uniform_real_distribution<real> u(lo, hi);
  pts<Dim> p(n);
  for (auto& v : p)
    for (int d = 0; d < Dim; ++d) v[d] = u(g);
  return p;
}

template <int Dim>
pts<Dim> clustered(std::size_t n, unsigned seed) {
  std::mt19937_64 g(seed);
  std::uniform_real_distribution<real> u(-5, 5);
  std::normal_distribution<real> nd(0, 0.05);
  pts<Dim> centres(4);
  for (auto& c : centres)
    for (int d = 0; d < Dim; ++d) c[d] = u(g);
  pts<Dim> p(n);
  for (std::size_t i = 0; i < n; ++i)
    for (int d = 0; d < Dim; ++d) p[i][d] = centres[i % 4][d] + nd(g);
  return p;
}

// Lists as sorted sets, for comparison.
std::vector<std::vector<index_t>> as_sets(const CSR& c) {
  std::vector<std::vector<index_t>> s(static_cast<std::size_t>(c.size()));
  for (index_t i = 0; i < c.size(); ++i) {
    auto l = c.of(i);
    s[static_cast<std::size_t>(i)].assign(l.begin(), l.end());
    std::sort(s[static_cast<std::size_t>(i)].begin(), s[static_cast<std::size_t>(i)].end());
  }
  return s;
}

template <class Search, int Dim>
std::set<std::pair<index_t, index_t>> pair_set(const Search& s, real r, const pts<Dim>& x) {
  std::set<std::pair<index_t, index_t>> out;
  s.for_each_pair(r, [&](index_t i, index_t j, const vec<Dim>& d, real r2) {
    CHECK(i < j);
    CHECK(out.insert({i, j}).second);  // each pair once
    // The pair's data are x_i - x_j and its squared norm.
    CHECK(d == vec<Dim>(x[static_cast<std::size_t>(i)] - x[static_cast<std::size_t>(j)]));
    CHECK(r2 == squared_distance<Dim>(x[static_cast<std::size_t>(i)], x[static_cast<std::size_t>(j)]));
  });
  return out;
}

// The pairs of the parallel half-pair reduction, gathered per block and concatenated in block
// order; each pair must come once, with i < j and its own separation.
template <int Dim>
std::set<std::pair<index_t, index_t>> reduced_pair_set(const CellList<Dim>& s, real r, const pts<Dim>& x) {
  using list = std::vector<std::pair<index_t, index_t>>;
  const list all = s.reduce_pairs(
      r, list{},
      [&](list& acc, index_t i, index_t j, const vec<Dim>& d, real r2) {
        CHECK(i < j);
        CHECK(d == vec<Dim>(x[static_cast<std::size_t>(i)] - x[static_cast<std::size_t>(j)]));
        CHECK(r2 == squared_distance<Dim>(x[static_cast<std::size_t>(i)], x[static_cast<std::size_t>(j)]));
        acc.push_back({i, j});
      },
      [](list a, const list& b) {
        a.insert(a.end(), b.begin(), b.end());
        return a;
      });
  std::set<std::pair<index_t, index_t>> out(all.begin(), all.end());
  CHECK(out.size() == all.size());  // each pair once
  return out;
}

// The 32-bit lists hold the same entries as the 64-bit ones, in the same order.
template <class Search>
void check_csr32_equals(const Search& s, real r, const CSR& ref) {
  CSR32 l;
  s.neighbour_lists(r, l);
  CHECK(l.offsets == ref.offsets);
  REQUIRE(l.indices.size() == ref.indices.size());
  CHECK(std::equal(l.indices.begin(), l.indices.end(), ref.indices.begin(),
                   [](std::int32_t a, index_t b) { return static_cast<index_t>(a) == b; }));
}

template <class Search, int Dim>
std::vector<index_t> point_query(const Search& s, const vec<Dim>& q, real r) {
  std::vector<index_t> out;
  s.for_each_neighbour_of_point(q, r, [&](index_t j, const vec<Dim>&, real) { out.push_back(j); });
  std::sort(out.begin(), out.end());
  return out;
}

// Compare every query of a CellList with the brute force on the set x; returns the number of
// (directed) neighbours found, so that callers can check the test was not vacuous.
template <int Dim>
index_t compare(const pts<Dim>& x, real cell, real r, grid_options opt = {}, unsigned seed = 1) {
  BruteForce<Dim> bf;
  bf.build(x, cell);
  CellList<Dim> cl(opt);
  cl.build(x, cell);
  REQUIRE(cl.size() == static_cast<index_t>(x.size()));
  CSR a, b, c;
  bf.neighbour_lists(r, a);
  cl.neighbour_lists(r, b);
  REQUIRE(b.size() == a.size());
  CHECK(as_sets(a) == as_sets(b));
  // The portable path (no AVX-512 kernels) gives the very same lists.
  opt.use_simd = !opt.use_simd;
  CellList<Dim> cl2(opt);
  cl2.build(x, cell);
  cl2.neighbour_lists(r, c);
  CHECK(c.offsets == b.offsets);
  CHECK(c.indices == b.indices);
  check_csr32_equals(cl, r, b);   // AVX-512 32-bit fill (or the portable path without AVX-512)
  check_csr32_equals(cl2, r, b);  // the other path
  const auto ref_pairs = pair_set(bf, r, x);
  CHECK(ref_pairs == pair_set(cl, r, x));
  CHECK(ref_pairs == reduced_pair_set(cl, r, x));
  // Query points: the particles themselves, random points in and beyond the box.
  std::mt19937_64 g(seed);
  real lo = 0, hi = 1;
  if (!x.empty()) {
    lo = x[0].minCoeff(), hi = x[0].maxCoeff();
    for (auto& p : x) lo = std::min(lo, p.minCoeff()), hi = std::max(hi, p.maxCoeff());
  }
  std::uniform_real_distribution<real> u(lo - 2 * r, hi + 2 * r);
  for (int t = 0; t < 60; ++t) {
    vec<Dim> q;
    if (t < 20 && !x.empty())
      q = x[static_cast<std::size_t>(g() % x.size())];
    else
      for (int d = 0; d < Dim; ++d) q[d] = u(g);
    CHECK(point_query(bf, q, r) == point_query(cl, q, r));
  }
  return a.total();
}

}  // namespace

TEST_CASE("neighbour: cell list equals brute force on random 3D sets (dense and sparse grids)") {
  for (auto layout : {grid_layout::automatic, grid_layout::dense, grid_layout::sparse}) {
    grid_options opt;
    opt.layout = layout;
    const auto x = random_box<3>(1500, -1.0, 1.0, 7);
    CHECK(compare<3>(x, 0.2, 0.2, opt) > 5000);  // ~ 1500 * 6.3 expected
    CHECK(compare<3>(x, 0.2, 0.13, opt) > 1000);  // radius below the cell size
    for (int sub : {1, 2, 7}) {
      opt.x_subdivision = sub;
      CHECK(compare<3>(x, 0.15, 0.15, opt) > 1000);
    }
  }
}

TEST_CASE("neighbour: cell list equals brute force on random 2D sets") {
  const auto x = random_box<2>(2000, 0.0, 3.0, 11);
  CHECK(compare<2>(x, 0.1, 0.1) > 5000);
  grid_options opt;
  opt.layout = grid_layout::sparse;
  CHECK(compare<2>(x, 0.1, 0.07, opt) > 2000);
}

TEST_CASE("neighbour: cell list equals brute force on clustered sets, all in one cell, coincident points") {
  CHECK(compare<3>(clustered<3>(1200, 3), 0.08, 0.08) > 10000);
  CHECK(compare<2>(clustered<2>(800, 5), 0.05, 0.05) > 10000);
  // All particles in one cell (box much smaller than a cell).
  CHECK(compare<3>(random_box<3>(300, 0.0, 0.01, 9), 1.0, 1.0) == 300 * 299);
  // Coincident particles: all neighbours of each other (distance 0 < radius).
  pts<3> same(50, vec3(0.3, -0.2, 1.0));
  CHECK(compare<3>(same, 0.1, 0.1) == 50 * 49);
  // All on a line (degenerate box: zero extent on two axes).
  pts<3> line;
  for (int i = 0; i < 400; ++i) line.push_back(vec3(0.01 * i, 2.0, -3.0));
  CHECK(compare<3>(line, 0.035, 0.035) == 2 * (399 + 398 + 397));
}

TEST_CASE("neighbour: empty set and one particle") {
  CHECK(compare<3>(pts<3>{}, 0.1, 0.1) == 0);
  CHECK(compare<3>(pts<3>{vec3(1, 2, 3)}, 0.1, 0.1) == 0);
  CellList<3> cl;
  cl.build(pts<3>{}, 0.1);
  CSR out;
  cl.neighbour_lists(0.1, out);
  CHECK(out.size() == 0);
  CHECK(out.total() == 0);
}

TEST_CASE("neighbour: boundary is open: pairs exactly at the radius and on cell faces are excluded") {
  // Integer lattice with spacing 1 and cell size = radius = 1: every lattice neighbour lies
  // exactly at the radius (excluded), and every particle lies exactly on cell faces. The
  // distances are exact in floating point, so the open boundary is tested exactly.
  pts<3> lat;
  for (int i = -3; i < 3; ++i)
    for (int j = -3; j < 3; ++j)
      for (int k = -3; k < 3; ++k) lat.push_back(vec3(i, j, k));
  CHECK(compare<3>(lat, 1.0, 1.0) == 0);
  // Slightly larger radius: the 6 face neighbours come in (interior points have 6).
  const index_t n6 = compare<3>(lat, 1.5, 1.0 + 1e-12);
  CHECK(n6 == 2 * 3 * 6 * 6 * 5);  // 3 axes x 36 lines x 5 bonds, both directions
  // Off-axis pairs at exactly the radius (3-4-5 triangles): the origin is exactly 5 from the
  // other three, which are more than 5 from each other.
  pts<2> tri{vec2(0, 0), vec2(3, 4), vec2(-4, 3), vec2(0, -5)};
  CHECK(compare<2>(tri, 6.0, 5.0) == 0);
  CHECK(compare<2>(tri, 6.0, std::nextafter(5.0, 6.0)) == 2 * 3);  // one ulp above: the 3 pairs with the origin
}

TEST_CASE("neighbour: particles exactly on the internal cell faces, and one ulp either side") {
  // The grid's own cells are a hair wider than cell_size; place particles on its faces (as
  // computed in floating point) and one ulp either side, plus a partner at the radius-ish
  // distances across each face, so that cell assignment rounding is exercised.
  const real cell = 0.1;
  std::vector<vec3> seed{vec3(-1, -1, -1), vec3(2, 2, 2)};  // fix the bounding box (all others inside)
  CellList<3> probe;
  probe.build(seed, cell);
  const auto o = probe.grid_origin();
  const auto h = probe.cell_widths();
  pts<3> x = seed;
  std::mt19937_64 g(3);
  std::uniform_int_distribution<int> ci(12, 40);
  std::uniform_real_distribution<real> u(0, 1);
  for (int t = 0; t < 600; ++t) {
    vec3 p;
    for (int d = 0; d < 3; ++d) p[d] = o[static_cast<std::size_t>(d)] + ci(g) * h[static_cast<std::size_t>(d)];
    const int axis = t % 3;
    const int shift = t % 5 - 2;  // -2 .. 2 ulps off the face on one axis
    for (int k = 0; k < std::abs(shift); ++k) p[axis] = std::nextafter(p[axis], shift > 0 ? 2.0 : -2.0);
    x.push_back(p);
    vec3 q = p;  // a partner across the face at a random distance up to ~ the radius
    q[axis] -= u(g) * cell;
    x.push_back(q);
  }
  CellList<3> same;
  same.build(x, cell);
  REQUIRE(same.grid_origin() == o);  // the faces are those of the grid actually used
  CHECK(compare<3>(x, cell, cell) > 300);
  grid_options opt;
  opt.layout = grid_layout::sparse;
  CHECK(compare<3>(x, cell, cell, opt) > 300);
}

TEST_CASE("neighbour: negative coordinates and far-from-origin sets") {
  CHECK(compare<3>(random_box<3>(1000, -7.0, -5.0, 21), 0.3, 0.3) > 5000);
  CHECK(compare<3>(random_box<3>(1000, 1e5, 1e5 + 2.0, 22), 0.3, 0.3) > 5000);
}

TEST_CASE("neighbour: very elongated domains use a sparse grid with memory ~ particles") {
  // A thin jet: 2000 particles along 100 m of x, 0.01 m wide, radius 1 mm: the dense box grid
  // would have ~ 1e5 x 10 x 10 x 4 cells; the automatic layout must choose the sparse one.
  std::mt19937_64 g(5);
  std::uniform_real_distribution<real> ux(0, 100), uy(0, 0.01);
  pts<3> jet(2000);
  for (auto& p : jet) p = vec3(ux(g), uy(g), uy(g));
  for (int i = 0; i < 500; ++i) jet.push_back(vec3(50 + 0.0005 * i, 0.005, 0.005));  // a dense line
  CellList<3> cl;
  cl.build(jet, 0.001);
  CHECK_FALSE(cl.dense());
  CHECK(cl.grid_bytes() < 200 * jet.size());
  CHECK(compare<3>(jet, 0.001, 0.001) > 900);
  // Elongated along the last axis (rows are short there).
  pts<3> zjet(1500);
  for (auto& p : zjet) p = vec3(uy(g), uy(g), ux(g));
  for (int i = 0; i < 500; ++i) zjet.push_back(vec3(0.005, 0.005, 50 + 0.0005 * i));
  CHECK(compare<3>(zjet, 0.001, 0.001) > 900);
}

TEST_CASE("neighbour: same lists with 1 and 2 threads, and cell order is a permutation") {
  const auto x = clustered<3>(20000, 13);
  CellList<3> a;
  CSR l1, l2;
#ifdef _OPENMP
  const int saved = omp_get_max_threads();
  omp_set_num_threads(1);
#endif
  a.build(x, 0.03);
  a.neighbour_lists(0.03, l1);
  const std::vector<index_t> o1(a.cell_order().begin(), a.cell_order().end());
#ifdef _OPENMP
  omp_set_num_threads(2);
#endif
  CellList<3> b;
  b.build(x, 0.03);
  b.neighbour_lists(0.03, l2);
#ifdef _OPENMP
  omp_set_num_threads(saved);
#endif
  CHECK(l1.total() > 100000);
  CHECK(l1.offsets == l2.offsets);
  CHECK(l1.indices == l2.indices);  // identical, not only as sets
  CHECK(std::equal(o1.begin(), o1.end(), b.cell_order().begin(), b.cell_order().end()));
  // The parallel pair reduction: a floating-point sum over ~1e5 pairs, whose value would change
  // with the summation order, is bit-identical with 1 and 2 threads (fixed blocks, combined in
  // block order), and the pair count is half the list total.
  struct acc_t {
    index_t pairs = 0;
    real sum_r2 = 0;
  };
  auto add = [](acc_t& s, index_t, index_t, const vec3&, real r2) {
    ++s.pairs;
    s.sum_r2 += r2;
  };
  auto merge = [](acc_t s, const acc_t& t) {
    s.pairs += t.pairs;
    s.sum_r2 += t.sum_r2;
    return s;
  };
  acc_t s1{}, s2{};
#ifdef _OPENMP
  omp_set_num_threads(1);
#endif
  s1 = a.reduce_pairs(0.03, acc_t{}, add, merge);
#ifdef _OPENMP
  omp_set_num_threads(2);
#endif
  s2 = b.reduce_pairs(0.03, acc_t{}, add, merge);
#ifdef _OPENMP
  omp_set_num_threads(saved);
#endif
  CHECK(2 * s1.pairs == l1.total());
  CHECK(s1.pairs == s2.pairs);
  CHECK(s1.sum_r2 == s2.sum_r2);
  std::vector<index_t> s = o1;
  std::sort(s.begin(), s.end());
  for (index_t i = 0; i < static_cast<index_t>(s.size()); ++i) REQUIRE(s[static_cast<std::size_t>(i)] == i);
}

TEST_CASE("neighbour: half lists hold each pair of the full lists once - in the list of the point first in cell order - and pairs span neighbouring layers") {
  // Random 3D and 2D sets, clustered sets and coincident points, dense and sparse grids, both
  // paths (AVX-512 where the CPU has it, and the portable one), 64- and 32-bit lists: the half
  // lists must be exactly the full lists cut to the later partner in cell order (same order of
  // neighbours), and the layers across the last axis must put the two points of every pair in
  // the same layer or in neighbouring ones (the race-free colouring of SPH's pair loops).
  auto check = [](const auto& x, real radius, grid_options opt) {
    constexpr int D = std::remove_cvref_t<decltype(x[0])>::RowsAtCompileTime;
    for (bool simd : {true, false}) {
      opt.use_simd = simd;
      CellList<D> c(opt);
      c.build(x, radius);
      CSR full, half;
      CSR32 half32;
      c.neighbour_lists(radius, full);
      c.half_neighbour_lists(radius, half);
      c.half_neighbour_lists(radius, half32);
      const index_t n = static_cast<index_t>(x.size());
      std::vector<index_t> pos(static_cast<std::size_t>(n));
      for (index_t k = 0; k < n; ++k) pos[static_cast<std::size_t>(c.cell_order()[static_cast<std::size_t>(k)])] = k;
      REQUIRE(2 * half.total() == full.total());
      std::vector<index_t> layers;
      c.layer_starts(layers);
      REQUIRE(layers.size() == static_cast<std::size_t>(c.layer_count()) + 1);
      REQUIRE(layers.back() == n);
      auto layer_of = [&](index_t i) {
        const index_t k = pos[static_cast<std::size_t>(i)];
        return static_cast<index_t>(std::upper_bound(layers.begin(), layers.end(), k) - layers.begin()) - 1;
      };
      bool same = true, order = true, span = true;
      for (index_t i = 0; i < n; ++i) {
        std::vector<index_t> cut;
        for (index_t k = full.offsets[static_cast<std::size_t>(i)]; k < full.offsets[static_cast<std::size_t>(i) + 1]; ++k) {
          const index_t j = full.indices[static_cast<std::size_t>(k)];
          if (pos[static_cast<std::size_t>(j)] > pos[static_cast<std::size_t>(i)]) cut.push_back(j);
        }
        const auto b = half.offsets[static_cast<std::size_t>(i)], e = half.offsets[static_cast<std::size_t>(i) + 1];
        same = same && std::equal(cut.begin(), cut.end(), half.indices.begin() + b, half.indices.begin() + e) &&
               half32.offsets[static_cast<std::size_t>(i)] == b;
        for (index_t k = b; k < e; ++k) {
          const index_t j = half.indices[static_cast<std::size_t>(k)];
          order = order && half32.indices[static_cast<std::size_t>(k)] == j;
          const index_t d = layer_of(j) - layer_of(i);
          span = span && (d == 0 || d == 1);
        }
      }
      CHECK(same);
      CHECK(order);
      CHECK(span);
      CHECK(half.total() > 0);
    }
  };
  for (auto layout : {grid_layout::dense, grid_layout::sparse}) {
    grid_options opt;
    opt.layout = layout;
    check(random_box<3>(3000, -1.0, 1.0, 5), 0.2, opt);
    check(random_box<2>(2000, 0.0, 3.0, 6), 0.15, opt);
    check(clustered<3>(3000, 8), 0.05, opt);
    pts<3> same_point(40, vec3(0.1, 0.2, 0.3));  // coincident points: every pair, once
    check(same_point, 0.1, opt);
  }
}

TEST_CASE("neighbour: errors name the particle or the parameter") {
  pts<3> x = random_box<3>(100, 0.0, 1.0, 1);
  x[42][1] = std::numeric_limits<real>::quiet_NaN();
  CellList<3> cl;
  CHECK_THROWS_WITH_AS(cl.build(x, 0.1), doctest::Contains("position of particle 42"), awj::invalid_argument);
  x[42][1] = 0.5;
  x[17][0] = std::numeric_limits<real>::infinity();
  CHECK_THROWS_WITH_AS(cl.build(x, 0.1), doctest::Contains("particle 17"), awj::invalid_argument);
  x[17][0] = 0.5;
  CHECK_THROWS_AS(cl.build(x, 0.0), awj::invalid_argument);
  CHECK_THROWS_AS(cl.build(x, -1.0), awj::invalid_argument);
  cl.build(x, 0.1);
  CSR out;
  CHECK_THROWS_WITH_AS(cl.neighbour_lists(0.2, out), doctest::Contains("neighbour search radius"), awj::invalid_argument);
  CHECK_THROWS_AS(cl.neighbour_lists(0.0, out), awj::invalid_argument);
  CHECK_THROWS_AS(cl.neighbour_lists(-0.1, out), awj::invalid_argument);
  CHECK_THROWS_AS(cl.for_each_pair(std::numeric_limits<real>::quiet_NaN(), [](auto...) {}), awj::invalid_argument);
  CHECK_THROWS_AS(cl.for_each_neighbour_of_point(vec3(0, std::numeric_limits<real>::infinity(), 0), 0.1, [](auto...) {}),
                  awj::invalid_argument);
  // A dense grid over the memory budget is an error when dense is forced ...
  grid_options opt;
  opt.layout = grid_layout::dense;
  opt.memory_budget_bytes = 1 << 20;
  CellList<3> d(opt);
  CHECK_THROWS_WITH_AS(d.build(x, 0.001), doctest::Contains("memory"), awj::invalid_argument);
  // ... and falls back to the sparse grid under automatic.
  opt.layout = grid_layout::automatic;
  CellList<3> a(opt);
  a.build(x, 0.001);
  CHECK_FALSE(a.dense());
  CHECK_THROWS_AS(CellList<3>(grid_options{grid_layout::automatic, 1000, 0, 8}), awj::invalid_argument);
}
