// awj/cases/nozzle_mixing.hpp: the nozzle-mixing case of the reference study as one library call,
// cases::run_nozzle_mixing(nozzle_mixing_case): how fast do the grains leave the Table 1 nozzle
// (Du et al.), and where does it wear? Three rungs of the fidelity ladder answer the same question
// and write the same summary.json (docs/validation/nozzle-mixing.md):
//   reduced : jet speed from the pressure + the grain-acceleration ODE along the tube (seconds)
//   one-way : DEM grains injected through the side inlet into a prescribed water jet (drag,
//             walls of the nozzle mesh, Finnie wear of every wall impact)
//   two-way : SPH water + DEM grains coupled both ways in a window (chamber to 3 mm into the
//             tube) between a one-way spin-up and a one-way tail (nozzle_two_way.hpp)
// examples/nozzle_mixing is its command line; bench/speed_accuracy runs it too.
#pragma once
#include "nozzle_two_way.hpp"

namespace awj::cases {

/// The case as it runs: the options checked across each other (the bore limit, the breakage
/// constants and pattern: refused before anything is written), --inject-at auto resolved, and the
/// --quick settings applied.
inline nozzle_mixing_case resolved(nozzle_mixing_case c) {
  if (const double bore_mm = units::to_mm(geometry::NozzleParams{}.tube_diameter_m); c.bore_limit_mm != 0 && !(c.bore_limit_mm > bore_mm))
    throw invalid_argument("--bore-limit-mm", c.bore_limit_mm, "0 (10 % over the bore) or (" + io::csv_table::format(bore_mm) + ", 100], larger than the tube's bore");
  (void)nozzle_mixing_detail::garnet_breakage(c);  // the breakage constants and pattern, refused before anything is written
  if (c.inject_at == "auto") c.inject_at = c.fidelity == "two-way" || c.quick ? "junction" : "outer";
  // --quick: the DEM step follows the smallest grain present (its contact time scales with its
  // size): with fragments down to the default 20 um the one-way quick run takes 237 747 steps,
  // 2.7 times the 88 816 without breakage. Fragments below 100 um, two thirds of the feed's
  // smallest 150 um, go to the fines instead (106 843 steps): fragments of 100-150 um still reach
  // the exit file, and the fines' term of the mass balance is not zero.
  if (c.quick) c.breakage_min_diameter_um = std::max(c.breakage_min_diameter_um, 100.0);
  if (c.quick && c.fidelity == "two-way") {
    // smoke test of the two-way path: coarse water, short phases
    c.dx_um = std::max(c.dx_um, 80.0);
    c.spinup_us = std::min(c.spinup_us, 100.0);
    c.two_way_us = std::min(c.two_way_us, 5.0);
    c.tail_us = std::min(c.tail_us, 20.0);
    c.feed_speed_m_s = std::max(c.feed_speed_m_s, 30.0);
    c.frames = std::min(c.frames, 4);
  } else if (c.quick) {
    c.feed_speed_m_s = std::max(c.feed_speed_m_s, 30.0);
    if (c.end_us == 0) c.end_us = 400;
    c.frames = std::min(c.frames, 4);
  }
  return c;
}

/// Runs the case and writes its outputs; returns a one-line summary.
inline std::string run_nozzle_mixing(const nozzle_mixing_case& given) {
  const nozzle_mixing_case c = resolved(given);
  using namespace nozzle_mixing_detail;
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
    o.substeps = c.two_way_dem_substeps;
    o.tail_us = c.end_us > 0 ? c.end_us - c.spinup_us - c.two_way_us : c.tail_us;
    if (o.tail_us < 0) throw invalid_argument("--end-us", c.end_us, ">= --spinup-us + --two-way-us = " + io::csv_table::format(c.spinup_us + c.two_way_us));
    o.coupling = c.two_way_coupling;
    o.walls = c.two_way_walls;
    o.wall_radius_mm = c.wall_radius_mm;
    o.skin = c.sph_skin;
    o.inflow_mm = c.inflow_mm;
    o.mist = c.two_way_mist;
    o.mist_parcels_per_us = c.mist_parcels_per_us;
    o.air = c.two_way_air;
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


}  // namespace awj::cases
