// awj/models/jet_structure.hpp: the abrasive jet between the focusing tube and the workpiece.
//
// - Spreading (Yanaida): R = d_n / 2 + C g(h) h in the reference study's notation. The study does
//   not give g; we use g = 1, i.e. a linear spreading R(h) = d_n/2 + C h (a constant divergence
//   half-angle atan C), with d_n the diameter the jet leaves (the focusing tube, 1.02 mm, for an
//   abrasive jet). C is an input; the kerf case uses C = tan(2 deg) (see cases/kerf_case.hpp).
// - Impact force (Momber & Kovacevic 1998, as quoted by the study): F = pi rho_w d^2 v^2 / 8,
//   i.e. the stagnation pressure rho v^2 / 2 on the jet area pi d^2 / 4.
// - Radial particle-flux profiles (JetProfile policies): the fraction of the grain mass flow
//   per unit area at radius r from the axis for a jet of radius R, normalised so that
//   integral over the plane of flux_per_m2 = 1. Grain speed is taken uniform across the jet.
#pragma once
#include <cmath>
#include <concepts>

#include "../core/errors.hpp"
#include "../core/types.hpp"
#include "../core/units.hpp"

namespace awj::models {

/// Yanaida spreading radius with g = 1 (linear): R = d_n / 2 + C h, metres.
inline real yanaida_radius_m(real exit_diameter_m, real spreading_coefficient, real standoff_m) {
  require_positive("exit_diameter_m", exit_diameter_m);
  require_non_negative("spreading_coefficient", spreading_coefficient);
  require_non_negative("standoff_m", standoff_m);
  return 0.5 * exit_diameter_m + spreading_coefficient * standoff_m;
}

/// Momber impact force of a jet of diameter d and speed v: F = pi rho d^2 v^2 / 8, newtons.
inline real momber_impact_force_N(real density_kg_m3, real jet_diameter_m, real speed_m_s) {
  require_positive("density_kg_m3", density_kg_m3);
  require_positive("jet_diameter_m", jet_diameter_m);
  require_non_negative("speed_m_s", speed_m_s);
  return units::pi * density_kg_m3 * jet_diameter_m * jet_diameter_m * speed_m_s * speed_m_s / 8.0;
}

/// A radial flux profile: flux_per_m2(r, R) >= 0 integrating to 1 over the plane, zero for
/// r > support_radius_m(R).
template <class P>
concept JetProfile = requires(const P& p, real r, real R) {
  { p.flux_per_m2(r, R) } -> std::convertible_to<real>;
  { p.support_radius_m(R) } -> std::convertible_to<real>;
};

/// Uniform ("top-hat") jet: every grain inside R, evenly spread. The uniform-jet assumption the
/// reference study compares against.
struct TopHatProfile {
  real flux_per_m2(real r, real R) const noexcept { return r <= R ? 1.0 / (units::pi * R * R) : 0.0; }
  real support_radius_m(real R) const noexcept { return R; }
};

/// Parabolic profile 2/(pi R^2) (1 - r^2/R^2): peaked on the axis, zero at the jet edge R (no
/// grain outside the spread jet). The default of the kerf case.
struct ParabolicProfile {
  real flux_per_m2(real r, real R) const noexcept {
    if (r >= R) return 0.0;
    const real s = r / R;
    return 2.0 / (units::pi * R * R) * (1.0 - s * s);
  }
  real support_radius_m(real R) const noexcept { return R; }
};

/// Gaussian profile with sigma = R / 2 (R holds 86.5 % of the flux), cut at 3 R (6 sigma,
/// where the flux is 1.5e-8 of the axis value; the cut mass, 1.5e-8 of the total, is dropped).
struct GaussianProfile {
  real flux_per_m2(real r, real R) const noexcept {
    if (r > 3.0 * R) return 0.0;
    const real sigma = 0.5 * R;
    return std::exp(-0.5 * r * r / (sigma * sigma)) / (2.0 * units::pi * sigma * sigma);
  }
  real support_radius_m(real R) const noexcept { return 3.0 * R; }
};

}  // namespace awj::models
