// awj/coupling/dem_fem_contact.hpp: DEM grains against the live, eroding surface of an FEM body,
// two-way, with a DEM contact law; momentum conserving to round-off.
//
//   coupling::DemFemContact<dem::HertzMindlin> contact(dem::HertzMindlin(garnet, steel, e, mu));
//   awj::Simulation<awj::none, MyDEM, MyFEM, decltype(contact)> sim(none{}, dem, fem, contact);
//
// Surface. The exterior faces of the elements not eroded (fem::Solver::surface_faces()), each a
// quadrilateral split along its diagonal n0-n2 into two triangles. When an element erodes the
// solver rebuilds the surface; the faces it uncovers are surface for the next contact evaluation
// (the one that follows the step in which it eroded).
// Contact geometry, per grain (centre x, radius R): the closest point q on every face within R
// (a uniform grid of the faces' bounding boxes finds them), with the feature q lies on: the
// face's interior (its diagonal included), one of its four edges, or one of its vertices
// (geometry::closest_point_on_triangle, Ericson 2005, sec. 5.1.5). A contact with an edge or a
// vertex shared by several faces would otherwise be counted once per face, and on a flat mesh a
// grain over face A also finds the edge it shares with face B. So, per grain (the rule of
// feature-based sphere-mesh contact, as in LIGGGHTS' mesh walls, Kloss et al. 2012, Progress in
// Computational Fluid Dynamics 12, 140): every face-interior contact counts; an edge contact counts
// once, and only if no counted face contains that edge; a vertex contact counts once, and only if
// no counted face or edge contains that vertex. A grain in a concave pit touches two faces'
// interiors and gets both contacts; a grain on a flat or convex surface gets exactly one. Then, as
// dem::MeshWall does, the deepest touch is kept first and a touch whose normal is within
// smooth_angle_deg (20) of a kept one is dropped: the faces of a dent or crater under a grain
// (a loaded node pushed in makes its four faces a shallow pit) are one curved surface, and Hertz
// forces of its facets would add up to a stiffer contact than the one surface gives.
// Overlap and normal: d = R - |x - q|, n = (x - q) / |x - q|; for a face-interior contact with the
// centre behind the face's plane (it passed the surface) n is the face's outward normal and
// d = R + distance: the contact pushes the grain back out, and d above max_overlap_fraction R
// (the DEM's option) is an instability_error naming the grain and the element, never a grain
// passing through.
// Force: the DEM contact law (contact_state from the grain's side: the overlap, n, the velocity of
// the grain's surface point relative to the face's material point at q, the grain's spin,
// R* = R, m* = the grain's mass, as against a DEM wall), its history kept per contact by grain id
// and feature; a contact that moves from one feature to another (sliding across a face boundary,
// or its face eroded under it) keeps its history when it is the grain's only contact before and
// after. The face's velocity at q is interpolated from the nodes' velocities at t^n
// (fem::Solver::velocity_at_time_m_s).
// Reaction: -F on the face's nodes by the linear shape functions at q (the barycentric weights of
// the triangle q lies on: they sum to one and reproduce q, so the nodal forces have the resultant
// -F and the moment of -F applied at q). The grain's torque is (q - x) x F, so linear and angular
// momentum are both exchanged exactly.
// Time integration. The force of t^n (grain at x^n, nodes at x^n) enters both sides as a force of
// that time in their own explicit schemes: on the FEM through add_coupling_force() (the central-
// difference kick by h = (dt^(n-1/2) + dt^(n+1/2)) / 2, work booked in its energy balance); on the
// grain as the same impulse h F (velocity and spin), applied before the DEM step. That is the
// velocity-Verlet (leapfrog) update for the contact force, second order and symplectic (a force
// held over the step, as the drag couplings do, is first order and gains about pi/2 omega dt of
// the energy of an elastic impact), and both sides get the impulse h F: the momentum of grains
// plus body is conserved to round-off (tests/unit/coupling/test_dem_fem.cpp). The grain's velocity
// read between steps lacks the last half kick (dt/2 F / m) while it is in contact; the law sees
// v^n predicted with the last step's force (and the face's nodes likewise, with the last coupling
// forces: fem::Solver::velocity_at_time_m_s), exact at rest and for a steady contact.
// Impacts: a grain that touches the body after a step in which it touched nothing is one impact,
// recorded as a dem::wall_impact (time, grain id, face = 6 element + local face, the element's
// region, contact point, normal and tangential approach speed relative to the face, angle from
// the surface, grain mass and diameter), read with take_impacts(): the input of the wear laws and
// crater statistics. A grain that stays in contact (at rest, sliding, or in a pit eroded under it)
// makes no new impact.
// Step bound: dt_fraction of the Hertz contact time of the smallest grain against the lightest
// surface node (reduced mass) at the DEM's max_impact_speed_m_s.
// The grain loop is serial (a deterministic scatter into the nodes, no atomics; the grains near a
// workpiece at one time are few); the face bounding boxes are computed in parallel.
#pragma once
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "../core/errors.hpp"
#include "../core/types.hpp"
#include "../dem/contact/concepts.hpp"
#include "../dem/solver.hpp"
#include "../dem/contact/hertz_mindlin.hpp"
#include "../dem/wall_impact.hpp"
#include "../fem/mesh.hpp"
#include "../geometry/closest_point.hpp"
#include "../io/checkpoint.hpp"
#include "fem_surface.hpp"

namespace awj::coupling {

struct dem_fem_contact_options {
  /// stable_dt = dt_fraction * Hertz contact time of the smallest grain on the lightest surface node
  real dt_fraction = 0.05;
  /// touches of one grain whose normals differ by less than this are one contact (the deepest):
  /// the faces of a dent or crater around a grain are one curved surface, not several contacts;
  /// a real concave corner (steeper than this) pushes twice. As dem::MeshWall's smooth angle.
  real smooth_angle_deg = 20;
  /// region of each FEM element for the impact records (empty: -1 for every element)
  std::vector<int> element_region{};
};

template <class Law = dem::HertzMindlin>
class DemFemContact {
  static_assert(dem::ContactLaw<Law>,
                "awj: Law does not model awj::dem::ContactLaw (needs a copyable `history` type, "
                "force(contact_state, history&) -> contact_force, contact_time_s(R, m, v), rayleigh_time_s(R, rho))");

 public:
  /// What one contact remembers from step to step (by grain id and feature).
  struct contact_entry {
    id_t grain;
    std::uint8_t kind;  ///< 0 face interior, 1 edge, 2 vertex
    index_t a, b;       ///< face key (6 element + local face) and 0; edge nodes (a < b); vertex node and 0
    typename Law::history history;
  };

  /// A grain in contact at the last evaluation and the force and torque the contacts put on it.
  struct grain_load {
    id_t grain;
    vec3 force_N, torque_N_m;
  };

  /// law: grain against the body's material (e.g. HertzMindlin(garnet, steel, restitution, friction)).
  explicit DemFemContact(Law law, dem_fem_contact_options p = {}) : law_(std::move(law)), p_(std::move(p)) {
    require_in_range("dt_fraction", p_.dt_fraction, 1e-4, 0.5);
    if (!(p_.smooth_angle_deg >= 0 && p_.smooth_angle_deg < 90)) throw invalid_argument("smooth_angle_deg", p_.smooth_angle_deg, "[0, 90)");
    cos_smooth_ = p_.smooth_angle_deg > 0 ? std::cos(p_.smooth_angle_deg * 3.14159265358979323846 / 180) : 2;
  }

  const Law& law() const noexcept { return law_; }
  const dem_fem_contact_options& options() const noexcept { return p_; }

  // ---------------------------------------------------------------- Simulation hooks
  template <class Sim>
  real stable_dt(Sim& sim) {
    auto& dem = sim.dem();
    auto& fem = sim.fem();
    const auto r = dem.radii();
    const auto m = dem.masses();
    if (r.empty()) return std::numeric_limits<real>::infinity();
    surf_.refresh(fem, p_.element_region);
    const real min_node_mass_ = surf_.min_node_mass_kg();
    if (!(min_node_mass_ < std::numeric_limits<real>::infinity())) return std::numeric_limits<real>::infinity();
    std::size_t k = 0;
    for (std::size_t i = 1; i < r.size(); ++i)
      if (r[i] < r[k]) k = i;
    const real mred = m[k] * min_node_mass_ / (m[k] + min_node_mass_);
    return p_.dt_fraction * law_.contact_time_s(r[k], mred, dem.options().max_impact_speed_m_s);
  }

  template <class Sim>
  void before_step(Sim& sim, real dt) {
    evaluate_step(sim.dem(), sim.fem(), dt, sim.time_s(), sim.steps());
  }
  /// The contact of the step of dt_s that starts at time_s (the step count `step`), outside a
  /// Simulation: before_step's work on a DEM solver and an FEM body (or a view of one's surface,
  /// as awj::mpi::DemFemContactDecomposition passes). active: per grain of the DEM's store, 0 for
  /// a grain to skip (a ghost copy of another rank's grain); nullptr: every grain.
  template <class DEM, class FEM>
  void evaluate_step(DEM& dem, FEM& fem, real dt_s, real time_s, std::int64_t step, const char* active = nullptr) {
    const real h = 0.5 * (dt_prev_ + dt_s);
    const real dt_last = dt_prev_;
    dt_prev_ = dt_s;
    evaluate(dem, fem, h, dt_s, dt_last, time_s, step, active);
  }

  // ---------------------------------------------------------------- results
  /// Impacts since the last call (appended to out), in the order they happened.
  void take_impacts(std::vector<dem::wall_impact>& out) {
    out.insert(out.end(), impacts_.begin(), impacts_.end());
    impacts_.clear();
  }
  std::size_t total_impacts() const noexcept { return total_impacts_; }
  /// Contacts counted at the last evaluation, and the sums of their forces on the grains and on
  /// the body (N): equal and opposite to round-off.
  std::size_t contacts() const noexcept { return entries_.size(); }
  const vec3& force_on_grains_N() const noexcept { return f_grains_; }
  const vec3& force_on_body_N() const noexcept { return f_body_; }
  /// The deepest overlap of the last evaluation over the grain's radius.
  real max_overlap_ratio() const noexcept { return max_overlap_; }
  const std::vector<contact_entry>& contact_entries() const noexcept { return entries_; }
  /// The grains in contact at the last evaluation with their loads, in id order.
  const std::vector<grain_load>& touching() const noexcept { return touching_; }
  /// Replaces the contact memory (histories by grain and feature, the grains in contact): the
  /// share of the grains a rank owns after they changed ranks (awj::mpi). touching is sorted here.
  void set_contact_memory(std::vector<contact_entry> entries, std::vector<grain_load> touching) {
    std::sort(touching.begin(), touching.end(), [](const grain_load& a, const grain_load& b) { return a.grain < b.grain; });
    entries_ = std::move(entries);
    touching_ = std::move(touching);
  }

  // ---------------------------------------------------------------- checkpoint
  // The state: contact histories (by grain id and feature), the grains in contact, the impacts not
  // yet taken, the previous step. The surface index is rebuilt from the FEM body.
  void save(io::checkpoint_writer& w, const std::string& p) const {
    w.text(p + ".kind", "awj::coupling::DemFemContact");
    w.vector(p + ".entries", entries_);
    w.vector(p + ".touching", touching_);  // the grains in contact with their loads
    w.vector(p + ".impacts", impacts_);
    w.value<std::uint64_t>(p + ".total_impacts", total_impacts_);
    w.value<real>(p + ".dt_prev_s", dt_prev_);
  }
  void load(const io::checkpoint_reader& r, const std::string& p) {
    if (r.text(p + ".kind") != "awj::coupling::DemFemContact") throw io_error(r.origin(), "section '" + p + "' is not a DEM-FEM contact");
    auto e = r.template vector<contact_entry>(p + ".entries");
    auto t = r.template vector<grain_load>(p + ".touching");
    auto im = r.template vector<dem::wall_impact>(p + ".impacts");
    const auto total = r.template value<std::uint64_t>(p + ".total_impacts");
    const auto dtp = r.template value<real>(p + ".dt_prev_s");
    if (!std::isfinite(dtp) || dtp < 0) throw io_error(r.origin(), "DEM-FEM contact checkpoint: previous step out of range");
    for (const auto& c : e)
      if (c.kind > 2) throw io_error(r.origin(), "DEM-FEM contact checkpoint: unknown contact feature");
    if (!std::is_sorted(t.begin(), t.end(), [](const grain_load& a, const grain_load& b) { return a.grain < b.grain; })) throw io_error(r.origin(), "DEM-FEM contact checkpoint: grains in contact not sorted");
    entries_ = std::move(e);
    touching_ = std::move(t);
    impacts_ = std::move(im);
    total_impacts_ = static_cast<std::size_t>(total);
    dt_prev_ = dtp;
    surf_.invalidate();
  }

  template <class DEM, class FEM>
  void evaluate(DEM& dem, FEM& fem, real h, real dt, real dt_last, real time_s, std::int64_t step, const char* active = nullptr) {
    surf_.refresh(fem, p_.element_region);
    auto& g = dem.grains();
    const auto xg = g.template span<awj::field::position<3>>();
    const auto vg = g.template span<awj::field::velocity<3>>();
    const auto wg = g.template span<dem::grain_field::angular_velocity>();
    const auto rg = std::as_const(g).template span<awj::field::radius>();
    const auto mg = std::as_const(g).template span<awj::field::mass>();
    const auto Ig = std::as_const(g).template span<dem::grain_field::inertia>();
    const auto ids = std::as_const(g).template span<awj::field::id>();
    const real max_overlap = dem.options().max_overlap_fraction;
    f_grains_ = f_body_ = vec3::Zero();
    max_overlap_ = 0;
    old_entries_.swap(entries_);
    entries_.clear();
    old_touching_.swap(touching_);
    touching_.clear();
    if (surf_.empty() || xg.empty()) {
      fem.set_coupling_energy_scale_J(0);
      return;
    }
    real reach = 0;
    for (real r : rg) reach = std::max(reach, r);
    surf_.build(fem, reach);
    // old entries sorted by (grain, feature) for the lookups (they were emitted grain by grain)
    std::sort(old_entries_.begin(), old_entries_.end(), [](const contact_entry& a, const contact_entry& b) {
      return std::tie(a.grain, a.kind, a.a, a.b) < std::tie(b.grain, b.kind, b.a, b.b);
    });
    real energy_in_contact = 0;
    for (std::size_t i = 0; i < xg.size(); ++i) {
      if (active && !active[i]) continue;
      const vec3 p = xg[i];
      const real R = rg[i];
      if (!surf_.near(p, R)) continue;
      surf_.touches(fem.positions(), p, R, cos_smooth_, accepted_);
      if (accepted_.empty()) continue;
      energy_in_contact += 0.5 * mg[i] * vg[i].squaredNorm() + 0.5 * Ig[i] * wg[i].squaredNorm();
      const id_t id = ids[i];
      // a receiver of the reactions that sums them across ranks is told whose they are
      if constexpr (requires { fem.begin_grain(id); }) fem.begin_grain(id);
      const auto old = std::lower_bound(old_touching_.begin(), old_touching_.end(), id, [](const grain_load& l, id_t v) { return l.grain < v; });
      const bool was_touching = old != old_touching_.end() && old->grain == id;
      const vec3 v_before = vg[i], w_before = wg[i];
      // the velocity of t^n the law sees: v lacks the second half kick of the last step, whose
      // force (of t^n) is not known yet; its predictor is the last force (velocity Verlet's v^n
      // to O(dt^2 dF/dt); exact at rest, where a missing half kick would read as an approach
      // speed dt F / (2 m) and the damping would carry part of the load)
      const vec3 v_law = was_touching ? vec3(v_before + (0.5 * dt_last / mg[i]) * old->force_N) : v_before;
      const vec3 w_law = was_touching ? vec3(w_before + (0.5 * dt_last / Ig[i]) * old->torque_N_m) : w_before;
      vec3 F_grain = vec3::Zero(), T_grain = vec3::Zero();
      // the grain's old entries (for the history), and the one-to-one carry-over
      auto lo_it = std::lower_bound(old_entries_.begin(), old_entries_.end(), id, [](const contact_entry& e, id_t v) { return e.grain < v; });
      auto hi_it = lo_it;
      while (hi_it != old_entries_.end() && hi_it->grain == id) ++hi_it;
      for (const FemSurfaceIndex::touch& c : accepted_) {
        if (c.overlap > max_overlap * R) {
          throw instability_error(step + 1, time_s, "grain id " + std::to_string(id) + " on FEM element " +
                                      std::to_string(surf_.face(c.quad).element),
                                  "overlap / radius", c.overlap / R, awj::detail::to_text(max_overlap) + " (max_overlap_fraction)");
        }
        contact_entry e{id, c.kind, c.a, c.b, {}};
        bool found = false;
        for (auto it = lo_it; it != hi_it; ++it)
          if (it->kind == c.kind && it->a == c.a && it->b == c.b) {
            e.history = it->history;
            found = true;
            break;
          }
        if (!found && accepted_.size() == 1 && hi_it - lo_it == 1) e.history = lo_it->history;
        // the face's material point at q, at t^n
        const auto& qd = surf_.face(c.quad);
        vec3 vface = vec3::Zero();
        for (int j = 0; j < 4; ++j)
          if (c.w[static_cast<std::size_t>(j)] != 0) vface += c.w[static_cast<std::size_t>(j)] * fem.velocity_at_time_m_s(qd.n[static_cast<std::size_t>(j)]);
        const vec3 lever = c.q - p;  // from the centre to the contact point
        const vec3 vrel = v_law + w_law.cross(lever) - vface;
        dem::contact_state cs{c.overlap, c.normal, vrel, w_law, R, mg[i], 0.0, dt};
        const dem::contact_force cf = law_.force(cs, e.history);
        const vec3 F = cf.force_N;
        F_grain += F;
        T_grain += lever.cross(F);
        for (int j = 0; j < 4; ++j)
          if (c.w[static_cast<std::size_t>(j)] != 0) fem.add_coupling_force(qd.n[static_cast<std::size_t>(j)], -c.w[static_cast<std::size_t>(j)] * F);
        f_grains_ += F;
        f_body_ -= F;
        max_overlap_ = std::max(max_overlap_, c.overlap / R);
        entries_.push_back(e);
      }
      // the impulse of all the grain's contacts, from the velocities they were evaluated with
      vg[i] += (h / mg[i]) * F_grain;
      wg[i] += (h / Ig[i]) * T_grain;
      touching_.push_back({id, F_grain, T_grain});
      if (!was_touching) {
        // a new impact: the first counted contact's point and normal, the approach relative to the face
        const FemSurfaceIndex::touch& c = accepted_.front();
        const auto& qd = surf_.face(c.quad);
        vec3 vface = vec3::Zero();
        for (int j = 0; j < 4; ++j)
          if (c.w[static_cast<std::size_t>(j)] != 0) vface += c.w[static_cast<std::size_t>(j)] * fem.velocity_at_time_m_s(qd.n[static_cast<std::size_t>(j)]);
        // the approach: the grain's velocity before this evaluation's kick, relative to the face
        const vec3 v = v_before - vface;
        const real vn = std::max<real>(0, -v.dot(c.normal));
        const real vt = (v - v.dot(c.normal) * c.normal).norm();
        impacts_.push_back({time_s, id, 6 * qd.element + qd.local, qd.region, c.q, vn, vt, std::atan2(vn, vt), mg[i], 2 * R});
        ++total_impacts_;
      }
    }
    std::sort(touching_.begin(), touching_.end(), [](const grain_load& a, const grain_load& b) { return a.grain < b.grain; });
    fem.set_coupling_energy_scale_J(energy_in_contact);
  }

  Law law_;
  dem_fem_contact_options p_;
  FemSurfaceIndex surf_;
  std::vector<FemSurfaceIndex::touch> accepted_;
  std::vector<contact_entry> entries_, old_entries_;
  std::vector<grain_load> touching_, old_touching_;
  std::vector<dem::wall_impact> impacts_;
  std::size_t total_impacts_ = 0;
  real dt_prev_ = 0;
  vec3 f_grains_ = vec3::Zero(), f_body_ = vec3::Zero();
  real max_overlap_ = 0;
  real cos_smooth_ = 2;
};

}  // namespace awj::coupling
