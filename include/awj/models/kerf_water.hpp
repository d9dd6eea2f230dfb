// awj/models/kerf_water.hpp: the grains' speed at depth in the kerf, from the water that carries
// them down the cutting front (a models::SpeedLoss policy for KerfSection).
//
// Below the surface the jet's water runs down the cutting front as a sheet as wide as the jet,
// w, carrying the grains. Per unit width it carries q = m_dot_w / w of water at speed U and
// g = m_dot_a / w of grains at speed v. Along the front (path s, taken equal to the depth: the
// front is steep) the sheet loses momentum to the wall's skin friction and exchanges it with the
// grains:
//   q dU/ds = -tau_w - g dv/ds,      tau_w = (c_f / 2) rho U^2                      (momentum)
//   dv/ds   = F_drag(U - v) / (m_p v)                                (grain, coupling::DragLaw)
// c_f is the Fanning friction coefficient of the sheet, a quarter of the Darcy factor f of
// Haaland's explicit form of the Colebrook equation (S. E. Haaland, "Simple and explicit formulas
// for the friction factor in turbulent pipe flow", J. Fluids Eng. 105 (1983) 89-90):
//   1 / sqrt(f) = -1.8 log10[(k_s / (3.7 D_h))^1.11 + 6.9 / Re],   Re = rho U D_h / mu,
// with the hydraulic diameter of a wide sheet of thickness delta = q / (rho U), D_h = 4 delta
// (so Re = 4 q / mu does not change along the front), and the wall's equivalent sand-grain
// roughness k_s = 5.863 Ra (T. Adams, C. Grant, H. Watson, "A simple algorithm to relate measured
// surface roughness to equivalent sand-grain roughness", Int. J. Mech. Eng. Mechatron. 1 (2012)
// 66-71). Ra of the cut wall is an input: 5 um by default, a typical value of the smooth upper
// zone of abrasive-waterjet cuts in steel (reported values run from about 3 to 7 um); it is an
// assumed value, not fitted. With constant c_f and no grains the sheet slows as
//   U(s) = U0 / (1 + s / l),   l = 2 q / (rho c_f U0)                  (decay_length_m())
// about 3.4 mm for the reference study's base point (the kerf example's summary.json), so a
// grain landing 19 mm down the front arrives at a fraction of its speed at the surface. This is the water film's friction on
// the kerf walls and the water's momentum, the two losses Hashish's energy picture of the kerf
// names (M. Hashish, "A model for abrasive-waterjet (AWJ) machining", J. Eng. Mater. Technol. 111
// (1989) 154-162).
//
// Grain-grain interference (intercepted_fraction): the grains the sheet carries down the front
// lie between the wall and the grains arriving at it. Per unit area of front the sheet holds
// n = g / (m_p v) grains (its grain flux per unit width over their speed), and a grain arriving
// across the sheet meets one of them when its centre passes within d_p of theirs, a cross-section
// pi d_p^2; with the resident grains placed at random (Poisson) the fraction of arrivals
// intercepted is
//   phi(d) = 1 - exp(-n pi d_p^2) = 1 - exp(-6 g / (rho_p d_p v(d)))
// This is the particle-flux (interference) effect of solid-particle erosion, incoming grains
// shielded by grains near the surface (D. R. Andrews, N. Horsfield, "Particle collisions in the
// vicinity of an eroding surface", J. Phys. D 16 (1983) 525-538: the collision frequency in
// sand-blast photographs follows a flux theory, and at low flux collisions do not reduce the
// number of particles that strike the target; the form above is derived here from the geometry).
// An intercepted grain is taken to remove nothing (its energy shared in a grain-grain collision
// inside the water; an upper bound of the loss). phi grows with the abrasive flow and with depth,
// where the grains have slowed and crowd the sheet.
//
// The ODE is integrated with classical RK4 on a fixed step (the table's spacing, 20 um by
// default; the solution is smooth) and tabulated; speed_m_s(v0, d) returns v0 times the
// tabulated ratio v(d) / v(0), linearly interpolated, and the last tabulated ratio beyond the
// table.
#pragma once
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

#include "../core/errors.hpp"
#include "../core/types.hpp"
#include "../core/units.hpp"
#include "../coupling/drag.hpp"

namespace awj::models {

/// Darcy friction factor from Haaland's (1983) explicit Colebrook form; Re > 0, rel_roughness =
/// k_s / D_h >= 0. Valid for turbulent flow (Re above about 4000), where the kerf sheet is
/// (Re = 4 q / mu is of order 10^5).
inline real haaland_darcy_friction(real reynolds, real relative_roughness) {
  require_positive("reynolds", reynolds);
  require_non_negative("relative_roughness", relative_roughness);
  const real x = std::pow(relative_roughness / 3.7, 1.11) + 6.9 / reynolds;
  const real s = -1.8 * std::log10(x);
  return 1.0 / (s * s);
}

/// Equivalent sand-grain roughness of a surface of arithmetic mean roughness Ra (Adams et al. 2012).
inline real sand_grain_roughness_m(real Ra_m) { return 5.863 * require_non_negative("Ra_m", Ra_m); }

/// What the water sheet in the kerf starts from, SI.
struct kerf_water_inputs {
  real water_speed_m_s = 740.0;                    ///< leaving the focusing tube
  real grain_speed_m_s = 700.0;                    ///< leaving the focusing tube
  real water_mass_flow_kg_s = 0.049;
  real abrasive_mass_flow_kg_s = units::kg_per_min(0.18);
  real sheet_width_m = units::mm(1.2);             ///< the width the water runs down (the jet's, 2R)
  real wall_roughness_Ra_m = units::um(5);         ///< Ra of the cut wall (assumed, header)
  real grain_diameter_m = units::mm(0.18);
  real grain_density_kg_m3 = 4100.0;
  real water_density_kg_m3 = 998.2;
  real water_viscosity_Pa_s = 1.0e-3;

  void validate() const {
    require_positive("water_speed_m_s", water_speed_m_s);
    require_positive("grain_speed_m_s", grain_speed_m_s);
    require_positive("water_mass_flow_kg_s", water_mass_flow_kg_s);
    require_non_negative("abrasive_mass_flow_kg_s", abrasive_mass_flow_kg_s);
    require_positive("sheet_width_m", sheet_width_m);
    require_non_negative("wall_roughness_Ra_m", wall_roughness_Ra_m);
    require_positive("grain_diameter_m", grain_diameter_m);
    require_positive("grain_density_kg_m3", grain_density_kg_m3);
    require_positive("water_density_kg_m3", water_density_kg_m3);
    require_positive("water_viscosity_Pa_s", water_viscosity_Pa_s);
  }
};

/// The grains' speed against depth in the kerf's water sheet (header); a SpeedLoss.
class KerfWaterSheet {
 public:
  template <class D = coupling::SchillerNaumann1933>
  explicit KerfWaterSheet(const kerf_water_inputs& in, D drag = {}, real max_depth_m = units::mm(200),
                          real step_m = units::um(20))
      : in_(in) {
    static_assert(coupling::DragLaw<D>, "awj: D does not model awj::coupling::DragLaw");
    in_.validate();
    require_positive("max_depth_m", max_depth_m);
    require_positive("step_m", step_m);
    if (!(max_depth_m / step_m <= 1e7)) throw invalid_argument("max_depth_m / step_m", max_depth_m / step_m, "<= 1e7");
    const real rho = in_.water_density_kg_m3;
    q_ = in_.water_mass_flow_kg_s / in_.sheet_width_m;
    g_ = in_.abrasive_mass_flow_kg_s / in_.sheet_width_m;
    re_ = 4.0 * q_ / in_.water_viscosity_Pa_s;
    ks_ = sand_grain_roughness_m(in_.wall_roughness_Ra_m);
    const real m_p = in_.grain_density_kg_m3 * units::pi * std::pow(in_.grain_diameter_m, 3) / 6.0;
    const coupling::drag_state ds{rho, in_.water_viscosity_Pa_s, 1.0, in_.grain_diameter_m};
    // state {U, v}
    auto rhs = [&](real U, real v, real& dU, real& dv) {
      const real cf = fanning_friction(U);
      const real F = drag.force_N(ds, vec3(U - v, 0.0, 0.0)).x();
      dv = F / (m_p * std::max(v, 1e-6));
      dU = (-0.5 * cf * rho * U * U - g_ * dv) / q_;
    };
    h_ = step_m;
    const std::size_t n = static_cast<std::size_t>(std::ceil(max_depth_m / step_m)) + 1;
    U_.reserve(n);
    v_.reserve(n);
    real U = in_.water_speed_m_s, v = in_.grain_speed_m_s;
    U_.push_back(U);
    v_.push_back(v);
    for (std::size_t i = 1; i < n; ++i) {
      real k1U, k1v, k2U, k2v, k3U, k3v, k4U, k4v;
      rhs(U, v, k1U, k1v);
      rhs(U + 0.5 * h_ * k1U, v + 0.5 * h_ * k1v, k2U, k2v);
      rhs(U + 0.5 * h_ * k2U, v + 0.5 * h_ * k2v, k3U, k3v);
      rhs(U + h_ * k3U, v + h_ * k3v, k4U, k4v);
      U += h_ / 6.0 * (k1U + 2 * k2U + 2 * k3U + k4U);
      v += h_ / 6.0 * (k1v + 2 * k2v + 2 * k3v + k4v);
      if (!(std::isfinite(U) && std::isfinite(v) && U > 0 && v > 0))
        throw instability_error(static_cast<std::int64_t>(i), h_ * static_cast<real>(i), "kerf water sheet", "grain speed", v,
                                "finite and > 0 (step_m too large for the drag relaxation)");
      U_.push_back(U);
      v_.push_back(v);
    }
  }

  /// Fraction of the grains arriving at depth d intercepted by the grains the sheet carries there:
  /// 1 - exp(-6 g / (rho_p d_p v(d))) (header). KerfSection scales the flux by 1 - phi.
  real intercepted_fraction(real d) const noexcept {
    if (!interference_) return 0;
    return -std::expm1(-6.0 * g_ / (in_.grain_density_kg_m3 * in_.grain_diameter_m * grain_speed_m_s(d)));
  }
  /// false: intercepted_fraction is zero (no interference).
  void set_interference(bool on) noexcept { interference_ = on; }
  /// Grain speed at depth d for a grain that left the surface at v0: v0 v(d) / v(0).
  real speed_m_s(real v0, real d) const noexcept { return v0 * grain_speed_m_s(d) / v_.front(); }
  /// Tabulated grain and water speed at depth d (linear interpolation, the last value beyond).
  real grain_speed_m_s(real d) const noexcept { return lookup(v_, d); }
  real water_speed_m_s(real d) const noexcept { return lookup(U_, d); }
  /// Fanning friction coefficient of the sheet at water speed U (Haaland, k_s / 4 delta).
  real fanning_friction(real U) const {
    const real delta = q_ / (in_.water_density_kg_m3 * U);
    return 0.25 * haaland_darcy_friction(re_, ks_ / (4.0 * delta));
  }
  /// l = 2 q / (rho c_f U0): the sheet's speed halves over l with constant c_f and no grains.
  real decay_length_m() const { return 2.0 * q_ / (in_.water_density_kg_m3 * fanning_friction(in_.water_speed_m_s) * in_.water_speed_m_s); }
  real sheet_reynolds() const noexcept { return re_; }
  real water_per_width_kg_s_m() const noexcept { return q_; }
  real grains_per_width_kg_s_m() const noexcept { return g_; }
  const kerf_water_inputs& inputs() const noexcept { return in_; }
  real table_step_m() const noexcept { return h_; }

 private:
  real lookup(const std::vector<real>& t, real d) const noexcept {
    if (!(d > 0)) return t.front();
    const real x = d / h_;
    const std::size_t i = static_cast<std::size_t>(x);
    if (i + 1 >= t.size()) return t.back();
    const real w = x - static_cast<real>(i);
    return t[i] + w * (t[i + 1] - t[i]);
  }

  kerf_water_inputs in_;
  real q_ = 0, g_ = 0, re_ = 0, ks_ = 0, h_ = 0;
  bool interference_ = true;
  std::vector<real> U_, v_;
};

}  // namespace awj::models
