// awj/coupling/sph_dem_penalty.hpp: two-way penalty contact between SPH water particles and DEM
// grains LARGER than the SPH spacing (resolved grains), momentum-conserving to round-off.
//
// The approach of node-to-surface penalty coupling of SPH particles and discrete elements in
// explicit commercial codes (the reference study's code couples its SPH water to its DEM
// spheres this way): a water particle j is a small sphere of contact radius s = gap_factor * dx
// (half the spacing by default, so the water's continuum edge, dx/2 beyond the last particle
// centre, coincides with the grain surface), and a grain g of radius R pushes it out along the
// line of centres when they overlap:
//   n = (x_j - x_g) / |x_j - x_g|,  delta = R + s - |x_j - x_g| > 0,  v_n = (v_j - v_g) . n
//   F_j = max(0, k delta - c v_n) n        on the water particle (no attraction)
//   F_g = - sum_j F_j                       on the grain
// Penalty stiffness from the water's own bulk modulus over one particle: k = f_k rho0 c0^2 dx
// (a column of water of section dx^2 and length dx compressed by delta: K A / L). The particle's
// oscillation frequency on it is sqrt(k / m_j) = sqrt(f_k) c0 / dx, so with f_k = 1:
//   - an impact at speed v overlaps by about v sqrt(m_j / k) = (v / c0) dx: below s = dx / 2 for
//     every impact slower than c0 / 2 (the nozzle's 600 m/s jet: 0.41 dx), i.e. no water particle
//     centre reaches the grain surface;
//   - a standing pressure p overlaps by p dx^2 / k = (p / (rho0 c0^2)) dx (0.08 dx at the 180 MPa
//     stagnation pressure of a 600 m/s jet);
//   - the contact period 2 pi dx / c0 is 24 times the SPH acoustic step 0.26 dx / c0 (CFL 0.2,
//     h = 1.3 dx), so the contact does not bound the step in practice; stable_dt(sim) still
//     returns dt_fraction * 2 pi sqrt(m_min / k) in case f_k is raised.
// Damping c = 2 zeta sqrt(k m_red), m_red = m_j m_g / (m_j + m_g): a dashpot that keeps the
// contact from ringing (zeta = 0.1, our choice, like the viscous damping of commercial penalty
// contacts; 0 makes it elastic). Frictionless: water carries no shear stress at contact.
// Every pair force is applied once to each side (a_j = F_j / m_j, F_g = -sum F_j), both as an
// impulse F dt over the step, so the impulse on the grains is minus the impulse on the water, to
// round-off (tests/unit/coupling/test_penalty.cpp).
// The contact search uses the SPH solver's own index when R + s fits in its cell (the support),
// and otherwise a cell list of the water particles built for the largest grain reach. The grain
// loop is serial (a deterministic scatter, no atomics): the resolved-grain regime has few grains.
//
// Which coupling when (docs/coupling.md): grains smaller than about the SPH spacing take
// SphDemDrag (a drag law on the kernel-interpolated water); grains spanning several particles
// (d >~ 2 dx) take SphDemPenalty, whose drag comes out of the resolved pressure field. Both write
// (not add) the components' external-force arrays: one exchange coupling per simulation.
#pragma once
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <span>

#include "../core/errors.hpp"
#include "../core/soa.hpp"
#include "../core/types.hpp"
#include "../core/units.hpp"
#include "../neighbour/cell_list.hpp"
#include "../sph/boundary.hpp"

namespace awj::coupling {

struct sph_dem_penalty_options {
  real stiffness_factor = 1.0;  ///< f_k in k = f_k rho0 c0^2 dx
  real gap_factor = 0.5;        ///< water particle contact radius s = gap_factor * dx
  real damping_ratio = 0.1;     ///< zeta of the normal dashpot (fraction of critical)
  real dt_fraction = 0.1;       ///< stable_dt = dt_fraction * contact period of the lightest particle
};

namespace detail {
/// The penalty spring of a water particle against a body (SphDemPenalty, SphFemPenalty): the
/// parameters' ranges, the stiffness k = f_k rho0 c0^2 dx, the contact radius s = gap dx and the
/// step bound, dt_fraction of the oscillation period of the lightest fluid particle on k.
template <class P>
void validate_water_penalty(const P& p) {
  require_in_range("stiffness_factor", p.stiffness_factor, 1e-3, 1e3);
  require_in_range("gap_factor", p.gap_factor, 0.05, 2.0);
  require_in_range("damping_ratio", p.damping_ratio, 0.0, 1.0);
  require_in_range("dt_fraction", p.dt_fraction, 1e-3, 0.5);
}
template <class P, class SPH>
real water_penalty_stiffness_N_m(const P& p, const SPH& sph) {
  const real c0 = sph.eos().reference_sound_speed_m_s(), rho0 = sph.eos().reference_density_kg_m3();
  return p.stiffness_factor * rho0 * c0 * c0 * sph.options().dx_m;
}
template <class P, class SPH>
real water_penalty_stable_dt(const P& p, const SPH& sph) {
  const auto m = sph.masses();
  const auto kd = sph.kinds();
  real mmin = std::numeric_limits<real>::infinity();
  for (std::size_t j = 0; j < m.size(); ++j)
    if (kd[j] == static_cast<std::uint8_t>(sph::kind::fluid)) mmin = std::min(mmin, m[j]);
  if (!std::isfinite(mmin)) return std::numeric_limits<real>::infinity();
  return p.dt_fraction * 2 * units::pi * std::sqrt(mmin / water_penalty_stiffness_N_m(p, sph));
}
}  // namespace detail

class SphDemPenalty {
 public:
  explicit SphDemPenalty(sph_dem_penalty_options p = {}) : p_(p) { detail::validate_water_penalty(p_); }

  /// Penalty stiffness k [N/m] and contact radius s [m] for a given SPH solver.
  template <class SPH>
  real stiffness_N_m(const SPH& sph) const { return detail::water_penalty_stiffness_N_m(p_, sph); }
  template <class SPH>
  real contact_radius_m(const SPH& sph) const { return p_.gap_factor * sph.options().dx_m; }

  /// The contact's bound on the step: dt_fraction of the oscillation period of the lightest water
  /// particle on the penalty spring.
  template <class Sim>
  real stable_dt(Sim& sim) const { return detail::water_penalty_stable_dt(p_, sim.sph()); }

  template <class Sim>
  void before_step(Sim& sim, real /*dt*/) {
    evaluate(sim.sph(), sim.dem());
  }
  /// before_step's work on an SPH solver (or a view of the water near the grains, as
  /// awj::mpi::SphDemPenaltyDecomposition passes) and a DEM solver. active: per grain of the
  /// DEM's store, 0 for a grain to skip (a ghost copy of another rank's grain; its external force
  /// is left as it is); nullptr: every grain.
  template <class SPH, class DEM>
  void evaluate(SPH& sph, DEM& dem, const char* active = nullptr) {
    sph.update_search();  // index the particles present now (injection and outflow change them)
    const auto xs = sph.positions();
    const auto vs = sph.velocities();
    const auto m = sph.masses();
    const auto kd = sph.kinds();
    const auto acc = sph.external_acceleration();
    for (auto& a : acc) a.setZero();
    const real k = stiffness_N_m(sph), s = contact_radius_m(sph);

    auto& g = dem.grains();
    const auto xg = g.template span<awj::field::position<3>>();
    const auto vg = g.template span<awj::field::velocity<3>>();
    const auto rg = g.template span<awj::field::radius>();
    const auto mg = g.template span<awj::field::mass>();
    const auto fext = dem.external_force();
    force_grains_ = force_water_ = vec3::Zero();
    contacts_ = 0;
    max_overlap_ = 0;
    real reach = 0;
    for (std::size_t i = 0; i < xg.size(); ++i)
      if (!active || active[i]) reach = std::max(reach, rg[i] + s);
    const bool own = reach > sph.support_radius_m();
    if (own && !xg.empty() && !xs.empty()) grid_.build(xs, reach);

    for (std::size_t i = 0; i < xg.size(); ++i) {
      if (active && !active[i]) continue;
      vec3 F = vec3::Zero();
      const real R = rg[i] + s;
      auto pair = [&](index_t j, const vec3& /*q - x_j*/, real r2) {
        if (kd[j] != fluid || r2 == 0) return;
        const real r = std::sqrt(r2), delta = R - r;
        if (delta <= 0) return;
        const vec3 n = (xs[j] - xg[i]) / r;
        const real mred = m[j] * mg[i] / (m[j] + mg[i]);
        const real c = 2 * p_.damping_ratio * std::sqrt(k * mred);
        const real fn = std::max<real>(0, k * delta - c * (vs[j] - vg[i]).dot(n));
        const vec3 Fj = fn * n;
        acc[j] += Fj / m[j];
        F -= Fj;
        force_water_ += Fj;
        ++contacts_;
        max_overlap_ = std::max(max_overlap_, delta / s);
      };
      if (own) {
        if (!xs.empty()) grid_.for_each_neighbour_of_point(xg[i], R, pair);  // an empty list answers nothing
      } else {
        sph.search().for_each_neighbour_of_point(xg[i], R, pair);
      }
      fext[i] = F;
      force_grains_ += F;
    }
  }

  /// Sum of the contact forces of the last step on the grains and on the water (N): equal and
  /// opposite to round-off.
  const vec3& force_on_grains_N() const noexcept { return force_grains_; }
  const vec3& force_on_water_N() const noexcept { return force_water_; }
  /// Number of grain-particle contacts of the last step, and the largest overlap over s.
  std::size_t contacts() const noexcept { return contacts_; }
  real max_overlap_ratio() const noexcept { return max_overlap_; }
  const sph_dem_penalty_options& options() const noexcept { return p_; }

 private:
  static constexpr auto fluid = static_cast<std::uint8_t>(sph::kind::fluid);
  sph_dem_penalty_options p_;
  neighbour::CellList<3> grid_;
  vec3 force_grains_ = vec3::Zero(), force_water_ = vec3::Zero();
  std::size_t contacts_ = 0;
  real max_overlap_ = 0;
};

}  // namespace awj::coupling
