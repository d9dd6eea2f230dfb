// awj/cases/kerf_case.hpp: the reference study's kerf case, from the process parameters of
// Table 2 to the kerf profile, on the general reduced models of awj/models/.
//
// Chain of reduced models (each in its own header of awj/models/):
//   pressure -> water jet speed (compressible Tait Bernoulli, times Cv) and water mass flow
//   (orifice, Cd)                                                            jet_speed.hpp
//   -> grain and water speed at the focusing-tube exit (drag ODE; the water crosses the bore as
//      the spray that carries its mass flow, droplet-impaction drag, by default; the filled bore
//      with Schiller-Naumann drag as an option)                              grain_acceleration.hpp
//   -> the jet at the workpiece: the tube's bore carried ballistically over the standoff with the
//      grains' spread of directions (a Gaussian fringe beyond the bore), by default; the Yanaida
//      cone with the parabolic profile as the option                divergent_jet.hpp, jet_structure.hpp
//   -> the grains' speed at depth in the kerf: the water sheet running down the cutting front,
//      slowed by wall friction (Haaland) and the grains it carries, which intercept a fraction
//      of the grains arriving (grain-grain interference)                      kerf_water.hpp
//   -> one traverse over a cross-section height field, the section's history being the steady
//      cutting front in the jet's frame: grains strike the front at its real angle (both
//      slopes), Finnie + Bitter erosion with repeated impacts
//                                               kerf.hpp, wear/bitter1963.hpp, wear/repeated_impacts.hpp
//   The one calibrated constant is the erosion flow stress of C45 (Finnie's p, with Bitter's
//   eps = p), fitted at the base point (kerf_calibration.hpp).
//
//   cases::kerf_process p{.pressure_Pa = units::MPa(280)};   // Table 2 base point otherwise
//   cases::kerf_case_result r = cases::run_kerf_case(p);      // r.kerf.max_depth_m, r.kerf.top_width_m
//
// The constants and where each comes from are listed in docs/models.md.
#pragma once
#include <cmath>

#include "../core/errors.hpp"
#include "../core/types.hpp"
#include "../core/units.hpp"
#include "../coupling/drag.hpp"
#include "../wear/bitter1963.hpp"
#include "../wear/repeated_impacts.hpp"
#include "../models/classical_kerf.hpp"
#include "../models/divergent_jet.hpp"
#include "../models/grain_acceleration.hpp"
#include "../models/jet_speed.hpp"
#include "../models/jet_structure.hpp"
#include "../models/kerf.hpp"
#include "../models/kerf_water.hpp"
#include "../models/nozzle_jet.hpp"
#include "kerf_calibration.hpp"

namespace awj::cases {

/// The jet at the workpiece in run_kerf_case(kerf_process).
enum class kerf_jet {
  divergent_bore,  ///< DivergentBoreJet: the bore with the grains' spread over the standoff (default)
  yanaida_cone,    ///< ParabolicProfile within the Yanaida radius (all grains inside R)
};

/// Process parameters of one cut (Table 2's four, SI) and the nozzle (Table 1).
struct kerf_process {
  real pressure_Pa = units::MPa(360);
  real standoff_m = units::mm(3);
  real traverse_speed_m_s = units::mm_per_min(80);
  real abrasive_mass_flow_kg_s = units::kg_per_min(0.18);
  // nozzle, Table 1
  real orifice_diameter_m = units::mm(0.33);
  real tube_diameter_m = units::mm(1.02);
  real tube_length_m = units::mm(76.2);
  // coefficients (docs/reference-data.md: Cv 0.9-0.98, Cd 0.6-0.75; we take mid-range values)
  real velocity_coefficient = 0.95;
  real discharge_coefficient = 0.7;
  // abrasive: garnet mesh 80
  real grain_diameter_m = units::mm(0.18);
  real grain_density_kg_m3 = 4100.0;
  real grain_entry_speed_m_s = 10.0;  ///< entering the tube; the exit speed barely depends on it
  // jet spreading: divergence half-angle of 2 degrees (C = tan 2 deg), an assumed value, not fitted;
  // the Yanaida radius a + C h, and for the divergent bore the r.m.s. divergence C / 2 per
  // transverse direction (divergent_jet.hpp)
  real spreading_coefficient = 0.03492076949174773;
  /// The jet's radial flux at the workpiece (run_kerf_case(kerf_process)).
  kerf_jet jet = kerf_jet::divergent_bore;
  /// true (default): the water crosses the focusing tube as the spray that carries its mass
  /// flow (coupling::DropletImpaction drag; conserves the water's mass flow); false: the water
  /// fills the bore (Schiller-Naumann drag in a continuum that carries 10-12 times the orifice's
  /// mass flow: faster grains, kept for comparison).
  bool tube_water_as_spray = true;
  /// true (default): the grains the kerf's water sheet carries intercept a fraction of those
  /// arriving (grain-grain interference, KerfWaterSheet::intercepted_fraction); false: none.
  bool grain_interference = true;
  /// Ra of the kerf wall, for the water sheet's friction (kerf_water.hpp; assumed, not fitted).
  real kerf_wall_roughness_Ra_m = units::um(5);
  /// Erosion law of the workpiece: Finnie's p and Bitter's eps = p at the calibrated erosion
  /// flow stress of C45 (kerf_calibration.hpp).
  wear::FinnieBitter erosion{kerf_calibrated_flow_stress_Pa, kerf_calibrated_flow_stress_Pa, 0};
  /// true (default): a grain keeps striking until its energy is spent (wear::RepeatedImpacts);
  /// false: one impact per grain (the flow stress would have to be recalibrated).
  bool repeated_impacts = true;

  void validate() const {
    require_in_range("pressure_Pa", pressure_Pa, 1e6, 1e9);
    require_non_negative("standoff_m", standoff_m);
    require_positive("traverse_speed_m_s", traverse_speed_m_s);
    require_positive("abrasive_mass_flow_kg_s", abrasive_mass_flow_kg_s);
    require_positive("orifice_diameter_m", orifice_diameter_m);
    require_non_negative("kerf_wall_roughness_Ra_m", kerf_wall_roughness_Ra_m);
    if (!(standoff_m <= units::mm(100)))
      throw invalid_argument("standoff_m", standoff_m, "[0, 0.1]");  // the jet models hold within 100 mm of the tube
  }
};

struct kerf_case_result {
  real water_speed_m_s = 0, water_mass_flow_kg_s = 0;
  models::tube_flow_result tube;
  real jet_radius_m = 0;
  real kerf_water_decay_length_m = 0;  ///< KerfWaterSheet::decay_length_m() at the surface
  real kerf_water_friction = 0;        ///< the sheet's Fanning friction coefficient at the surface
  real impact_force_N = 0;  ///< Momber, water jet of the tube diameter at the tube-exit water speed
  models::kerf_result kerf;
};

/// The tube inputs that the process implies (for the ODE, and for a DEM run in the same conditions).
inline models::tube_flow_inputs tube_inputs_of(const kerf_process& p) {
  p.validate();
  const models::water w{};
  models::tube_flow_inputs t;
  t.tube_length_m = p.tube_length_m;
  t.tube_diameter_m = p.tube_diameter_m;
  t.water_speed_m_s = models::compressible_speed_m_s(p.pressure_Pa, w, p.velocity_coefficient);
  t.water_mass_flow_kg_s = models::orifice_mass_flow_kg_s(p.pressure_Pa, p.orifice_diameter_m, p.discharge_coefficient, w);
  t.grain_diameter_m = p.grain_diameter_m;
  t.grain_density_kg_m3 = p.grain_density_kg_m3;
  t.abrasive_mass_flow_kg_s = p.abrasive_mass_flow_kg_s;
  t.initial_grain_speed_m_s = p.grain_entry_speed_m_s;
  t.water_density_kg_m3 = w.rho0_kg_m3;
  t.water_as_spray = p.tube_water_as_spray;
  return t;
}

/// The classical models' inputs at a process point (`base` supplies what the process does not:
/// the models' own constants, the jet diameter, the flow stress), with the grain speed at the
/// tube exit given (the tube model's, for the same point).
inline models::classical_kerf_inputs classical_inputs_of(const kerf_process& p, real grain_speed_m_s,
                                                        models::classical_kerf_inputs base = {}) {
  base.pressure_Pa = p.pressure_Pa;
  base.orifice_diameter_m = p.orifice_diameter_m;
  base.tube_diameter_m = p.tube_diameter_m;
  base.abrasive_mass_flow_kg_s = p.abrasive_mass_flow_kg_s;
  base.traverse_speed_m_s = p.traverse_speed_m_s;
  base.grain_density_kg_m3 = p.grain_density_kg_m3;
  base.grain_speed_m_s = grain_speed_m_s;
  return base;
}

/// The default grid of the kerf case: 10 um cells over +-(profile support + 0.3 mm).
inline models::kerf_grid kerf_grid_for(real support_radius_m, real cell_m = units::um(10)) {
  models::kerf_grid g;
  g.cell_m = cell_m;
  g.half_width_m = support_radius_m + units::mm(0.3);
  return g;
}

/// The water sheet in the kerf for a process point, its tube run and the radius of the jet the
/// sheet spreads from (its width is twice that).
inline models::KerfWaterSheet kerf_water_of(const kerf_process& p, const models::tube_flow_inputs& t, const models::tube_flow_result& tube,
                                            real jet_radius_m) {
  models::kerf_water_inputs w;
  w.water_speed_m_s = tube.exit_water_speed_m_s;
  w.grain_speed_m_s = tube.exit_grain_speed_m_s;
  w.water_mass_flow_kg_s = t.water_mass_flow_kg_s;
  w.abrasive_mass_flow_kg_s = t.abrasive_mass_flow_kg_s;
  w.sheet_width_m = 2.0 * jet_radius_m;
  w.wall_roughness_Ra_m = p.kerf_wall_roughness_Ra_m;
  w.grain_diameter_m = p.grain_diameter_m;
  w.grain_density_kg_m3 = p.grain_density_kg_m3;
  w.water_density_kg_m3 = t.water_density_kg_m3;
  w.water_viscosity_Pa_s = t.water_viscosity_Pa_s;
  models::KerfWaterSheet sheet(w);
  sheet.set_interference(p.grain_interference);
  return sheet;
}

/// Run the whole chain for one process point with the jet profile `profile` (a JetProfile; one
/// with speed_ratio(r) and equivalent_radius_m(R), such as NozzleJet, also sets the speed across
/// the jet and the width of the kerf's water sheet).
template <class P>
kerf_case_result run_kerf_case_with(const kerf_process& p, const P& profile, real cell_m = units::um(10)) {
  static_assert(models::JetProfile<P>, "awj: P does not model awj::models::JetProfile");
  kerf_case_result r;
  const models::tube_flow_inputs t = tube_inputs_of(p);
  r.water_speed_m_s = t.water_speed_m_s;
  r.water_mass_flow_kg_s = t.water_mass_flow_kg_s;
  models::tube_flow_options o;
  o.profile_points = 77;  // every mm of the 76.2 mm tube
  r.tube = models::accelerate_grains(t, o);
  r.jet_radius_m = models::yanaida_radius_m(p.tube_diameter_m, p.spreading_coefficient, p.standoff_m);
  r.impact_force_N = models::momber_impact_force_N(t.water_density_kg_m3, p.tube_diameter_m, r.tube.exit_water_speed_m_s);
  real sheet_radius_m = r.jet_radius_m;
  if constexpr (requires(const P& q, real R) {
                  { q.equivalent_radius_m(R) } -> std::convertible_to<real>;
                })
    sheet_radius_m = profile.equivalent_radius_m(r.jet_radius_m);
  const models::KerfWaterSheet sheet = kerf_water_of(p, t, r.tube, sheet_radius_m);
  r.kerf_water_decay_length_m = sheet.decay_length_m();
  r.kerf_water_friction = sheet.fanning_friction(r.tube.exit_water_speed_m_s);
  const models::kerf_grid grid = kerf_grid_for(profile.support_radius_m(r.jet_radius_m), cell_m);
  models::kerf_pass pass;
  pass.grain_speed_m_s = r.tube.exit_grain_speed_m_s;
  pass.abrasive_mass_flow_kg_s = p.abrasive_mass_flow_kg_s;
  pass.traverse_speed_m_s = p.traverse_speed_m_s;
  pass.jet_radius_m = r.jet_radius_m;
  if (p.repeated_impacts) {
    using law = wear::RepeatedImpacts<wear::FinnieBitter>;
    models::KerfSection<law, P, models::KerfWaterSheet> section(law(p.erosion), profile, sheet, grid, p.grain_diameter_m);
    r.kerf = section.cut(pass);
  } else {
    models::KerfSection<wear::FinnieBitter, P, models::KerfWaterSheet> section(p.erosion, profile, sheet, grid, p.grain_diameter_m);
    r.kerf = section.cut(pass);
  }
  return r;
}

/// Run the whole chain for one process point with the jet p.jet: the divergent bore (default,
/// DivergentBoreJet::for_spreading) or the Yanaida cone with the parabolic profile.
inline kerf_case_result run_kerf_case(const kerf_process& p, real cell_m = units::um(10)) {
  p.validate();
  if (p.jet == kerf_jet::yanaida_cone) return run_kerf_case_with(p, models::ParabolicProfile{}, cell_m);
  return run_kerf_case_with(p, models::DivergentBoreJet::for_spreading(p.tube_diameter_m, p.spreading_coefficient, p.standoff_m), cell_m);
}

/// Run the whole chain for one process point with the Yanaida cone of radius R and the flux
/// profile P{} (a JetProfile), whatever p.jet says.
template <class P>
kerf_case_result run_kerf_case(const kerf_process& p, real cell_m = units::um(10)) {
  return run_kerf_case_with(p, P{}, cell_m);
}

/// Run the whole chain with the jet a nozzle run made: its recorded exits carried over the
/// standoff (NozzleJet), their speeds scaled to the process point's tube model.
inline kerf_case_result run_kerf_case(const kerf_process& p, const dem::recorded_exits& exits, real cell_m = units::um(10)) {
  p.validate();
  return run_kerf_case_with(p, models::NozzleJet(exits, p.standoff_m, p.grain_density_kg_m3), cell_m);
}

/// Bisect the erosion flow stress (Finnie's p and Bitter's eps = p, log scale) so that the point
/// `p` cuts `target_depth_m`. The depth falls monotonically with the flow stress. Returns Pa.
inline real calibrate_erosion_flow_stress_Pa(kerf_process p, real target_depth_m, real rel_tol = 1e-6, real cell_m = units::um(10)) {
  require_positive("target_depth_m", target_depth_m);
  require_in_range("rel_tol", rel_tol, 1e-12, 0.1);
  real lo = 1e8, hi = 1e11;  // Pa: 0.1 GPa cuts metres, 100 GPa microns
  for (int it = 0; it < 200 && hi / lo > 1.0 + rel_tol; ++it) {
    const real mid = std::sqrt(lo * hi);
    p.erosion = wear::FinnieBitter(mid, mid, 0);
    const real d = run_kerf_case(p, cell_m).kerf.max_depth_m;
    (d > target_depth_m ? lo : hi) = mid;
  }
  return std::sqrt(lo * hi);
}

}  // namespace awj::cases
