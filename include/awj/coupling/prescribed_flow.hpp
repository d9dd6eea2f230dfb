// awj/coupling/prescribed_flow.hpp: one-way drag on DEM grains from a prescribed water field
// (rung (ii) of the fidelity ladder: DEM grains in a prescribed jet, no SPH).
//
// A FlowField gives the fluid state at a point: `flow_sample sample(const vec3& x_m) const`.
// PrescribedFlowDrag<Field, Drag> is a Simulation coupling: before each step it sets every grain's
// external force to the drag law's force for the local slip (or adds it, with
// prescribed_drag_options::add_to_force; and adds nothing to any water: the
// field is prescribed, so momentum is not exchanged; rung (iii) does that). By default the slip is
// the centre's; with prescribed_drag_options::surface_drag the force is spread over the grain's
// surface (surface_drag_N at an edge of the water, surface_drag_gradient_N elsewhere), so water
// that changes across the grain pushes it sideways.
//
// NozzleJetField is the field of the AWJ cutting head (Du et al.'s nozzle; axis z, orifice at
// z = 0, flow toward +z): a free water jet from the orifice exit, of radius
// r_j(z) = r_orifice + (z - z_orifice_exit) tan(beta), at the jet speed, in still air: solid water
// out to r_j (jet_profile top_hat, the default here) or a Gaussian spray of the same spread
// carrying the jet's mass flow (gaussian; examples/nozzle_mixing takes it). In the
// focusing tube the water moves at the water speed of the reduced model's profile v(z)
// (models::accelerate_grains), so that grains in the tube see the same water speed as the
// one-dimensional ODE and the rungs can be compared. Where the water is in the tube is a choice
// (tube_water_model):
// - filled (the classical 1-D tube model): the water (with the entrained air) fills the bore, a
//   continuum that carries 10-12 times the orifice's mass flow at the study's conditions;
// - jet: the free jet goes on into the tube with its radius r_j(z), capped at the bore; a grain off
//   it is in still air (the study's SPH jet, and the SPH of our two-way window before grains
//   disturb it: water without air stays a coherent core of about the orifice's diameter);
// - spray (the default, as in the reduced model's default: it conserves the water's mass flow):
//   the water is spread over the whole bore as a spray, at the volume fraction that carries
//   the jet's mass flow, alpha(z) = r_o^2 U / (R_t^2 v(z)) (capped at 1); a grain is pushed by
//   the momentum flux of the droplets it meets (coupling::DropletImpaction). With
//   water_mass_flow_kg_s given, alpha = m_w / (rho_w v(z) pi R_t^2) instead (a jet whose vena
//   contracta is narrower than the orifice). The two-way window's SPH water does this at times:
//   when grains hit the jet, its particles 0.2-2.8 mm into the tube spread over the bore at the
//   jet's mass flow, and between such events they are a coherent core (docs/coupling.md, "The
//   focusing tube's water").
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

/// A FlowField that knows where its water ends: `straddles_boundary(x, r)` is true when the ball
/// of radius r about x may hold both water and no water (conservative: true near any boundary),
/// and false when the ball is wholly in one region. PrescribedFlowDrag then integrates the drag
/// over the grain's wetted surface (surface_drag_N) instead of taking the centre's sample.
template <class F>
concept BoundaryAwareFlowField = FlowField<F> && requires(const F& f, const vec3& x, real r) {
  { f.straddles_boundary(x, r) } -> std::convertible_to<bool>;
};

struct nozzle_jet_options {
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
  /// the chamber's jet: water at its full density out to the spreading radius r_j(z) (top_hat), or
  /// a spray carrying the jet's mass flow with a Gaussian profile of the same spread (gaussian):
  /// alpha(r, z) = alpha_0(z) exp(-r^2 / b^2), b = r_j(z) / sqrt(2) (the top hat's second moment),
  /// alpha_0 = m_w / (rho_w U pi b^2) capped at 1; the water ends where alpha falls to
  /// gaussian_cutoff of alpha_0 (r = 3.03 b)
  enum class jet_profile_model { top_hat, gaussian };
  jet_profile_model jet_profile = jet_profile_model::top_hat;
  static constexpr real gaussian_cutoff = 1e-4;
  tube_water_model tube_water = tube_water_model::spray;
  real water_mass_flow_kg_s = 0;  ///< spray: the water's mass flow (0: the orifice area at the jet speed)
  /// water speed along the tube: (z_m, speed_m_s) pairs, increasing z; empty: jet_speed_m_s
  std::vector<std::pair<real, real>> tube_speed_profile{};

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
inline nozzle_jet_options nozzle_jet_options_for(const geometry::Nozzle& nz, real jet_speed_m_s, std::span<const real> x_m,
                                               std::span<const real> water_speed_m_s) {
  if (x_m.size() != water_speed_m_s.size())
    throw invalid_argument("water_speed_m_s size", static_cast<double>(water_speed_m_s.size()),
                           "the size of x_m, " + awj::detail::to_text(static_cast<double>(x_m.size())));
  nozzle_jet_options p;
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
  using model = nozzle_jet_options::tube_water_model;
  using profile = nozzle_jet_options::jet_profile_model;

 public:
  explicit NozzleJetField(nozzle_jet_options p) : p_(std::move(p)) {
    p_.validate();
    tan_spread_ = std::tan(p_.spreading_half_angle_rad);  // once, not per sample: per sample it costs about 5 % of a one-way run (perf)
    cos_spread_ = std::cos(p_.spreading_half_angle_rad);
  }

  flow_sample sample(const vec3& x) const noexcept {
    flow_sample s;
    s.density_kg_m3 = p_.air_density_kg_m3;
    s.viscosity_Pa_s = p_.air_viscosity_Pa_s;
    const real z = x.z(), r = std::hypot(x.x(), x.y());
    const bool tube = z >= p_.z_tube_start_m;
    if (tube) {
      s.water = r <= tube_water_radius_m(z);
    } else if (z >= p_.z_orifice_exit_m) {
      s.water = r <= chamber_water_radius_m(z);
    }
    if (s.water) {
      const real v = water_speed_m_s(z);
      s.density_kg_m3 = p_.water_density_kg_m3;
      if (tube && p_.tube_water == model::spray) s.spray_fraction = spray_fraction(v);
      if (!tube && p_.jet_profile == profile::gaussian) {
        const real b = gaussian_width_m(z), a = gaussian_axis_fraction(z) * std::exp(-r * r / (b * b));
        if (a < 1) s.spray_fraction = a;  // a coherent core (alpha = 1, near the orifice) is a continuum
      }
      s.viscosity_Pa_s = p_.water_viscosity_Pa_s;
      s.velocity_m_s = vec3(0, 0, v);
    }
    return s;
  }
  /// Distance from x to the nearest water (0 inside): the chamber's jet (a cone frustum from the
  /// orifice exit to the tube entrance) and the tube's water (a cylinder of the bore, or of the
  /// jet's radius with tube_water = jet). Exact to first order in the spreading angle (the cone's
  /// slant is taken as cos(beta) times the radial gap).
  real distance_to_water_m(const vec3& x) const noexcept {
    const real z = x.z(), r = std::hypot(x.x(), x.y());
    const real zo = p_.z_orifice_exit_m, zt = p_.z_tube_start_m, ze = p_.z_exit_m, cb = cos_spread_;
    real jet;  // to the chamber's jet
    if (z < zo) jet = std::hypot(zo - z, std::max<real>(0, r - chamber_water_radius_m(zo)));
    else if (z < zt) jet = std::max<real>(0, r - chamber_water_radius_m(z)) * cb;
    else jet = std::hypot(z - zt, std::max<real>(0, r - chamber_water_radius_m(zt)));
    const real rw = tube_water_radius_m(std::clamp(z, zt, ze));
    const real dz = z < zt ? zt - z : z > ze ? z - ze : 0;
    return std::min(jet, std::hypot(dz, std::max<real>(0, r - rw)));
  }
  /// BoundaryAwareFlowField: the ball (x, radius_m) may reach across the water's edge: the jet's
  /// surface in the chamber, the jet's start (orifice exit), the tube entrance (where the water's
  /// radius changes) and, with tube_water = jet, the jet's surface in the tube. The bore's edge in
  /// a filled or sprayed tube is the wall, not an edge of the water.
  bool straddles_boundary(const vec3& x, real radius_m) const noexcept {
    if (!(distance_to_water_m(x) < radius_m)) return false;  // wholly dry
    const real z = x.z(), r = std::hypot(x.x(), x.y()), a = radius_m;
    const real zo = p_.z_orifice_exit_m, zt = p_.z_tube_start_m, cb = cos_spread_;
    // in the chamber: wholly in the top hat? (the Gaussian spray has no edge worth the name: its
    // cut-off holds 1e-4 of the axis' water; its smooth variation is surface_drag_gradient_N's)
    if (z - a >= zo && z + a < zt) return p_.jet_profile == profile::top_hat && (jet_radius_m(z) - r) * cb < a;
    if (z - a >= zt) {
      const real rw = tube_water_radius_m(z);
      return rw < p_.tube_radius_m && rw - r < a;
    }
    return true;  // across the orifice exit or the tube entrance
  }
  /// Water volume fraction of the spray model at water speed v_m_s: the jet's mass flow (given, or
  /// the orifice area at the jet speed) spread over the bore, capped at 1.
  real spray_fraction(real v_m_s) const noexcept {
    const real rt = p_.tube_radius_m;
    return spray_volume_fraction(water_mass_flow_kg_s(), p_.water_density_kg_m3, v_m_s, units::pi * rt * rt);
  }
  real jet_radius_m(real z) const noexcept {
    return p_.orifice_radius_m + std::max<real>(0, z - p_.z_orifice_exit_m) * tan_spread_;
  }
  /// Radius of the chamber's water at z: the top hat's r_j(z), or where the Gaussian spray falls to
  /// gaussian_cutoff of its axis value.
  real chamber_water_radius_m(real z) const noexcept {
    if (p_.jet_profile == profile::top_hat) return jet_radius_m(z);
    return gaussian_width_m(z) * std::sqrt(-std::log(nozzle_jet_options::gaussian_cutoff));
  }
  /// The Gaussian spray's width b(z) = r_j(z) / sqrt(2) and its axis volume fraction (capped at 1).
  real gaussian_width_m(real z) const noexcept { return jet_radius_m(z) / std::sqrt(2.0); }
  real gaussian_axis_fraction(real z) const noexcept {
    const real b = gaussian_width_m(z);
    return spray_volume_fraction(water_mass_flow_kg_s(), p_.water_density_kg_m3, p_.jet_speed_m_s, units::pi * b * b);
  }
  /// The jet's mass flow: given, or the orifice area at the jet speed.
  real water_mass_flow_kg_s() const noexcept {
    const real ro = p_.orifice_radius_m;
    return p_.water_mass_flow_kg_s > 0 ? p_.water_mass_flow_kg_s : p_.water_density_kg_m3 * units::pi * ro * ro * p_.jet_speed_m_s;
  }
  /// Radius of the tube's water at z (in the tube): the bore, or the jet's radius capped at it.
  real tube_water_radius_m(real z) const noexcept {
    return p_.tube_water == model::jet ? std::min(p_.tube_radius_m, jet_radius_m(z)) : p_.tube_radius_m;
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
  const nozzle_jet_options& options() const noexcept { return p_; }

 private:
  nozzle_jet_options p_;
  real tan_spread_ = 0, cos_spread_ = 1;  // of spreading_half_angle_rad
};

/// A uniform stream (tests, and the drag-ODE comparison).
struct UniformFlow {
  vec3 velocity_m_s = vec3::Zero();
  real density_kg_m3 = 998.2;
  real viscosity_Pa_s = 1.0e-3;
  flow_sample sample(const vec3&) const noexcept { return {velocity_m_s, density_kg_m3, viscosity_Pa_s, 1.0, true, 0}; }
};

/// The force on a whole grain of diameter d in the fluid state s at slip `slip`: DropletImpaction
/// where s is a spray (spray_fraction > 0), else the drag law. What PrescribedFlowDrag applies at a
/// grain's centre, and the magnitude the surface rules below spread over its surface.
template <class Drag>
vec3 sample_drag_N(const Drag& drag, const flow_sample& s, real d, const vec3& slip) noexcept {
  if (s.spray_fraction > 0) return DropletImpaction{}.force_N(drag_state{s.density_kg_m3, s.viscosity_Pa_s, s.spray_fraction, d}, slip);
  return drag.force_N(drag_state{s.density_kg_m3, s.viscosity_Pa_s, s.fluid_fraction, d}, slip);
}

/// Quadrature of surface_drag_N: azimuths about the slip, polar scan points per azimuth, and
/// bisections of each wet/dry transition (the edge is then placed to (pi/2) / 6 / 2^8 = 1e-3 rad).
struct surface_drag_quadrature {
  static constexpr int azimuths = 48, polar_scan = 6, bisections = 8, search = 128;
};

/// The drag on a grain (centre x_m, velocity v_m_s, radius radius_m) that is partly in the water,
/// by the local-inclination (Newtonian impact) distribution of the drag law over its wetted front:
/// the water pushes on each surface element facing it (outward normal n, n . w < 0, w the water's
/// slip) with a pressure proportional to (n . w / |w|)^2, along -n, scaled so that a grain wholly
/// in a uniform stream gets exactly the drag law's force:
///   F = sum over the wetted front of |F_law(s, w)| (2 / pi) (n . w-hat)^2 (-n) dOmega,
/// where (2/pi) integral over the whole front of (n . w-hat)^2 (-n) dOmega = w-hat. A grain half in a
/// stream with a plane edge through its centre gets F_law / 2 along the stream and F_law / 4 away
/// from the water, a grain whose cap of depth delta is wet gets (F_law / 4) sin^4(psi) sideways,
/// cos(psi) = 1 - delta / R (integrals in docs/coupling.md). That is the force the SPH window's
/// penalty contact gives (docs/validation/two-way-window.md: the SPH jet turns back a
/// grain that reaches its surface and pushes out one half in it) and a drag law on the centre's
/// sample cannot: it has no sideways force and is all or nothing at the edge.
/// The water's state is sampled at the middle of each wetted arc (its density, speed, spray
/// fraction set |F_law| there); the direction of the slip is that of the centre if it is wet, else
/// of the first wet point found (one water velocity per grain: the jet's is uniform). The dry part
/// of the front keeps the drag law of the dry state (air: about 1e-3 of the water's) in proportion
/// to its share of the front. The grain's spin is ignored, as in the drag laws.
/// Integration: along azimuths phi about the slip, the wetted polar arcs are found by a scan and
/// bisection of the field's `water` flag, and (n . w-hat)^2 (-n) sin(theta) is integrated over each
/// arc in closed form; the azimuths are the midpoint rule (exact for a wholly wet grain; for a wet
/// cap of half-angle psi within about 5 h^2 / (24 psi^2), h = 2 pi / 48: 1.8 % at a depth of R / 10;
/// docs/coupling.md). About 800 field samples for one edge (48 x (7 + 8 + 1)), plus up to 128 when the centre is dry.
template <class Field, class Drag>
vec3 surface_drag_N(const Field& field, const Drag& drag, const vec3& x_m, const vec3& v_m_s, real radius_m) noexcept {
  using Q = surface_drag_quadrature;
  const real a = radius_m, d = 2 * radius_m;
  const real golden_angle = units::pi * (3 - std::sqrt(5.0));
  const flow_sample centre = field.sample(x_m);
  flow_sample wet = centre, dry = centre;
  bool have_dry = !centre.water;
  if (!centre.water) {
    // a wet point on the surface: a golden-spiral set of Q::search points (one per 0.1 sr: a wet
    // cap much smaller than that can go unseen; its force is below 1e-3 of the law's)
    bool found = false;
    for (int k = 0; k < Q::search && !found; ++k) {
      const real zk = 1 - 2 * (k + 0.5) / Q::search, rk = std::sqrt(1 - zk * zk), pk = golden_angle * (k + 0.5);
      const flow_sample s = field.sample(x_m + a * vec3(rk * std::cos(pk), rk * std::sin(pk), zk));
      if (s.water) wet = s, found = true;
    }
    if (!found) return sample_drag_N(drag, centre, d, centre.velocity_m_s - v_m_s);
  }
  const vec3 w = wet.velocity_m_s - v_m_s;
  const real wn = w.norm();
  if (!(wn > 0)) return sample_drag_N(drag, centre, d, centre.velocity_m_s - v_m_s);
  const vec3 e3 = w / wn;
  const vec3 e1 = (std::abs(e3.x()) < 0.9 ? vec3(1, 0, 0) : vec3(0, 1, 0)).cross(e3).normalized();
  const vec3 e2 = e3.cross(e1);
  constexpr real half_pi = units::pi / 2;
  const real dphi_w = (2 / units::pi) * (2 * units::pi / Q::azimuths);  // (2/pi) dphi
  // closed forms over a polar arc: axial int cos^3 sin = -cos^4/4, lateral int cos^2 sin^2 = t/8 - sin 4t / 32
  auto axial = [](real t) { const real c = std::cos(t); return -c * c * c * c / 4; };
  auto lateral = [](real t) { return t / 8 - std::sin(4 * t) / 32; };
  vec3 F = vec3::Zero();
  real wet_share = 0;  // share of the front's drag integral that is wet (1: wholly wet)
  for (int jphi = 0; jphi < Q::azimuths; ++jphi) {
    const real phi = (jphi + 0.5) * (2 * units::pi / Q::azimuths);
    const vec3 radial = std::cos(phi) * e1 + std::sin(phi) * e2;
    auto point = [&](real t) -> vec3 { return x_m + a * (-std::cos(t) * e3 + std::sin(t) * radial); };
    auto add_arc = [&](real t0, real t1) {
      const flow_sample s = field.sample(point(0.5 * (t0 + t1)));
      if (!s.water) return;  // a dry sliver between two scan points: the arc is not wet after all
      const real ax = axial(t1) - axial(t0), lat = lateral(t1) - lateral(t0);
      wet_share += dphi_w * ax;
      F += sample_drag_N(drag, s, d, s.velocity_m_s - v_m_s).norm() * dphi_w * (ax * e3 - lat * radial);
    };
    real t_prev = 0, arc_start = 0;
    const flow_sample s0 = field.sample(point(0));
    if (!s0.water && !have_dry) dry = s0, have_dry = true;
    bool prev = s0.water;
    for (int k = 1; k <= Q::polar_scan; ++k) {
      const real t = half_pi * k / Q::polar_scan;
      const flow_sample st = field.sample(point(t));
      if (!st.water && !have_dry) dry = st, have_dry = true;
      if (st.water != prev) {
        real lo = t_prev, hi = t;
        for (int b = 0; b < Q::bisections; ++b) {
          const real mid = 0.5 * (lo + hi);
          (field.sample(point(mid)).water == prev ? lo : hi) = mid;
        }
        const real edge = 0.5 * (lo + hi);
        if (prev) add_arc(arc_start, edge);
        arc_start = edge;
        prev = st.water;
      }
      t_prev = t;
    }
    if (prev) add_arc(arc_start, half_pi);
  }
  if (have_dry) F += (1 - std::clamp<real>(wet_share, 0, 1)) * sample_drag_N(drag, dry, d, dry.velocity_m_s - v_m_s);
  return F;
}

/// The drag on a grain in water that varies smoothly across it (no edge within it), to first order
/// in the grain's radius R: the local-inclination rule of surface_drag_N with the law's magnitude
/// f(x) expanded about the centre, f(x + R n) = f_0 + R n . grad f, gives
///   F = f_0 w-hat - R [ (4/5) w-hat (w-hat . grad f) + (4/15) (grad f - w-hat (w-hat . grad f)) ],
/// from the front's moments (2/pi) integral (n . w-hat)^2 n n^T dOmega = (4/5) w-hat w-hat^T +
/// (4/15) (I - w-hat w-hat^T): the water pushes the grain toward where it is thinner, with
/// 4/15 R |grad f| sideways (a Gaussian spray of width b: (8/15) (R r / b^2) f_0 at radius r).
/// grad f by central differences of the law's magnitude at x +- (R/2) e_k (six samples); f_0 and
/// w-hat at the centre. The correction is capped at |f_0| (the expansion fails where f changes by
/// more than itself across the grain). A uniform stream gets the drag law exactly.
template <class Field, class Drag>
vec3 surface_drag_gradient_N(const Field& field, const Drag& drag, const vec3& x_m, const vec3& v_m_s, real radius_m) noexcept {
  const real d = 2 * radius_m, h = radius_m / 2;
  const flow_sample c = field.sample(x_m);
  const vec3 F0 = sample_drag_N(drag, c, d, c.velocity_m_s - v_m_s);
  const vec3 w = c.velocity_m_s - v_m_s;
  const real wn = w.norm(), f0 = F0.norm();
  if (!(wn > 0) || !c.water) return F0;
  vec3 grad;
  for (int k = 0; k < 3; ++k) {
    const vec3 e = vec3::Unit(k) * h;
    const flow_sample sp = field.sample(x_m + e), sm = field.sample(x_m - e);
    grad[k] = (sample_drag_N(drag, sp, d, sp.velocity_m_s - v_m_s).norm() - sample_drag_N(drag, sm, d, sm.velocity_m_s - v_m_s).norm()) / (2 * h);
  }
  const vec3 wh = w / wn;
  const real g_par = wh.dot(grad);
  vec3 corr = -radius_m * ((4.0 / 5.0) * g_par * wh + (4.0 / 15.0) * (grad - g_par * wh));
  const real cn = corr.norm();
  if (cn > f0) corr *= f0 / cn;
  return F0 + corr;
}

/// Options of PrescribedFlowDrag.
struct prescribed_drag_options {
  /// true: the drag is spread over the grain's surface by the local-inclination rule, so the water's
  /// variation across the grain pushes it sideways: where the grain straddles an edge of the water
  /// (a BoundaryAwareFlowField says so) by the wetted-surface integral (surface_drag_N: a coherent
  /// edge pushes a grain it grazes sideways and back, as the SPH jet does), elsewhere to first
  /// order in the grain's radius (surface_drag_gradient_N: toward thinner water). false (the
  /// default): the drag law on the centre's sample, all or nothing at an edge, with no sideways
  /// force. In the nozzle a coherent (top-hat) jet edge turns back every grain fed at 10 m/s and
  /// starves the focusing tube (docs/validation/nozzle-mixing.md).
  bool surface_drag = false;
  /// true: the drag is added to the grains' external force (for a field that acts beside another
  /// coupling which sets that force first, e.g. the air of coupling::EntrainedAir beside the SPH
  /// window's exchange); false (the default): it sets the force.
  bool add_to_force = false;
};

/// Simulation coupling: drag from a prescribed field on the DEM grains (one-way).
template <class Field, class Drag>
class PrescribedFlowDrag {
  static_assert(FlowField<Field>, "awj: Field does not model awj::coupling::FlowField (needs flow_sample sample(const vec3&) const)");
  static_assert(DragLaw<Drag>, "awj: Drag does not model awj::coupling::DragLaw (needs vec3 force_N(const drag_state&, const vec3&) const)");

 public:
  PrescribedFlowDrag(Field field, Drag drag, prescribed_drag_options o = {}) : field_(std::move(field)), drag_(std::move(drag)), o_(o) {}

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
      const vec3 F = force_on_N(x[i], v[i], rad[i]);
      f[i] = o_.add_to_force ? vec3(f[i] + F) : F;
    }
  }
  /// The drag on one grain (centre x, velocity v, radius): the law on the centre's sample, or
  /// spread over the surface (prescribed_drag_options::surface_drag).
  vec3 force_on_N(const vec3& x, const vec3& v, real radius_m) const noexcept {
    if (o_.surface_drag) {
      if constexpr (BoundaryAwareFlowField<Field>) {
        if (field_.straddles_boundary(x, radius_m)) return surface_drag_N(field_, drag_, x, v, radius_m);
      }
      return surface_drag_gradient_N(field_, drag_, x, v, radius_m);
    }
    const flow_sample s = field_.sample(x);
    return sample_drag_N(drag_, s, 2 * radius_m, s.velocity_m_s - v);
  }
  const Field& field() const noexcept { return field_; }
  const prescribed_drag_options& options() const noexcept { return o_; }
  /// Checkpoint: the drag is recomputed from the grains before every step.
  static constexpr bool checkpoint_stateless = true;

 private:
  Field field_;
  Drag drag_;
  prescribed_drag_options o_;
};

}  // namespace awj::coupling
