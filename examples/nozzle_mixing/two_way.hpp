// examples/nozzle_mixing/two_way.hpp: rung (iii), SPH water and DEM grains coupled both ways, in
// a window of space and time that fits the 10-minute budget on two cores (docs/coupling.md).
//
// The whole nozzle at a useful spacing does not fit (about 2.4e10 particle-steps, docs/validation.md),
// so the two-way physics runs where the grains meet the jet, with the one-way rung on either side:
//   A. spin-up, one-way (DEM in the prescribed jet): grains fed through the side inlet until they
//      have crossed the chamber to the jet (--spinup-us);
//   B. the two-way window (--two-way-us): SPH water (Tait EOS, c0 = 1480 m/s, cavitation at -0.1 MPa
//      gauge, Wendland C2, spacing
//      --dx-um) injected at the orifice exit at the jet speed and pre-filled along the jet as the
//      one-way field has it (a 600 m/s column of the orifice diameter), removed past the window's
//      end (--window-mm into the focusing tube) or outside the chamber; SPH walls on the tube part
//      of the window (the cone and chamber walls are far from the 0.33 mm jet); grains coupled to
//      the water by SphDemDrag (default) or SphDemPenalty (--two-way-coupling); the DEM
//      sub-cycled inside each SPH step;
//   C. tail, one-way, no more feed (--tail-us): the grains carry on down the rest of the 76 mm
//      tube in the prescribed tube flow to the exit.
// The water exit speed in the summary is the one-way tube's (the SPH window ends 3 mm into the
// tube); the window's own water speed is reported next to it.
#pragma once
#include <awj/coupling/sph_dem_drag.hpp>
#include <awj/coupling/sph_dem_penalty.hpp>
#include <awj/sph.hpp>

namespace nozzle_detail {
using namespace awj;
using Water = sph::Solver<3, sph::WendlandC2<3>, sph::Tait, sph::MolteniColagrossi2009>;
using GrainLaw = dem::HertzMindlin;
using Grains = subcycled<dem::Solver<GrainLaw>>;

/// Where the water is: the prescribed jet (phases A, C) or the SPH water (phase B, when set).
struct water_source {
  const coupling::NozzleJetField* field = nullptr;
  const Water* water = nullptr;
};
/// "In the water": the Shepard sum sum_j V_j W_j of the SPH water at x is at least 1/2 (the point
/// is at least half inside the water), or a water particle is in contact reach of a grain centred
/// at x (within contact_reach_m: the largest grain radius plus the penalty's dx/2; a resolved grain
/// pushes the water out of its own volume, so the Shepard sum at its centre stays small however
/// deep in the jet it is), or the prescribed field says water.
struct in_water_test {
  const water_source* src;
  real contact_reach_m = 0;
  bool operator()(const vec3& x) const {
    if (!src->water) return src->field->sample(x).water;
    const Water& w = *src->water;
    const auto m = w.masses();
    const auto rho = w.densities();
    const auto kd = w.kinds();
    const auto& K = w.kernel();
    const real h = w.smoothing_length_m(), reach2 = contact_reach_m * contact_reach_m;
    real sw = 0;
    bool touch = false;
    w.search().for_each_neighbour_of_point(x, w.support_radius_m(), [&](index_t j, const vec3&, real r2) {
      if (kd[j] != static_cast<std::uint8_t>(sph::kind::fluid)) return;
      sw += m[j] / rho[j] * K.W(std::sqrt(r2), h);
      touch = touch || r2 < reach2;
    });
    return touch || sw >= 0.5;
  }
};
/// Phase B bookkeeping after each step: re-index the SPH water (inflow and outflow changed it),
/// then mark the grains that are in the SPH water (the grains the two-way coupling acted on).
struct wet_marker {
  in_water_test in_water;
  std::vector<char> wet;  // by grain id
  template <class Sim>
  void after_step(Sim& sim, real /*dt*/) {
    sim.sph().update_search();
    auto& g = sim.dem().grains();
    const auto x = g.template span<field::position<3>>();
    const auto id = g.template span<field::id>();
    for (std::size_t i = 0; i < x.size(); ++i) {
      if (static_cast<std::size_t>(id[i]) >= wet.size()) wet.resize(static_cast<std::size_t>(id[i]) + 1024, 0);
      if (!wet[static_cast<std::size_t>(id[i])] && in_water(x[i])) wet[static_cast<std::size_t>(id[i])] = 1;
    }
  }
  bool is_wet(awj::id_t id) const { return id < wet.size() && wet[static_cast<std::size_t>(id)]; }
};

/// The DEM of the nozzle (the same as the one-way rung's): garnet spheres, carbide walls.
inline dem::Solver<GrainLaw> nozzle_dem(const geometry::TriangleMesh& walls, double jet_speed_m_s) {
  dem::solver_options opt;
  opt.gravity_m_s2 = vec3(0, 0, units::g_m_s2);
  opt.max_impact_speed_m_s = 1.05 * jet_speed_m_s;
  dem::Solver<GrainLaw> dem(GrainLaw(garnet, garnet, 0.5, 0.3), GrainLaw(garnet, tungsten_carbide, 0.5, 0.3), dem::NoRolling{}, opt);
  dem.add_wall(dem::MeshWall(walls));
  return dem;
}
/// The step bound of the smallest grain the injector can add.
inline double smallest_grain_dt(const dem::injector_options& io, double jet_speed_m_s) {
  dem::solver_options opt;
  opt.max_impact_speed_m_s = 1.05 * jet_speed_m_s;
  const GrainLaw gg(garnet, garnet, 0.5, 0.3), gw(garnet, tungsten_carbide, 0.5, 0.3);
  const double r = 0.5 * io.sizes.min_diameter_m, m = 4.0 / 3.0 * units::pi * r * r * r * io.density_kg_m3;
  const double tc = std::min(gg.contact_time_s(0.5 * r, 0.5 * m, opt.max_impact_speed_m_s), gw.contact_time_s(r, m, opt.max_impact_speed_m_s));
  return std::min(opt.contact_time_fraction * tc, opt.rayleigh_fraction * gg.rayleigh_time_s(r, io.density_kg_m3));
}

struct two_way_options {
  double dx_um = 55, window_mm = 3, spinup_us = 400, two_way_us = 100, tail_us = 300;
  std::string coupling = "penalty";
  std::string walls = "cone-tube";
  double wall_radius_mm = 0;  ///< radius of the SPH domain (walls on the cone inside it, outflow beyond); 0: the chamber's  ///< SPH walls: "cone-tube", "tube" (the first version), "none"
  int substeps = 4;
};

/// Phases A-B-C (header). Fills the summary fields shared with the other rungs and returns the
/// one-line summary.
template <class Exchange>
std::string run_two_way(const nozzle_case& c, const two_way_options& o, Exchange exchange, const geometry::Nozzle& nz,
                        const jet_inputs& j, const models::tube_flow_result& ode, io::json_object& s, io::csv_table& profile) {
  namespace fs = std::filesystem;
  const fs::path out(c.out);
  const auto& np = nz.params;
  coupling::nozzle_jet_params jp;
  jp.z_orifice_exit_m = nz.z_chamber_top_m;
  jp.z_tube_start_m = nz.z_tube_start_m;
  jp.z_exit_m = nz.z_exit_m;
  jp.orifice_radius_m = np.orifice_diameter_m / 2;
  jp.tube_radius_m = np.tube_diameter_m / 2;
  jp.jet_speed_m_s = j.speed_m_s;
  for (std::size_t k = 0; k < ode.x_m.size(); ++k) jp.tube_speed_profile.emplace_back(ode.x_m[k], ode.water_speed_m_s[k]);
  const coupling::NozzleJetField field(jp);
  water_source ws{&field, nullptr};

  const auto walls = wall_only(nz);
  const dem::injector_options io = garnet_feed(c, nz);
  const double dt_cap = smallest_grain_dt(io, j.speed_m_s);
  const double contact_reach = 0.5 * io.sizes.max_diameter_m + 0.5e-6 * o.dx_um;  // largest grain radius + the penalty's dx/2

  wear::WearMap<wear::Finnie1960> wear(walls, wear::Finnie1960(units::GPa(c.flow_stress_GPa)));
  coupling::nozzle_tracker_params tp;
  tp.z_top_m = 0;
  tp.z_exit_m = nz.z_exit_m;
  tp.max_radius_m = (nz.inlet_outer_centre_m.head<2>().norm()) + nz.inlet_diameter_m;
  using Tracker = coupling::NozzleTracker<decltype(wear), in_water_test>;
  using OneWay = coupling::PrescribedFlowDrag<coupling::NozzleJetField, coupling::SchillerNaumann>;

  const double t_a = units::us(o.spinup_us), t_b = units::us(o.two_way_us), t_c = units::us(o.tail_us);
  const double end_s = t_a + t_b + t_c;
  io::progress prog(end_s, !c.quiet);
  io::pvd_series gpvd, wpvd;
  int gframe = 0, wframe = 0;
  io::csv_table traj({"grain_id", "t_s", "x_m", "y_m", "z_m", "speed_m_s"});
  double t_off = 0;  // simulated time at the start of the current phase
  long long steps_total = 0;
  auto grains_out = [&](auto& sm) {
    auto& g = sm.dem().grains();
    const auto x = g.template span<field::position<3>>();
    const auto v = g.template span<field::velocity<3>>();
    const auto id = g.template span<field::id>();
    for (std::size_t i = 0; i < x.size(); ++i)
      if (id[i] % 10 == 0) traj.row({static_cast<double>(id[i]), t_off + sm.time_s(), x[i].x(), x[i].y(), x[i].z(), v[i].norm()});
    if (c.frames > 0) {
      std::vector<double> speed(x.size());
      for (std::size_t i = 0; i < x.size(); ++i) speed[i] = v[i].norm();
      char name[64];
      std::snprintf(name, sizeof name, "grains_%04d.vtu", gframe++);
      io::vtk_points<3>(x).vector("velocity_m_s", v).scalar("speed_m_s", speed).save(out / name);
      gpvd.add(t_off + sm.time_s(), name);
      gpvd.save(out / "grains.pvd");
    }
  };
  const double frame_dt = c.frames > 0 ? end_s / c.frames : 2 * end_s;

  // ---- A: one-way spin-up
  auto grains = Grains(nozzle_dem(walls, j.speed_m_s), 1);
  Simulation simA(none{}, std::move(grains), none{}, coupling::GrainSource<dem::Injector>(dem::Injector(io)), OneWay(field, {}),
                  Tracker(wear, in_water_test{&ws, contact_reach}, tp));
  simA.set_max_dt(dt_cap);
  simA.run(t_a, [&](auto& sm) { grains_out(sm); prog.update(t_off + sm.time_s(), steps_total + sm.steps(), 0, "A one-way, grains " + std::to_string(sm.dem().size())); }, frame_dt);
  steps_total += simA.steps();
  t_off += simA.time_s();

  // ---- B: the two-way window
  sph::Settings<3> st;
  st.dx_m = o.dx_um * 1e-6;
  st.h_m = 1.3 * st.dx_m;
  st.gravity_m_s2 = vec3(0, 0, units::g_m_s2);
  // Tait at the real c0, with cavitation: the chamber is at atmospheric pressure and water's
  // vapour pressure (2.3 kPa at 20 C) is about 0 absolute, so the gauge pressure cannot fall
  // below -0.1 MPa; a stretched particle (a grain pulling the jet apart) cavitates instead of
  // carrying tension (without the floor the first run broke the 0.8 rho0 band at 54 us).
  Water water({}, sph::Tait(998.2, 1480, 7, -1.0e5), sph::MolteniColagrossi2009(0.1), st);
  const double z_w = nz.z_tube_start_m + o.window_mm * 1e-3;
  const double r_jet = np.orifice_diameter_m / 2, dx = st.dx_m;
  const int layers = static_cast<int>(std::ceil(water.support_radius_m() / dx - 1e-9));
  // inflow: the emission disc sits `layers` spacings up the orifice, so the water becomes fluid at
  // the orifice exit (the chamber roof), moving at the jet speed
  sph::CircularInlet<3> in(vec3(0, 0, nz.z_chamber_top_m - layers * dx), vec3(0, 0, 1), r_jet, j.speed_m_s);
  water.add_inlet(in);
  // initial state: the one-way field's free jet, a column of the orifice diameter at the jet speed
  // on the inlet's lattice (so the emitted particles continue it)
  {
    const long n = std::max(1L, static_cast<long>(std::floor(2 * r_jet / dx + 1e-9)));
    for (double z = nz.z_chamber_top_m + 0.5 * dx; z < z_w; z += dx)
      for (long a = 0; a < n; ++a)
        for (long b = 0; b < n; ++b) {
          const double u = (a - 0.5 * (n - 1)) * dx, w = (b - 0.5 * (n - 1)) * dx;
          if (std::hypot(u, w) < r_jet) water.add_fluid_particle(vec3(u, w, z), vec3(0, 0, j.speed_m_s));
        }
  }
  // SPH walls (Adami et al. 2012 boundary particles) on the
  // converging cone and on the tube part of the window: the water a grain deflects runs down the
  // cone into the tube, as in the nozzle, instead of leaving through a wall that is not there (the
  // first version had walls on the tube only, and water deflected into the cone was crushed
  // against the back of the tube's wall particles at the cone/tube junction: the 55 us stop).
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
  sph::OutflowBox<3> ob{vec3(-r_dom, -r_dom, nz.z_chamber_top_m - (layers + 2) * dx), vec3(r_dom, r_dom, z_w)};
  ob.max_radius_m = r_dom;
  water.set_outflow(ob);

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
      const auto& iw = sm.template coupling<2>().in_water;
      long long in_w = 0;
      for (const auto& q : xg) in_w += iw(q) ? 1 : 0;
      const double rho0 = w.eos().reference_density();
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
      std::vector<vec3> xf, vf;
      std::vector<double> sp, p, rho;
      for (std::size_t k = 0; k < x.size(); ++k) {
        if (kd[k] != static_cast<std::uint8_t>(sph::kind::fluid)) continue;
        xf.push_back(x[k]);
        vf.push_back(v[k]);
        sp.push_back(v[k].norm());
        p.push_back(w.pressures()[k]);
        rho.push_back(w.densities()[k]);
      }
      char name[64];
      std::snprintf(name, sizeof name, "water_%04d.vtu", wframe++);
      io::vtk_points<3>(xf).vector("velocity_m_s", vf).scalar("speed_m_s", sp).scalar("pressure_Pa", p).scalar("density_kg_m3", rho).save(out / name);
      wpvd.add(t_off + sm.time_s(), name);
      wpvd.save(out / "water.pvd");
    }
  };
  const auto wall_b0 = std::chrono::steady_clock::now();
  auto gB = std::move(simA.dem());
  gB.set_max_substeps(o.substeps);
  Simulation simB(std::move(water), std::move(gB), none{}, std::move(simA.template coupling<0>()), std::move(exchange),
                  wet_marker{in_water_test{&ws, contact_reach}, {}}, std::move(simA.template coupling<2>()));
  ws.water = &simB.sph();
  simB.sph().update_search();
  const double water_interval = t_b / std::max(4, c.frames);
  long long b_calls = 0;
  simB.run(t_b, [&](auto& sm) {
    water_out(sm);
    if (b_calls++ % std::max(1, static_cast<int>(std::lround(frame_dt / water_interval))) == 0) grains_out(sm);
    prog.update(t_off + sm.time_s(), steps_total + sm.steps(), 0,
                "B two-way, water " + std::to_string(sm.sph().fluid_count()) + ", grains " + std::to_string(sm.dem().size()));
  }, water_interval);
  const double wall_b = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_b0).count();
  steps_total += simB.steps();
  t_off += simB.time_s();
  ws.water = nullptr;
  const auto& wB = simB.sph();
  const auto& marker = simB.template coupling<2>();

  // ---- C: one-way tail, no feed
  auto gC = std::move(simB.dem());
  gC.set_max_substeps(1);
  Simulation simC(none{}, std::move(gC), none{}, OneWay(field, {}), std::move(simB.template coupling<3>()));
  simC.set_max_dt(dt_cap);
  simC.run(t_c, [&](auto& sm) { grains_out(sm); prog.update(t_off + sm.time_s(), steps_total + sm.steps(), 0, "C one-way tail, grains " + std::to_string(sm.dem().size())); }, frame_dt);
  steps_total += simC.steps();
  auto& tracker = simC.template coupling<1>();

  // ---- summary (the same fields as the one-way rung)
  std::vector<double> all, a, b, wet;
  for (const auto& e : tracker.exits()) {
    all.push_back(e.speed_m_s);
    if (e.cls == coupling::grain_class::a_jet_first) a.push_back(e.speed_m_s);
    if (e.cls == coupling::grain_class::b_wall_first) b.push_back(e.speed_m_s);
    if (marker.is_wet(e.id)) wet.push_back(e.speed_m_s);
  }
  const auto sa = describe(all), sa_a = describe(a), sa_b = describe(b), sa_w = describe(wet);
  s.set("water_exit_speed_m_s", field.water_speed_m_s(nz.z_exit_m));
  s.set("abrasive_exit_speed_m_s", to_json(sa));
  s.set("class_a_exit_speed_m_s", to_json(sa_a));
  s.set("class_b_exit_speed_m_s", to_json(sa_b));
  size_breakdown(s, tracker.exits());
  const auto d = wear.depths_m();
  index_t fmax = 0;
  for (index_t f = 1; f < walls.num_faces(); ++f)
    if (d[static_cast<std::size_t>(f)] > d[static_cast<std::size_t>(fmax)]) fmax = f;
  const bool worn = d[static_cast<std::size_t>(fmax)] > 0;
  const std::string region = worn ? walls.region_names[static_cast<std::size_t>(walls.region_of(fmax))] : std::string("none");
  s.set("max_wear_region", region);
  s.set("max_wear_axial_position_mm", worn ? units::to_mm(walls.centroid(fmax).z()) : NAN);
  s.set("max_wear_depth_m", d[static_cast<std::size_t>(fmax)]);
  s.set("wall_impacts", wear.total_impacts());
  io::json_object grains_j;
  double present_kg = 0;
  for (double x : simC.dem().grains().template span<field::mass>()) present_kg += x;
  const auto& inj = simB.template coupling<0>().injector();
  grains_j.set("injected_kg", inj.injected_mass_kg()).set("present_kg", present_kg);
  grains_j.set("exited_kg", tracker.exited_mass_kg()).set("lost_kg", tracker.lost_mass_kg());
  grains_j.set("balance_error_kg", inj.injected_mass_kg() - present_kg - tracker.exited_mass_kg() - tracker.lost_mass_kg());
  grains_j.set("injected_count", inj.injected_count()).set("present_count", static_cast<long long>(simC.dem().size()));
  grains_j.set("exited_count", static_cast<long long>(tracker.exits().size()));
  grains_j.set("class_a_count", static_cast<long long>(tracker.class_count(coupling::grain_class::a_jet_first)));
  grains_j.set("class_b_count", static_cast<long long>(tracker.class_count(coupling::grain_class::b_wall_first)));
  s.set("grain_mass_balance", grains_j);
  s.set("steps", steps_total);
  s.set("simulated_time_s", t_off + simC.time_s());
  // two-way specifics
  io::json_object tw;
  tw.set("coupling", o.coupling).set("dx_um", o.dx_um).set("h_over_dx", 1.3).set("sound_speed_m_s", 1480.0);
  tw.set("window_z_from_mm", units::to_mm(nz.z_chamber_top_m)).set("window_z_to_mm", units::to_mm(z_w));
  tw.set("spinup_one_way_us", o.spinup_us).set("two_way_us", o.two_way_us).set("tail_one_way_us", o.tail_us);
  tw.set("two_way_steps", static_cast<long long>(simB.steps())).set("two_way_wall_clock_s", wall_b);
  tw.set("dem_substeps_max", o.substeps);
  tw.set("sph_fluid_particles_max", static_cast<long long>(max_fluid)).set("sph_wall_particles", static_cast<long long>(sph_wall_particles));
  tw.set("window_exit_water_speed_m_s", exit_count ? exit_sum / static_cast<double>(exit_count) : NAN);
  io::json_object wm;
  wm.set("initial_kg", wB.initial_mass_kg()).set("injected_kg", wB.injected_mass_kg()).set("removed_kg", wB.removed_mass_kg());
  wm.set("present_kg", wB.present_mass_kg());
  wm.set("balance_error_kg", wB.initial_mass_kg() + wB.injected_mass_kg() - wB.removed_mass_kg() - wB.present_mass_kg());
  tw.set("water_mass_balance", wm);
  tw.set("grains_wet_in_window", static_cast<long long>(std::count(marker.wet.begin(), marker.wet.end(), 1)));
  tw.set("exit_speed_of_grains_wet_in_window_m_s", to_json(sa_w));
  s.set("two_way", tw);
  const auto wp = wear.axial_profile(static_cast<int>(tracker.bins()), {}, vec3(0, 0, 1), vec3::Zero(), 0.0, nz.z_exit_m);
  // axial profile: SPH water in the window (time mean of the second half), the one-way tube beyond
  for (std::size_t bb = 0; bb < tracker.bins(); ++bb) {
    const double z = tracker.bin_centre_m(bb);
    const auto wb = static_cast<std::size_t>(z / 1e-3);
    double wv = field.sample(vec3(0, 0, z)).water ? field.water_speed_m_s(z) : 0.0;
    if (z < z_w && wb < nb) wv = wcount[wb] ? wsum[wb] / static_cast<double>(wcount[wb]) : 0.0;
    profile.row({units::to_mm(z), wv, tracker.mean_speed_m_s(bb), bb < wp.size() ? static_cast<double>(wp[bb].max_depth_m) : NAN});
  }
  wear.save_vtp(out / "wall_wear.vtp");
  wear.save_regions_csv(out / "wear_regions.csv");
  traj.save(out / "trajectories.csv");
  series.save(out / "window_series.csv");
  return "two-way (" + o.coupling + ", dx " + io::csv_table::format(o.dx_um) + " um): " + std::to_string(tracker.exits().size()) +
         " grains left at " + num_text(sa.mean) + " m/s mean (class a " + num_text(sa_a.mean) + ", class b " + num_text(sa_b.mean) + ", " +
         std::to_string(wet.size()) + " wet in the window at " + num_text(sa_w.mean) + "); window water " +
         num_text(exit_count ? exit_sum / static_cast<double>(exit_count) : NAN) + " m/s; deepest wear in " + region;
}

}  // namespace nozzle_detail
