// awj/coupling/entrained_air.hpp: the air a round high-speed water jet draws along with it, as a
// prescribed FlowField (coupling/prescribed_flow.hpp), for the drag of that air on DEM grains.
//
// Axis z, the jet (radius r_o, speed U, water density rho_w, mass flow m_w = rho_w U pi r_o^2; for
// a jet of known mass flow, r_o is the radius of the solid column at U that carries it) enters the
// air (density rho_a) at z_0 and runs toward +z.
//
// Free jet. Ricou & Spalding (1961), "Measurements of entrainment by axisymmetrical turbulent
// jets", J. Fluid Mech. 11(1) 21-32: the mass flow of a round jet grows with the distance from
// its nozzle as
//   m(z) / m_w = K (z - z_0) / d_j sqrt(rho_a / rho_w),   K = 0.32, d_j = 2 r_o,
// so the jet draws in air at the constant rate e = dm_e/dz = K sqrt(rho_a / rho_w) m_w / d_j per
// unit length (= 0.282 sqrt(rho_a J) with J = m_w U the jet's momentum flux). Their jets were gas
// jets (density ratios 0.07-1.3) measured far from the nozzle; a water jet in air (density ratio
// about 830) over a few of its equivalent diameters d_j sqrt(rho_w / rho_a) is outside that
// range: the law is an extrapolation there and an upper bound (docs/coupling.md, "The entrained
// air").
//
// The field (mass conserving by construction, air incompressible at rho_a):
// - co-flow: the entrained air m_e(z) moves with the jet at U (no slip between the air and the
//   jet's droplets) in the annulus r_o < r < r_m(z) about the water, r_m^2 = r_o^2 + m_e / (pi rho_a U);
//   inside r_m the field is U along z (within r_o that is the water's place: a grain there feels
//   the water, whose drag is about rho_w / rho_a = 830 times the air's);
// - inflow: outside r_m, a line sink of strength e: u_r = -e / (2 pi rho_a r), u_z = 0. The flux
//   through a cylinder of radius r > r_m between z_1 and z_2 is e (z_2 - z_1) inward; both parts
//   are divergence-free, and the inflow's flux through the co-flow's edge r_m(z) is the co-flow's
//   growth, rho_a U pi d(r_m^2)/dz = e (the two meet at a shear layer).
// Confined (confined = true, the default): the jet in the AWJ head's mixing chamber, sealed but
// for the abrasive inlet and the focusing tube (entrance z_t, bore radius R_t, exit z_x). The air
// the jet draws is the air that passes through the nozzle, m_a: in at the inlet, out through the
// tube. The tube carries at most the air that fills its bore around the water at the jet's speed,
//   m_cap = rho_a U pi (R_t^2 - r_o^2)
// (no air faster than the water that drives it: our bound, not a measurement), and the free jet
// could draw at most m_free = e_free (z_t - z_0). m_a is given (air_mass_flow_kg_s) or, by default,
// the smaller of the two. In the chamber (z_0 < z < z_t) the jet draws it at the uniform rate
// e = m_a / (z_t - z_0) (the free law's linear growth scaled to the through-flow: the chamber's
// suction adjusts until the jet draws what the inlet supplies; the further air a free jet would
// entrain recirculates inside the chamber, which is not modelled). In the tube the co-flow keeps
// m_a at U within r_m(z_t) <= R_t; the bore outside r_m (m_a < m_cap) holds still air. Upstream of
// z_0, beyond the bore in the tube and past the tube's exit the field is still air.
// The real inflow comes through the inlet on one side of the chamber; the field is its
// axisymmetric mean. The air's momentum (m_a U: 0.3 N at the options' defaults, a 600 m/s jet from
// a 0.33 mm orifice into a 1.02 mm tube, against the water's 31 N) is not taken from the water, and
// the air's drag on grains is not given back to it: a drag coupling with this field is one-way.
#pragma once
#include <algorithm>
#include <cmath>

#include "../core/errors.hpp"
#include "../core/types.hpp"
#include "../core/units.hpp"
#include "../geometry/nozzle.hpp"
#include "prescribed_flow.hpp"

namespace awj::coupling {

struct entrained_air_options {
  real z_jet_start_m = 1e-3;   ///< z_0: where the water jet enters the air (the orifice exit)
  real z_tube_start_m = 0;     ///< z_t: focusing tube entrance (confined)
  real z_tube_exit_m = 0;      ///< z_x: focusing tube exit (confined)
  real jet_radius_m = 0.165e-3;  ///< r_o: the water column's radius (its mass flow is rho_w U pi r_o^2)
  real tube_radius_m = 0.51e-3;
  real jet_speed_m_s = 600;
  real water_density_kg_m3 = 998.2;
  real air_density_kg_m3 = 1.2;
  real air_viscosity_Pa_s = 1.8e-5;
  real entrainment_coefficient = 0.32;  ///< K of Ricou & Spalding (1961)
  bool confined = true;                 ///< false: the free jet's law everywhere downstream of z_0 (no tube)
  /// confined: the air through the nozzle; 0: the smaller of the tube's capacity and the free jet's
  /// entrainment over the chamber (header)
  real air_mass_flow_kg_s = 0;

  real water_mass_flow_kg_s() const noexcept { return water_density_kg_m3 * jet_speed_m_s * units::pi * jet_radius_m * jet_radius_m; }
  /// e_free = K sqrt(rho_a / rho_w) m_w / d_j (Ricou & Spalding 1961).
  real free_jet_rate_kg_s_m() const noexcept {
    return entrainment_coefficient * std::sqrt(air_density_kg_m3 / water_density_kg_m3) * water_mass_flow_kg_s() / (2 * jet_radius_m);
  }
  /// m_cap = rho_a U pi (R_t^2 - r_o^2): the bore around the water filled with air at the jet's speed.
  real tube_capacity_kg_s() const noexcept {
    return air_density_kg_m3 * jet_speed_m_s * units::pi * (tube_radius_m * tube_radius_m - jet_radius_m * jet_radius_m);
  }
  /// m_free = e_free (z_t - z_0): what the free jet draws over the chamber.
  real free_jet_chamber_kg_s() const noexcept { return free_jet_rate_kg_s_m() * (z_tube_start_m - z_jet_start_m); }

  void validate() const {
    require_finite("z_jet_start_m", z_jet_start_m);
    require_positive("jet_radius_m", jet_radius_m);
    require_positive("jet_speed_m_s", jet_speed_m_s);
    require_positive("water_density_kg_m3", water_density_kg_m3);
    require_positive("air_density_kg_m3", air_density_kg_m3);
    require_positive("air_viscosity_Pa_s", air_viscosity_Pa_s);
    require_in_range("entrainment_coefficient", entrainment_coefficient, 0.0, 10.0);
    if (!confined) return;
    if (!(z_tube_start_m > z_jet_start_m))
      throw invalid_argument("z_tube_start_m", z_tube_start_m, "> z_jet_start_m = " + awj::detail::to_text(z_jet_start_m));
    if (!(z_tube_exit_m > z_tube_start_m))
      throw invalid_argument("z_tube_exit_m", z_tube_exit_m, "> z_tube_start_m = " + awj::detail::to_text(z_tube_start_m));
    if (!(std::isfinite(tube_radius_m) && tube_radius_m > jet_radius_m))
      throw invalid_argument("tube_radius_m", tube_radius_m, "> jet_radius_m = " + awj::detail::to_text(jet_radius_m));
    const real most = std::min(tube_capacity_kg_s(), free_jet_chamber_kg_s());
    require_in_range("air_mass_flow_kg_s", air_mass_flow_kg_s, 0.0, most);
  }
};

/// The field's options for a nozzle made by geometry::make_nozzle, a jet speed and the jet's water
/// mass flow (0: the orifice's full area at the jet speed); the jet enters the air at the orifice
/// exit, the chamber's roof, as the column of radius sqrt(m_w / (rho_w U pi)); the other fields keep
/// their defaults.
inline entrained_air_options entrained_air_options_for(const geometry::Nozzle& nz, real jet_speed_m_s, real water_mass_flow_kg_s = 0) {
  require_non_negative("water_mass_flow_kg_s", water_mass_flow_kg_s);
  entrained_air_options p;
  p.z_jet_start_m = nz.z_chamber_top_m;
  p.z_tube_start_m = nz.z_tube_start_m;
  p.z_tube_exit_m = nz.z_exit_m;
  p.tube_radius_m = nz.params.tube_diameter_m / 2;
  p.jet_speed_m_s = jet_speed_m_s;
  p.jet_radius_m = water_mass_flow_kg_s > 0 ? std::sqrt(water_mass_flow_kg_s / (p.water_density_kg_m3 * jet_speed_m_s * units::pi))
                                            : nz.params.orifice_diameter_m / 2;
  return p;
}

/// The entrained air (header). A FlowField: sample(x) is air (density, viscosity) moving at the
/// field's velocity, never water.
class EntrainedAir {
 public:
  explicit EntrainedAir(entrained_air_options p) : p_(p) {
    p_.validate();
    if (p_.confined) {
      air_kg_s_ = p_.air_mass_flow_kg_s > 0 ? p_.air_mass_flow_kg_s : std::min(p_.tube_capacity_kg_s(), p_.free_jet_chamber_kg_s());
      rate_ = air_kg_s_ / (p_.z_tube_start_m - p_.z_jet_start_m);
    } else {
      rate_ = p_.free_jet_rate_kg_s_m();
    }
  }

  /// e(z): the air drawn in per unit length at height z (kg/s/m): the chamber's (or the free jet's)
  /// rate downstream of z_0, 0 upstream and in the tube.
  real entrainment_rate_kg_s_m(real z) const noexcept {
    if (!(z > p_.z_jet_start_m)) return 0;
    if (p_.confined && z >= p_.z_tube_start_m) return 0;
    return rate_;
  }
  /// m_e(z): the air moving with the jet at height z (kg/s).
  real entrained_mass_flow_kg_s(real z) const noexcept {
    if (!(z > p_.z_jet_start_m)) return 0;
    if (p_.confined) {
      if (z > p_.z_tube_exit_m) return 0;
      if (z >= p_.z_tube_start_m) return air_kg_s_;
    }
    return rate_ * (z - p_.z_jet_start_m);
  }
  /// r_m(z), the co-flow's outer radius: r_m^2 = r_o^2 + m_e / (pi rho_a U).
  real coflow_radius_m(real z) const noexcept {
    const real ro = p_.jet_radius_m;
    return std::sqrt(ro * ro + entrained_mass_flow_kg_s(z) / (units::pi * p_.air_density_kg_m3 * p_.jet_speed_m_s));
  }
  /// The air through the nozzle (confined; 0 for a free jet).
  real air_mass_flow_kg_s() const noexcept { return air_kg_s_; }

  vec3 velocity_m_s(const vec3& x) const noexcept {
    const real z = x.z();
    if (!(z > p_.z_jet_start_m)) return vec3::Zero();
    const real r = std::hypot(x.x(), x.y());
    if (p_.confined && z >= p_.z_tube_start_m && (z > p_.z_tube_exit_m || r > p_.tube_radius_m)) return vec3::Zero();
    if (r < coflow_radius_m(z)) return vec3(0, 0, p_.jet_speed_m_s);
    const real e = entrainment_rate_kg_s_m(z);
    if (!(e > 0)) return vec3::Zero();
    const real ur = -e / (2 * units::pi * p_.air_density_kg_m3 * r);  // r >= r_m >= r_o > 0
    return vec3(ur * x.x() / r, ur * x.y() / r, 0);
  }
  flow_sample sample(const vec3& x) const noexcept {
    flow_sample s;
    s.velocity_m_s = velocity_m_s(x);
    s.density_kg_m3 = p_.air_density_kg_m3;
    s.viscosity_Pa_s = p_.air_viscosity_Pa_s;
    return s;
  }
  const entrained_air_options& options() const noexcept { return p_; }

 private:
  entrained_air_options p_;
  real rate_ = 0, air_kg_s_ = 0;
};

}  // namespace awj::coupling
