// awj/cases/nozzle_mixing_outputs.hpp: what the nozzle-mixing case writes: summary.json's size,
// class, steadiness, mass-balance, wear and tube-life fields, the stdout line's words, the VTK
// frames, exits.csv, the impact log, the wear history and the axial wear profiles.
#pragma once
#include "nozzle_mixing_case.hpp"

namespace awj::cases::nozzle_mixing_detail {

/// summary.json's size fields: feed_size_um and exit_size_um (coupling::summarise_sizes by mass:
/// p_f the diameter below which the fraction f of the mass lies, mean the mass-weighted mean
/// diameter D[4,3]) over every injected grain and every exit of the run, broken_share, and the
/// breakage constants.
template <class Breakage>
void size_summary_json(io::json_object& s, const nozzle_mixing_case& c, const Breakage& b, const std::vector<coupling::grain_exit>& exits, double injected_kg) {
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
std::string breakage_text(const nozzle_mixing_case& c, const Breakage& b, const std::vector<coupling::grain_exit>& exits) {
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


/// statistics window [from_s, end_s] (the same impact on a second facet left out) under the
/// tungsten-carbide law (Haugen1995, --tube-grade) and under Finnie (--wall-flow-stress-GPa), put on
/// the clock by the grains that left the tube in the window against the nominal feed
/// (wear::real_seconds_per_simulated_second), binned along the tube (--bore-bin-mm) into the bore's
/// growth and the tube's life to the bore limit (wear::life_to_limit), each bin's rate with its
/// statistical error (wear::relative_errors).
template <class Log>
void tube_wear_clock(io::json_object& s, const Log& log, const std::vector<coupling::grain_exit>& exits, const geometry::TriangleMesh& walls,
                     const geometry::Nozzle& nz, const nozzle_mixing_case& c, double from_s, double end_s, const std::filesystem::path& out) {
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

}  // namespace awj::cases::nozzle_mixing_detail
