// awj/dem/integrator.hpp: Solver::stable_dt, Solver::step and the two half kicks and the drift of
// velocity Verlet, for translation and rotation.
//
// Velocity Verlet: v += h ((F + F_ext) / m + g), w += (h / I) T with h = dt/2, x += dt v, the forces
// at the new positions, then the second half kick. The half-step velocities drive the velocity-dependent contact forces, as
// in LAMMPS' fix nve/sphere. The first half kick, the drift (with the periodic wrap and the
// largest displacement since the list build) and the packed grain state the contact loop reads
// are one pass over the grains (kick_drift_pack); the second half kick is done by the contact
// loop as soon as a grain's force and torque are final (contact_loop.hpp).
//
// Time step bound: min(contact_time_fraction * Hertz contact time of the smallest grain at the
// highest expected impact speed (with another grain and with a wall), rayleigh_fraction *
// Rayleigh time of the smallest grain). step(dt) refuses dt above it.
#pragma once

#include "solver.hpp"

namespace awj::dem {

/// The step bound of one grain: its contact time with its twin and with a wall, and its Rayleigh time.
template <class Law, class Rolling, class Search>
inline real Solver<Law, Rolling, Search>::step_bound_for(real radius_m, real mass_kg, real density_kg_m3) const {
  const real v = opt_.max_impact_speed_m_s;
  const real t = std::min({law_.contact_time_s(0.5 * radius_m, 0.5 * mass_kg, v), wall_law_.contact_time_s(radius_m, mass_kg, v)}) *
                 opt_.contact_time_fraction;
  return std::min(t, opt_.rayleigh_fraction * law_.rayleigh_time_s(radius_m, density_kg_m3));
}

/// The largest step step() accepts (infinite without grains).
template <class Law, class Rolling, class Search>
inline real Solver<Law, Rolling, Search>::stable_dt() {
  if (dt_bound_valid_) return dt_bound_;
  const auto r = std::as_const(g_).template span<awj::field::radius>();
  const auto m = std::as_const(g_).template span<awj::field::mass>();
  real bound = std::numeric_limits<real>::infinity();
  // The contact time grows with mass and radius: the smallest grain (with its twin and with a
  // wall) and the smallest Rayleigh time bound every pair of a size distribution.
  for (std::size_t i = 0; i < r.size(); ++i) {
    const real rho = m[i] / (4.0 / 3.0 * 3.14159265358979323846 * r[i] * r[i] * r[i]);
    bound = std::min(bound, step_bound_for(r[i], m[i], rho));
  }
  dt_bound_ = bound;
  dt_bound_valid_ = true;
  return bound;
}

/// Advances every grain by dt_s (velocity Verlet).
template <class Law, class Rolling, class Search>
inline void Solver<Law, Rolling, Search>::step(real dt_s) {
  begin_step(dt_s);
  ensure_lists();  // a rebuild neither moves nor reorders grains: the packed state stays valid
  current_time_ = time_ + dt_s;
  evaluate_forces(dt_s, true, 0.5 * dt_s);  // with the second half kick and the finiteness check
  time_ += dt_s;
  ++step_;
}

/// The first half of step(): the bound checked, the forces if they are not valid, the first half
/// kick and drift, the walls moved.
template <class Law, class Rolling, class Search>
inline void Solver<Law, Rolling, Search>::begin_step(real dt_s) {
  const real bound = stable_dt();
  if (!(dt_s > 0 && dt_s <= bound))
    throw invalid_argument("time step dt_s", dt_s, "(0, " + awj::detail::to_text(bound) + "] (the contact-time and Rayleigh bound)");
  if (!forces_valid_) {
    current_time_ = time_;
    ensure_lists();
    compute_forces(0);
  }
  kick_drift_pack(0.5 * dt_s, dt_s);  // also the packed state the contact loop reads
  if (wall_count_ > 0) move_walls(dt_s);
}

/// The second half of step() after states were written: the largest displacement since the list
/// build measured again at the positions as they are (the drift's measure saw the states before
/// they were written), the state packed again, forces and the second half kick.
template <class Law, class Rolling, class Search>
inline void Solver<Law, Rolling, Search>::end_step(real dt_s) {
  const auto x = std::as_const(g_).template span<position>();
  if (!lists_dirty_) {
    if (x_ref_.size() != x.size()) {
      lists_dirty_ = true;
    } else {
      real maxd2 = 0;
      const index_t n = static_cast<index_t>(x.size());
      const vec3* xr = x_ref_.data();
      const minimum_image img = img_;
#pragma omp parallel for schedule(static) reduction(max : maxd2) if (n >= parallel_min_grains)
      for (index_t i = 0; i < n; ++i) {
        vec3 d = x[i] - xr[i];
        img.apply(d);
        maxd2 = std::max(maxd2, d.squaredNorm());
      }
      if (4 * maxd2 > skin_ * skin_) lists_dirty_ = true;
    }
  }
  ensure_lists();
  current_time_ = time_ + dt_s;
  evaluate_forces(dt_s, false, 0.5 * dt_s);
  time_ += dt_s;
  ++step_;
}

/// half_kick: one grain's half kick over h, written back.
template <class Law, class Rolling, class Search>
inline void Solver<Law, Rolling, Search>::half_kick::operator()(index_t i, real h, vec3& vi, vec3& wi) const noexcept {
  vi = v[i] + h * ((f[i] + fe[i]) / m[i] + g);
  wi = w[i] + (h / I[i]) * tq[i];
  v[i] = vi;
  w[i] = wi;
}

template <class Law, class Rolling, class Search>
inline auto Solver<Law, Rolling, Search>::kicker() noexcept -> half_kick {
  return {g_.template span<velocity>(),
          g_.template span<grain_field::angular_velocity>(),
          std::as_const(g_).template span<force>(),
          std::as_const(g_).template span<grain_field::external_force>(),
          std::as_const(g_).template span<grain_field::torque>(),
          std::as_const(g_).template span<awj::field::mass>(),
          std::as_const(g_).template span<grain_field::inertia>(),
          opt_.gravity_m_s2};
}

/// First half kick, drift (periodic wrap, largest displacement since the list build against
/// half the skin) and the packed grain state of the contact loop, in one pass over the grains
/// (the arithmetic of a kick then a drift, per grain).
template <class Law, class Rolling, class Search>
inline void Solver<Law, Rolling, Search>::kick_drift_pack(real h, real dt) {
  const index_t n = static_cast<index_t>(g_.size());
  const auto x = g_.template span<position>();
  const auto m = std::as_const(g_).template span<awj::field::mass>();
  const auto rad = std::as_const(g_).template span<awj::field::radius>();
  const half_kick kick = kicker();
  const vec3 lo = opt_.box.lo_m, hi = opt_.box.hi_m, L = img_.length;
  const std::array<bool, 3> per = opt_.box.periodic;
  const bool any = opt_.box.any();
  real maxd2 = 0;
  const vec3* xr = x_ref_.data();
  const bool have_ref = !lists_dirty_ && x_ref_.size() == static_cast<std::size_t>(n);
  packed_.resize(static_cast<std::size_t>(n));
  packed_grain* pk = packed_.data();
  const minimum_image img = img_;
#pragma omp parallel for schedule(static) reduction(max : maxd2) if (n >= parallel_min_grains)
  for (index_t i = 0; i < n; ++i) {
    vec3 vi, wi;
    kick(i, h, vi, wi);
    vec3 p = x[i] + dt * vi;
    if (any)
      for (int a = 0; a < 3; ++a)
        if (per[a]) {
          p[a] += p[a] < lo[a] ? L[a] : 0.0;
          p[a] -= p[a] >= hi[a] ? L[a] : 0.0;
        }
    x[i] = p;
    pk[i] = {p, rad[i], vi, m[i], wi, 0};
    if (have_ref) {
      vec3 d = p - xr[i];
      img.apply(d);
      maxd2 = std::max(maxd2, d.squaredNorm());
    }
  }
  if (!have_ref || 4 * maxd2 > skin_ * skin_) lists_dirty_ = true;
}

}  // namespace awj::dem
