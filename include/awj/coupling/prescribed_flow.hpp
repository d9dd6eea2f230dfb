// awj/coupling/prescribed_flow.hpp: one-way drag on DEM grains from a prescribed water field
// (rung (ii) of the fidelity ladder: DEM grains in a prescribed jet, no SPH).
//
// A FlowField gives the fluid state at a point: `flow_sample sample(const vec3& x_m) const`.
// PrescribedFlowDrag<Field, Drag> is a Simulation coupling: before each step it sets every grain's
// external force to the drag law's force for the local slip (and adds nothing to any water: the
// field is prescribed, so momentum is not exchanged; rung (iii) does that).
//
// NozzleJetField is the field of the AWJ cutting head (Du et al.'s nozzle; axis z, orifice at
// z = 0, flow toward +z): a free water jet from the orifice exit, of radius
// r_j(z) = r_orifice + (z - z_orifice_exit) tan(beta), at the jet speed, in still air. In the
// focusing tube the water moves at the water speed of the reduced model's profile v(z)
// (models::accelerate_grains), so that grains in the tube see the same water speed as the
// one-dimensional ODE and the rungs can be compared. Where the water is in the tube is a choice
// (tube_water_model):
// - filled (the default here, as in the reduced model's default, the classical 1-D tube model;
//   examples/nozzle_mixing takes spray): the water (with the entrained air) fills the bore;
// - jet: the free jet goes on into the tube with its radius r_j(z), capped at the bore; a grain off
//   it is in still air (the study's SPH jet, and the SPH of our two-way window before grains
//   disturb it: water without air stays a coherent core of about the orifice's diameter);
// - spray: the water is spread over the whole bore as a spray, at the volume fraction that carries
//   the jet's mass flow, alpha(z) = r_o^2 U / (R_t^2 v(z)) (capped at 1); a grain is pushed by
//   the momentum flux of the droplets it meets (coupling::DropletImpaction). With
//   water_mass_flow_kg_s given, alpha = m_w / (rho_w v(z) pi R_t^2) instead (a jet whose vena
//   contracta is narrower than the orifice). The two-way window's SPH water does this at times:
//   when grains hit the jet, its particles 0.2-2.8 mm into the tube spread over the bore at the
//   jet's mass flow, and between such events they are a coherent core (docs/validation.md, "The
//   focusing tube's water, session 7").
#pragma once
#include <algorithm>
#include <cmath>
#include <span>
#include <utility>
#include <vector>

#include "../core/errors.hpp"
#include "../core/soa.hpp"
#include "../core/types.hpp"
#include "../geometry/nozzle.hpp"
#include "drag.hpp"

namespace awj::coupling {

/// Fluid state at a point.
struct flow_sample {
  vec3 velocity_m_s = vec3::Zero();
  real density_kg_m3 = 1.2;
  real viscosity_Pa_s = 1.8e-5;
  real fluid_fraction = 1.0;
  bool water = false;  ///< true inside the water (the jet, or the tube's water)
  /// > 0: the water here is a spray of droplets at this volume fraction (density_kg_m3 is then
  /// the water's own); PrescribedFlowDrag applies DropletImpaction there instead of its drag law
  real spray_fraction = 0;
};

template <class F>
concept FlowField = requires(const F& f, const vec3& x) {
  { f.sample(x) } -> std::convertible_to<flow_sample>;
};

struct nozzle_jet_params {
  real z_orifice_exit_m = 1e-3;      ///< where the free jet starts (orifice exit = chamber roof)
  real z_tube_start_m = 0;           ///< focusing tube entrance
  real z_exit_m = 0;                 ///< focusing tube exit
  real orifice_radius_m = 0.165e-3;
  real tube_radius_m = 0.51e-3;
  real jet_speed_m_s = 600;
  real spreading_half_angle_rad = 0.035;  ///< about 2 degrees: a coherent high-speed water jet in air
  real water_density_kg_m3 = 998.2;
  real water_viscosity_Pa_s = 1.0e-3;
  real air_density_kg_m3 = 1.2;
  real air_viscosity_Pa_s = 1.8e-5;
  /// where the water is in the focusing tube (header): the whole bore, the jet's radius, or a spray
  /// over the bore at the jet's mass flow
  enum class tube_water_model { filled, jet, spray };
  tube_water_model tube_water = tube_water_model::filled;
  real water_mass_flow_kg_s = 0;  ///< spray: the water's mass flow (0: the orifice area at the jet speed)
  /// water speed along the tube: (z_m, speed_m_s) pairs, increasing z; empty: jet_speed_m_s
  std::vector<std::pair<real, real>> tube_speed_profile;

  void validate() const {
    require_finite("z_orifice_exit_m", z_orifice_exit_m);
    if (!(z_tube_start_m > z_orifice_exit_m))
      throw invalid_argument("z_tube_start_m", z_tube_start_m, "> z_orifice_exit_m = " + awj::detail::to_text(z_orifice_exit_m));
    if (!(z_exit_m > z_tube_start_m))
      throw invalid_argument("z_exit_m", z_exit_m, "> z_tube_start_m = " + awj::detail::to_text(z_tube_start_m));
    require_positive("orifice_radius_m", orifice_radius_m);
    require_positive("tube_radius_m", tube_radius_m);
    require_positive("jet_speed_m_s", jet_speed_m_s);
    require_in_range("spreading_half_angle_rad", spreading_half_angle_rad, 0.0, 0.5);
    require_positive("water_density_kg_m3", water_density_kg_m3);
    require_positive("water_viscosity_Pa_s", water_viscosity_Pa_s);
    require_positive("air_density_kg_m3", air_density_kg_m3);
    require_positive("air_viscosity_Pa_s", air_viscosity_Pa_s);
    require_non_negative("water_mass_flow_kg_s", water_mass_flow_kg_s);
    for (std::size_t k = 0; k < tube_speed_profile.size(); ++k) {
      require_positive("tube_speed_profile speed", tube_speed_profile[k].second);
      if (k && !(tube_speed_profile[k].first > tube_speed_profile[k - 1].first))
        throw invalid_argument("tube_speed_profile z", tube_speed_profile[k].first, "strictly increasing");
    }
  }
};

/// The field's parameters for a nozzle made by geometry::make_nozzle (orifice exit, tube entrance
/// and exit, orifice and bore radii), a jet speed and the tube's water speed profile (positions
/// from the tube entrance, e.g. models::tube_flow_result's x_m and water_speed_m_s); the other
/// fields keep their defaults.
inline nozzle_jet_params nozzle_jet_params_for(const geometry::Nozzle& nz, real jet_speed_m_s, std::span<const double> x_m,
                                               std::span<const double> water_speed_m_s) {
  if (x_m.size() != water_speed_m_s.size())
    throw invalid_argument("water_speed_m_s size", static_cast<double>(water_speed_m_s.size()),
                           "the size of x_m, " + awj::detail::to_text(static_cast<double>(x_m.size())));
  nozzle_jet_params p;
  p.z_orifice_exit_m = nz.z_chamber_top_m;
  p.z_tube_start_m = nz.z_tube_start_m;
  p.z_exit_m = nz.z_exit_m;
  p.orifice_radius_m = nz.params.orifice_diameter_m / 2;
  p.tube_radius_m = nz.params.tube_diameter_m / 2;
  p.jet_speed_m_s = jet_speed_m_s;
  for (std::size_t k = 0; k < x_m.size(); ++k) p.tube_speed_profile.emplace_back(x_m[k], water_speed_m_s[k]);
  return p;
}

class NozzleJetField {
  using model = nozzle_jet_params::tube_water_model;

 public:
  explicit NozzleJetField(nozzle_jet_params p) : p_(std::move(p)) { p_.validate(); }

  flow_sample sample(const vec3& x) const noexcept {
    flow_sample s;
    s.density_kg_m3 = p_.air_density_kg_m3;
    s.viscosity_Pa_s = p_.air_viscosity_Pa_s;
    const real z = x.z(), r = std::hypot(x.x(), x.y());
    const bool tube = z >= p_.z_tube_start_m;
    if (tube) {
      s.water = r <= (p_.tube_water == model::jet ? std::min(p_.tube_radius_m, jet_radius_m(z)) : p_.tube_radius_m);
    } else if (z >= p_.z_orifice_exit_m) {
      s.water = r <= jet_radius_m(z);
    }
    if (s.water) {
      const real v = water_speed_m_s(z);
      s.density_kg_m3 = p_.water_density_kg_m3;
      if (tube && p_.tube_water == model::spray) s.spray_fraction = spray_fraction(v);
      s.viscosity_Pa_s = p_.water_viscosity_Pa_s;
      s.velocity_m_s = vec3(0, 0, v);
    }
    return s;
  }
  /// Water volume fraction of the spray model at water speed v_m_s: the jet's mass flow (given, or
  /// the orifice area at the jet speed) spread over the bore, capped at 1.
  real spray_fraction(real v_m_s) const noexcept {
    const real ro = p_.orifice_radius_m, rt = p_.tube_radius_m;
    const real m_w = p_.water_mass_flow_kg_s > 0 ? p_.water_mass_flow_kg_s : p_.water_density_kg_m3 * units::pi * ro * ro * p_.jet_speed_m_s;
    return spray_volume_fraction(m_w, p_.water_density_kg_m3, v_m_s, units::pi * rt * rt);
  }
  real jet_radius_m(real z) const noexcept {
    return p_.orifice_radius_m + std::max<real>(0, z - p_.z_orifice_exit_m) * std::tan(p_.spreading_half_angle_rad);
  }
  /// Water speed on the axis at z: the jet speed in the chamber, the profile in the tube.
  real water_speed_m_s(real z) const noexcept {
    const auto& t = p_.tube_speed_profile;
    if (z < p_.z_tube_start_m || t.empty()) return p_.jet_speed_m_s;
    const real zt = z - p_.z_tube_start_m;  // profile positions are measured from the tube entrance
    if (zt <= t.front().first) return t.front().second;
    for (std::size_t k = 1; k < t.size(); ++k)
      if (zt <= t[k].first) {
        const real w = (zt - t[k - 1].first) / (t[k].first - t[k - 1].first);
        return t[k - 1].second + w * (t[k].second - t[k - 1].second);
      }
    return t.back().second;
  }
  const nozzle_jet_params& params() const noexcept { return p_; }

 private:
  nozzle_jet_params p_;
};

/// A uniform stream (tests, and the drag-ODE comparison).
struct UniformFlow {
  vec3 velocity_m_s = vec3::Zero();
  real density_kg_m3 = 998.2;
  real viscosity_Pa_s = 1.0e-3;
  flow_sample sample(const vec3&) const noexcept { return {velocity_m_s, density_kg_m3, viscosity_Pa_s, 1.0, true, 0}; }
};

/// Simulation coupling: drag from a prescribed field on the DEM grains (one-way).
template <class Field, class Drag>
class PrescribedFlowDrag {
  static_assert(FlowField<Field>, "awj: Field does not model awj::coupling::FlowField (needs flow_sample sample(const vec3&) const)");
  static_assert(DragLaw<Drag>, "awj: Drag does not model awj::coupling::DragLaw (needs vec3 force_N(const drag_state&, const vec3&) const)");

 public:
  PrescribedFlowDrag(Field field, Drag drag) : field_(std::move(field)), drag_(std::move(drag)) {}

  template <class Sim>
  void before_step(Sim& sim, real /*dt*/) {
    auto& dem = sim.dem();
    auto& g = dem.grains();
    const auto x = g.template span<awj::field::position<3>>();
    const auto v = g.template span<awj::field::velocity<3>>();
    const auto rad = g.template span<awj::field::radius>();
    const auto f = dem.external_force();
    const auto n = static_cast<index_t>(x.size());
    // Few grains (hundreds) in a nozzle: a parallel region would cost more than the loop.
#pragma omp parallel for schedule(static) if (n > 4096)
    for (index_t i = 0; i < n; ++i) {
      const flow_sample s = field_.sample(x[i]);
      if (s.spray_fraction > 0) {
        const drag_state st{s.density_kg_m3, s.viscosity_Pa_s, s.spray_fraction, 2 * rad[i]};
        f[i] = DropletImpaction{}.force_N(st, s.velocity_m_s - v[i]);
      } else {
        const drag_state st{s.density_kg_m3, s.viscosity_Pa_s, s.fluid_fraction, 2 * rad[i]};
        f[i] = drag_.force_N(st, s.velocity_m_s - v[i]);
      }
    }
  }
  const Field& field() const noexcept { return field_; }
  /// Checkpoint (issue 11): the drag is recomputed from the grains before every step.
  static constexpr bool checkpoint_stateless = true;

 private:
  Field field_;
  Drag drag_;
};

}  // namespace awj::coupling
