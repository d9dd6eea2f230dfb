// awj/coupling/fem_surface.hpp: the live exterior surface of an FEM body indexed for sphere
// queries (DEM grains in coupling/dem_fem_contact.hpp): the faces of the elements not eroded as
// quadrilaterals split along n0-n2, a uniform grid of their current bounding boxes, and the
// touches of a sphere with the feature rule and smooth-angle merge described in
// coupling/dem_fem_contact.hpp.
#pragma once
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <tuple>
#include <vector>

#include "../core/errors.hpp"
#include "../core/types.hpp"
#include "../fem/mesh.hpp"
#include "../geometry/closest_point.hpp"

namespace awj::coupling {

/// The live exterior surface of an FEM body indexed for sphere queries: its faces as quads
/// (two triangles each), a uniform grid of their bounding boxes at the current node positions,
/// and the touches of a sphere by the feature rule of coupling/dem_fem_contact.hpp.
class FemSurfaceIndex {
 public:
  struct quad {
    std::array<index_t, 4> n;
    index_t element;
    int local;
    int region;
  };
  /// One touch of a sphere: its feature (kind 0 face interior, 1 edge, 2 vertex; a, b as in
  /// DemFemContact::contact_entry), quad, contact point, nodal weights, unit normal, overlap.
  struct touch {
    std::uint8_t kind = 0;
    index_t a = 0, b = 0;
    int quad = 0;
    vec3 q = vec3::Zero();                     // contact point
    std::array<real, 4> w{};                   // weights of the quad's nodes at q
    vec3 normal = vec3::Zero();
    real overlap = 0;
  };

  /// Takes the body's current surface (a no-op while it has not changed); element_region: one
  /// region per element for the records, or empty.
  template <class FEM>
  void refresh(FEM& fem, const std::vector<int>& element_region) {
    const auto& faces = fem.surface_faces();
    if (fem.surface_generation() == surface_gen_ && quads_.size() == faces.size()) return;
    surface_gen_ = fem.surface_generation();
    if (!element_region.empty() && static_cast<index_t>(element_region.size()) != fem.element_count())
      throw invalid_argument("element_region size", static_cast<index_t>(element_region.size()),
                             std::to_string(fem.element_count()) + " (one region per FEM element) or 0");
    quads_.clear();
    min_node_mass_ = std::numeric_limits<real>::infinity();
    const auto& mass = fem.nodal_masses();
    for (const auto& f : faces) {
      int local = -1;
      const auto& c = fem.conn(f.element);
      for (int k = 0; k < 6 && local < 0; ++k) {
        bool same = true;
        for (int j = 0; j < 4; ++j) same = same && c[static_cast<std::size_t>(fem::hex_faces[k][j])] == f.n[j];
        if (same) local = k;
      }
      const int region = element_region.empty() ? -1 : element_region[static_cast<std::size_t>(f.element)];
      quads_.push_back({f.n, f.element, local, region});
      for (index_t i : f.n) min_node_mass_ = std::min(min_node_mass_, mass[static_cast<std::size_t>(i)]);
    }
    stamp_.assign(quads_.size(), -1);
  }

  /// Indexes the faces at the body's current node positions for spheres of radius up to reach.
  template <class FEM>
  void build(const FEM& fem, real reach) {
    const auto& x = fem.positions();
    const std::size_t nq = quads_.size();
    box_lo_.resize(nq);
    box_hi_.resize(nq);
    vec3 lo = vec3::Constant(std::numeric_limits<real>::infinity()), hi = -lo;
    real size_sum = 0;
    for (std::size_t f = 0; f < nq; ++f) {
      vec3 a = x[static_cast<std::size_t>(quads_[f].n[0])], b = a;
      for (int j = 1; j < 4; ++j) {
        a = a.cwiseMin(x[static_cast<std::size_t>(quads_[f].n[j])]);
        b = b.cwiseMax(x[static_cast<std::size_t>(quads_[f].n[j])]);
      }
      box_lo_[f] = a;
      box_hi_[f] = b;
      lo = lo.cwiseMin(a);
      hi = hi.cwiseMax(b);
      size_sum += (b - a).maxCoeff();
    }
    const real mean_size = nq ? size_sum / static_cast<real>(nq) : 0;
    cell_ = std::max({2 * reach, mean_size, 1e-12});
    // at most about 2^21 cells: a body much larger than its faces gets coarser cells
    for (;;) {
      for (int a = 0; a < 3; ++a) dims_[a] = std::max<index_t>(1, static_cast<index_t>(std::floor((hi[a] - lo[a]) / cell_)) + 1);
      if (dims_[0] * dims_[1] * dims_[2] <= (index_t(1) << 21)) break;
      cell_ *= 1.5;
    }
    grid_lo_ = lo;
    const std::size_t ncell = static_cast<std::size_t>(dims_[0] * dims_[1] * dims_[2]);
    cell_start_.assign(ncell + 1, 0);
    auto cells_of = [&](std::size_t f, auto&& fn) {
      std::array<index_t, 3> c0, c1;
      for (int a = 0; a < 3; ++a) {
        c0[a] = cell_index(box_lo_[f][a], a);
        c1[a] = cell_index(box_hi_[f][a], a);
      }
      for (index_t k = c0[2]; k <= c1[2]; ++k)
        for (index_t j = c0[1]; j <= c1[1]; ++j)
          for (index_t i = c0[0]; i <= c1[0]; ++i) fn(static_cast<std::size_t>((k * dims_[1] + j) * dims_[0] + i));
    };
    for (std::size_t f = 0; f < nq; ++f) cells_of(f, [&](std::size_t c) { ++cell_start_[c + 1]; });
    for (std::size_t c = 0; c < ncell; ++c) cell_start_[c + 1] += cell_start_[c];
    cell_faces_.resize(static_cast<std::size_t>(cell_start_[ncell]));
    fill_.assign(cell_start_.begin(), cell_start_.end() - 1);
    for (std::size_t f = 0; f < nq; ++f) cells_of(f, [&](std::size_t c) { cell_faces_[static_cast<std::size_t>(fill_[c]++)] = static_cast<int>(f); });
  }
  void invalidate() noexcept { surface_gen_ = std::numeric_limits<std::uint64_t>::max(); }
  bool empty() const noexcept { return quads_.empty(); }
  const quad& face(int f) const { return quads_[static_cast<std::size_t>(f)]; }
  /// The lightest node of the surface (kg).
  real min_node_mass_kg() const noexcept { return min_node_mass_; }
  /// Whether a sphere at p of radius R can touch anything indexed.
  bool near(const vec3& p, real R) const noexcept {
    const vec3 hi = grid_lo_ + cell_ * vec3(real(dims_[0]), real(dims_[1]), real(dims_[2]));
    return !((p.array() + R < grid_lo_.array()).any() || (p.array() - R > hi.array()).any());
  }

 private:
  index_t cell_index(real v, int a) const {
    const index_t c = static_cast<index_t>(std::floor((v - grid_lo_[a]) / cell_));
    return std::clamp<index_t>(c, 0, dims_[a] - 1);
  }

  // Closest point of quad f to p: point, feature and nodal weights.
  template <class X>
  bool closest(const X& x, int f, const vec3& p, real R, touch& out) const {
    const auto& qd = quads_[static_cast<std::size_t>(f)];
    const vec3 &x0 = x[static_cast<std::size_t>(qd.n[0])], &x1 = x[static_cast<std::size_t>(qd.n[1])],
               &x2 = x[static_cast<std::size_t>(qd.n[2])], &x3 = x[static_cast<std::size_t>(qd.n[3])];
    const auto r0 = geometry::closest_point_on_triangle(p, x0, x1, x2);
    const auto r1 = geometry::closest_point_on_triangle(p, x0, x2, x3);
    const real d0 = (p - r0.point).squaredNorm(), d1 = (p - r1.point).squaredNorm();
    const bool first = d0 <= d1;
    const auto& r = first ? r0 : r1;
    const real d2 = first ? d0 : d1;
    // triangle (a, b, c) = (n0, n1, n2) or (n0, n2, n3), as quad-local node numbers
    const std::array<int, 3> t = first ? std::array<int, 3>{0, 1, 2} : std::array<int, 3>{0, 2, 3};
    const vec3& A = x0;
    const vec3& B = first ? x1 : x2;
    const vec3& C = first ? x2 : x3;
    const vec3 tn = (B - A).cross(C - A);  // outward (hex_faces order)
    const real tn2 = tn.squaredNorm();
    if (!(tn2 > 0)) return false;  // degenerate triangle
    // barycentric weights of q in (A, B, C) (Ericson 2005, sec. 3.4)
    const vec3 v0 = B - A, v1 = C - A, v2 = r.point - A;
    const real d00 = v0.dot(v0), d01 = v0.dot(v1), d11 = v1.dot(v1), d20 = v2.dot(v0), d21 = v2.dot(v1);
    const real den = d00 * d11 - d01 * d01;
    real wb = (d11 * d20 - d01 * d21) / den, wc = (d00 * d21 - d01 * d20) / den;
    wb = std::clamp<real>(wb, 0, 1);
    wc = std::clamp<real>(wc, 0, 1 - wb);
    out.w = {0, 0, 0, 0};
    out.w[static_cast<std::size_t>(t[0])] = 1 - wb - wc;
    out.w[static_cast<std::size_t>(t[1])] = wb;
    out.w[static_cast<std::size_t>(t[2])] = wc;
    out.quad = f;
    out.q = r.point;
    using geometry::feature;
    // the quad's feature: the diagonal (n0-n2) is interior
    auto edge = [&](int i, int j) {
      out.kind = 1;
      out.a = std::min(qd.n[static_cast<std::size_t>(i)], qd.n[static_cast<std::size_t>(j)]);
      out.b = std::max(qd.n[static_cast<std::size_t>(i)], qd.n[static_cast<std::size_t>(j)]);
    };
    auto vertex = [&](int i) {
      out.kind = 2;
      out.a = qd.n[static_cast<std::size_t>(i)];
      out.b = 0;
    };
    switch (r.where) {
      case feature::face: out.kind = 0; break;
      case feature::edge_ab: if (first) edge(0, 1); else out.kind = 0; break;  // (n0, n2) is the diagonal
      case feature::edge_bc: if (first) edge(1, 2); else edge(2, 3); break;
      case feature::edge_ca: if (first) out.kind = 0; else edge(3, 0); break;  // (n2, n0) is the diagonal
      case feature::vertex_a: vertex(0); break;
      case feature::vertex_b: vertex(t[1]); break;
      case feature::vertex_c: vertex(t[2]); break;
    }
    if (out.kind == 0) {
      out.a = 6 * qd.element + qd.local;
      out.b = 0;
    }
    const real dist = std::sqrt(d2);
    const vec3 unit_n = tn / std::sqrt(tn2);
    const real side = (p - r.point).dot(unit_n);
    if (out.kind == 0 && side < 0) {
      // the centre is behind the face's plane, within R of it: it passed the surface (an overlap
      // above R, which the caller reports as an instability)
      if (dist >= R) return false;
      out.normal = unit_n;
      out.overlap = R + dist;
      return true;
    }
    if (dist >= R || !(dist > 0)) {
      if (dist > 0 || out.kind != 0) return false;
      out.normal = unit_n;  // centre exactly on the face
      out.overlap = R;
      return true;
    }
    out.normal = (p - r.point) / dist;
    out.overlap = R - dist;
    return true;
  }

  bool face_has_node(int f, index_t node) const {
    const auto& n = quads_[static_cast<std::size_t>(f)].n;
    return n[0] == node || n[1] == node || n[2] == node || n[3] == node;
  }
 public:
  /// The touches of a sphere at p of radius R (the header's rule: every face interior, each edge
  /// and vertex once where no counted face (or edge) contains it, then the deepest first and a
  /// touch within the smooth angle of a kept one dropped; cos_smooth = cos of that angle, 2 keeps
  /// every one) into out (cleared).
  template <class X>
  void touches(const X& x, const vec3& p, real R, real cos_smooth, std::vector<touch>& out) {
    out.clear();
    // touch faces of the cells the grain's box overlaps
    cand_.clear();
    const std::int64_t gi = ++query_;
    std::array<index_t, 3> c0, c1;
    for (int a = 0; a < 3; ++a) {
      c0[a] = cell_index(p[a] - R, a);
      c1[a] = cell_index(p[a] + R, a);
    }
    for (index_t k = c0[2]; k <= c1[2]; ++k)
      for (index_t j = c0[1]; j <= c1[1]; ++j)
        for (index_t ii = c0[0]; ii <= c1[0]; ++ii) {
          const std::size_t c = static_cast<std::size_t>((k * dims_[1] + j) * dims_[0] + ii);
          for (index_t s = cell_start_[c]; s < cell_start_[c + 1]; ++s) {
            const int f = cell_faces_[static_cast<std::size_t>(s)];
            if (stamp_[static_cast<std::size_t>(f)] == gi) continue;
            stamp_[static_cast<std::size_t>(f)] = gi;
            if ((p.array() + R < box_lo_[static_cast<std::size_t>(f)].array()).any() ||
                (p.array() - R > box_hi_[static_cast<std::size_t>(f)].array()).any())
              continue;
            touch cd;
            if (closest(x, f, p, R, cd)) cand_.push_back(cd);
          }
        }
    if (cand_.empty()) return;
    // the feature rule (header): faces, then edges no counted face contains, then vertices no
    // counted face or edge contains; each edge and vertex once
    std::sort(cand_.begin(), cand_.end(), [](const touch& a, const touch& b) {
      return std::tie(a.kind, a.a, a.b, a.quad) < std::tie(b.kind, b.a, b.b, b.quad);
    });
    out.clear();
    for (std::size_t k = 0; k < cand_.size(); ++k) {
      const touch& c = cand_[k];
      if (k > 0 && c.kind != 0 && cand_[k - 1].kind == c.kind && cand_[k - 1].a == c.a && cand_[k - 1].b == c.b) continue;
      bool covered = false;
      if (c.kind >= 1)
        for (const touch& o : out) {
          if (o.kind == 0) covered = covered || (c.kind == 1 ? face_has_node(o.quad, c.a) && face_has_node(o.quad, c.b) : face_has_node(o.quad, c.a));
          else if (o.kind == 1 && c.kind == 2) covered = covered || o.a == c.a || o.b == c.a;
        }
      if (!covered) out.push_back(c);
    }
    // deepest first; a touch nearly parallel to a deeper kept one is the same curved surface
    std::sort(out.begin(), out.end(), [](const touch& a, const touch& b) {
      return a.overlap != b.overlap ? a.overlap > b.overlap : std::tie(a.kind, a.a, a.b) < std::tie(b.kind, b.a, b.b);
    });
    std::size_t kept = 0;
    for (std::size_t k = 0; k < out.size(); ++k) {
      bool same = false;
      for (std::size_t j = 0; j < kept && !same; ++j) same = out[j].normal.dot(out[k].normal) > cos_smooth;
      if (!same) out[kept++] = out[k];
    }
    out.resize(kept);
  }

 private:
  std::vector<quad> quads_;
  std::uint64_t surface_gen_ = std::numeric_limits<std::uint64_t>::max();
  real min_node_mass_ = std::numeric_limits<real>::infinity();
  std::vector<vec3> box_lo_, box_hi_;
  vec3 grid_lo_ = vec3::Zero();
  real cell_ = 1;
  std::array<index_t, 3> dims_{1, 1, 1};
  std::vector<index_t> cell_start_, fill_;
  std::vector<int> cell_faces_;
  std::vector<std::int64_t> stamp_;
  std::int64_t query_ = 0;
  std::vector<touch> cand_;
};

}  // namespace awj::coupling
