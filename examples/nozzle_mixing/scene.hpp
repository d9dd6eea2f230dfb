// examples/nozzle_mixing/scene.hpp: the nozzle-mixing case, built from library calls.
// run_nozzle_case() builds the scene for one rung of the fidelity ladder, runs it and writes the
// outputs; main.cpp only parses the command line.
#pragma once
#include <algorithm>
#include <awj/awj.hpp>
#include <awj/io/json.hpp>
#include <awj/coupling/drag.hpp>
#include <awj/coupling/grain_breakage.hpp>
#include <awj/coupling/grain_sizes.hpp>
#include <awj/coupling/nozzle_tracking.hpp>
#include <awj/coupling/prescribed_flow.hpp>
#include <awj/dem.hpp>
#include <awj/geometry/nozzle.hpp>
#include <awj/io/plot.hpp>
#include <awj/models/grain_acceleration.hpp>
#include <awj/models/jet_speed.hpp>
#include <awj/simulation.hpp>
#include <awj/wear/finnie1960.hpp>
#include <awj/wear/haugen1995.hpp>
#include <awj/wear/tube_life.hpp>
#include <awj/io/checkpoint_outputs.hpp>
#include <awj/io/interrupt.hpp>
#include <awj/wear/wear_map.hpp>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

struct nozzle_case {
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
  double dx_um = 55, window_mm = 3, spinup_us = 700, two_way_us = 300, tail_us = 800;
  std::string two_way_coupling = "penalty";
  std::string two_way_walls = "cone-tube";
  double wall_radius_mm = 1.0;            ///< SPH domain radius (0: the chamber's)
  double sph_skin = 0.3, inflow_mm = 5.0;  ///< Verlet skin of the SPH lists; SPH inflow plane (mm from the orifice entrance)
  bool two_way_mist = true;                ///< the window's jet: an SPH core and a mist of droplet parcels (coupling::SprayEdge); false: all SPH
  double mist_parcels_per_us = 1000;       ///< the mist's parcels emitted per us
  // checkpoint / restart (docs/reliability.md): checkpoints go to <out>/checkpoint-<step>.ckpt
  long long checkpoint_every = 0, stop_after_steps = 0;
  std::string restart;
  // the tube's wear clock (tube_wear_clock): the carbide grade, the bore limit (0: 10 % over the bore), the axial bins
  std::string tube_grade = "DC-05";
  std::string bore_limit_at = "exit";  ///< tube_life_h: the exit bin ("exit") or the fastest-growing bin ("anywhere")
  double bore_limit_mm = 0, bore_bin_mm = 2;
};

namespace nozzle_detail {
using namespace awj;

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
decltype(auto) with_contact_laws(const nozzle_case& c, F&& f) {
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
inline breakage_model garnet_breakage(const nozzle_case& c) {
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
/// summary.json's size fields: feed_size_um and exit_size_um (coupling::summarise_sizes by mass:
/// p_f the diameter below which the fraction f of the mass lies, mean the mass-weighted mean
/// diameter D[4,3]) over every injected grain and every exit of the run, broken_share, and the
/// breakage constants.
template <class Breakage>
void size_summary_json(io::json_object& s, const nozzle_case& c, const Breakage& b, const std::vector<coupling::grain_exit>& exits, double injected_kg) {
  auto sizes = [](const coupling::size_summary& z) {
    io::json_object o;
    o.set("mean", 1e6 * z.mean_m).set("p10", 1e6 * z.p10_m).set("p50", 1e6 * z.p50_m).set("p90", 1e6 * z.p90_m);
    o.set("count", static_cast<long long>(z.count));
    o.set("weighting", "by mass: p_f the diameter below which the fraction f of the grains' mass lies, mean the mass-weighted mean diameter D[4,3]");
    return o;
  };
  s.set("feed_size_um", sizes(coupling::summarise_sizes(b.feed_diameters_m())));
  s.set("exit_size_um", sizes(coupling::summarise_sizes(coupling::diameters_of(exits))));
  const auto& t = b.model().totals();
  io::json_object sh;
  const auto fed = static_cast<double>(b.feed_count());
  sh.set("grains", fed > 0 ? static_cast<double>(b.broken_feed_count()) / fed : NAN);
  sh.set("broken_grains", static_cast<long long>(b.broken_feed_count())).set("injected_grains", static_cast<long long>(b.feed_count()));
  sh.set("broken_mass_fraction", injected_kg > 0 ? b.broken_feed_mass_kg() / injected_kg : NAN);
  sh.set("fines_mass_fraction", injected_kg > 0 ? t.fines_mass_kg / injected_kg : NAN).set("fines_kg", t.fines_mass_kg);
  sh.set("breakages", static_cast<long long>(t.broken)).set("fragments", static_cast<long long>(t.fragments));
  sh.set("pending_at_end", static_cast<long long>(t.pending)).set("left_before_replacement", static_cast<long long>(t.lost_pending));
  sh.set("wall_impacts_taken", static_cast<long long>(t.impacts)).set("replacement_waits", static_cast<long long>(t.waits));
  sh.set("note", "grains: the fraction of the injected grains replaced by their fragments (broken_grains / injected_grains; a fragment "
                 "that breaks again is a breakage, not another broken grain); fines: fragments below min_diameter_um, not simulated, "
                 "as a fraction of the injected mass");
  s.set("broken_share", sh);
  io::json_object k;
  k.set("on", c.breakage).set("f_mat_kg_J_m", c.breakage_f_mat_kg_J_m).set("x_w_min_J_m_kg", c.breakage_x_w_min_J_m_kg);
  if (c.breakage_fragment_pattern.empty()) k.set("fragments", "Hill-Ng").set("fragments_per_breakage", static_cast<long long>(c.breakage_fragments)).set("fragment_shape", c.breakage_fragment_shape);
  else k.set("fragments", "pattern " + c.breakage_fragment_pattern);
  k.set("min_diameter_um", c.breakage_min_diameter_um).set("impact_energy", c.breakage_energy);
  k.set("constants", "Vogel & Peukert (2003) probability with ASSUMED garnet constants unless set on the command line (no measured ones: docs/validation/garnet-breakage.md)");
  s.set("breakage", k);
}
inline std::string num_text(double v);
/// The stdout line's word on the breakage: the share of the injected grains that broke and the
/// exits' mass median against the feed's.
template <class Breakage>
std::string breakage_text(const nozzle_case& c, const Breakage& b, const std::vector<coupling::grain_exit>& exits) {
  if (!c.breakage) return "breakage off";
  const auto feed = coupling::summarise_sizes(b.feed_diameters_m()), ex = coupling::summarise_sizes(coupling::diameters_of(exits));
  return std::to_string(b.broken_feed_count()) + " of " + std::to_string(b.feed_count()) + " grains broke (assumed constants), mass median " +
         num_text(1e6 * feed.p50_m) + " um fed, " + num_text(1e6 * ex.p50_m) + " um at the exit";
}
/// breakage_events.csv: one row per breakage (time, parent, its diameter and impacts, the
/// fragments that replaced it and their first id, the mass sent to the fines).
inline void save_breakage_events(const std::vector<dem::breakage_event>& ev, const std::filesystem::path& path) {
  io::csv_table t({"t_us", "decided_us", "parent_id", "parent_diameter_um", "impacts", "fragments", "first_fragment_id", "fines_kg"});
  for (const auto& e : ev)
    t.row({units::to_us(e.time_s), units::to_us(e.decided_s), static_cast<double>(e.parent_id), 1e6 * e.parent_diameter_m, static_cast<double>(e.impacts),
           static_cast<double>(e.fragments), static_cast<double>(e.first_fragment_id), e.fines_mass_kg});
  t.save(path);
}

struct stats {
  double mean = NAN, p10 = NAN, p50 = NAN, p90 = NAN;
  double standard_error = NAN;  ///< of the mean: sample standard deviation / sqrt(n), n >= 2
  std::size_t n = 0;
};
inline stats describe(std::vector<double> v) {
  stats s;
  s.n = v.size();
  if (v.empty()) return s;
  std::sort(v.begin(), v.end());
  const auto me = coupling::mean_and_standard_error(v);
  s.mean = me.mean, s.standard_error = me.standard_error;
  auto q = [&](double f) { return coupling::quantile_of_sorted(v, f); };
  s.p10 = q(0.1), s.p50 = q(0.5), s.p90 = q(0.9);
  return s;
}
/// A number for the stdout summary line: "n/a" when there is none (no grain of that class exited;
/// summary.json writes null for the same value).
/// One VTK frame of the grains (.vtu): velocity_m_s, speed_m_s, radius_m, id and class (the
/// tracker's coupling::grain_class: 0 not yet classed, 1 met the jet first, 2 met the wall first),
/// so that ParaView can draw them as spheres of their radius coloured by class.
template <class Grains, class Tracker>
void save_grain_frame(Grains& g, const Tracker& tracker, const std::filesystem::path& path) {
  const auto x = g.template span<field::position<3>>();
  const auto v = g.template span<field::velocity<3>>();
  const auto r = g.template span<field::radius>();
  const auto id = g.template span<field::id>();
  std::vector<double> speed(x.size()), radius(r.begin(), r.end());
  std::vector<std::uint8_t> cls(x.size());
  for (std::size_t i = 0; i < x.size(); ++i) {
    speed[i] = v[i].norm();
    cls[i] = static_cast<std::uint8_t>(tracker.grain_class_of(id[i]));
  }
  io::vtk_points<3>(x).vector("velocity_m_s", v).scalar("speed_m_s", speed).scalar("radius_m", radius).integer("id", id).integer("class", cls).save(path);
}
inline std::string num_text(double v) { return std::isfinite(v) ? io::csv_table::format(v) : std::string("n/a"); }
inline io::json_object to_json(const stats& s) {
  io::json_object o;
  o.set("mean", s.mean).set("standard_error", s.standard_error).set("p10", s.p10).set("p50", s.p50).set("p90", s.p90);
  o.set("count", static_cast<long long>(s.n));
  return o;
}
/// summary.json's exit_flow: is the exit flow statistically steady (coupling::exit_flow_steadiness)?
inline io::json_object to_json(const coupling::exit_steadiness& r) {
  io::json_object o;
  o.set("exits", static_cast<long long>(r.exits));
  o.set("early_half_mean_speed_m_s", r.early_mean_speed_m_s).set("early_half_standard_error_m_s", r.early_standard_error_m_s);
  o.set("late_half_mean_speed_m_s", r.late_mean_speed_m_s).set("late_half_standard_error_m_s", r.late_standard_error_m_s);
  o.set("speed_drift_m_s", r.speed_drift_m_s).set("speed_drift_standard_error_m_s", r.speed_drift_standard_error_m_s);
  o.set("speed_steady", r.speed_steady);
  o.set("quarter_us", units::to_us(r.quarter_s)).set("third_quarter_exits", static_cast<long long>(r.third_quarter_exits));
  o.set("last_quarter_exits", static_cast<long long>(r.last_quarter_exits));
  o.set("last_quarter_exit_rate_to_feed", r.exit_to_feed()).set("rate_steady", r.rate_steady).set("steady", r.steady());
  o.set("tests", "speed: |late - early half's mean| <= 2 standard errors; rate: the exits of the last two quarters of "
                 "[first exit, end], |n4 - n3| <= 2 sqrt(n3 + n4)");
  return o;
}
/// The stdout line's word on it.
inline std::string steadiness_text(const coupling::exit_steadiness& r) {
  if (r.exits < 8) return "too few exits to judge steadiness";
  if (r.steady()) return "exit flow statistically steady";
  std::string t = "exit flow not yet steady (";
  if (!r.speed_steady) t += "speed drift " + io::csv_table::format(r.speed_drift_m_s) + " +- " + io::csv_table::format(r.speed_drift_standard_error_m_s) + " m/s";
  if (!r.speed_steady && !r.rate_steady) t += ", ";
  if (!r.rate_steady) t += "exits per quarter " + std::to_string(r.third_quarter_exits) + " then " + std::to_string(r.last_quarter_exits);
  return t + "; a longer --end-us gives more exits)";
}

/// The nozzle wall without its three open caps (water inlet, grain inlet, outlet).
/// The garnet feed through the side inlet: mesh-80 sizes at the case's rate, speed and seed,
/// entering at the inlet's outer opening or 1 mm before the chamber (c.inject_at).
inline dem::injector_options garnet_feed(const nozzle_case& c, const geometry::Nozzle& nz) {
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
inline jet_inputs jet(const nozzle_case& c, const geometry::NozzleParams& np) {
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

inline models::tube_flow_result tube_ode(const nozzle_case& c, const geometry::NozzleParams& np, const jet_inputs& j) {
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
inline coupling::nozzle_jet_options jet_field(const nozzle_case& c, const geometry::Nozzle& nz, const jet_inputs& j,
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
inline coupling::prescribed_drag_options drag_options(const nozzle_case& c) {
  coupling::prescribed_drag_options o;
  o.surface_drag = c.surface_drag;
  return o;
}

/// Diameter (um) of a garnet grain of mass m_kg (the feed's 4100 kg/m3).
inline double garnet_diameter_um(double m_kg) { return 1e6 * coupling::sphere_diameter_m(m_kg, garnet_density_kg_m3); }
/// Mean diameter of the exited grains of a class, the mean exit speed by diameter band, and class
/// b minus class a as the class means differ and at equal diameter: the exit slip of a grain grows
/// with its diameter (docs/validation/nozzle-mixing.md), so a class difference can be a size
/// difference. Returns the comparison (coupling::compare_classes_at_equal_size).
inline coupling::class_speed_comparison size_breakdown(io::json_object& s, const std::vector<coupling::grain_exit>& exits) {
  const auto cmp = coupling::compare_classes_at_equal_size(exits, garnet_density_kg_m3);
  const double edges[4] = {0, 170, 190, 1e9};
  double sum[3] = {0, 0, 0};
  long long cnt[3] = {0, 0, 0};
  for (const auto& e : exits) {
    const double d = garnet_diameter_um(e.mass_kg);
    for (int k = 0; k < 3; ++k)
      if (d >= edges[k] && d < edges[k + 1]) sum[k] += e.speed_m_s, ++cnt[k];
  }
  s.set("class_a_mean_diameter_um", 1e6 * cmp.class_a_mean_diameter_m);
  s.set("class_b_mean_diameter_um", 1e6 * cmp.class_b_mean_diameter_m);
  io::json_object by;
  const char* names[3] = {"below_170_um", "170_to_190_um", "above_190_um"};
  for (int k = 0; k < 3; ++k) {
    io::json_object o;
    o.set("mean", cnt[k] ? sum[k] / static_cast<double>(cnt[k]) : NAN).set("count", cnt[k]);
    by.set(names[k], o);
  }
  s.set("exit_speed_by_diameter_m_s", by);
  io::json_object d;
  d.set("raw", cmp.raw_difference_m_s).set("raw_standard_error", cmp.raw_standard_error_m_s);
  d.set("at_equal_size", cmp.adjusted_difference_m_s).set("at_equal_size_standard_error", cmp.adjusted_standard_error_m_s);
  d.set("speed_per_diameter_m_s_per_um", 1e-6 * cmp.speed_per_diameter_m_s_per_m);
  d.set("speed_per_diameter_standard_error_m_s_per_um", 1e-6 * cmp.speed_per_diameter_standard_error_m_s_per_m);
  d.set("residual_sd_m_s", cmp.residual_sd_m_s);
  d.set("method", "least squares v = b0 + b1 (d - mean d) + b2 [class b] over the exits of classes a and b; at_equal_size is b2");
  s.set("class_b_minus_class_a_m_s", d);
  return cmp;
}
/// The stdout line's class comparison at equal size.
inline std::string class_difference_text(const coupling::class_speed_comparison& cmp) {
  if (!std::isfinite(cmp.adjusted_difference_m_s)) return "";
  char t[96];
  std::snprintf(t, sizeof t, "; at equal size class b - a = %.3f +- %.3f m/s", cmp.adjusted_difference_m_s, cmp.adjusted_standard_error_m_s);
  return t;
}
/// summary.json's tube_strikes_by_class: for the exited grains of each class, their strikes on the
/// focusing tube's wall (counted impacts of the tracker's log, region tube) per grain, the mean
/// normal speed and angle of those strikes, and the share of grains that struck it at all. How the
/// classes meet the tube (docs/validation/nozzle-mixing.md).
inline void tube_strikes_by_class(io::json_object& s, const std::vector<coupling::grain_exit>& exits,
                                  const std::vector<coupling::logged_impact>& log) {
  std::vector<coupling::grain_class> cls_of;  // by grain id; unknown: not an exited grain
  for (const auto& e : exits) {
    if (static_cast<std::size_t>(e.id) >= cls_of.size()) cls_of.resize(static_cast<std::size_t>(e.id) + 1, coupling::grain_class::unknown);
    cls_of[static_cast<std::size_t>(e.id)] = e.cls;
  }
  io::json_object out;
  for (const auto c : {coupling::grain_class::a_jet_first, coupling::grain_class::b_wall_first}) {
    long long grains = 0, strikes = 0, struck = 0;
    double vn = 0, angle = 0;
    std::vector<char> hit(cls_of.size(), 0);
    for (const auto& e : exits) grains += e.cls == c;
    for (const auto& e : log) {
      const auto g = static_cast<std::size_t>(e.grain_id);
      if (e.same_impact || e.region != geometry::Nozzle::tube || g >= cls_of.size() || cls_of[g] != c) continue;
      ++strikes, vn += e.normal_speed_m_s, angle += e.angle_rad;
      if (!hit[g]) hit[g] = 1, ++struck;
    }
    io::json_object o;
    o.set("exited_grains", grains).set("strikes_per_grain", grains ? static_cast<double>(strikes) / static_cast<double>(grains) : NAN);
    o.set("share_of_grains_that_struck", grains ? static_cast<double>(struck) / static_cast<double>(grains) : NAN);
    o.set("mean_normal_speed_m_s", strikes ? vn / static_cast<double>(strikes) : NAN);
    o.set("mean_angle_deg", strikes ? units::to_deg(angle / static_cast<double>(strikes)) : NAN);
    out.set(c == coupling::grain_class::a_jet_first ? "class_a" : "class_b", o);
  }
  s.set("tube_strikes_by_class", out);
}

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
/// summary.json's grain_mass_balance.lost_by_opening (kg; the three sum to lost_kg).
inline io::json_object lost_by_opening_json(const coupling::lost_by_opening& l) {
  io::json_object o;
  o.set("abrasive_inlet", l.abrasive_inlet_kg).set("orifice_side", l.orifice_kg).set("through_wall", l.through_wall_kg);
  return o;
}
/// summary.json's grain_mass_balance.lost_count_by_opening (grains; the three sum to lost_count).
inline io::json_object lost_count_by_opening_json(const coupling::lost_by_opening& l) {
  io::json_object o;
  o.set("abrasive_inlet", static_cast<long long>(l.abrasive_inlet_count)).set("orifice_side", static_cast<long long>(l.orifice_count));
  o.set("through_wall", static_cast<long long>(l.through_wall_count));
  return o;
}
/// summary.json's grain_mass_balance: what the injector fed, what is present, what left by the
/// exit and by other openings, the balance's error, the counts by class.
/// With breakage the fines (fragments too small to simulate) are a fourth sink, and the grain
/// count changes by fragments_count - broken_count (each breakage removes its parent and adds its
/// fragments): injected + fragments - broken = present + exited + lost.
template <class Tracker, class Injector, class Breakage>
io::json_object grain_mass_balance_json(const Tracker& tracker, const Injector& inj, const Breakage& breakage, double present_kg, std::size_t present_count) {
  io::json_object g;
  const auto& bt = breakage.model().totals();
  g.set("injected_kg", inj.injected_mass_kg()).set("present_kg", present_kg);
  g.set("exited_kg", tracker.exited_mass_kg()).set("lost_kg", tracker.lost_mass_kg()).set("fines_kg", bt.fines_mass_kg);
  g.set("lost_by_opening", lost_by_opening_json(tracker.lost_by_opening_kg()));
  g.set("balance_error_kg", inj.injected_mass_kg() - present_kg - tracker.exited_mass_kg() - tracker.lost_mass_kg() - bt.fines_mass_kg);
  g.set("balance", "injected_kg - present_kg - exited_kg - lost_kg - fines_kg");
  g.set("broken_count", static_cast<long long>(bt.broken)).set("fragments_count", static_cast<long long>(bt.fragments));
  g.set("injected_count", inj.injected_count()).set("present_count", static_cast<long long>(present_count));
  g.set("exited_count", static_cast<long long>(tracker.exits().size()));
  g.set("lost_count", static_cast<long long>(tracker.lost_count()));
  g.set("lost_count_by_opening", lost_count_by_opening_json(tracker.lost_by_opening_kg()));
  g.set("class_a_count", static_cast<long long>(tracker.class_count(coupling::grain_class::a_jet_first)));
  g.set("class_b_count", static_cast<long long>(tracker.class_count(coupling::grain_class::b_wall_first)));
  return g;
}
inline std::vector<int> wear_band_regions() { return {geometry::Nozzle::chamber, geometry::Nozzle::cone, geometry::Nozzle::tube}; }

struct wear_state {
  wear::axial_band band;
  index_t deepest_face = -1;  ///< -1: no wear
  double deepest_face_depth_m = 0;
};
template <class Map>
wear_state wear_now(const Map& wear, const geometry::TriangleMesh& walls) {
  wear_state w;
  w.band = wear.deepest_band(wear_band_m, wear_band_regions());
  const auto d = wear.depths_m();
  for (index_t f = 0; f < walls.num_faces(); ++f)
    if (d[static_cast<std::size_t>(f)] > w.deepest_face_depth_m) w.deepest_face_depth_m = d[static_cast<std::size_t>(f)], w.deepest_face = f;
  return w;
}
inline std::string region_name(const geometry::TriangleMesh& walls, int r) {
  return r >= 0 && r < static_cast<int>(walls.region_names.size()) ? walls.region_names[static_cast<std::size_t>(r)] : std::string("none");
}
/// The summary's wear fields: max_wear_* from the deepest band, the deepest face beside it.
template <class Map>
std::string wear_summary(io::json_object& s, const Map& wear, const geometry::TriangleMesh& walls) {
  const wear_state w = wear_now(wear, walls);
  const bool worn = w.band.region >= 0;
  s.set("max_wear_region", region_name(walls, w.band.region));
  s.set("max_wear_axial_position_mm", worn ? units::to_mm(w.band.z_centroid_m) : NAN);
  s.set("max_wear_depth_m", w.band.mean_depth_m);
  io::json_object b;
  b.set("estimator", "the 0.5 mm axial band of the chamber, cone and tube walls with the largest mean depth (removed volume / area)");
  b.set("z_from_mm", worn ? units::to_mm(w.band.z_lo_m) : NAN).set("z_to_mm", worn ? units::to_mm(w.band.z_hi_m) : NAN);
  b.set("mean_depth_m", w.band.mean_depth_m).set("deepest_face_in_band_m", w.band.max_depth_m);
  b.set("impacts", w.band.impacts).set("faces", w.band.faces);
  s.set("max_wear_band", b);
  io::json_object f;
  f.set("region", w.deepest_face >= 0 ? region_name(walls, walls.region_of(w.deepest_face)) : std::string("none"));
  f.set("axial_position_mm", w.deepest_face >= 0 ? units::to_mm(walls.centroid(w.deepest_face).z()) : NAN);
  f.set("depth_m", w.deepest_face_depth_m).set("impacts", w.deepest_face >= 0 ? wear.impacts(w.deepest_face) : 0LL);
  f.set("note", "the extreme of a few impacts per face: where along the axis the wall wears most is max_wear_* (the deepest band)");
  s.set("deepest_face", f);
  s.set("wall_impacts", wear.total_impacts());
  return region_name(walls, w.band.region);
}
/// wear_history.csv: one row per observer call.
inline io::csv_table wear_history_table() {
  return io::csv_table({"t_us", "wear_volume_m3", "tube_wear_extent_mm", "band_z_mm", "band_region", "band_mean_depth_m", "band_impacts",
                        "deepest_face_z_mm", "deepest_face_region", "deepest_face_depth_m", "tube_wear_p50_mm", "tube_wear_p90_mm"});
}
template <class Map>
void wear_history_row(io::csv_table& t, double t_us, const Map& wear, const geometry::TriangleMesh& walls, const geometry::Nozzle& nz) {
  // how far down the tube the wear reaches (faces of the tube with depth above 1 % of the max)
  const wear_state w = wear_now(wear, walls);
  const auto d = wear.depths_m();
  double zext = 0;
  for (index_t f = 0; f < walls.num_faces(); ++f)
    if (walls.region_of(f) == geometry::Nozzle::tube && w.deepest_face_depth_m > 0 && d[static_cast<std::size_t>(f)] > 0.01 * w.deepest_face_depth_m)
      zext = std::max(zext, walls.centroid(f).z() - nz.z_tube_start_m);
  // how the tube's wear spreads: the depth below the tube entrance above which 50 % and 90 % of
  // the tube's removed volume lie (the extent above follows single faces, so it reaches the exit
  // with the first grain that scrapes the whole tube)
  std::vector<std::pair<double, double>> tube;  // (z below the entrance, volume)
  double tube_v = 0;
  for (index_t f = 0; f < walls.num_faces(); ++f)
    if (walls.region_of(f) == geometry::Nozzle::tube && wear.volume_m3(f) > 0)
      tube.emplace_back(walls.centroid(f).z() - nz.z_tube_start_m, wear.volume_m3(f)), tube_v += wear.volume_m3(f);
  std::sort(tube.begin(), tube.end());
  double p50 = NAN, p90 = NAN, cum = 0;
  for (const auto& [z, v] : tube) {
    cum += v;
    if (std::isnan(p50) && cum >= 0.5 * tube_v) p50 = units::to_mm(z);
    if (std::isnan(p90) && cum >= 0.9 * tube_v) p90 = units::to_mm(z);
  }
  const bool worn = w.band.region >= 0;
  t.row({t_us, wear.total_volume_m3(), units::to_mm(zext), worn ? units::to_mm(w.band.z_centroid_m) : NAN, static_cast<double>(w.band.region),
         w.band.mean_depth_m, static_cast<double>(w.band.impacts), w.deepest_face >= 0 ? units::to_mm(walls.centroid(w.deepest_face).z()) : NAN,
         w.deepest_face >= 0 ? static_cast<double>(walls.region_of(w.deepest_face)) : -1.0, w.deepest_face_depth_m, p50, p90});
}
/// exits.csv: every grain that left through the exit plane: when, its id (the grain_id of
/// wall_impacts.csv and trajectories.csv), class (coupling::grain_class: 1 a, 2 b, 0 unknown),
/// diameter (from its mass at the garnet density: its own diameter to round-off) and speed, then
/// where it crossed (its centre at the first step past the plane, nozzle frame: axis z through
/// x = y = 0) and its velocity: what dem::RecordedGrainSource replays on a workpiece.
inline void save_exits(const std::vector<coupling::grain_exit>& exits, const std::filesystem::path& path) {
  io::csv_table t({"t_us", "grain_id", "class", "diameter_um", "speed_m_s", "axial_speed_m_s", "x_mm", "y_mm", "z_mm", "vx_m_s", "vy_m_s", "vz_m_s"});
  for (const auto& e : exits)
    t.row({units::to_us(e.time_s), static_cast<double>(e.id), static_cast<double>(e.cls), garnet_diameter_um(e.mass_kg), e.speed_m_s,
           e.axial_speed_m_s, units::to_mm(e.position_m.x()), units::to_mm(e.position_m.y()), units::to_mm(e.position_m.z()), e.velocity_m_s.x(),
           e.velocity_m_s.y(), e.velocity_m_s.z()});
  t.save(path);
}
/// wall_impacts.csv: every mesh impact (NozzleTracker's log), in the order the wear map took them.
inline void save_impact_log(const std::vector<coupling::logged_impact>& log, const std::filesystem::path& path) {
  io::csv_table t({"t_us", "grain_id", "face", "region", "x_mm", "y_mm", "z_mm", "speed_m_s", "angle_deg", "diameter_um", "volume_m3", "same_impact"});
  for (const auto& e : log)
    t.row({units::to_us(e.time_s), static_cast<double>(e.grain_id), static_cast<double>(e.face), static_cast<double>(e.region), units::to_mm(e.x_m),
           units::to_mm(e.y_m), units::to_mm(e.z_m), std::hypot(e.normal_speed_m_s, e.tangential_speed_m_s), e.angle_rad * 180.0 / units::pi,
           e.grain_diameter_m * 1e6, e.volume_m3, e.same_impact ? 1.0 : 0.0});
  t.save(path);
}
/// The axial profile's wear columns: per bin the deepest face (wear_depth_m, all regions) and the
/// mean depth of the banded walls (wear_mean_depth_m: volume / area of the chamber, cone and tube faces).
template <class Map>
std::pair<std::vector<wear::axial_bin>, std::vector<wear::axial_bin>> wear_profiles(const Map& wear, int bins, double z_exit_m) {
  return {wear.axial_profile(bins, {}, vec3(0, 0, 1), vec3::Zero(), 0.0, z_exit_m),
          wear.axial_profile(bins, wear_band_regions(), vec3(0, 0, 1), vec3::Zero(), 0.0, z_exit_m)};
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
inline double bore_limit_m(const nozzle_case& c, const geometry::Nozzle& nz) {
  return c.bore_limit_mm > 0 ? units::mm(c.bore_limit_mm) : 1.1 * nz.params.tube_diameter_m;
}
/// summary.json's tube_wear and tube_life_h, and bore_growth.csv: the wall impacts of the
/// statistics window [from_s, end_s] (the same impact on a second facet left out) under the
/// tungsten-carbide law (Haugen1995, --tube-grade) and under Finnie (--wall-flow-stress-GPa), put on
/// the clock by the grains that left the tube in the window against the nominal feed
/// (wear::real_seconds_per_simulated_second), binned along the tube (--bore-bin-mm) into the bore's
/// growth and the tube's life to the bore limit (wear::life_to_limit), each bin's rate with its
/// statistical error (wear::relative_errors).
template <class Log>
void tube_wear_clock(io::json_object& s, const Log& log, const std::vector<coupling::grain_exit>& exits, const geometry::TriangleMesh& walls,
                     const geometry::Nozzle& nz, const nozzle_case& c, double from_s, double end_s, const std::filesystem::path& out) {
  const wear::Haugen1995 law(carbide_grade(c.tube_grade));
  wear::WearMap<wear::Haugen1995> carbide(walls, law);
  wear::WearMap<wear::Finnie1960> finnie(walls, wear::Finnie1960(units::GPa(c.flow_stress_GPa)));
  std::vector<coupling::logged_impact> in;
  for (const auto& e : log)
    if (e.time_s >= from_s && !e.same_impact) in.push_back(e);
  carbide.add_all(in);
  finnie.add_all(in);
  double through_kg = 0;
  for (const auto& e : exits)
    if (e.time_s >= from_s) through_kg += e.mass_kg;
  const double window_s = end_s - from_s, feed_kg_s = units::kg_per_min(c.abrasive_kg_min);
  const double D = nz.params.tube_diameter_m, D_lim = bore_limit_m(c, nz);
  const int bins = std::max(1, static_cast<int>(std::lround(nz.params.tube_length_m / units::mm(c.bore_bin_mm))));
  io::json_object t;
  t.set("law", std::string(wear::Haugen1995::name) + " (solid tungsten carbide " + law.grade_label() + ": K " + io::csv_table::format(law.K()) +
                   ", n " + io::csv_table::format(law.n()) + ", density " + io::csv_table::format(law.density_kg_m3()) + " kg/m3; DNV-RP-O501 Table 3-1)");
  t.set("window_from_us", units::to_us(from_s)).set("window_to_us", units::to_us(end_s)).set("impacts_in_window", static_cast<long long>(in.size()));
  t.set("grains_through_tube_kg", through_kg).set("nominal_feed_kg_min", c.abrasive_kg_min);
  t.set("bore_diameter_mm", units::to_mm(D)).set("bore_limit_mm", units::to_mm(D_lim)).set("bore_bin_mm", units::to_mm(nz.params.tube_length_m / bins));
  if (!(window_s > 0 && through_kg > 0 && feed_kg_s > 0)) {
    t.set("note", "no clock: no grain left the tube in the window (or no feed)");
    s.set("tube_wear", t);
    s.set("tube_life_h", NAN);
    return;
  }
  const double per_s = wear::real_seconds_per_simulated_second(through_kg / window_s, feed_kg_s);
  const double operating_s = window_s * per_s;
  auto growth = [&](const auto& map) {
    return wear::bore_growth(map.axial_profile(bins, {geometry::Nozzle::tube}, vec3(0, 0, 1), vec3::Zero(), nz.z_tube_start_m, nz.z_exit_m), operating_s);
  };
  const auto g = growth(carbide), gf = growth(finnie);
  const auto err = wear::relative_errors(carbide, in, bins, {geometry::Nozzle::tube}, vec3(0, 0, 1), vec3::Zero(), nz.z_tube_start_m, nz.z_exit_m);
  auto rel_error = [&](int b) { return b >= 0 ? err[static_cast<std::size_t>(b)] : NAN; };
  const auto life = wear::life_to_limit(g, D, D_lim), at_exit = wear::life_to_limit({g.back()}, D, D_lim), life_f = wear::life_to_limit(gf, D, D_lim);
  constexpr double um_h = 1e6 * 3600;  // m/s -> um/h
  const auto at_exit_f = wear::life_to_limit({gf.back()}, D, D_lim);
  const bool exit = c.bore_limit_at == "exit";
  t.set("real_seconds_per_simulated_second", per_s).set("operating_s", operating_s);
  t.set("tube_life_criterion", exit ? "the bore limit at the exit (the tube's last bin)" : "the bore limit anywhere along the tube (the fastest-growing bin)");
  t.set("tube_life_h", (exit ? at_exit : life).life_s / 3600).set("tube_life_relative_error", exit ? rel_error(bins - 1) : rel_error(life.bin));
  t.set("tube_life_at_exit_h", at_exit.life_s / 3600).set("exit_bore_growth_um_h", at_exit.diameter_rate_m_s * um_h);
  t.set("exit_bin_impacts", at_exit.impacts).set("exit_relative_error", rel_error(bins - 1));
  t.set("tube_life_anywhere_h", life.life_s / 3600).set("max_bore_growth_um_h", life.diameter_rate_m_s * um_h);
  t.set("max_growth_z_below_tube_entry_mm", units::to_mm(life.z_m - nz.z_tube_start_m)).set("max_growth_bin_impacts", life.impacts);
  t.set("max_growth_relative_error", rel_error(life.bin));
  t.set("finnie_tube_life_h", (exit ? at_exit_f : life_f).life_s / 3600).set("finnie_max_bore_growth_um_h", life_f.diameter_rate_m_s * um_h);
  t.set("finnie_exit_bore_growth_um_h", at_exit_f.diameter_rate_m_s * um_h);
  t.set("note", "the present growth rate held constant to the bore limit; impact erosion only (no sliding abrasion); relative errors: statistical (compound Poisson) only; docs/validation/nozzle-wear.md");
  std::vector<double> zmid, rate;
  io::csv_table csv({"z_below_tube_entry_mm", "area_mm2", "impacts", "bore_growth_um_h", "relative_error", "finnie_bore_growth_um_h"});
  for (int b = 0; b < bins; ++b) {
    const auto& x = g[static_cast<std::size_t>(b)];
    zmid.push_back(units::to_mm(0.5 * (x.z_lo_m + x.z_hi_m) - nz.z_tube_start_m));
    rate.push_back(x.diameter_rate_m_s * um_h);
    csv.row({zmid.back(), x.area_m2 * 1e6, static_cast<double>(x.impacts), rate.back(), rel_error(b), gf[static_cast<std::size_t>(b)].diameter_rate_m_s * um_h});
  }
  t.set("bore_growth_profile", io::json_object{}.set("z_below_tube_entry_mm", zmid).set("bore_growth_um_h", rate));
  csv.save(out / "bore_growth.csv");
  s.set("tube_wear", t);
  s.set("tube_life_h", (exit ? at_exit : life).life_s / 3600);
}

}  // namespace nozzle_detail

#include "two_way.hpp"

/// Runs the case and writes its outputs; returns a one-line summary.
inline std::string run_nozzle_case(const nozzle_case& c) {
  using namespace awj;
  using namespace nozzle_detail;
  namespace fs = std::filesystem;
  const auto wall_start = std::chrono::steady_clock::now();
  const fs::path out(c.out);
  fs::create_directories(out);

  geometry::NozzleParams np;
  np.segments = c.quick ? std::min(c.segments, 24) : c.segments;
  const geometry::Nozzle nz = geometry::make_nozzle(np);
  const jet_inputs j = jet(c, np);
  const auto ode = tube_ode(c, np, j);

  io::json_object s;
  s.set("fidelity", c.fidelity);
  s.set("jet_spreading_deg", c.jet_spreading_deg).set("tube_water", c.tube_water).set("surface_drag", c.surface_drag).set("jet_profile", c.jet_profile);
  s.set("contact_law", c.fidelity == "reduced" ? std::string("n/a (no grain contacts)") : c.contact_law);
  if (c.fidelity != "reduced" && c.contact_law == "thornton")
    s.set("limit_pressure_GPa", io::json_object{}.set("garnet", c.garnet_limit_pressure_GPa).set("carbide", carbide_limit_pressure_GPa));
  s.set("water_inlet_speed_m_s", j.speed_m_s);
  s.set("water_mass_flow_kg_min", units::to_kg_per_min(j.water_kg_s));
  s.set("abrasive_mass_flow_kg_min", c.abrasive_kg_min);
  io::csv_table profile({"z_mm", "water_speed_m_s", "abrasive_speed_m_s", "wear_depth_m", "wear_mean_depth_m"});
  std::string line;

  if (c.fidelity == "reduced") {
    if (c.tube_water == "jet")
      throw invalid_argument("--tube-water", c.tube_water, "filled|spray with --fidelity reduced (the 1-D model has no jet radius)");
    // Rung (i): the ODE alone. One grain size, no walls: no classes, no wear.
    s.set("water_exit_speed_m_s", ode.exit_water_speed_m_s);
    stats one;
    one.mean = one.p10 = one.p50 = one.p90 = ode.exit_grain_speed_m_s;
    one.n = 1;
    s.set("abrasive_exit_speed_m_s", to_json(one));
    s.set("class_a_exit_speed_m_s", io::json_object{}).set("class_b_exit_speed_m_s", io::json_object{});
    s.set("max_wear_region", "n/a (the reduced model has no walls)");
    s.set("max_wear_axial_position_mm", NAN);
    for (std::size_t k = 0; k < ode.x_m.size(); k += 4)
      profile.row({units::to_mm(nz.z_tube_start_m + ode.x_m[k]), ode.water_speed_m_s[k], ode.grain_speed_m_s[k], NAN, NAN});
    line = "reduced: water exit " + io::csv_table::format(ode.exit_water_speed_m_s) + " m/s, grains exit " +
           io::csv_table::format(ode.exit_grain_speed_m_s) + " m/s";
  } else if (c.fidelity == "one-way") {
    // The grains' contact laws (--contact-law, with_contact_laws; the study tuned its own,
    // unpublished).
    auto one_way = [&](const auto& gg, const auto& gw) -> bool {
      // Rung (ii): DEM grains in the prescribed jet. A few hundred grains: the DEM and the drag
      // coupling run their loops serially below 1024 / 4096 grains (an OpenMP region per loop would
      // cost more than the loop), so the thread count does not matter here.
      const coupling::NozzleJetField field(jet_field(c, nz, j, ode));

      dem::solver_options opt;
      opt.gravity_m_s2 = vec3(0, 0, units::g_m_s2);  // the cutting head points down: +z is down
      opt.max_impact_speed_m_s = 1.05 * j.speed_m_s;
      using Law = std::decay_t<decltype(gg)>;
      dem::Solver<Law> dem(gg, gw, dem::NoRolling{}, opt);
      const auto walls = nz.walls();
      dem.add_wall(dem::MeshWall(walls));

      const dem::injector_options io = garnet_feed(c, nz);

      wear::WearMap<wear::Finnie1960> wear(walls, wear::Finnie1960(units::GPa(c.flow_stress_GPa)));
      // class a: the water pushed the grain before a wall did: its centre entered the water, or with
      // --surface-drag on its surface touched it
      auto in_water = [&field, surface = c.surface_drag](const vec3& x, real radius_m) {
        return surface ? field.distance_to_water_m(x) < radius_m : field.sample(x).water;
      };
      const coupling::nozzle_tracker_options tp = nozzle_tracker_setup(nz, io);

      // breakage (--breakage): before the tracker, so that it sees the step's wall impacts before
      // the tracker takes them; the fragments take their parent's class (the tracker's adopt)
      auto bmodel = garnet_breakage(c);
      auto heirs = [](auto& sm, const dem::breakage_event& e) {
        for (std::int32_t k = 0; k < e.fragments; ++k) sm.template coupling<3>().adopt(e.first_fragment_id + static_cast<awj::id_t>(k), e.parent_id);
      };
      Simulation sim(none{}, std::move(dem), none{}, coupling::GrainSource<dem::Injector>(dem::Injector(io)),
                     coupling::PrescribedFlowDrag<coupling::NozzleJetField, coupling::SchillerNaumann1933>(field, {}, drag_options(c)),
                     coupling::GrainBreakage<breakage_model, decltype(heirs)>(bmodel, heirs, {.apply = c.breakage}),
                     coupling::NozzleTracker<decltype(wear), decltype(in_water)>(wear, in_water, tp));
      auto& tracker = sim.template coupling<3>();
      const auto& breakage = sim.template coupling<2>();
      {
        // The step bound of the smallest grain the injector can add (DEM's own bound only knows the
        // grains already present, and grains are added within a step).
        const double r = 0.5 * io.sizes.min_diameter_m, m = 4.0 / 3.0 * units::pi * r * r * r * io.density_kg_m3;
        const double tc = std::min(gg.contact_time_s(0.5 * r, 0.5 * m, opt.max_impact_speed_m_s), gw.contact_time_s(r, m, opt.max_impact_speed_m_s));
        sim.set_max_dt(std::min(opt.contact_time_fraction * tc, opt.rayleigh_fraction * gg.rayleigh_time_s(r, io.density_kg_m3)));
      }

      const double end_s = units::us(c.end_us > 0 ? c.end_us : (c.quick ? 300.0 : 5000.0));
      io::progress prog(end_s, !c.quiet);
      io::pvd_series pvd;
      int frame = 0;
      const double frame_dt = c.frames > 0 ? end_s / c.frames : 2 * end_s;
      io::csv_table traj({"grain_id", "t_s", "x_m", "y_m", "z_m", "speed_m_s"});
      io::csv_table wear_hist = wear_history_table();
      auto observe = [&](auto& sm) {
        auto& g = sm.dem().grains();
        const auto x = g.template span<field::position<3>>();
        const auto v = g.template span<field::velocity<3>>();
        const auto id = g.template span<field::id>();
        for (std::size_t i = 0; i < x.size(); ++i)
          if (id[i] % 10 == 0) traj.row({static_cast<double>(id[i]), sm.time_s(), x[i].x(), x[i].y(), x[i].z(), v[i].norm()});
        if (c.frames > 0) {
          char name[64];
          std::snprintf(name, sizeof name, "grains_%04d.vtu", frame++);
          save_grain_frame(g, tracker, out / name);
          pvd.add(sm.time_s(), name);
          pvd.save(out / "grains.pvd");
        }
        wear_history_row(wear_hist, units::to_us(sm.time_s()), wear, walls, nz);
        prog.update(sm.time_s(), sm.steps(), sm.last_dt_s(), "grains " + std::to_string(x.size()));
      };
      // Checkpoint / restart: the outputs that accumulate (trajectories, wear history, the frame
      // list) travel in the checkpoint, so a restarted run writes the same files.
      auto carry = [&](io::checkpoint_writer& w) {
        w.text("example.trajectories", traj.str());
        w.text("example.wear_history", wear_hist.str());
        w.text("example.pvd", pvd.str());
        w.value<int>("example.frame", frame);
      };
      if (!c.restart.empty())
        sim.load_checkpoint(c.restart, [&](const io::checkpoint_reader& r) {
          auto t = io::csv_from_text(r.text("example.trajectories"), r.origin());
          auto wh = io::csv_from_text(r.text("example.wear_history"), r.origin());
          auto p = io::pvd_from_text(r.text("example.pvd"), r.origin());
          const int f = r.value<int>("example.frame");
          traj = std::move(t), wear_hist = std::move(wh), pvd = std::move(p), frame = f;
        });
      sim.checkpoint_every(c.checkpoint_every, out, carry);
      if (c.stop_after_steps > 0) sim.stop_at_step(c.stop_after_steps);
      io::catch_interrupts();
      if (!sim.run(end_s, observe, frame_dt)) {
        // SIGINT/SIGTERM or --stop-after-steps: the outputs so far, whole, and the checkpoint to
        // continue from; no summary (it describes a finished run)
        traj.save(out / "trajectories.csv");
        wear_hist.save(out / "wear_history.csv");
        pvd.save(out / "grains.pvd");
        line = "stopped at step " + std::to_string(sim.steps()) + "; continue with --restart " + sim.last_checkpoint().string();
        return false;
      }

      // exit statistics: the exits of the run's last part (c.stats_from_fraction of the simulated
      // time on: by default the second half, after the nozzle has filled), all grains, class a, class b
      const double stats_from_s = c.stats_from_fraction * end_s;
      std::vector<coupling::grain_exit> counted;
      for (const auto& e : tracker.exits())
        if (e.time_s >= stats_from_s) counted.push_back(e);
      std::vector<double> all, a, b;
      for (const auto& e : counted) {
        all.push_back(e.speed_m_s);
        if (e.cls == coupling::grain_class::a_jet_first) a.push_back(e.speed_m_s);
        if (e.cls == coupling::grain_class::b_wall_first) b.push_back(e.speed_m_s);
      }
      const auto sa = describe(all), sa_a = describe(a), sa_b = describe(b);
      s.set("water_exit_speed_m_s", field.water_speed_m_s(nz.z_exit_m));
      s.set("abrasive_exit_speed_m_s", to_json(sa));
      s.set("class_a_exit_speed_m_s", to_json(sa_a));
      s.set("class_b_exit_speed_m_s", to_json(sa_b));
      s.set("abrasive_to_water_exit_speed_ratio", sa.mean / field.water_speed_m_s(nz.z_exit_m));
      s.set("exit_statistics_from_us", units::to_us(stats_from_s));
      s.set("exit_statistics_grains", "one-way: the exits from " + io::csv_table::format(units::to_us(stats_from_s)) + " us to the end (--stats-from-fraction " +
                                          io::csv_table::format(c.stats_from_fraction) + "), " + std::to_string(counted.size()) + " of " +
                                          std::to_string(tracker.exits().size()) + " exits");
      const auto classes = size_breakdown(s, counted);
      const auto steady = coupling::exit_flow_steadiness(counted, units::kg_per_min(c.abrasive_kg_min), sim.dem().time_s());
      s.set("exit_flow", to_json(steady));
      tube_strikes_by_class(s, counted, tracker.impact_log());
      // deepest wear
      const std::string worn_region = wear_summary(s, wear, walls);
      tube_wear_clock(s, tracker.impact_log(), tracker.exits(), walls, nz, c, stats_from_s, sim.dem().time_s(), out);
      const double present_kg = [&] {
        double m = 0;
        for (double x : sim.dem().grains().template span<field::mass>()) m += x;
        return m;
      }();
      s.set("grain_mass_balance", grain_mass_balance_json(tracker, sim.template coupling<0>().injector(), breakage, present_kg, sim.dem().size()));
      size_summary_json(s, c, breakage, tracker.exits(), sim.template coupling<0>().injector().injected_mass_kg());
      s.set("same_impacts_on_a_second_facet", tracker.same_impacts());
      s.set("steps", static_cast<long long>(sim.steps()));
      s.set("simulated_time_s", sim.time_s());
      // axial profile: water on the axis from the field, grains from the tracker's bins, wear per bin
      const auto [wp, wm] = wear_profiles(wear, static_cast<int>(tracker.bins()), nz.z_exit_m);
      for (std::size_t b = 0; b < tracker.bins(); ++b) {
        const double z = tracker.bin_centre_m(b);
        profile.row({units::to_mm(z), field.sample(vec3(0, 0, z)).water ? field.water_speed_m_s(z) : 0.0, tracker.mean_speed_m_s(b),
                     b < wp.size() ? wp[b].max_depth_m : NAN, b < wm.size() ? wm[b].mean_depth_m : NAN});
      }
      wear.save_vtp(out / "wall_wear.vtp");
      wear.save_regions_csv(out / "wear_regions.csv");
      traj.save(out / "trajectories.csv");
      wear_hist.save(out / "wear_history.csv");
      save_impact_log(tracker.impact_log(), out / "wall_impacts.csv");
      save_exits(tracker.exits(), out / "exits.csv");
      save_breakage_events(breakage.events(), out / "breakage_events.csv");
      line = "one-way: " + std::to_string(counted.size()) + " grains left from " + io::csv_table::format(units::to_us(stats_from_s)) + " us at " + num_text(sa.mean) +
             " m/s mean (class a " + num_text(sa_a.mean) + ", class b " + num_text(sa_b.mean) + class_difference_text(classes) +
             "); deepest wear in " + worn_region + "; " + breakage_text(c, breakage, tracker.exits()) + "; " + steadiness_text(steady);
      return true;
    };
    if (!with_contact_laws(c, one_way)) return line;
  } else if (c.fidelity == "two-way") {
    two_way_options o;
    o.dx_um = c.dx_um;
    o.window_mm = c.window_mm;
    o.spinup_us = c.spinup_us;
    o.two_way_us = c.two_way_us;
    o.tail_us = c.end_us > 0 ? c.end_us - c.spinup_us - c.two_way_us : c.tail_us;
    if (o.tail_us < 0) throw invalid_argument("--end-us", c.end_us, ">= --spinup-us + --two-way-us = " + io::csv_table::format(c.spinup_us + c.two_way_us));
    o.coupling = c.two_way_coupling;
    o.walls = c.two_way_walls;
    o.wall_radius_mm = c.wall_radius_mm;
    o.skin = c.sph_skin;
    o.inflow_mm = c.inflow_mm;
    o.mist = c.two_way_mist;
    o.mist_parcels_per_us = c.mist_parcels_per_us;
    line = with_contact_laws(c, [&](const auto& gg, const auto& gw) {
      if (c.two_way_coupling == "penalty") return run_two_way(c, o, gg, gw, coupling::SphDemPenalty{}, nz, j, ode, s, profile);
      return run_two_way(c, o, gg, gw, coupling::SphDemDrag<coupling::SchillerNaumann1933>{}, nz, j, ode, s, profile);
    });
  } else {
    throw invalid_argument("--fidelity", c.fidelity, "reduced|one-way|two-way");
  }
  s.set("wall_clock_s", std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count());
  profile.save(out / "axial_profile.csv");
  s.save(out / "summary.json");
  if (c.plots) io::run_plot_script("scripts/plot_nozzle_mixing.py", out.string());
  return line + " -> " + (out / "summary.json").string();
}
