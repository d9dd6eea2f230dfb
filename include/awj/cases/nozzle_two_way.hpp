// awj/cases/nozzle_two_way.hpp: rung (iii), SPH water and DEM grains coupled both ways, in
// a window of space and time that fits the 15-minute budget on two cores (docs/coupling.md).
//
// The whole nozzle at a useful spacing does not fit (about 2.4e10 particle-steps, docs/validation/two-way-window.md),
// so the two-way physics runs where the grains meet the jet, with the one-way rung on either side:
//   A. spin-up, one-way (DEM in the prescribed jet): grains fed through the side inlet until the
//      grain stream reaches the jet at a steady rate (--spinup-us);
//   B. the two-way window (--two-way-us): SPH water (Tait EOS, c0 = 1480 m/s, cavitation at -0.1 MPa
//      gauge, Wendland C2, spacing --dx-um) injected at the inflow plane (--two-way-inflow-mm) at
//      the jet speed and pre-filled along the jet as the one-way field has it (a 600 m/s column of
//      the orifice diameter, minus the volume of grains already there), removed past the window's
//      end (--window-mm into the focusing tube), above the inflow or beyond --two-way-radius-mm;
//      SPH walls on the cone inside that radius and on the tube part of the window; grains
//      coupled to the water by SphDemPenalty (default) or SphDemDrag (--two-way-coupling); the
//      DEM sub-cycled inside each SPH step;
//   C. tail, one-way, no more feed (--tail-us): the grains carry on down the rest of the 76 mm
//      tube in the prescribed tube flow to the exit.
// coupling::FirstWaterMarker records which water each grain met first; the summary's exit
// statistics are those of the two-way grains only (group_of below), the others are reported
// separately. The water exit speed in the summary is the one-way tube's (the SPH window ends 3 mm
// into the tube); the window's own water speed is reported next to it.
#pragma once
#include "nozzle_two_way_parts.hpp"

namespace awj::cases::nozzle_mixing_detail {


/// Phases A-B-C (header). Fills the summary fields shared with the other rungs and returns the
/// one-line summary.
template <class Law, class Exchange>
std::string run_two_way(const nozzle_mixing_case& c, const two_way_options& o, const Law& gg, const Law& gw, Exchange exchange, const geometry::Nozzle& nz,
                        const jet_inputs& j, const models::tube_flow_result& ode, io::json_object& s, io::csv_table& profile) {
  namespace fs = std::filesystem;
  const fs::path out(c.out);
  const auto& np = nz.params;
  const coupling::NozzleJetField field(jet_field(c, nz, j, ode));
  water_source ws{&field, nullptr};

  const auto walls = nz.walls();
  const dem::injector_options io = garnet_feed(c, nz);
  const double dt_cap = smallest_grain_dt(io, j.speed_m_s, gg, gw);
  const double contact_reach = 0.5 * io.sizes.max_diameter_m + 0.5e-6 * o.dx_um;  // largest grain radius + the penalty's dx/2
  constexpr double response_time_s = 5e-6;

  wear::WearMap<wear::Finnie1960> wear(walls, wear::Finnie1960(units::GPa(c.flow_stress_GPa)));
  const coupling::nozzle_tracker_options tp = nozzle_tracker_setup(nz, io);
  using Tracker = coupling::NozzleTracker<decltype(wear), in_water_test>;
  using OneWay = coupling::PrescribedFlowDrag<coupling::NozzleJetField, coupling::SchillerNaumann1933>;

  const double t_a = units::us(o.spinup_us), t_b = units::us(o.two_way_us), t_c = units::us(o.tail_us);
  const double end_s = t_a + t_b + t_c;
  io::progress prog(end_s, !c.quiet);
  io::pvd_series gpvd, wpvd;
  int gframe = 0, wframe = 0;
  io::csv_table traj({"grain_id", "t_s", "x_m", "y_m", "z_m", "speed_m_s"});
  io::csv_table wear_hist = wear_history_table();
  double t_off = 0;  // simulated time at the start of the current phase
  long long steps_total = 0;
  auto grains_out = [&](auto& sm) {
    auto& g = sm.dem().grains();
    const auto x = g.template span<field::position<3>>();
    const auto v = g.template span<field::velocity<3>>();
    const auto id = g.template span<field::id>();
    for (std::size_t i = 0; i < x.size(); ++i)
      if (id[i] % 10 == 0) traj.row({static_cast<double>(id[i]), t_off + sm.time_s(), x[i].x(), x[i].y(), x[i].z(), v[i].norm()});
    wear_history_row(wear_hist, units::to_us(t_off + sm.time_s()), wear, walls, nz);
    if (c.frames > 0) {
      char name[64];
      std::snprintf(name, sizeof name, "grains_%04d.vtu", gframe++);
      save_grain_frame(g, sm.template coupling<Tracker>(), out / name);
      gpvd.add(t_off + sm.time_s(), name);
      gpvd.save(out / "grains.pvd");
    }
  };
  const double frame_dt = c.frames > 0 ? end_s / c.frames : 2 * end_s;

  // ---- A: one-way spin-up
  auto grains = subcycled<dem::Solver<Law>>(nozzle_dem(walls, j.speed_m_s, gg, gw), 1);
  // where the SPH water enters: the orifice exit (the chamber roof), or lower (--two-way-inflow-mm):
  // the jet is a free column of the orifice diameter at the jet speed in both rungs between the
  // roof and the first grain it meets, so the SPH can start above the highest point where grains
  // meet it (measured: the first contacts of 78 grains in a 1200 us one-way spin-up all lay at
  // z >= 6.4 mm; docs/validation/two-way-window.md). Grains that come near the axis above the inflow plane during
  // the window are counted (two_way.grains_near_axis_above_inflow): there the model has no water.
  const double z_in = std::max<double>(nz.z_chamber_top_m, o.inflow_mm * 1e-3);
  if (!(z_in < nz.z_tube_start_m)) throw invalid_argument("--two-way-inflow-mm", o.inflow_mm, "< the tube entrance, " + io::csv_table::format(units::to_mm(nz.z_tube_start_m)) + " mm");
  // the response to the first water, 5 us after the contact: the one-way rung's drag ODE at the
  // jet speed (Schiller-Naumann, C_d = 0.44, 180 um garnet) takes a grain at rest to 343 m/s in
  // 5 us; a grain bounced off a coherent jet's surface gains a few m/s (docs/coupling.md)
  Marker mark0(in_water_test{&ws, contact_reach, c.surface_drag}, {z_in, j.speed_m_s, nz.z_tube_start_m, response_time_s});
  mark0.begin_stage(stage_spinup, 0, false);
  // breakage (--breakage) in all three phases, before the tracker (it sees a step's wall impacts
  // before the tracker takes them); a fragment takes its parent's class and first-water record
  auto bmodel = garnet_breakage(c);
  coupling::SprayEdge* mist_ptr = nullptr;  // the window's mist, once it exists (its first contacts)
  auto heirs = [&mist_ptr](auto& sm, const dem::breakage_event& e) {
    for (std::int32_t k = 0; k < e.fragments; ++k) {
      const auto f = e.first_fragment_id + static_cast<awj::id_t>(k);
      sm.template coupling<Tracker>().adopt(f, e.parent_id);
      sm.template coupling<Marker>().adopt(f, e.parent_id);
      if (mist_ptr) mist_ptr->adopt(f, e.parent_id);
    }
  };
  using Breakage = coupling::GrainBreakage<breakage_model, decltype(heirs)>;
  Simulation simA(none{}, std::move(grains), none{}, coupling::GrainSource<dem::Injector>(dem::Injector(io)), OneWay(field, {}, drag_options(c)),
                  Breakage(bmodel, heirs, {.apply = c.breakage}), Tracker(wear, in_water_test{&ws, contact_reach, c.surface_drag}, tp), std::move(mark0));
  simA.run(t_a, [&](auto& sm) { grains_out(sm); prog.update(t_off + sm.time_s(), steps_total + sm.steps(), sm.last_dt_s(), "A one-way, grains " + std::to_string(sm.dem().size())); }, frame_dt);
  steps_total += simA.steps();
  t_off += simA.time_s();

  // ---- B: the two-way window
  sph::solver_options<3> st;
  st.dx_m = o.dx_um * 1e-6;
  st.h_m = 1.3 * st.dx_m;
  st.gravity_m_s2 = vec3(0, 0, units::g_m_s2);
  st.neighbour_skin = o.skin;
  // The density detector's upper limit: the jet meets grains at 600 m/s, and the shock of a
  // 600 m/s impact on a rigid body compresses Tait water (n = 7, c0 = 1480 m/s) to 1.29 rho0
  // (Rankine-Hugoniot: rho0 u^2 eta / (eta - 1) = B (eta^7 - 1) with B = rho0 c0^2 / 7; real
  // water's Hugoniot, Us = c0 + 1.79 u, gives 1.31). The default band's 1.3 is that physical
  // compression: a window with a steady grain stream in the jet stops on it at 1.3004 rho0,
  // 62 us in. 1.5 is the compression of an impact at 1290 m/s, twice the jet speed,
  // which nothing in the nozzle reaches: it still stops a run whose water is crushed unphysically.
  st.density_ratio_max = 1.5;
  // Tait at the real c0, with cavitation: the chamber is at atmospheric pressure and water's
  // vapour pressure (2.3 kPa at 20 C) is about 0 absolute, so the gauge pressure cannot fall
  // below -0.1 MPa; a stretched particle (a grain pulling the jet apart) cavitates instead of
  // carrying tension (without the floor the first run broke the 0.8 rho0 band at 54 us).
  Water water({}, eos::Tait(998.2, 1480, 7, -1.0e5), sph::MolteniColagrossi2009(0.1), st);
  const double z_w = nz.z_tube_start_m + o.window_mm * 1e-3;
  const double dx = st.dx_m;
  const int layers = static_cast<int>(std::ceil(water.support_radius_m() / dx - 1e-9));
  // the jet's spray edge (--two-way-mist on, coupling::SprayEdge): at the inflow plane the one-way
  // rung's Gaussian spray holds a share exp(-r_o^2 / b^2) of the jet's mass flow outside the
  // orifice radius r_o; that share enters as droplet parcels, the rest as the SPH core, a solid
  // column of the radius that carries it at the jet speed
  coupling::spray_edge_options mo;
  mo.z_inflow_m = z_in;
  mo.z_end_m = nz.z_tube_start_m + o.window_mm * 1e-3;
  mo.z_orifice_exit_m = nz.z_chamber_top_m;
  mo.orifice_radius_m = np.orifice_diameter_m / 2;
  mo.core_radius_m = np.orifice_diameter_m / 2;
  mo.jet_speed_m_s = j.speed_m_s;
  mo.spreading_half_angle_rad = field.options().spreading_half_angle_rad;
  mo.water_density_kg_m3 = field.options().water_density_kg_m3;
  mo.parcels_per_s = o.mist_parcels_per_us * 1e6;
  const double m_w = field.water_mass_flow_kg_s();
  const coupling::inflow_split inflow = coupling::split_inflow(mo, m_w);
  const double r_jet = o.mist ? inflow.core_inlet_radius_m : np.orifice_diameter_m / 2;
  // inflow: the emission disc sits `layers` spacings up the orifice, so the water becomes fluid at
  // the orifice exit (the chamber roof), moving at the jet speed
  sph::CircularInlet<3> in(vec3(0, 0, z_in - layers * dx), vec3(0, 0, 1), r_jet, j.speed_m_s);
  water.add_inlet(in);
  // the mist carries the rest of m_w: the core's mass flow is its lattice's, not pi r^2 exactly
  mo.mist_mass_flow_kg_s = o.mist ? std::max(0.0, m_w - water.inlet_mass_flow_kg_s()) : 0.0;
  // initial state: the one-way field's free jet, a column of the orifice diameter at the jet speed
  // on the inlet's lattice (so the emitted particles continue it), without the particles a grain
  // present now would overlap on the penalty (closer than its radius + dx/2: after a long spin-up
  // grains sit in the jet when the window opens, and an overlap of up to R + dx/2 on the spring
  // k = rho0 c0^2 dx would fling the particle off at hundreds of m/s in the first step). The
  // water then flows around those grains from the first step; they met the prescribed jet first
  // and are not in the two-way statistics (the first-water marker).
  std::size_t prefill_skipped = 0;
  {
    const auto& gA = simA.dem().grains();
    const auto xg = gA.template span<field::position<3>>();
    const auto rg = gA.template span<field::radius>();
    auto held = [&](const vec3& q) {
      for (std::size_t i = 0; i < xg.size(); ++i)
        if ((q - xg[i]).squaredNorm() < (rg[i] + 0.5 * dx) * (rg[i] + 0.5 * dx)) return true;
      return false;
    };
    const long n = std::max(1L, static_cast<long>(std::floor(2 * r_jet / dx + 1e-9)));
    for (double z = z_in + 0.5 * dx; z < z_w; z += dx)
      for (long a = 0; a < n; ++a)
        for (long b = 0; b < n; ++b) {
          const double u = (a - 0.5 * (n - 1)) * dx, w = (b - 0.5 * (n - 1)) * dx;
          if (std::hypot(u, w) >= r_jet) continue;
          if (held(vec3(u, w, z))) ++prefill_skipped;
          else water.add_fluid_particle(vec3(u, w, z), vec3(0, 0, j.speed_m_s));
        }
  }
  water.enable_phase_timers();
  // SPH walls (Adami et al. 2012 boundary particles) on the
  // converging cone and on the tube part of the window: the water a grain deflects runs down the
  // cone into the tube, as in the nozzle, instead of leaving through a wall that is not there (with
  // walls on the tube only, "tube", water deflected into the cone is crushed against the back
  // of the tube's wall particles at the cone/tube junction; measured: the density detector
  // stopped that run at 55 us).
  // The cylindrical chamber wall and the roof get none: they are 2.3 mm from the 0.33 mm jet and
  // water reaching them is removed there (an absorbing boundary: the outflow cylinder below), at
  // about 3x fewer wall particles than walling the chamber too.
  // The wall particles are laid on the surface of revolution (sph::revolution_wall_points: one
  // per dx^3, as the solver's wall mass assumes; the triangle mesh's long thin cone faces gave
  // about twice that density). Two layers: at h = 1.3 dx the support is 2.6 dx, and a fluid particle
  // kept dx/2 from the surface sees the third layer (3 dx away) not at all.
  const double r_tube = np.tube_diameter_m / 2, R_ch = np.chamber_diameter_m / 2;
  const double r_dom = o.wall_radius_mm > 0 ? std::min(R_ch, o.wall_radius_mm * 1e-3) : R_ch;  // SPH domain radius
  const int wall_layers = 2;
  std::size_t sph_wall_particles = 0;
  if (o.walls != "none") {
    const double tan_half = std::tan(np.cone_angle_rad / 2);
    std::vector<std::array<real, 2>> prof;
    if (o.walls == "cone-tube") {
      // from the domain radius (plus the wall's depth, so the fluid at the domain's rim still sees
      // a full wall) down the cone to the tube
      const double r0 = std::min(R_ch, r_dom + wall_layers * dx);
      prof.push_back({r0, nz.z_tube_start_m - (r0 - r_tube) / tan_half});
    }
    prof.push_back({r_tube, nz.z_tube_start_m});
    prof.push_back({r_tube, z_w + (wall_layers + 1) * dx});
    const auto pts = sph::revolution_wall_points(prof, dx, wall_layers);
    water.add_wall_particles(pts);
    sph_wall_particles = pts.size();
  }
  // outflow: past the window's end, above the roof, or beyond the domain radius (the chamber
  // wall's by default)
  sph::OutflowBox<3> ob{vec3(-r_dom, -r_dom, z_in - (layers + 2) * dx), vec3(r_dom, r_dom, z_w)};
  ob.max_radius_m = r_dom;
  water.set_outflow(ob);
  // the mist's parcels: removed past the window's end, beyond the SPH domain's radius and on the
  // chamber's cone and tube wall (the nozzle's own surface of revolution); the window opens on the
  // steady mist (prefill over the window's length at the jet speed)
  mo.domain_radius_m = r_dom;
  {
    const double tan_half = std::tan(np.cone_angle_rad / 2);
    mo.wall_profile = {{R_ch, nz.z_tube_start_m - (R_ch - r_tube) / tan_half}, {r_tube, nz.z_tube_start_m}, {r_tube, z_w + 1e-3}};
  }
  coupling::SprayEdge mist(mo);
  mist.set_max_grain_radius_m(0.5 * io.sizes.max_diameter_m);
  mist.prefill((z_w - z_in) / j.speed_m_s);
  // the entrained air (--two-way-air): confined, the air through the nozzle at the tube's capacity
  // (the bore around the water full of air at the jet speed); free, Ricou & Spalding's free-jet
  // law with no tube (an upper bound); its drag adds to the exchange's force
  coupling::entrained_air_options ao = coupling::entrained_air_options_for(nz, j.speed_m_s, m_w);
  ao.confined = o.air != "free";
  window_air air;
  air.z_to_m = z_w;
  if (o.air != "off") air.drag.emplace(coupling::EntrainedAir(ao), coupling::SchillerNaumann1933{});

  // water sampling over the second half of the window: axial speed in 1 mm bins, and in the last
  // mm before the window's end
  const std::size_t nb = static_cast<std::size_t>(std::ceil(z_w / 1e-3));
  std::vector<double> wsum(nb, 0.0);
  std::vector<long long> wcount(nb, 0);
  double exit_sum = 0;
  long long exit_count = 0;
  std::size_t max_fluid = 0;
  io::csv_table series({"t_window_us", "exit_water_speed_m_s", "exit_particles", "fluid_particles", "removed_water_kg", "grains_in_water",
                        "min_density_ratio", "max_density_ratio"});
  auto water_out = [&](auto& sm) {
    const auto& w = sm.sph();
    const auto x = w.positions();
    const auto v = w.velocities();
    const auto kd = w.kinds();
    max_fluid = std::max(max_fluid, w.fluid_count());
    {
      // the window's time series: is its exit flow steady, and how many grains are in the water
      double es = 0, rmin = 1e300, rmax = 0;
      long long ec = 0;
      const auto rho = w.densities();
      for (std::size_t k = 0; k < x.size(); ++k) {
        if (kd[k] != static_cast<std::uint8_t>(sph::kind::fluid)) continue;
        if (x[k].z() > z_w - 1e-3) es += v[k].z(), ++ec;
        rmin = std::min(rmin, rho[k]), rmax = std::max(rmax, rho[k]);
      }
      const auto& g = sm.dem().grains();
      const auto xg = g.template span<field::position<3>>();
      const auto rg = g.template span<field::radius>();
      const auto& iw = sm.template coupling<Marker>().in_water();
      long long in_w = 0;
      for (std::size_t q = 0; q < xg.size(); ++q) in_w += iw(xg[q], rg[q]) ? 1 : 0;
      const double rho0 = w.eos().reference_density_kg_m3();
      series.row({units::to_us(sm.time_s()), ec ? es / static_cast<double>(ec) : NAN, static_cast<double>(ec), static_cast<double>(w.fluid_count()),
                  w.removed_mass_kg(), static_cast<double>(in_w), rmin / rho0, rmax / rho0});
    }
    if (sm.time_s() >= 0.5 * t_b)
      for (std::size_t k = 0; k < x.size(); ++k) {
        if (kd[k] != static_cast<std::uint8_t>(sph::kind::fluid)) continue;
        const auto b = static_cast<std::size_t>(x[k].z() / 1e-3);
        if (x[k].z() > 0 && b < nb) wsum[b] += v[k].z(), ++wcount[b];
        if (x[k].z() > z_w - 1e-3) exit_sum += v[k].z(), ++exit_count;
      }
    if (c.frames > 0) {
      // the fluid particles, drawn as spheres of half the particle spacing (neighbours touch)
      std::vector<vec3> xf, vf;
      std::vector<double> sp, p, rho;
      std::vector<awj::id_t> ids;
      std::vector<std::uint8_t> kinds;
      for (std::size_t k = 0; k < x.size(); ++k) {
        if (kd[k] != static_cast<std::uint8_t>(sph::kind::fluid)) continue;
        xf.push_back(x[k]);
        vf.push_back(v[k]);
        sp.push_back(v[k].norm());
        p.push_back(w.pressures()[k]);
        rho.push_back(w.densities()[k]);
        ids.push_back(w.ids()[k]);
        kinds.push_back(kd[k]);
      }
      const std::vector<double> radius(xf.size(), 0.5 * w.options().dx_m);
      char name[64];
      std::snprintf(name, sizeof name, "water_%04d.vtu", wframe++);
      io::vtk_points<3>(xf).vector("velocity_m_s", vf).scalar("speed_m_s", sp).scalar("pressure_Pa", p).scalar("density_kg_m3", rho)
          .scalar("radius_m", radius).integer("id", ids).integer("kind", kinds).save(out / name);
      wpvd.add(t_off + sm.time_s(), name);
      wpvd.save(out / "water.pvd");
    }
  };
  const auto wall_b0 = std::chrono::steady_clock::now();
  auto gB = std::move(simA.dem());
  gB.set_max_substeps(o.substeps);
  // the marker and the tracker test "in the water" on the SPH search after each step: it is
  // current then (the symplectic step indexes the particles after its drift and in/outflow, and
  // nothing moves the water between steps), so the marker needs no extra rebuild
  simA.template coupling<Marker>().begin_stage(stage_window, 0, true);
  Simulation simB(std::move(water), std::move(gB), none{}, std::move(simA.template coupling<0>()), std::move(exchange), std::move(mist), std::move(air),
                  std::move(simA.template coupling<Breakage>()), std::move(simA.template coupling<Marker>()), std::move(simA.template coupling<Tracker>()),
                  above_inflow_watch{z_in, r_jet + contact_reach, {}, 0}, tube_beyond_window{&field, z_w, {}});
  ws.water = &simB.sph();
  ws.mist = mist_ptr = &simB.template coupling<coupling::SprayEdge>();
  simB.sph().update_search();
  const double water_interval = t_b / std::max(4, c.frames);
  long long b_calls = 0;
  simB.run(t_b, [&](auto& sm) {
    water_out(sm);
    if (b_calls++ % std::max(1, static_cast<int>(std::lround(frame_dt / water_interval))) == 0) grains_out(sm);
    prog.update(t_off + sm.time_s(), steps_total + sm.steps(), sm.last_dt_s(),
                "B two-way, water " + std::to_string(sm.sph().fluid_count()) + ", grains " + std::to_string(sm.dem().size()));
  }, water_interval);
  const double wall_b = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_b0).count();
  steps_total += simB.steps();
  t_off += simB.time_s();
  ws.water = nullptr;
  ws.mist = nullptr;
  const auto& wB = simB.sph();
  const auto& mistB = simB.template coupling<coupling::SprayEdge>();
  const auto& airB = simB.template coupling<window_air>();

  // ---- C: one-way tail, no feed
  auto gC = std::move(simB.dem());
  gC.set_max_substeps(1);
  simB.template coupling<Marker>().begin_stage(stage_tail, 0, false);
  Simulation simC(none{}, std::move(gC), none{}, OneWay(field, {}, drag_options(c)), std::move(simB.template coupling<Breakage>()),
                  std::move(simB.template coupling<Tracker>()), std::move(simB.template coupling<Marker>()));
  simC.set_max_dt(dt_cap);
  simC.run(t_c, [&](auto& sm) { grains_out(sm); prog.update(t_off + sm.time_s(), steps_total + sm.steps(), sm.last_dt_s(), "C one-way tail, grains " + std::to_string(sm.dem().size())); }, frame_dt);
  steps_total += simC.steps();
  auto& tracker = simC.template coupling<Tracker>();
  const auto& marker = simC.template coupling<Marker>();
  const auto& breakage = simC.template coupling<Breakage>();

  // ---- summary (the same fields as the one-way rung). The exit statistics at the top level are
  // those of the two-way grains only (first water: the window's own SPH water); the grains whose
  // first water was the prescribed jet, or the SPH prefill, are in two_way.exits_by_first_water.
  struct split {
    std::vector<double> all, a, b;
    std::vector<coupling::grain_exit> exits;
    void add(const coupling::grain_exit& e) {
      all.push_back(e.speed_m_s);
      if (e.cls == coupling::grain_class::a_jet_first) a.push_back(e.speed_m_s);
      if (e.cls == coupling::grain_class::b_wall_first) b.push_back(e.speed_m_s);
      exits.push_back(e);
    }
    io::json_object json() const {
      io::json_object o;
      o.set("all", to_json(describe(all))).set("class_a", to_json(describe(a))).set("class_b", to_json(describe(b)));
      return o;
    }
  };
  split by_first[first_water_groups];
  std::vector<double> entry_all, entry_a, entry_b;  // tube-entrance speed of the two-way grains that entered in the window
  for (const auto& e : tracker.exits()) by_first[static_cast<int>(group_of(marker.record(e.id)))].add(e);
  long long group_count[first_water_groups] = {};
  // the per-grain tables are of the injected grains (fragments, whose ids are interleaved with
  // theirs, are skipped: a fragment's record is its parent's)
  const auto n_ids = static_cast<awj::id_t>(std::min<std::size_t>(
      marker.ids(), static_cast<std::size_t>(simB.template coupling<0>().injector().injected_count()) + breakage.model().totals().fragments));
  for (awj::id_t gid = 0; gid < n_ids; ++gid) {
    if (breakage.is_fragment(gid)) continue;
    const auto r = marker.record(gid);
    ++group_count[static_cast<int>(group_of(r))];
    if (group_of(r) != first_water::sph) continue;
    const auto cls = tracker.grain_class_of(gid);
    entry_all.push_back(r.crossing_speed_m_s);
    if (cls == coupling::grain_class::a_jet_first) entry_a.push_back(r.crossing_speed_m_s);
    if (cls == coupling::grain_class::b_wall_first) entry_b.push_back(r.crossing_speed_m_s);
  }
  const split& tw_exits = by_first[static_cast<int>(first_water::sph)];
  const auto sa = describe(tw_exits.all), sa_a = describe(tw_exits.a), sa_b = describe(tw_exits.b);
  const double water_exit = field.water_speed_m_s(nz.z_exit_m);
  s.set("water_exit_speed_m_s", water_exit);
  s.set("abrasive_exit_speed_m_s", to_json(sa));
  s.set("class_a_exit_speed_m_s", to_json(sa_a));
  s.set("class_b_exit_speed_m_s", to_json(sa_b));
  s.set("abrasive_to_water_exit_speed_ratio", sa.mean / water_exit);
  s.set("exit_statistics_grains", "two-way: grains whose first water was the SPH window's own (not its prefill) and which entered the tube inside the window, " +
                                      std::to_string(sa.n) + " exits (class a " + std::to_string(sa_a.n) + ", class b " + std::to_string(sa_b.n) + ")");
  size_breakdown(s, tw_exits.exits);
  // steadiness of the whole exit flow (every exit, whatever water it met first: the flow the
  // tube delivers), on the DEM's clock, which runs on through the three phases
  const auto steady = coupling::exit_flow_steadiness(tracker.exits(), io.mass_flow_kg_s, simC.dem().time_s());
  s.set("exit_flow", to_json(steady));
  tube_strikes_by_class(s, tracker.exits(), tracker.impact_log());
  const std::string region = wear_summary(s, wear, walls);
  tube_wear_clock(s, tracker.impact_log(), tracker.exits(), walls, nz, c, c.stats_from_fraction * simC.dem().time_s(), simC.dem().time_s(), out);
  double present_kg = 0;
  for (double x : simC.dem().grains().template span<field::mass>()) present_kg += x;
  s.set("grain_mass_balance", grain_mass_balance_json(tracker, simB.template coupling<0>().injector(), breakage, present_kg, simC.dem().size()));
  size_summary_json(s, c, breakage, tracker.exits(), simB.template coupling<0>().injector().injected_mass_kg());
  s.set("same_impacts_on_a_second_facet", tracker.same_impacts());
  s.set("steps", steps_total);
  s.set("simulated_time_s", t_off + simC.time_s());
  // two-way specifics
  io::json_object tw;
  tw.set("coupling", o.coupling).set("dx_um", o.dx_um).set("h_over_dx", 1.3).set("sound_speed_m_s", 1480.0);
  tw.set("window_z_from_mm", units::to_mm(z_in)).set("window_z_to_mm", units::to_mm(z_w));
  tw.set("spinup_one_way_us", o.spinup_us).set("two_way_us", o.two_way_us).set("tail_one_way_us", o.tail_us);
  tw.set("two_way_steps", static_cast<long long>(simB.steps())).set("two_way_wall_clock_s", wall_b);
  tw.set("dem_substeps_max", o.substeps);
  tw.set("prefill_particles_skipped_in_grains", static_cast<long long>(prefill_skipped));
  tw.set("grains_near_axis_above_inflow", simB.template coupling<above_inflow_watch>().count);
  tw.set("sph_domain_radius_mm", units::to_mm(r_dom));
  tw.set("sph_fluid_particles_max", static_cast<long long>(max_fluid)).set("sph_wall_particles", static_cast<long long>(sph_wall_particles));
  tw.set("window_exit_water_speed_m_s", exit_count ? exit_sum / static_cast<double>(exit_count) : NAN);
  io::json_object wm;
  wm.set("initial_kg", wB.initial_mass_kg()).set("injected_kg", wB.injected_mass_kg()).set("removed_kg", wB.removed_mass_kg());
  wm.set("present_kg", wB.present_mass_kg());
  wm.set("balance_error_kg", wB.initial_mass_kg() + wB.injected_mass_kg() - wB.removed_mass_kg() - wB.present_mass_kg());
  tw.set("water_mass_balance", wm);
  {
    // how many grains met which water first, and the exits of each group (separately: no number
    // mixes the rungs)
    const char* names[first_water_groups] = {"never", "one_way_spinup", "sph_prefill", "sph", "sph_then_one_way", "one_way_tail"};
    io::json_object cnt, ex;
    for (int k = 0; k < first_water_groups; ++k) {
      cnt.set(names[k], group_count[k]);
      ex.set(names[k], by_first[k].json());
    }
    tw.set("grains_by_first_water", cnt);
    tw.set("exits_by_first_water_m_s", ex);
    {
      // what the first water did to the grains: axial speed and radial speed (> 0: away from the
      // axis) 5 us after the first contact, by the water met (the one-way jet or the SPH water)
      std::vector<double> ax[first_water_groups], rad[first_water_groups];
      long long away[first_water_groups] = {};
      for (awj::id_t gid = 0; gid < n_ids; ++gid) {
        if (breakage.is_fragment(gid)) continue;
        const auto r = marker.record(gid);
        if (!r.responded) continue;
        const int k = static_cast<int>(group_of(r));
        ax[k].push_back(r.response_axial_m_s);
        rad[k].push_back(r.response_radial_m_s);
        away[k] += r.response_radial_m_s > 0 ? 1 : 0;
      }
      io::json_object rs;
      rs.set("response_time_us", units::to_us(response_time_s));
      rs.set("drag_ode_speed_from_rest_m_s", 343.0);
      for (int k = 0; k < first_water_groups; ++k) {
        if (ax[k].empty()) continue;
        io::json_object g;
        g.set("axial_speed_m_s", to_json(describe(ax[k]))).set("radial_speed_m_s", to_json(describe(rad[k])));
        g.set("moving_away_from_axis", away[k]);
        rs.set(names[k], g);
      }
      tw.set("response_to_first_water", rs);
    }
    io::json_object en;
    en.set("all", to_json(describe(entry_all))).set("class_a", to_json(describe(entry_a))).set("class_b", to_json(describe(entry_b)));
    tw.set("tube_entry_speed_of_two_way_grains_m_s", en);
  }
  {
    // where the SPH time went (CPU of the master thread per phase of the solver's step)
    io::json_object ph;
    const auto& pt = wB.phase_times();
    for (int k = 0; k < static_cast<int>(sph::phase::count); ++k) ph.set(sph::phase_name(static_cast<sph::phase>(k)), pt.cpu_s[static_cast<std::size_t>(k)]);
    tw.set("sph_phase_cpu_s", ph);
  }
  {
    // the jet's spray edge: the inflow's split, the mist's mass balance, and the two-way grains by
    // the part of the SPH jet they met first (the mist: the grain swept a parcel no later than the
    // marker saw it wet; else the SPH core), their exits beside the one-way rung's
    io::json_object me;
    const auto mb = mistB.balance();
    me.set("enabled", o.mist).set("jet_mass_flow_kg_s", m_w).set("mist_share_of_gaussian", inflow.mist_share);
    me.set("sph_core_inlet_radius_mm", units::to_mm(r_jet)).set("sph_core_mass_flow_kg_s", wB.inlet_mass_flow_kg_s());
    me.set("mist_mass_flow_kg_s", mo.mist_mass_flow_kg_s).set("parcel_mass_kg", mistB.parcel_mass_kg()).set("parcels_present_at_end", static_cast<long long>(mistB.size()));
    me.set("parcels_swept_by_grains", mistB.swept_total());
    io::json_object mbj;
    mbj.set("emitted_kg", mb.emitted_kg).set("present_kg", mb.present_kg).set("left_window_end_kg", mb.left_end_kg).set("left_domain_radius_kg", mb.left_radius_kg);
    mbj.set("on_wall_kg", mb.on_wall_kg).set("deposited_on_grains_kg", mb.deposited_on_grains_kg).set("balance_error_kg", mb.error_kg());
    me.set("mist_mass_balance", mbj);
    tw.set("spray_edge", me);
    split core_exits, mist_exits;
    long long injected_exits = 0;  // of the two-way exits, those of injected grains (the rest are their fragments)
    for (const auto& e : tw_exits.exits) {
      injected_exits += breakage.is_fragment(e.id) ? 0 : 1;
      // The marker tests the water after a step and books the step's start time; the mist sweeps
      // a grain in the next step's before_step and books that step's start, one step later, for
      // a grain whose first water was a parcel (the parcels also move between the two, so a few
      // steps are allowed: 3 window steps, about 20 ns, in which a grain at the feed's speed
      // moves 0.2 um). A grain first swept later than that met the core (or its contact reach).
      const double tm = mistB.first_contact_s(e.id);
      const bool by_mist = std::isfinite(tm) && tm <= static_cast<double>(marker.record(e.id).t_s) + 3 * simB.last_dt_s();
      (by_mist ? mist_exits : core_exits).add(e);
    }
    tw.set("sph_first_exits", static_cast<long long>(tw_exits.all.size()));
    tw.set("sph_first_exits_of_injected_grains", injected_exits).set("sph_first_exits_of_fragments", static_cast<long long>(tw_exits.all.size()) - injected_exits);
    tw.set("sph_first_exits_mist", static_cast<long long>(mist_exits.all.size())).set("sph_first_exits_core", static_cast<long long>(core_exits.all.size()));
    io::json_object side;
    side.set("two_way_sph_first", tw_exits.json()).set("two_way_mist_first", mist_exits.json()).set("two_way_core_first", core_exits.json());
    side.set("one_way_spinup_first", by_first[static_cast<int>(first_water::one_way_spinup)].json());
    side.set("one_way_tail_first", by_first[static_cast<int>(first_water::one_way_tail)].json());
    tw.set("exit_speed_two_way_beside_one_way_m_s", side);
  }
  {
    // the entrained air: its model's numbers and what it gave the grains over the window
    io::json_object ae;
    ae.set("model", o.air).set("free_jet_rate_kg_s_m", ao.free_jet_rate_kg_s_m()).set("tube_capacity_kg_s", ao.tube_capacity_kg_s());
    ae.set("free_jet_over_chamber_kg_s", ao.free_jet_chamber_kg_s());
    if (airB.drag) {
      const auto& fa = airB.drag->field();
      ae.set("air_mass_flow_kg_s", fa.air_mass_flow_kg_s()).set("entrainment_rate_kg_s_m", fa.entrainment_rate_kg_s_m(z_in));
      ae.set("coflow_radius_at_inflow_mm", units::to_mm(fa.coflow_radius_m(z_in))).set("coflow_radius_at_tube_mm", units::to_mm(fa.coflow_radius_m(nz.z_tube_start_m)));
      const double inward = -fa.velocity_m_s(vec3(1e-3, 0, z_in)).x();  // toward the axis at 1 mm (0 inside the co-flow)
      ae.set("inflow_speed_at_1mm_m_s", inward > 0 ? inward : 0.0);
    }
    ae.set("impulse_on_grains_axial_N_s", static_cast<double>(airB.impulse_N_s.z())).set("impulse_on_grains_inward_N_s", static_cast<double>(airB.impulse_inward_N_s));
    ae.set("largest_grain_acceleration_m_s2", static_cast<double>(airB.max_acceleration_m_s2));
    // the velocity the air gave each grain (and fragment) it touched over the window: its size and
    // its axial part
    std::vector<double> dv, dvz;
    for (const vec3& d : airB.dv_by_id)
      if (d.squaredNorm() > 0) dv.push_back(d.norm()), dvz.push_back(d.z());
    ae.set("speed_given_to_grains_m_s", to_json(describe(dv))).set("axial_speed_given_to_grains_m_s", to_json(describe(dvz)));
    tw.set("entrained_air", ae);
  }
  s.set("two_way", tw);
  const auto [wp, wmean] = wear_profiles(wear, static_cast<int>(tracker.bins()), nz.z_exit_m);
  // axial profile: SPH water in the window (time mean of the second half), the one-way tube beyond
  for (std::size_t bb = 0; bb < tracker.bins(); ++bb) {
    const double z = tracker.bin_centre_m(bb);
    const auto wb = static_cast<std::size_t>(z / 1e-3);
    double wv = field.sample(vec3(0, 0, z)).water ? field.water_speed_m_s(z) : 0.0;
    if (z < z_w && wb < nb) wv = wcount[wb] ? wsum[wb] / static_cast<double>(wcount[wb]) : 0.0;
    profile.row({units::to_mm(z), wv, tracker.mean_speed_m_s(bb), bb < wp.size() ? static_cast<double>(wp[bb].max_depth_m) : NAN,
                 bb < wmean.size() ? static_cast<double>(wmean[bb].mean_depth_m) : NAN});
  }
  wear.save_vtp(out / "wall_wear.vtp");
  wear.save_regions_csv(out / "wear_regions.csv");
  traj.save(out / "trajectories.csv");
  wear_hist.save(out / "wear_history.csv");
  save_impact_log(tracker.impact_log(), out / "wall_impacts.csv");
  save_exits(tracker.exits(), out / "exits.csv");
  save_breakage_events(breakage.events(), out / "breakage_events.csv");
  series.save(out / "window_series.csv");
  {
    // one row per grain: which water it met first, when (us from the run's start) and where, its
    // class, the phase and speed of its tube entry, and its exit speed (NaN: not exited)
    // first_water: 0 never, 1 one-way spin-up, 2 SPH prefill, 3 SPH (two-way: wet and into the
    // tube in the window), 4 SPH, then still in the chamber when the window closed, 5 one-way tail;
    // class: 0 unknown, 1 a, 2 b; tube_entry_stage: 0 not entered, 1 spin-up, 2 window, 3 tail;
    // then its speed at the first contact and its axial and radial (> 0: away from the axis)
    // velocity 5 us later (NaN: not recorded, e.g. its stage ended first)
    io::csv_table fw({"grain_id", "first_water", "t_first_us", "z_first_mm", "r_first_mm", "class", "tube_entry_stage", "tube_entry_speed_m_s", "exit_speed_m_s",
                      "speed_at_first_water_m_s", "axial_speed_5us_after_m_s", "radial_speed_5us_after_m_s"});
    std::vector<double> exit_speed(static_cast<std::size_t>(n_ids), NAN);
    for (const auto& e : tracker.exits())
      if (e.id < exit_speed.size()) exit_speed[static_cast<std::size_t>(e.id)] = e.speed_m_s;
    const double stage_start_us[4] = {0, 0, o.spinup_us, o.spinup_us + o.two_way_us};  // by stage tag
    for (awj::id_t gid = 0; gid < n_ids; ++gid) {
      if (breakage.is_fragment(gid)) continue;
      const auto r = marker.record(gid);
      const bool met = r.stage != 0;
      fw.row({static_cast<double>(gid), static_cast<double>(group_of(r)), met ? stage_start_us[r.stage] + units::to_us(r.t_s) : NAN,
              met ? units::to_mm(r.z_m) : NAN, met ? units::to_mm(r.r_m) : NAN, static_cast<double>(tracker.grain_class_of(gid)), static_cast<double>(r.crossing_stage),
              r.crossing_stage ? static_cast<double>(r.crossing_speed_m_s) : NAN, exit_speed[static_cast<std::size_t>(gid)],
              met ? static_cast<double>(r.first_speed_m_s) : NAN, r.responded ? static_cast<double>(r.response_axial_m_s) : NAN,
              r.responded ? static_cast<double>(r.response_radial_m_s) : NAN});
    }
    fw.save(out / "first_water.csv");
  }
  const auto& ow = by_first[static_cast<int>(first_water::one_way_spinup)];
  return "two-way (" + o.coupling + ", dx " + io::csv_table::format(o.dx_um) + " um, mist " + (o.mist ? "on" : "off") + ", air " + o.air + "): " + std::to_string(sa.n) +
         " two-way grains (first water the SPH window's) left at " + num_text(sa.mean) + " m/s mean (class a " + num_text(sa_a.mean) + " of " +
         std::to_string(sa_a.n) + ", class b " + num_text(sa_b.mean) + " of " + std::to_string(sa_b.n) + "), ratio to the water " +
         num_text(sa.mean / water_exit) + "; " + std::to_string(ow.all.size()) + " one-way-first grains at " + num_text(describe(ow.all).mean) + "; window water " +
         num_text(exit_count ? exit_sum / static_cast<double>(exit_count) : NAN) + " m/s; deepest wear in " + region + "; " + breakage_text(c, breakage, tracker.exits()) + "; " + steadiness_text(steady);
}

}  // namespace awj::cases::nozzle_mixing_detail
