// awj/cases/whole_stage.hpp: the whole stage of the reference study (examples/whole_stage): the grains that left
// the nozzle (a recorded exits.csv of examples/nozzle_mixing) replayed onto the study's
// deforming, eroding C45 workpiece, alone (rung "replayed") or with the water jet (rung
// "grains-and-water"). run_whole_stage() validates the case, builds the
// scene from library calls, runs it and writes the outputs; main.cpp only parses the command line.
//
// The scene (docs/coupling.md, "The whole stage"):
// - workpiece: a C45 block, 10 x 10 x 2 mm, top face at z = 0, Johnson-Cook plasticity, Mie-
//   Gruneisen EOS, Johnson-Cook damage with element erosion at D = 1, stiffness hourglass control,
//   Lysmer-Kuhlemeyer dashpots on the sides and the bottom (fem::Solver); the mesh is a uniform
//   fine core under the jet, graded to the sides, and graded through the thickness from the
//   core's element size at the top;
// - grains: mesh-80 garnet spheres (DEM, Hertz-Mindlin, grain-grain contacts on, no gravity: in
//   the 150 us simulated it would change a 500 m/s grain's speed by 1.5 mm/s) fed by a
//   dem::RecordedGrainSource from the recorded tube exit placed at the standoff above the block,
//   axis -z, at the abrasive mass flow; the tube exit moves along +x at the traverse speed (the
//   block is fixed: the same relative motion);
// - contact: coupling::DemFemContact, garnet on steel, restitution 0.5 and friction 0.3 (as the
//   nozzle's walls);
// - water (grains-and-water): SPH Tait water at the real sound speed leaving the tube exit as a
//   coherent column of the water's mass flow at its speed (sph::CircularInlet), on the block
//   through coupling::SphFemPenalty, removed past the outflow radius; grains and water do not
//   act on each other;
// - a WorkpieceMonitor coupling: the force of grains and water on the block at every step, the
//   impacts, the grains that leave (rebounded above the tube exit or past the block's sides), the
//   balances.
#pragma once
#include <algorithm>
#include <array>
#include "../awj.hpp"
#include "../io/json.hpp"
#include "../coupling/dem_fem_contact.hpp"
#include "../coupling/nozzle_tracking.hpp"
#include "../coupling/sph_dem_penalty.hpp"
#include "../coupling/sph_fem_penalty.hpp"
#include "../dem.hpp"
#include "../dem/recorded_source.hpp"
#include "../fem.hpp"
#include "plate_stream.hpp"
#include "../io/checkpoint_outputs.hpp"
#include "../io/interrupt.hpp"
#include "../io/plot.hpp"
#include "../simulation.hpp"
#include "../sph.hpp"
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <type_traits>
#include <vector>

#include "whole_stage_monitor.hpp"

namespace awj::cases {

/// The whole stage's settings, in the units of examples/whole_stage's options (`--standoff-mm` is
/// `standoff_mm`); run_whole_stage() validates them. `exits` is read relative to the working
/// directory (the default: the committed recording, from the repository's root).
struct whole_stage_case {
  std::string fidelity = "replayed";
  double water_kg_min = 2.151, water_speed_m_s = 557;  ///< the water leaving the tube (the default nozzle run's)
  double water_dx_um = 0;                               ///< SPH spacing; 0: the jet's radius / 5
  double water_outflow_mm = 1.0;                        ///< radius where the spreading sheet is removed
  std::string exits = "examples/whole_stage/exits.csv";
  double standoff_mm = 3, abrasive_kg_min = 0.18, traverse_mm_min = 80;
  double width_mm = 10, thickness_mm = 2;
  double core_mm = 1.25, core_element_um = 62.5;  ///< the fine zone under the jet and its element size
  long long n_outer = 6, nz = 8;                 ///< graded elements each side of the core; layers
  double end_us = 150, force_bin_us = 1.0;
  double hourglass_limit = 10;
  long long frames = 10;
  std::uint64_t seed = 1;
  bool quick = false, quiet = false, plots = true;
  std::string out = "out/whole_stage";
  long long checkpoint_every = 0, stop_after_steps = 0;
  std::string restart{};
};

namespace whole_stage_detail {


/// The block's mesh: x and y a uniform core of core_m in elements of core_element_m, centred on
/// the jet, n_outer graded elements to each side; z nz layers graded from core_element_m at the
/// top face (z = 0) to the bottom (z = -thickness).
inline fem::hex_mesh block_mesh(const whole_stage_case& c) {
  const real w = units::mm(c.width_mm), core = units::mm(c.core_mm), h = units::um(c.core_element_um), t = units::mm(c.thickness_mm);
  const auto n_core = static_cast<index_t>(std::max(1L, std::lround(core / h)));
  const auto xs = fem::core_graded_coordinates(w, core, n_core, static_cast<index_t>(c.n_outer));
  const real rz = fem::geometric_ratio_for(t, h, static_cast<index_t>(c.nz));
  std::vector<real> zs{0.0}, dz;
  real s = h;
  for (long long k = 0; k < c.nz; ++k, s *= rz) dz.push_back(s);
  for (auto it = dz.rbegin(); it != dz.rend(); ++it) zs.push_back(zs.back() + *it);
  zs.back() = t;
  return fem::box_mesh(vec3(-0.5 * w, -0.5 * w, -t), {xs, xs, zs});
}

/// The live elements of the block as a VTK unstructured grid of hexahedra at the current node
/// positions, with the von Mises stress, plastic strain and damage per cell and the
/// displacement per node (.vtu, binary, written whole).
template <class FEM>
void save_block_vtu(const FEM& f, const std::filesystem::path& path) {
  std::vector<std::array<index_t, 8>> cells;
  std::vector<double> vm, ep, dmg;
  for (index_t e = 0; e < f.element_count(); ++e) {
    if (!f.alive(e)) continue;
    std::array<index_t, 8> c{};
    for (int k = 0; k < 8; ++k) c[static_cast<std::size_t>(k)] = f.conn(e)[k];
    cells.push_back(c);
    vm.push_back(1e-6 * f.von_mises_Pa(e));
    ep.push_back(f.plastic_strain(e));
    dmg.push_back(f.damage(e));
  }
  const auto x = f.positions();
  std::vector<vec3> nodes(x.begin(), x.end()), u(nodes.size());
  for (std::size_t i = 0; i < nodes.size(); ++i) u[i] = nodes[i] - f.reference_positions()[i];
  io::vtk_hex_mesh(nodes, cells).point_vector("displacement_m", u).cell_scalar("von_mises_MPa", vm).cell_scalar("plastic_strain", ep)
      .cell_scalar("damage", dmg).save(path);
}

/// What run_whole_stage validated and read before anything is built.
struct prepared {
  dem::recorded_exits rec;
  double d_max = 0, d_min = INFINITY, v_max = 0, vz_min = INFINITY;
  fem::hex_mesh mesh;
  std::chrono::steady_clock::time_point wall_start;
};

inline constexpr double water_density_kg_m3 = 998.2;  // Tait's rho0, as examples/nozzle_mixing
/// The jet's radius from continuity: a coherent column carrying the water's mass flow at its
/// speed, R = sqrt(mdot / (pi rho U)).
inline double water_jet_radius_m(const whole_stage_case& c) {
  return std::sqrt(units::kg_per_min(c.water_kg_min) / (units::pi * water_density_kg_m3 * c.water_speed_m_s));
}
/// The area sph::CircularInlet's square lattice of spacing dx covers in a disc of radius R: its
/// points closer than R to the centre, dx^2 each.
inline double inlet_lattice_area_m2(double R, double dx) {
  const long n = std::max(1L, static_cast<long>(std::floor(2 * R / dx + 1e-9)));
  long points = 0;
  for (long a = 0; a < n; ++a)
    for (long b = 0; b < n; ++b) points += std::hypot((a - 0.5 * (n - 1)) * dx, (b - 0.5 * (n - 1)) * dx) < R;
  return static_cast<double>(points) * dx * dx;
}
/// The SPH spacing: the user's, or the one within 10 % below R / per_radius whose inlet lattice
/// covers pi R^2 most closely (the particle mass carries the mass flow exactly; the lattice's
/// area sets the emitted water's density, rho = mdot / (U A_lattice)).
inline double water_dx_m(const whole_stage_case& c, double per_radius = 5) {
  if (c.water_dx_um > 0) return units::um(c.water_dx_um);
  const double R = water_jet_radius_m(c), target = R / per_radius;
  double best = target, err = INFINITY;
  for (int k = 0; k <= 100; ++k) {
    const double dx = target * (1 - 0.001 * k), e = std::abs(inlet_lattice_area_m2(R, dx) / (units::pi * R * R) - 1);
    if (e < err) err = e, best = dx;
  }
  return best;
}

/// The water of the grains-and-water rung: the jet leaves the tube exit (the plane z = standoff)
/// as a coherent column of the water's mass flow at its speed (sph::CircularInlet, its buffer
/// above the plane), spreads on the block and is removed where the sheet passes the outflow
/// radius, or above the inlet or below the block.
inline Water make_water(const whole_stage_case& c) {
  sph::solver_options<3> st;
  st.dx_m = water_dx_m(c);
  st.h_m = 1.3 * st.dx_m;
  // artificial viscosity 0.1 at the stagnation point of a 557 m/s jet, as the SPH-FEM jet
  // force validation (docs/validation/sph-fem.md)
  st.alpha = 0.1;
  st.neighbour_skin = 0.3;
  // the first water to strike the block is compressed as in a 557 m/s impact on a rigid wall:
  // 1.27 rho0 for Tait water (n = 7, c0 = 1480 m/s; Rankine-Hugoniot as in nozzle_mixing's
  // two-way rung); 1.5 is an impact at twice the jet speed, which nothing here reaches
  st.density_ratio_max = 1.5;
  // Tait at the real c0, cavitating at -0.1 MPa (the water is at atmospheric pressure)
  Water w({}, eos::Tait(water_density_kg_m3, 1480, 7, -1.0e5), sph::MolteniColagrossi2009(0.1), st);
  const real dx = st.dx_m, R = water_jet_radius_m(c), z0 = units::mm(c.standoff_mm);
  const int layers = static_cast<int>(std::ceil(w.support_radius_m() / dx - 1e-9));
  sph::CircularInlet<3> in(vec3(0, 0, z0 + layers * dx), vec3(0, 0, -1), R, c.water_speed_m_s);
  in.mass_flow_kg_s = units::kg_per_min(c.water_kg_min);  // the particle mass carries the mass flow exactly
  w.add_inlet(in);
  const real r_out = units::mm(c.water_outflow_mm);
  sph::OutflowBox<3> ob{vec3(-r_out, -r_out, -units::mm(c.thickness_mm) - 1e-3), vec3(r_out, r_out, z0 + (layers + 2) * dx)};
  ob.max_radius_m = r_out;
  w.set_outflow(ob);
  return w;
}

/// Builds the scene with the water component W (none: the replayed-grains rung), runs it and
/// writes the outputs.
template <class W>
std::string run_scene(const whole_stage_case& c, prepared pr, W water) {
  namespace fs = std::filesystem;
  constexpr bool wet = !is_none_v<W>;
  const real end_s = units::us(c.end_us);
  const fs::path out(c.out);

  // ---- the workpiece
  fem::solver_options fo;
  // hourglass checks: elements smaller than a 180 um grain put 0.3-0.45 of the internal energy
  // into hourglass modes for a few steps of its first contact (40 um elements:
  // docs/validation/plate-stream.md; the default run ends at 0.055), the stiffness form holds it
  // elastically; the energy-balance check stays on
  fo.hourglass_energy_limit = c.hourglass_limit;
  fo.hourglass_kinetic_limit = c.hourglass_limit;
  const auto jc = cases::plate_stream_case::c45();
  // Mie-Gruneisen steel of docs/reference-data.md (c0 4569, s 1.49, gamma0 2.17), density 7850
  Block block(std::move(pr.mesh), fem::JohnsonCook1983(jc), eos::MieGruneisen(7850, 4569, 1.49, 2.17), fem::FlanaganBelytschkoStiffness1981(0.05),
              fem::JohnsonCookDamage1985(fem::JohnsonCookDamage1985::steel_1045()), fo);
  block.non_reflecting_faces([](const vec3&, const vec3& n) { return n.z() < 0.5; });  // sides and bottom
  const index_t elements = block.element_count();

  // ---- the grains and their source
  dem::solver_options dopt;
  dopt.gravity_m_s2 = vec3::Zero();
  dopt.max_impact_speed_m_s = 1.05 * pr.v_max;
  Grains grains(Law(garnet, garnet, 0.5, 0.3), Law(garnet, steel, 0.5, 0.3), dem::NoRolling{}, dopt);
  dem::recorded_source_options so;
  so.exit_point_m = vec3(0, 0, units::mm(c.standoff_mm));
  so.axis = vec3(0, 0, -1);
  so.plane_velocity_m_s = vec3(units::mm(c.traverse_mm_min) / 60.0, 0, 0);
  so.mass_flow_kg_s = units::kg_per_min(c.abrasive_kg_min);
  so.density_kg_m3 = garnet_density_kg_m3;
  so.seed = c.seed;
  dem::RecordedGrainSource source(std::move(pr.rec), so);
  const vec3 rec_mean_v = source.recorded_mean_velocity_m_s();
  const std::size_t records = source.records().grains.size();

  WorkpieceMonitor::params mp{};
  mp.z_remove_above_m = units::mm(c.standoff_mm) + 0.5e-3;
  mp.z_rising_m = units::mm(c.standoff_mm) - pr.d_max;
  mp.half_width_m = 0.5 * units::mm(c.width_mm) + 1e-3;
  mp.z_bottom_m = -units::mm(c.thickness_mm) - 1e-3;
  mp.bin_s = units::us(c.force_bin_us);
  // steady part: from the time the slowest recorded grain crosses the standoff, plus 1 us (a
  // few Hertz contact times): from then on grains of every recorded speed are arriving. With
  // the water also from the time its front, turned on the block, reaches the outflow radius,
  // plus 2 us (about 8 R / U, R the jet's radius: the stagnation region's pressure has settled
  // after a few transits of the jet's radius; docs/validation/whole-stage.md)
  real steady_from_s = units::mm(c.standoff_mm) / pr.vz_min + 1e-6;
  if constexpr (wet) steady_from_s = std::max<real>(steady_from_s, (units::mm(c.standoff_mm) + units::mm(c.water_outflow_mm)) / c.water_speed_m_s + 2e-6);
  if (!(steady_from_s < end_s))
    throw invalid_argument("--end-us", c.end_us,
                           "> the start of the steady part, " + awj::detail::to_text(units::to_us(steady_from_s)) +
                               " us (standoff / slowest recorded axial speed + 1 us; with water also (standoff + outflow radius) / water speed + 2 us)");
  mp.steady_from_s = steady_from_s;
  auto make_sim = [&] {
    if constexpr (wet)
      return Simulation(std::move(water), std::move(grains), std::move(block), Source(std::move(source)), Contact(Law(garnet, steel, 0.5, 0.3)), WaterContact{},
                        WorkpieceMonitor(mp));
    else
      return Simulation(none{}, std::move(grains), std::move(block), Source(std::move(source)), Contact(Law(garnet, steel, 0.5, 0.3)), WorkpieceMonitor(mp));
  };
  auto sim = make_sim();
  {
    // The DEM's step bound for the smallest recorded grain: the source adds grains inside a
    // step, after the step was chosen from the grains already present (as nozzle_mixing does)
    const Law gg(garnet, garnet, 0.5, 0.3);
    const double r = 0.5 * pr.d_min, m = 4.0 / 3.0 * units::pi * r * r * r * garnet_density_kg_m3;
    sim.set_max_dt(std::min(dopt.contact_time_fraction * gg.contact_time_s(0.5 * r, 0.5 * m, dopt.max_impact_speed_m_s),
                            dopt.rayleigh_fraction * gg.rayleigh_time_s(r, garnet_density_kg_m3)));
  }
  auto& src = sim.template coupling<0>().injector();
  auto& mon = sim.template coupling<WorkpieceMonitor>();

  fs::create_directories(out);
  // ---- outputs during the run: VTK frames of the grains, the block and the water (one .pvd each)
  io::pvd_series grains_pvd, block_pvd, water_pvd;
  long long frame = 0;
  io::progress prog(end_s, !c.quiet);
  const real frame_dt = c.frames > 0 ? end_s / static_cast<real>(c.frames) : 2 * end_s;
  auto observe = [&](auto& sm) {
    if (c.frames > 0) {
      auto& g = sm.dem().grains();
      const auto x = g.template span<field::position<3>>();
      const auto v = g.template span<field::velocity<3>>();
      const auto r = g.template span<field::radius>();
      const auto gid = g.template span<field::id>();
      std::vector<double> speed(x.size()), diam(x.size()), radius(r.begin(), r.end());
      for (std::size_t i = 0; i < x.size(); ++i) speed[i] = v[i].norm(), diam[i] = 2e6 * r[i];
      char name[64];
      std::snprintf(name, sizeof name, "grains_%04lld.vtu", frame);
      // no class here: the replayed grains carry none (the recording's class column is not read)
      io::vtk_points<3>(x).vector("velocity_m_s", v).scalar("speed_m_s", speed).scalar("diameter_um", diam).scalar("radius_m", radius)
          .integer("id", gid).save(out / name);
      grains_pvd.add(sm.time_s(), name);
      std::snprintf(name, sizeof name, "block_%04lld.vtu", frame);
      save_block_vtu(sm.fem(), out / name);
      block_pvd.add(sm.time_s(), name);
      if constexpr (wet) {
        // the water (fluid particles; the inlet's buffer above the exit plane is left out)
        const auto& w = sm.sph();
        // (drawn as spheres of half the particle spacing: neighbours touch)
        std::vector<vec3> wx, wv;
        std::vector<double> wp, ws;
        std::vector<awj::id_t> wid;
        std::vector<std::uint8_t> wk;
        for (std::size_t i = 0; i < w.size(); ++i)
          if (w.kinds()[i] == static_cast<std::uint8_t>(sph::kind::fluid)) {
            wx.push_back(w.positions()[i]), wv.push_back(w.velocities()[i]), wp.push_back(w.pressures()[i]), ws.push_back(w.velocities()[i].norm());
            wid.push_back(w.ids()[i]), wk.push_back(w.kinds()[i]);
          }
        const std::vector<double> wr(wx.size(), 0.5 * w.options().dx_m);
        std::snprintf(name, sizeof name, "water_%04lld.vtu", frame);
        io::vtk_points<3>(std::span<const vec3>(wx)).vector("velocity_m_s", std::span<const vec3>(wv)).scalar("speed_m_s", ws).scalar("pressure_Pa", wp)
            .scalar("radius_m", wr).integer("id", wid).integer("kind", wk).save(out / name);
        water_pvd.add(sm.time_s(), name);
        water_pvd.save(out / "water.pvd");
      }
      ++frame;
      grains_pvd.save(out / "grains.pvd");
      block_pvd.save(out / "block.pvd");
    }
    std::string line = "grains " + std::to_string(sm.dem().size()) + ", impacts " + std::to_string(mon.impact_speeds_m_s().size()) + ", eroded " +
                       std::to_string(sm.fem().eroded().elements);
    if constexpr (wet) line += ", water particles " + std::to_string(sm.sph().fluid_count());
    prog.update(sm.time_s(), sm.steps(), sm.last_dt_s(), line);
  };
  auto carry = [&](io::checkpoint_writer& w) {
    w.text("example.grains_pvd", grains_pvd.str());
    w.text("example.block_pvd", block_pvd.str());
    w.text("example.water_pvd", water_pvd.str());
    w.value<long long>("example.frame", frame);
  };
  if (!c.restart.empty())
    sim.load_checkpoint(c.restart, [&](const io::checkpoint_reader& r) {
      auto a = io::pvd_from_text(r.text("example.grains_pvd"), r.origin());
      auto b = io::pvd_from_text(r.text("example.block_pvd"), r.origin());
      auto d = io::pvd_from_text(r.text("example.water_pvd"), r.origin());
      const auto f = r.value<long long>("example.frame");
      grains_pvd = std::move(a), block_pvd = std::move(b), water_pvd = std::move(d), frame = f;
    });
  sim.checkpoint_every(c.checkpoint_every, out, carry);
  if (c.stop_after_steps > 0) sim.stop_at_step(c.stop_after_steps);
  io::catch_interrupts();
  auto save_series = [&] {
    grains_pvd.save(out / "grains.pvd");
    block_pvd.save(out / "block.pvd");
    if constexpr (wet) water_pvd.save(out / "water.pvd");
  };
  if (!sim.run(end_s, observe, frame_dt)) {
    // SIGINT/SIGTERM or --stop-after-steps: the frame lists so far, whole, and the checkpoint to
    // continue from; no summary (it describes a finished run)
    save_series();
    return "stopped at step " + std::to_string(sim.steps()) + "; continue with --restart " + sim.last_checkpoint().string();
  }

  // ---- force over time (force.csv) and over the steady part: the grains', the water's, both
  io::csv_table force({"t_us", "mean_force_N", "grains_force_N", "water_force_N", "peak_force_N", "contacts"});
  double fmin = INFINITY, fmax = -INFINITY, steady_impulse = 0, steady_water = 0, steady_len = 0;
  double wmin = INFINITY, wmax = -INFINITY;
  for (std::size_t k = 0; k < mon.bins(); ++k) {
    const double t0 = static_cast<double>(k) * mon.bin_s(), t1 = std::min<double>(t0 + mon.bin_s(), sim.time_s());
    if (!(t1 > t0)) continue;
    const double g_k = mon.bin_impulse_N_s(k) / (t1 - t0), w_k = mon.bin_water_impulse_N_s(k) / (t1 - t0), mean_k = g_k + w_k;
    force.row({units::to_us(0.5 * (t0 + t1)), mean_k, g_k, w_k, mon.bin_peak_N(k), mon.bin_contacts(k)});
    // the steady part: the whole bins from steady_from_s on
    if (t0 >= steady_from_s - 1e-15 && t1 - t0 > 0.999 * mon.bin_s()) {
      fmin = std::min(fmin, mean_k), fmax = std::max(fmax, mean_k);
      wmin = std::min(wmin, w_k), wmax = std::max(wmax, w_k);
      steady_impulse += mon.bin_impulse_N_s(k), steady_water += mon.bin_water_impulse_N_s(k), steady_len += t1 - t0;
    }
  }
  const double g_mean = steady_len > 0 ? steady_impulse / steady_len : NAN;
  const double w_mean = wet && steady_len > 0 ? steady_water / steady_len : NAN;
  const double f_mean = wet ? g_mean + w_mean : g_mean;
  if (!(steady_len > 0)) fmin = fmax = NAN;
  if (!wet || !(steady_len > 0)) wmin = wmax = NAN;

  // ---- balances: mass, and the grains' momentum (what the source fed = grains present + grains
  // removed + the impulse given to the block - the impulse taken from the water; no gravity,
  // grain-grain contacts conserve momentum)
  double present_kg = 0;
  vec3 present_p = vec3::Zero();
  {
    const auto m = sim.dem().masses();
    const auto v = sim.dem().velocities();
    for (std::size_t i = 0; i < m.size(); ++i) present_kg += m[i], present_p += m[i] * v[i];
  }
  const vec3 p_in = src.injected_momentum_kg_m_s();
  const double mass_error = src.injected_mass_kg() - present_kg - mon.removed_mass_kg();
  const double p_error =
      (p_in + mon.grain_water_impulse_N_s() - present_p - mon.removed_momentum_kg_m_s() - mon.impulse_N_s()).norm() / p_in.norm();
  // the momentum flux through the exit plane: the axial momentum fed / the time fed
  const double flux_in = p_in.dot(so.axis) / src.time_s();
  double water_flux = NAN;
  io::json_object wj;
  if constexpr (wet) {
    const auto& w = sim.sph();
    // the water's momentum flux at the exit plane: its mass flow (the particle mass times the
    // emission rate) times its speed
    water_flux = w.inlet_mass_flow_kg_s() * c.water_speed_m_s;
    // over the steady part: the water removed, its mass-weighted mean speed and its mean velocity
    // along the block's normal (up > 0). By the water's momentum balance between the exit plane
    // and the outflow, once steady the water pushes the block with mdot_out (U + v_up) (the jet
    // leaves the tube at ambient pressure; what the water inside holds changes little)
    const auto& b0 = mon.water_books_at_steady();
    const double dm = w.removed_mass_kg() - b0[0];
    const double ms_all = w.removed_mass_kg() > 0 ? w.removed_mean_speed_m_s() * w.removed_mass_kg() : 0;
    const double v_after = dm > 0 ? (ms_all - b0[1]) / dm : NAN, v_up = dm > 0 ? (w.removed_momentum_kg_m_s().z() - b0[2]) / dm : NAN;
    const double mdot_out = dm / (sim.time_s() - steady_from_s);
    wj.set("speed_after_impact_m_s", v_after);
    wj.set("speed_after_impact_note", "mass-weighted mean speed of the water removed over the steady part: at the outflow radius (the spreading sheet), or above or below the block");
    wj.set("vertical_speed_after_impact_m_s", v_up);
    wj.set("removal_rate_steady_kg_s", mdot_out);
    wj.set("force_from_momentum_balance_N", mdot_out * (c.water_speed_m_s + v_up));
    wj.set("exit_speed_m_s", c.water_speed_m_s).set("mass_flow_kg_min", 60 * w.inlet_mass_flow_kg_s());
    wj.set("jet_diameter_mm", units::to_mm(2 * water_jet_radius_m(c))).set("dx_um", units::to_um(w.options().dx_m));
    wj.set("outflow_radius_mm", c.water_outflow_mm);
    wj.set("injected_kg", w.injected_mass_kg()).set("removed_kg", w.removed_mass_kg()).set("present_kg", w.present_mass_kg());
    wj.set("mass_error_kg", w.initial_mass_kg() + w.injected_mass_kg() - w.present_mass_kg() - w.removed_mass_kg());
    wj.set("particles_present", static_cast<long long>(w.fluid_count())).set("particles_removed", static_cast<long long>(w.removed_count()));
    wj.set("contact_max_overlap_ratio", sim.template coupling<WaterContact>().max_overlap_ratio());
  } else {
    wj.set("speed_after_impact_m_s", NAN);
    wj.set("speed_after_impact_note", "no water in the replayed rung (--fidelity grains-and-water)");
  }

  auto& f = sim.fem();
  double max_eps = 0;
  for (index_t e = 0; e < f.element_count(); ++e) max_eps = std::max(max_eps, f.plastic_strain(e));
  const double ie = f.internal_energy_J() + f.eroded().internal_energy_J;
  const auto speed = describe(mon.impact_speeds_m_s()), angle = describe(mon.impact_angles_deg());

  io::json_object s;
  s.set("fidelity", c.fidelity);
  s.set("exits_file", fs::path(c.exits).filename().string()).set("recorded_grains", static_cast<long long>(records));
  s.set("simulated_time_us", units::to_us(sim.time_s())).set("steps", static_cast<long long>(sim.steps()));
  s.set("steady_from_us", units::to_us(steady_from_s));
  s.set("standoff_mm", c.standoff_mm).set("traverse_mm_min", c.traverse_mm_min);
  s.set("traverse_distance_um", units::to_um(src.plane_centre_m().x() - so.exit_point_m.x()));
  io::json_object mesh_j;
  mesh_j.set("elements", static_cast<long long>(elements)).set("core_element_um", c.core_element_um).set("core_mm", c.core_mm);
  mesh_j.set("n_outer", c.n_outer).set("layers", c.nz).set("width_mm", c.width_mm).set("thickness_mm", c.thickness_mm);
  s.set("mesh", mesh_j);
  io::json_object w;
  io::json_object fj;
  fj.set("mean", f_mean).set("min", fmin).set("max", fmax).set("bin_us", c.force_bin_us);
  fj.set("note", "normal force of the grains and the water on the block; min and max of the bin means over the steady part, mean its impulse / its length");
  w.set("force_N", fj);
  io::json_object fg, fw;
  fg.set("mean", g_mean);
  fw.set("mean", w_mean).set("min", wmin).set("max", wmax);
  w.set("force_by_grains_N", fg).set("force_by_water_N", fw);
  w.set("peak_von_mises_Pa", mon.peak_von_mises_Pa()).set("peak_von_mises_steady_Pa", mon.peak_von_mises_steady_Pa());
  w.set("eroded_volume_m3", f.eroded().volume_m3).set("eroded_elements", static_cast<long long>(f.eroded().elements));
  w.set("grain_impacts", static_cast<long long>(mon.impact_speeds_m_s().size()));
  w.set("impact_speed_m_s", to_json(speed)).set("impact_angle_deg", to_json(angle));
  w.set("rebound_ratio", mon.rebound_ratio()).set("rebounds", mon.rebounds());
  w.set("max_plastic_strain", max_eps).set("hourglass_to_internal_energy", ie > 0 ? f.hourglass_energy_J() / ie : NAN);
  w.set("energy_balance_error_J", f.energy_balance_error_J()).set("energy_absorbed_by_boundaries_J", f.nonreflecting_work_J());
  s.set("workpiece", w);
  s.set("water", wj);
  io::json_object in;
  in.set("abrasive_mass_flow_kg_min", c.abrasive_kg_min);
  in.set("abrasive_momentum_flux_N", flux_in);
  in.set("water_momentum_flux_N", water_flux);
  in.set("recorded_mass_mean_axial_speed_m_s", rec_mean_v.dot(so.axis));
  in.set("plane_blocked_steps", static_cast<long long>(src.blocked_calls()));
  in.set("grains_injected", static_cast<long long>(src.injected_count())).set("passes_through_the_recording", static_cast<long long>(src.passes()));
  s.set("inflow", in);
  io::json_object bal;
  bal.set("grain_mass_error_kg", mass_error).set("momentum_error_relative", p_error);
  bal.set("injected_kg", src.injected_mass_kg()).set("present_kg", present_kg).set("removed_kg", mon.removed_mass_kg());
  bal.set("removed_count", mon.removed_count());
  s.set("balance", bal);
  io::json_object chk;
  chk.set("force_to_momentum_flux", g_mean / flux_in);
  // the grains fed over a time as long as the steady part: its mass at the source's rate over the
  // mean grain mass (the band of the force test is argued in these grains)
  chk.set("grains_in_steady_part", src.injected_count() > 0 ? steady_len * so.mass_flow_kg_s / (src.injected_mass_kg() / static_cast<double>(src.injected_count())) : 0.0);
  chk.set("predicted_force_to_momentum_flux", 1 + mon.rebound_ratio());
  chk.set("water_force_to_momentum_flux", w_mean / water_flux);
  chk.set("total_force_to_momentum_flux", wet ? f_mean / (flux_in + water_flux) : g_mean / flux_in);
  chk.set("note", "a grain stream on a plate pushes with mdot (1 + e) v normal: between 1 (grains stopped) and 2 (elastic rebound) times the momentum flux, "
                  "within 1/N below and 2/N above for N grains in the steady part (docs/validation/whole-stage.md); predicted: 1 + rebound_ratio of the first impacts; "
                  "a water jet turned along the plate pushes with its momentum flux");
  s.set("check", chk);
  io::json_object st;
  st.set("force_N", "about 50 (14.6-86.4), water and grains").set("peak_von_mises_Pa", 170e6).set("water_speed_after_impact_m_s", 26.0);
  s.set("study", st);
  s.set("wall_clock_s", std::chrono::duration<double>(std::chrono::steady_clock::now() - pr.wall_start).count());
  force.save(out / "force.csv");
  save_series();
  s.save(out / "summary.json");
  if (c.plots) io::run_plot_script("scripts/plot_whole_stage.py", out.string());
  // the replayed rung has no water: its line leaves the water's figures out
  char water_part[96] = "", water_flux_part[64] = "";
  if (wet) {
    std::snprintf(water_part, sizeof water_part, ", of it water %.3g N", w_mean);
    std::snprintf(water_flux_part, sizeof water_flux_part, " + %.3g N water", water_flux);
  }
  char line[512];
  std::snprintf(line, sizeof line,
                "whole_stage (%s): %lld grains on %lld elements, %lld impacts; force %.3g N mean (%.3g-%.3g) over %.1f us%s; "
                "momentum flux %.3g N grains%s; peak von Mises %.0f MPa; eroded %.3g um3",
                c.fidelity.c_str(), static_cast<long long>(src.injected_count()), static_cast<long long>(elements),
                static_cast<long long>(mon.impact_speeds_m_s().size()), f_mean, fmin, fmax, units::to_us(steady_len), water_part, flux_in,
                water_flux_part, 1e-6 * mon.peak_von_mises_Pa(), 1e18 * f.eroded().volume_m3);
  return std::string(line) + " -> " + (out / "summary.json").string();
}

}  // namespace whole_stage_detail

/// Validates the case (before anything is written), runs it and writes the outputs; returns a
/// one-line summary.
/// The case with its defaults resolved: end_us 0 means 150 us replayed, 50 us grains-and-water
/// (20 us with quick); quick is the small, fast run of the CI smoke tests (a 3 x 3 x 1 mm block of
/// 100 um elements, two graded elements each side, four layers, the water at the jet's radius / 3).
inline whole_stage_case resolved(whole_stage_case c) {
  if (c.end_us == 0) c.end_us = c.quick ? 20 : (c.fidelity == "grains-and-water" ? 50 : 150);
  if (c.quick) {
    c.width_mm = std::min(c.width_mm, 3.0);
    c.thickness_mm = std::min(c.thickness_mm, 1.0);
    c.core_mm = std::min(c.core_mm, 2.0);
    c.core_element_um = std::max(c.core_element_um, 100.0);
    c.n_outer = std::min<long long>(c.n_outer, 2);
    c.nz = std::min<long long>(c.nz, 4);
    c.frames = std::min<long long>(c.frames, 2);
    if (c.water_dx_um == 0) c.water_dx_um = 1e6 * whole_stage_detail::water_dx_m(c, 3);
  }
  return c;
}

inline std::string run_whole_stage(const whole_stage_case& c) {
  using namespace awj;
  using namespace whole_stage_detail;
  prepared pr;
  pr.wall_start = std::chrono::steady_clock::now();

  // ---- the case, refused before any output exists
  if (c.fidelity != "replayed" && c.fidelity != "grains-and-water") throw invalid_argument("--fidelity", c.fidelity, "replayed|grains-and-water");
  pr.rec = dem::load_recorded_exits(c.exits);
  for (const auto& g : pr.rec.grains)
    pr.d_max = std::max(pr.d_max, g.diameter_m), pr.d_min = std::min(pr.d_min, g.diameter_m), pr.v_max = std::max(pr.v_max, g.velocity_m_s.norm()),
    pr.vz_min = std::min(pr.vz_min, g.velocity_m_s.z());
  if (!(pr.vz_min > 0))
    throw io_error(c.exits, "a recorded grain moves against the tube's axis (vz_m_s = " + awj::detail::to_text(pr.vz_min) + "): not an exit flow");
  // the tube exit must clear the block: a standoff of at least the largest grain's diameter (at
  // 0 or below the block would be inside the nozzle)
  if (!(units::mm(c.standoff_mm) > pr.d_max))
    throw invalid_argument("--standoff-mm", c.standoff_mm,
                           "> the largest recorded grain diameter, " + awj::detail::to_text(units::to_mm(pr.d_max)) + " mm (the tube exit above the block, not inside it)");
  if (!(c.thickness_mm >= 1e-3 * c.core_element_um))
    throw invalid_argument("--thickness-mm", c.thickness_mm,
                           ">= one element, --core-element-um = " + awj::detail::to_text(1e-3 * c.core_element_um) + " mm");
  if (!(c.core_mm <= c.width_mm)) throw invalid_argument("--core-mm", c.core_mm, "<= --width-mm = " + awj::detail::to_text(c.width_mm));
  if (!(1e-3 * c.core_element_um <= c.core_mm))
    throw invalid_argument("--core-element-um", c.core_element_um, "<= --core-mm x 1000 = " + awj::detail::to_text(1e3 * c.core_mm));
  if (c.fidelity == "grains-and-water") {
    const double R = water_jet_radius_m(c), dx = water_dx_m(c), dx_um = c.water_dx_um > 0 ? c.water_dx_um : units::to_um(dx);
    // at least two spacings across the jet's radius (the inlet's lattice then holds a disc), and
    // the sheet removed inside the block's top face, beyond the jet
    if (!(dx <= 0.5 * R))
      throw invalid_argument("--water-dx-um", dx_um, "<= half the jet's radius, " + awj::detail::to_text(units::to_um(0.5 * R)) + " um");
    // the emitted water's density is mdot / (U A_lattice): within 3 % of rho0 (a pressure of
    // 3 % of rho0 c0^2 / 7 = 9 MPa at most, 6 % of the jet's stagnation pressure, at the inlet)
    const double area = inlet_lattice_area_m2(R, dx) / (units::pi * R * R);
    if (!(std::abs(area - 1) <= 0.03))
      throw invalid_argument("--water-dx-um", dx_um,
                             "a spacing whose inlet lattice covers the jet's section within 3 % (this one: " + awj::detail::to_text(area) +
                                 " of it; 0 picks one near the jet's radius / 5)");
    if (!(units::mm(c.water_outflow_mm) >= R + 2 * dx && c.water_outflow_mm <= 0.5 * c.width_mm))
      throw invalid_argument("--water-outflow-mm", c.water_outflow_mm,
                             "[the jet's radius + 2 dx = " + awj::detail::to_text(units::to_mm(R + 2 * dx)) + " mm, half the block's width = " +
                                 awj::detail::to_text(0.5 * c.width_mm) + " mm]");
  }
  pr.mesh = block_mesh(c);  // refuses a thickness the graded layers cannot fill
  if (c.fidelity == "grains-and-water") return run_scene(c, std::move(pr), make_water(c));
  return run_scene(c, std::move(pr), none{});
}

}  // namespace awj::cases
