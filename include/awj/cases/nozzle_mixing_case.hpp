// awj/cases/nozzle_mixing_case.hpp: the nozzle-mixing case of the reference study (Du et al.,
// Table 1 nozzle): its options (nozzle_mixing_case, one field per command-line option of
// examples/nozzle_mixing) and the scene's parts: garnet and tungsten carbide, the contact laws,
// the grains' breakage, the feed, the jet and the tube ODE, the prescribed water, the tracker.
// The run is cases::run_nozzle_mixing (nozzle_mixing.hpp); its outputs nozzle_mixing_outputs.hpp.
#pragma once
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "../awj.hpp"
#include "../coupling/drag.hpp"
#include "../coupling/grain_breakage.hpp"
#include "../coupling/grain_sizes.hpp"
#include "../coupling/nozzle_tracking.hpp"
#include "../coupling/prescribed_flow.hpp"
#include "../dem.hpp"
#include "../geometry/nozzle.hpp"
#include "../io/checkpoint_outputs.hpp"
#include "../io/interrupt.hpp"
#include "../io/json.hpp"
#include "../io/plot.hpp"
#include "../models/grain_acceleration.hpp"
#include "../models/jet_speed.hpp"
#include "../simulation.hpp"
#include "../wear/finnie1960.hpp"
#include "../wear/haugen1995.hpp"
#include "../wear/tube_life.hpp"
#include "../wear/wear_map.hpp"

namespace awj::cases {

struct nozzle_mixing_case {
  std::string fidelity = "one-way";
  double pressure_MPa = 0, jet_speed_m_s = 600, Cv = 1.0;
  double abrasive_kg_min = 0.18, water_kg_min = 0, feed_speed_m_s = 10;
  double end_us = 0, flow_stress_GPa = 6.0;
  double stats_from_fraction = 0.5;  ///< one-way: the exit statistics count the exits from this fraction of the simulated time on
  double jet_spreading_deg = 2.0;    ///< half-angle of the prescribed free jet (coupling::nozzle_jet_options)
  bool surface_drag = true;          ///< DEM rungs: the drag spread over each grain's surface (coupling::prescribed_drag_options::surface_drag); false: the centre's sample
  std::string jet_profile = "gaussian";  ///< DEM rungs: the chamber's jet, a Gaussian spray carrying its mass flow ("gaussian") or solid water out to its spreading radius ("top-hat")
  std::string tube_water = "spray";  ///< the prescribed water in the focusing tube: "filled" (the bore), "jet" (the jet's radius) or "spray" (the bore at the jet's mass flow)
  std::string contact_law = "thornton";  ///< DEM rungs' grain contacts: "thornton" (elastic-perfectly plastic, restitution falling with impact speed) or "hertz" (Hertz-Mindlin, e 0.5)
  double garnet_limit_pressure_GPa = 15;  ///< "thornton": garnet's limiting contact pressure p_y (its hardness)
  // grain breakage on wall impacts (DEM rungs; dem::BreakageModel, garnet_breakage() below)
  bool breakage = true;
  double breakage_f_mat_kg_J_m = 1.0;       ///< Vogel & Peukert's f_Mat (assumed for garnet)
  double breakage_x_w_min_J_m_kg = 0.5;     ///< x W_m,min (assumed for garnet)
  int breakage_fragments = 4;               ///< Hill & Ng: fragments per breakage
  double breakage_fragment_shape = 1.0;     ///< Hill & Ng: Dirichlet shape q
  std::string breakage_fragment_pattern;    ///< volume fractions "f1,f2,..." (summing to 1) instead of Hill & Ng; empty: Hill & Ng
  double breakage_min_diameter_um = 20;     ///< fragments below it go to the fines tally
  std::string breakage_energy = "normal";   ///< the impact energy from the normal speed ("normal") or the whole speed ("total")
  int segments = 48, frames = 20;
  std::uint64_t seed = 1;
  std::string inject_at = "auto";  ///< "auto": outer for one-way, junction for two-way; "outer": the side inlet's outer opening; "junction": 1 mm before it meets the chamber
  bool quick = false, quiet = false;
  bool plots = true;  ///< axial_profile.png beside axial_profile.csv (scripts/plot_nozzle_mixing.py)
  std::string out = "out/nozzle_mixing";
  // two-way rung (two_way.hpp)
  double dx_um = 55, window_mm = 3, spinup_us = 700, two_way_us = 1200, tail_us = 800;
  std::string two_way_coupling = "penalty";
  std::string two_way_walls = "cone-tube";
  double wall_radius_mm = 1.0;            ///< SPH domain radius (0: the chamber's)
  double sph_skin = 0.3, inflow_mm = 5.0;  ///< Verlet skin of the SPH lists; SPH inflow plane (mm from the orifice entrance)
  bool two_way_mist = true;                ///< the window's jet: an SPH core and a mist of droplet parcels (coupling::SprayEdge); false: all SPH
  double mist_parcels_per_us = 1000;       ///< the mist's parcels emitted per us
  /// the air the jet entrains in the window (coupling::EntrainedAir), its drag on the grains: "off",
  /// "confined" (the air through the nozzle, the tube's capacity) or "free" (Ricou & Spalding's
  /// free-jet law unconfined: an upper bound)
  std::string two_way_air = "off";
  int two_way_dem_substeps = 32;           ///< the DEM's sub-steps per window step at most (awj::subcycled)
  // checkpoint / restart (docs/reliability.md): checkpoints go to <out>/checkpoint-<step>.ckpt
  long long checkpoint_every = 0, stop_after_steps = 0;
  std::string restart;
  // the tube's wear clock (tube_wear_clock): the carbide grade, the bore limit (0: 10 % over the bore), the axial bins
  std::string tube_grade = "DC-05";
  std::string bore_limit_at = "exit";  ///< tube_life_h: the exit bin ("exit") or the fastest-growing bin ("anywhere")
  double bore_limit_mm = 0, bore_bin_mm = 2;
};

namespace nozzle_mixing_detail {

// Garnet, mesh 80 (docs/reference-data.md: about 0.18 mm, 4100 kg/m3, E about 250 GPa, Poisson 0.27),
// sieve range 150-212 um with a normal law of mean 180 um, sd 20 um (our choice of spread).
inline constexpr double garnet_density_kg_m3 = 4100;
inline dem::size_distribution garnet_sizes() { return dem::size_distribution::normal(150e-6, 212e-6, 180e-6, 20e-6); }
inline const dem::elastic_material garnet{250e9, 0.27};
inline const dem::elastic_material tungsten_carbide{550e9, 0.31};  // the study's nozzle wall
// Limiting contact pressures of Thornton's contact (docs/dem.md): each side's indentation
// hardness, the mean pressure of a fully plastic contact, which is what Thornton's p_y is once a
// contact is well past its first yield (our assumption; the first yield of a Tabor solid would be
// at about half of it). Garnet (almandine-pyrope): H about 15 GPa (Whitney, Broz & Cook 2007),
// the default of --garnet-limit-pressure-GPa; tungsten carbide: 1700 HV = 16.7 GPa, the low end of
// its tabulated 1700-2400 HV. The contact's p_y is the smaller: garnet's at the default.
inline constexpr double carbide_limit_pressure_GPa = 16.7;

/// Calls f(grain-grain law, grain-wall law) with the case's contact laws (--contact-law
/// "thornton": Thornton's elastic-perfectly plastic contact with the limiting pressures above;
/// "hertz": Hertz-Mindlin with a restitution of 0.5 for garnet on garnet and on WC, spheres
/// standing in for angular grains that lose energy at impact: our choice). Friction 0.3 both.
template <class F>
decltype(auto) with_contact_laws(const nozzle_mixing_case& c, F&& f) {
  if (c.contact_law == "thornton") {
    const double py = units::GPa(c.garnet_limit_pressure_GPa);
    return f(dem::ThorntonMindlin(garnet, garnet, py, py, 0.3), dem::ThorntonMindlin(garnet, tungsten_carbide, py, units::GPa(carbide_limit_pressure_GPa), 0.3));
  }
  if (c.contact_law == "hertz") return f(dem::HertzMindlin(garnet, garnet, 0.5, 0.3), dem::HertzMindlin(garnet, tungsten_carbide, 0.5, 0.3));
  throw invalid_argument("--contact-law", c.contact_law, "thornton|hertz");
}

/// The grains' breakage on their wall impacts (--breakage and the --breakage-* options):
/// Vogel & Peukert's probability with the case's constants (by default the library's assumed
/// garnet constants, dem::VogelPeukert::garnet_assumed(): no measured ones exist), Hill & Ng
/// fragments or a fixed pattern, fragments below the minimum diameter to the fines; the
/// strengths and fragments drawn from the case's seed.
using breakage_model = dem::BreakageModel<dem::VogelPeukert, dem::AnyFragments>;
inline breakage_model garnet_breakage(const nozzle_mixing_case& c) {
  dem::breakage_options o;
  o.seed = c.seed;
  o.energy = c.breakage_energy == "total" ? dem::impact_energy::total : dem::impact_energy::normal;
  if (c.breakage_energy != "total" && c.breakage_energy != "normal") throw invalid_argument("--breakage-energy", c.breakage_energy, "normal|total");
  o.min_diameter_m = units::um(c.breakage_min_diameter_um);
  const dem::VogelPeukert vp(c.breakage_f_mat_kg_J_m, c.breakage_x_w_min_J_m_kg);
  if (!c.breakage_fragment_pattern.empty())
    return breakage_model(vp, dem::AnyFragments(dem::parse_fragment_pattern(c.breakage_fragment_pattern, "--breakage-fragment-pattern")), o);
  return breakage_model(vp, dem::AnyFragments(dem::HillNgFragments(c.breakage_fragments, c.breakage_fragment_shape)), o);
}

/// The garnet feed through the side inlet: mesh-80 sizes at the case's rate, speed and seed,
/// entering at the inlet's outer opening or 1 mm before the chamber (c.inject_at).
inline dem::injector_options garnet_feed(const nozzle_mixing_case& c, const geometry::Nozzle& nz) {
  dem::injector_options io;
  io.direction = nz.inlet_direction;
  io.centre_m = c.inject_at == "junction" ? vec3(nz.inlet_wall_centre_m - 1e-3 * nz.inlet_direction)
                                          : vec3(nz.inlet_outer_centre_m + 0.5e-3 * nz.inlet_direction);
  io.inlet_radius_m = 0.45 * nz.inlet_diameter_m;
  io.mass_flow_kg_s = units::kg_per_min(c.abrasive_kg_min);
  io.sizes = garnet_sizes();
  io.density_kg_m3 = garnet_density_kg_m3;
  io.speed_m_s = c.feed_speed_m_s;
  io.seed = c.seed;
  return io;
}

struct jet_inputs {
  double speed_m_s, water_kg_s;
};
inline jet_inputs jet(const nozzle_mixing_case& c, const geometry::NozzleParams& np) {
  const double Cd = 0.7;  // discharge coefficient of a sapphire orifice (docs/reference-data.md: 0.6-0.75)
  jet_inputs j{};
  if (c.pressure_MPa > 0) {
    j.speed_m_s = models::compressible_speed_m_s(units::MPa(c.pressure_MPa), {}, c.Cv);
    j.water_kg_s = models::orifice_mass_flow_kg_s(units::MPa(c.pressure_MPa), np.orifice_diameter_m, Cd);
  } else {
    j.speed_m_s = c.jet_speed_m_s;
    // the same Cd applied to the flow at the given exit speed: m = Cd/Cv rho A v with Cv = 1
    j.water_kg_s = Cd * 998.2 * units::pi * np.orifice_diameter_m * np.orifice_diameter_m / 4 * j.speed_m_s;
  }
  if (c.water_kg_min > 0) j.water_kg_s = units::kg_per_min(c.water_kg_min);
  return j;
}

inline models::tube_flow_result tube_ode(const nozzle_mixing_case& c, const geometry::NozzleParams& np, const jet_inputs& j) {
  models::tube_flow_inputs in;
  in.tube_length_m = np.tube_length_m;
  in.tube_diameter_m = np.tube_diameter_m;
  in.water_speed_m_s = j.speed_m_s;
  in.water_mass_flow_kg_s = j.water_kg_s;
  in.grain_diameter_m = 180e-6;
  in.grain_density_kg_m3 = garnet_density_kg_m3;
  in.abrasive_mass_flow_kg_s = units::kg_per_min(c.abrasive_kg_min);
  in.initial_grain_speed_m_s = std::min(c.feed_speed_m_s, j.speed_m_s);
  // the tube's water as the DEM rungs see it (--tube-water): a spray pushes by droplet impaction,
  // a continuum (filled) by Schiller-Naumann drag
  if (c.tube_water == "spray") {
    in.water_as_spray = true;
    return models::accelerate_grains(in, coupling::DropletImpaction{});
  }
  in.water_as_spray = false;
  return models::accelerate_grains(in, coupling::SchillerNaumann1933{});
}

/// The prescribed water of the DEM rungs (one-way, and the two-way rung's spin-up and tail): the
/// free jet from the orifice exit at the jet speed, and in the focusing tube the reduced model's
/// water speed, over the bore (--tube-water filled), the jet's radius (jet) or the bore as a
/// spray at the jet's mass flow (spray).
inline coupling::nozzle_jet_options jet_field(const nozzle_mixing_case& c, const geometry::Nozzle& nz, const jet_inputs& j,
                                             const models::tube_flow_result& ode) {
  coupling::nozzle_jet_options jp = coupling::nozzle_jet_options_for(nz, j.speed_m_s, ode.x_m, ode.water_speed_m_s);
  jp.water_mass_flow_kg_s = j.water_kg_s;
  jp.spreading_half_angle_rad = c.jet_spreading_deg * units::pi / 180;
  jp.jet_profile = c.jet_profile == "gaussian" ? coupling::nozzle_jet_options::jet_profile_model::gaussian
                                               : coupling::nozzle_jet_options::jet_profile_model::top_hat;
  using twm = coupling::nozzle_jet_options::tube_water_model;
  jp.tube_water = c.tube_water == "jet" ? twm::jet : c.tube_water == "spray" ? twm::spray : twm::filled;
  return jp;
}

/// The one-way drag's options (--surface-drag).
inline coupling::prescribed_drag_options drag_options(const nozzle_mixing_case& c) {
  coupling::prescribed_drag_options o;
  o.surface_drag = c.surface_drag;
  return o;
}

/// Diameter (um) of a garnet grain of mass m_kg (the feed's 4100 kg/m3).
inline double garnet_diameter_um(double m_kg) { return 1e6 * coupling::sphere_diameter_m(m_kg, garnet_density_kg_m3); }

// ---- where the nozzle wears most (both DEM rungs)
// The deepest single face is the extreme of a few impacts (1-6 per face in a 2 ms run) and moves
// between the cone's last row and the tube from run to run; the summary's max_wear_* fields are
// therefore the deepest axial band (WearMap::deepest_band), which pools a whole ring of faces
// (tens of impacts). 0.5 mm: at least one whole row of the default mesh's faces (0.27 mm on the
// cone, 0.33 mm on the tube at 48 segments) and narrower than the 1.3 mm gap between the cone's
// last row and the ring 1.8 mm down the bore that grains leaving the cone's lip strike
// (docs/validation/nozzle-mixing.md). The chamber, cone and tube are banded; the side inlet
// (not a surface of revolution about the axis) and the orifice are not.
inline constexpr double wear_band_m = 0.5e-3;
/// The same impact on two facets (coupling::nozzle_tracker_options::same_impact_s): measured in the
/// two-way default run, 40 of 523 mesh contacts started 0.004-0.2 us after the same grain's
/// previous one, 9-54 um from it, on the adjacent facet, at the same speed. Window: the Hertz
/// contact time of the largest grain on carbide at the feed's 10 m/s (0.3 us; faster impacts are
/// shorter), so the first contact is still on when its twin starts; distance: the smallest grain
/// radius (75 um), against R theta = 12 um across the tube's facets. A genuine second impact (a
/// bounce) comes back after a flight, about 1 us or more later. Since dem::MeshWall merges touches
/// within 20 degrees of each other, the facets of the chamber, cone and tube make no such
/// twins; the rule stays for the real corners (the 30-degree chamber/cone corner, the
/// side inlet's rim), where a grain pressed into the corner touches two faces.
inline void same_impact_rule(coupling::nozzle_tracker_options& tp, const dem::injector_options& io) {
  const dem::HertzMindlin gw(garnet, tungsten_carbide, 0.5, 0.3);
  const double r = 0.5 * io.sizes.max_diameter_m, m = 4.0 / 3.0 * units::pi * r * r * r * io.density_kg_m3;
  tp.same_impact_s = gw.contact_time_s(r, m, 10.0);
  tp.same_impact_m = 0.5 * io.sizes.min_diameter_m;
}
/// The openings a lost grain can leave by (coupling::nozzle_tracker_options): the water orifice's
/// bore, the side inlet's outer opening; an exit outside the tube's bore left through the wall.
inline void tracker_openings(coupling::nozzle_tracker_options& tp, const geometry::Nozzle& nz) {
  tp.orifice_radius_m = 0.5 * nz.params.orifice_diameter_m;
  tp.side_inlet_outer_centre_m = nz.inlet_outer_centre_m;
  tp.side_inlet_direction = nz.inlet_direction;
  tp.side_inlet_radius_m = 0.5 * nz.inlet_diameter_m;
  tp.exit_radius_m = 0.5 * nz.params.tube_diameter_m;
}
/// The tracker of both rungs: from the top of the chamber to the exit plane, within the side
/// inlet's reach, every impact logged, with the openings and the same-impact rule above.
inline coupling::nozzle_tracker_options nozzle_tracker_setup(const geometry::Nozzle& nz, const dem::injector_options& io) {
  coupling::nozzle_tracker_options tp;
  tp.z_top_m = 0;
  tp.z_exit_m = nz.z_exit_m;
  tp.max_radius_m = (nz.inlet_outer_centre_m.head<2>().norm()) + nz.inlet_diameter_m;
  tp.log_impacts = true;
  tracker_openings(tp, nz);
  same_impact_rule(tp, io);
  return tp;
}

// ---- the tube's wear clock (both DEM rungs)
/// The carbide grade of --tube-grade (wear::Haugen1995's DNV-RP-O501 constants).
inline wear::Haugen1995::grade carbide_grade(const std::string& g) {
  if (g == "DC-05") return wear::Haugen1995::dc05();
  if (g == "CS-10") return wear::Haugen1995::cs10();
  if (g == "CR-37") return wear::Haugen1995::cr37();
  throw invalid_argument("--tube-grade", g, "DC-05|CS-10|CR-37");
}
/// The bore limit: --bore-limit-mm, or 10 % over the bore.
inline double bore_limit_m(const nozzle_mixing_case& c, const geometry::Nozzle& nz) {
  return c.bore_limit_mm > 0 ? units::mm(c.bore_limit_mm) : 1.1 * nz.params.tube_diameter_m;
}
/// summary.json's tube_wear and tube_life_h, and bore_growth.csv: the wall impacts of the

}  // namespace nozzle_mixing_detail
}  // namespace awj::cases
