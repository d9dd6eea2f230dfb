// awj/coupling/sph_fem_penalty.hpp: SPH water against the live surface of an FEM body, two-way
// penalty contact, momentum conserving to round-off.
//
//   awj::Simulation<MySPH, awj::none, MyFEM, coupling::SphFemPenalty> sim(water, none{}, plate, {});
//
// The same contact as coupling::SphDemPenalty with the FEM surface in place of the grain: each
// fluid particle is a small sphere of contact radius s = gap_factor dx (dx / 2: the water's
// continuum edge then lies on the surface) that the surface pushes out along the contact normal
// when they overlap by d (the faces, features and smooth-angle merge of coupling/fem_surface.hpp,
// as for DEM grains):
//   F_j = max(0, k d - c v_n) n on the particle, v_n = (v_j - v_face) . n,
//   k = stiffness_factor rho0 c0^2 dx (the water's bulk modulus over one particle),
//   c = 2 zeta sqrt(k m_j) (zeta = damping_ratio, 0.1), no attraction, no friction (water carries
//   no shear stress at contact).
// The reaction -F_j goes to the face's nodes by the linear shape functions at the contact point.
// Both sides get the force of t^n as the impulse h F, h = (dt^(n-1/2) + dt^(n+1/2)) / 2: the
// particle's velocity is kicked before the SPH step (as coupling::DemFemContact kicks grains) and
// the FEM takes F through add_coupling_force() (its central-difference kick is by h); that is the
// leapfrog update of the contact force, and the momentum of water plus body is conserved to
// round-off. The law sees the particle's velocity of t^n predicted with its last contact force
// and the face's from fem::Solver::velocity_at_time_m_s.
// With f_k = 1 an impact at v overlaps by about (v / c0) dx and a standing pressure p by
// (p / (rho0 c0^2)) dx (SphDemPenalty's header); the contact's period 2 pi dx / c0 is many SPH
// acoustic steps, and stable_dt(sim) returns dt_fraction of it in case f_k is raised.
// A particle whose centre reaches the surface (overlap above s) raises awj::instability_error.
// The fluid loop is serial (a deterministic scatter into the nodes); particles whose contact
// sphere is outside the box of the body's surface are skipped at once.
#pragma once
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "../core/errors.hpp"
#include "../core/soa.hpp"
#include "../core/types.hpp"
#include "../core/units.hpp"
#include "../io/checkpoint.hpp"
#include "../sph/boundary.hpp"
#include "fem_surface.hpp"
#include "sph_dem_penalty.hpp"

namespace awj::coupling {

struct sph_fem_penalty_params {
  real stiffness_factor = 1.0;  ///< f_k in k = f_k rho0 c0^2 dx
  real gap_factor = 0.5;        ///< water particle contact radius s = gap_factor * dx
  real damping_ratio = 0.1;     ///< zeta of the normal dashpot (fraction of critical)
  real dt_fraction = 0.1;       ///< stable_dt = dt_fraction * contact period of the lightest particle
  real smooth_angle_deg = 20;   ///< as dem_fem_contact_params::smooth_angle_deg
};

class SphFemPenalty {
 public:
  explicit SphFemPenalty(sph_fem_penalty_params p = {}) : p_(p) {
    detail::validate_water_penalty(p_);
    if (!(p_.smooth_angle_deg >= 0 && p_.smooth_angle_deg < 90)) throw invalid_argument("smooth_angle_deg", p_.smooth_angle_deg, "[0, 90)");
    cos_smooth_ = p_.smooth_angle_deg > 0 ? std::cos(p_.smooth_angle_deg * units::pi / 180) : 2;
  }

  template <class SPH>
  real stiffness_N_m(const SPH& sph) const { return detail::water_penalty_stiffness_N_m(p_, sph); }
  template <class SPH>
  real contact_radius_m(const SPH& sph) const { return p_.gap_factor * sph.settings().dx_m; }

  template <class Sim>
  real stable_dt(Sim& sim) const { return detail::water_penalty_stable_dt(p_, sim.sph()); }

  template <class Sim>
  void before_step(Sim& sim, real dt) {
    auto& sph = sim.sph();
    auto& fem = sim.fem();
    const real h = 0.5 * (dt_prev_ + dt), dt_last = dt_prev_;
    dt_prev_ = dt;
    force_water_ = force_body_ = vec3::Zero();
    contacts_ = 0;
    max_overlap_ = 0;
    old_.swap(loads_);
    loads_.clear();
    surf_.refresh(fem, no_regions_);
    if (surf_.empty()) {
      fem.set_coupling_energy_scale_J(0);
      return;
    }
    real energy_in_contact = 0;
    const real k = stiffness_N_m(sph), s = contact_radius_m(sph);
    surf_.build(fem, s);
    auto& P = sph.particles();
    const auto x = std::as_const(P).template span<awj::field::position<3>>();
    const auto v = P.template span<awj::field::velocity<3>>();
    const auto m = std::as_const(P).template span<awj::field::mass>();
    const auto ids = std::as_const(P).template span<awj::field::id>();
    const auto kd = sph.kinds();
    for (std::size_t j = 0; j < x.size(); ++j) {
      if (kd[j] != fluid || !surf_.near(x[j], s)) continue;
      surf_.touches(fem.positions(), x[j], s, cos_smooth_, touches_);
      if (touches_.empty()) continue;
      // v^n of the particle: its last contact force's missing half kick added (header)
      vec3 v_law = v[j];
      const auto old = std::lower_bound(old_.begin(), old_.end(), ids[j], [](const particle_load& l, id_t i) { return l.id < i; });
      if (old != old_.end() && old->id == ids[j]) v_law += (0.5 * dt_last / m[j]) * old->force_N;
      const real c = 2 * p_.damping_ratio * std::sqrt(k * m[j]);
      vec3 F = vec3::Zero();
      for (const auto& t : touches_) {
        if (t.overlap > s)  // the centre is past the surface: reported, never passed through
          throw instability_error(sph.steps() + 1, sph.time_s(), "water particle id " + std::to_string(ids[j]) + " on FEM element " +
                                      std::to_string(surf_.face(t.quad).element),
                                  "overlap / contact radius", t.overlap / s, "1 (the particle's centre reached the surface)");
        const auto& qd = surf_.face(t.quad);
        vec3 vface = vec3::Zero();
        for (int i = 0; i < 4; ++i)
          if (t.w[static_cast<std::size_t>(i)] != 0) vface += t.w[static_cast<std::size_t>(i)] * fem.velocity_at_time_m_s(qd.n[static_cast<std::size_t>(i)]);
        const real fn = std::max<real>(0, k * t.overlap - c * (v_law - vface).dot(t.normal));
        const vec3 Ft = fn * t.normal;
        for (int i = 0; i < 4; ++i)
          if (t.w[static_cast<std::size_t>(i)] != 0) fem.add_coupling_force(qd.n[static_cast<std::size_t>(i)], -t.w[static_cast<std::size_t>(i)] * Ft);
        F += Ft;
        ++contacts_;
        max_overlap_ = std::max(max_overlap_, t.overlap / s);
      }
      energy_in_contact += 0.5 * m[j] * v[j].squaredNorm();
      v[j] += (h / m[j]) * F;
      force_water_ += F;
      force_body_ -= F;
      loads_.push_back({ids[j], F});
    }
    std::sort(loads_.begin(), loads_.end(), [](const particle_load& a, const particle_load& b) { return a.id < b.id; });
    // the energy the water in contact can put in: the scale of the FEM's energy checks (as the
    // grains' in DemFemContact; the FEM keeps the largest scale it has seen)
    fem.set_coupling_energy_scale_J(energy_in_contact);
  }

  /// Sums of the contact forces of the last evaluation on the water and on the body (N): equal
  /// and opposite to round-off.
  const vec3& force_on_water_N() const noexcept { return force_water_; }
  const vec3& force_on_body_N() const noexcept { return force_body_; }
  /// Particle-face contacts of the last evaluation, and the largest overlap over s.
  std::size_t contacts() const noexcept { return contacts_; }
  real max_overlap_ratio() const noexcept { return max_overlap_; }
  const sph_fem_penalty_params& params() const noexcept { return p_; }

  // The state: the particles in contact with their last force (by id) and the previous step.
  void save(io::checkpoint_writer& w, const std::string& p) const {
    w.text(p + ".kind", "awj::coupling::SphFemPenalty");
    w.vector(p + ".loads", loads_);
    w.value<real>(p + ".dt_prev_s", dt_prev_);
  }
  void load(const io::checkpoint_reader& r, const std::string& p) {
    if (r.text(p + ".kind") != "awj::coupling::SphFemPenalty") throw io_error(r.origin(), "section '" + p + "' is not an SPH-FEM penalty contact");
    auto l = r.template vector<particle_load>(p + ".loads");
    const auto dtp = r.template value<real>(p + ".dt_prev_s");
    if (!std::isfinite(dtp) || dtp < 0) throw io_error(r.origin(), "SPH-FEM penalty checkpoint: previous step out of range");
    if (!std::is_sorted(l.begin(), l.end(), [](const particle_load& a, const particle_load& b) { return a.id < b.id; }))
      throw io_error(r.origin(), "SPH-FEM penalty checkpoint: particles in contact not sorted");
    loads_ = std::move(l);
    dt_prev_ = dtp;
    surf_.invalidate();
  }

 private:
  struct particle_load {
    id_t id;
    vec3 force_N;
  };
  static constexpr auto fluid = static_cast<std::uint8_t>(sph::kind::fluid);
  sph_fem_penalty_params p_;
  real cos_smooth_ = 2;
  FemSurfaceIndex surf_;
  std::vector<FemSurfaceIndex::touch> touches_;
  std::vector<int> no_regions_;
  std::vector<particle_load> loads_, old_;
  real dt_prev_ = 0;
  vec3 force_water_ = vec3::Zero(), force_body_ = vec3::Zero();
  std::size_t contacts_ = 0;
  real max_overlap_ = 0;
};

}  // namespace awj::coupling
