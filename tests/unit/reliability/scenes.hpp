// tests/unit/reliability/scenes.hpp: small scenes built twice, identically, by the restart tests
// (a restart builds the same scene and loads the state into it), and the bitwise comparisons.
#pragma once
#include <awj/coupling/drag.hpp>
#include <awj/coupling/nozzle_tracking.hpp>
#include <awj/coupling/prescribed_flow.hpp>
#include <awj/coupling/sph_dem_drag.hpp>
#include <awj/dem.hpp>
#include <awj/fem.hpp>
#include <awj/geometry/nozzle.hpp>
#include <awj/models/grain_acceleration.hpp>
#include <awj/simulation.hpp>
#include <awj/sph.hpp>
#include <awj/wear/finnie1960.hpp>
#include <awj/wear/wear_map.hpp>
#include <cstring>
#include <memory>
#include <random>
#include <span>
#include <vector>

namespace rel {
using namespace awj;

/// Bit-for-bit equality of two spans (NaN-safe, -0 != +0: the strictest sense).
template <class T>
bool same_bits(std::span<const T> a, std::span<const T> b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}
template <class T>
bool same_bits(const std::vector<T>& a, const std::vector<T>& b) {
  return same_bits(std::span<const T>(a), std::span<const T>(b));
}

// ---- DEM: 216 grains with rolling resistance falling onto a floor (grain-grain and wall
// contacts with histories, list rebuilds) ----
using DemLaw = dem::HertzMindlin;
using Dem = dem::Solver<DemLaw, dem::ElasticPlasticSpringDashpot>;
inline Dem dem_scene() {
  const dem::elastic_material mat{1e8, 0.3};
  const DemLaw law(mat, mat, 0.5, 0.5);
  dem::solver_options o;
  o.gravity_m_s2 = vec3(0, 0, -9.81);
  o.max_impact_speed_m_s = 2;
  o.record_slides = true;  // the wall contacts' open sliding records are state too
  Dem d(law, law, dem::ElasticPlasticSpringDashpot(0.1, 0.3), o);
  d.add_wall(dem::PlaneWall(vec3::Zero(), vec3::UnitZ()));
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<real> u(-1, 1);
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j)
      for (int k = 0; k < 6; ++k)
        d.add_grain(vec3(2.05e-3 * i + 0.1e-3 * u(rng), 2.05e-3 * j + 0.1e-3 * u(rng), 1.2e-3 + 2.05e-3 * k),
                    vec3(0.3 * u(rng), 0.3 * u(rng), -0.5 + 0.3 * u(rng)), 1e-3 * (0.9 + 0.05 * u(rng)), 2500);
  return d;
}
inline void dem_steps(Dem& d, int n) {
  for (int k = 0; k < n; ++k) d.step(d.stable_dt());
}
template <class L, class R>
bool same_state(const dem::Solver<L, R>& a, const dem::Solver<L, R>& b) {
  const auto& ga = a.grains();
  const auto& gb = b.grains();
  return a.time_s() == b.time_s() && a.steps() == b.steps() && a.total_impacts() == b.total_impacts() &&
         a.total_slides() == b.total_slides() && same_bits(a.slides(), b.slides()) &&
         same_bits(ga.template span<field::position<3>>(), gb.template span<field::position<3>>()) &&
         same_bits(ga.template span<field::velocity<3>>(), gb.template span<field::velocity<3>>()) &&
         same_bits(ga.template span<dem::grain_field::angular_velocity>(), gb.template span<dem::grain_field::angular_velocity>()) &&
         same_bits(ga.template span<field::force<3>>(), gb.template span<field::force<3>>()) &&
         same_bits(ga.template span<dem::grain_field::torque>(), gb.template span<dem::grain_field::torque>()) &&
         same_bits(ga.template span<field::id>(), gb.template span<field::id>());
}

// ---- SPH: a 3D water jet at the real sound speed (Tait, c0 = 1480 m/s) from an inlet into an
// outflow box: inlet phases, emission and removal counters, ids ----
using Water = sph::Solver<3, sph::WendlandC2<3>, eos::Tait, sph::MolteniColagrossi2009>;
inline Water sph_jet(real dx = 0.1e-3, sph::integrator integ = sph::integrator::symplectic) {
  sph::solver_options<3> s;
  s.time_integrator = integ;
  s.dx_m = dx;
  s.h_m = 1.3 * s.dx_m;
  s.alpha = 0.02;
  Water w({}, eos::Tait(998.2, 1480, 7, -1e5), sph::MolteniColagrossi2009(0.1), s);
  w.add_inlet(sph::CircularInlet<3>{vec3::Zero(), vec3(0, 0, 1), 0.25e-3, 100});
  w.set_outflow(sph::OutflowBox<3>{vec3(-1e-3, -1e-3, -1e-3), vec3(1e-3, 1e-3, 0.6e-3)});
  return w;
}
inline bool same_state(const Water& a, const Water& b) {
  const auto& pa = a.particles();
  const auto& pb = b.particles();
  return a.time_s() == b.time_s() && a.steps() == b.steps() && a.injected_count() == b.injected_count() &&
         a.removed_count() == b.removed_count() && a.injected_mass_kg() == b.injected_mass_kg() && a.removed_mass_kg() == b.removed_mass_kg() &&
         same_bits(pa.span<field::position<3>>(), pb.span<field::position<3>>()) &&
         same_bits(pa.span<field::velocity<3>>(), pb.span<field::velocity<3>>()) &&
         same_bits(pa.span<field::density>(), pb.span<field::density>()) && same_bits(pa.span<field::pressure>(), pb.span<field::pressure>()) &&
         same_bits(pa.span<field::id>(), pb.span<field::id>());
}

// ---- FEM: the erosion scene of tests/unit/fem (a C45 bar torn apart at 600 m/s: Johnson-Cook
// plasticity and damage, Mie-Gruneisen, erosion) ----
using Bar = fem::Solver<fem::JohnsonCook1983, eos::MieGruneisen, fem::FlanaganBelytschkoViscous1981, fem::JohnsonCookDamage1985>;
inline Bar fem_bar(std::array<index_t, 3> n = {16, 4, 4}) {
  fem::JohnsonCook1983::parameters p;
  p.E_Pa = 210e9;
  p.poisson = 0.3;
  p.A_Pa = 553.1e6;
  p.B_Pa = 600.8e6;
  p.n = 0.234;
  p.C = 0.0134;
  p.m = 1.0;
  p.melt_K = 1733;
  p.specific_heat_J_kgK = 486;
  fem::solver_options opt;
  opt.erosion_plastic_strain = 0.3;
  Bar s(fem::box_mesh(vec3::Zero(), vec3(4e-3, 1e-3, 1e-3), n), fem::JohnsonCook1983(p), eos::MieGruneisen(7850, 4569, 1.49, 2.17),
        fem::FlanaganBelytschkoViscous1981(0.1), fem::JohnsonCookDamage1985(fem::JohnsonCookDamage1985::steel_1045()), opt);
  for (index_t i = 0; i < s.node_count(); ++i) s.set_velocity({i}, vec3(600.0 * (s.reference_positions()[i].x() / 2e-3 - 1.0), 0, 0));
  return s;
}
inline bool same_state(const Bar& a, const Bar& b) {
  bool ok = a.time_s() == b.time_s() && a.steps() == b.steps() && a.eroded().elements == b.eroded().elements &&
            same_bits(a.positions(), b.positions()) && same_bits(a.velocities(), b.velocities()) &&
            a.kinetic_energy_J() == b.kinetic_energy_J() && a.internal_energy_J() == b.internal_energy_J();
  for (index_t e = 0; ok && e < a.element_count(); ++e)
    ok = a.alive(e) == b.alive(e) && a.pressure_Pa(e) == b.pressure_Pa(e) && a.damage(e) == b.damage(e) &&
         a.plastic_strain(e) == b.plastic_strain(e) && a.deviatoric_stress_Pa(e) == b.deviatoric_stress_Pa(e);
  return ok;
}

// ---- the coupled nozzle quick case (examples/nozzle_mixing --quick, one-way rung): DEM grains
// from the injector in the prescribed jet, mesh walls, the tracker and its Finnie wear map ----
struct in_jet {
  const coupling::NozzleJetField* field;
  bool operator()(const vec3& x) const { return field->sample(x).water; }
};
using Wear = wear::WearMap<wear::Finnie1960>;
using NozzleSim = Simulation<none, dem::Solver<DemLaw>, none, coupling::GrainSource<dem::Injector>,
                             coupling::PrescribedFlowDrag<coupling::NozzleJetField, coupling::SchillerNaumann1933>,
                             coupling::NozzleTracker<Wear, in_jet>>;
struct nozzle_quick {
  geometry::NozzleParams np;
  geometry::Nozzle nz;
  geometry::TriangleMesh walls;
  std::unique_ptr<coupling::NozzleJetField> field;
  std::unique_ptr<Wear> wear;
  std::unique_ptr<NozzleSim> sim;
  /// feed_m_s and junction: the grains enter 1 mm before the chamber at feed_m_s (the example's
  /// --inject-at junction) so that a few thousand steps of a test reach the walls and the jet.
  /// exit_m > 0: the tracker's exit plane that far down the tube (grains leave sooner).
  explicit nozzle_quick(std::uint64_t seed = 1, real abrasive_kg_s = 0.18 / 60, real feed_m_s = 10, bool junction = false, real exit_m = 0) {
    np.segments = 24;
    nz = geometry::make_nozzle(np);
    const real U = 600;
    const real water_kg_s = 0.7 * 998.2 * 3.14159265358979 * np.orifice_diameter_m * np.orifice_diameter_m / 4 * U;
    models::tube_flow_inputs in;
    in.tube_length_m = np.tube_length_m;
    in.tube_diameter_m = np.tube_diameter_m;
    in.water_speed_m_s = U;
    in.water_mass_flow_kg_s = water_kg_s;
    in.grain_diameter_m = 180e-6;
    in.grain_density_kg_m3 = 4100;
    in.abrasive_mass_flow_kg_s = abrasive_kg_s;
    in.initial_grain_speed_m_s = std::min<real>(feed_m_s, U);
    in.water_as_spray = false;  // the filled bore, in the ODE and in the field
    const auto ode = models::accelerate_grains(in, coupling::SchillerNaumann1933{});
    coupling::nozzle_jet_options jo = coupling::nozzle_jet_options_for(nz, U, ode.x_m, ode.water_speed_m_s);
    jo.tube_water = coupling::nozzle_jet_options::tube_water_model::filled;
    field = std::make_unique<coupling::NozzleJetField>(jo);
    const dem::elastic_material garnet{250e9, 0.27}, wc{550e9, 0.31};
    dem::solver_options opt;
    opt.gravity_m_s2 = vec3(0, 0, 9.81);
    opt.max_impact_speed_m_s = 1.05 * U;
    dem::Solver<DemLaw> d(DemLaw(garnet, garnet, 0.5, 0.3), DemLaw(garnet, wc, 0.5, 0.3), dem::NoRolling{}, opt);
    walls = nz.walls();
    d.add_wall(dem::MeshWall(walls));
    dem::injector_options io;
    io.direction = nz.inlet_direction;
    io.centre_m = junction ? vec3(nz.inlet_wall_centre_m - 1e-3 * nz.inlet_direction) : vec3(nz.inlet_outer_centre_m + 0.5e-3 * nz.inlet_direction);
    io.inlet_radius_m = 0.45 * nz.inlet_diameter_m;
    io.mass_flow_kg_s = abrasive_kg_s;
    io.sizes = dem::size_distribution::normal(150e-6, 212e-6, 180e-6, 20e-6);
    io.density_kg_m3 = 4100;
    io.speed_m_s = feed_m_s;
    io.seed = seed;
    wear = std::make_unique<Wear>(walls, wear::Finnie1960(6e9));
    coupling::nozzle_tracker_options tp;
    tp.z_exit_m = exit_m > 0 ? nz.z_tube_start_m + exit_m : nz.z_exit_m;
    tp.max_radius_m = nz.inlet_outer_centre_m.head<2>().norm() + nz.inlet_diameter_m;
    sim = std::make_unique<NozzleSim>(none{}, std::move(d), none{}, coupling::GrainSource<dem::Injector>(dem::Injector(io)),
                                      coupling::PrescribedFlowDrag<coupling::NozzleJetField, coupling::SchillerNaumann1933>(*field, {}),
                                      coupling::NozzleTracker<Wear, in_jet>(*wear, in_jet{field.get()}, tp));
  }
  void steps(int n) {
    for (int k = 0; k < n; ++k) sim->step();
  }
  auto& tracker() { return sim->coupling<2>(); }
};
inline bool same_state(nozzle_quick& a, nozzle_quick& b) {
  auto& ta = a.tracker();
  auto& tb = b.tracker();
  return a.sim->steps() == b.sim->steps() && a.sim->time_s() == b.sim->time_s() && same_state(a.sim->dem(), b.sim->dem()) &&
         ta.exits().size() == tb.exits().size() && ta.exited_mass_kg() == tb.exited_mass_kg() && ta.lost_mass_kg() == tb.lost_mass_kg() &&
         ta.lost_by_opening_kg().abrasive_inlet_kg == tb.lost_by_opening_kg().abrasive_inlet_kg &&
         ta.lost_by_opening_kg().orifice_kg == tb.lost_by_opening_kg().orifice_kg &&
         ta.lost_by_opening_kg().through_wall_kg == tb.lost_by_opening_kg().through_wall_kg &&
         ta.lost_by_opening_kg().abrasive_inlet_count == tb.lost_by_opening_kg().abrasive_inlet_count &&
         ta.lost_by_opening_kg().orifice_count == tb.lost_by_opening_kg().orifice_count &&
         ta.lost_by_opening_kg().through_wall_count == tb.lost_by_opening_kg().through_wall_count &&
         ta.wear_volume_m3() == tb.wear_volume_m3() && same_bits(a.wear->depths_m(), b.wear->depths_m()) &&
         a.sim->coupling<0>().injector().injected_count() == b.sim->coupling<0>().injector().injected_count();
}

}  // namespace rel
