// Models bad input: every user-reachable validated parameter of the reduced models (the water of
// the jet-speed formulas, the jet speed and orifice mass flow, the focusing-tube ODE's inputs and
// options, the jet structure, the speed losses, the kerf section's grain diameter,
// the kerf grid and pass, the height-field step, the drag-back angle, the kerf water sheet and its
// friction, the kerf process and the flow-stress calibration), each
// given one bad value (all else valid). Each must raise awj::invalid_argument whose message names
// the parameter, the value and the valid range.
//
// The table reaches every validation site of include/awj/models/ outside classical_kerf.hpp
// (whose sites test_classical_kerf.cpp reaches) and of the kerf case, include/awj/cases/
// kerf_case.hpp (cases/kerf_calibration.hpp holds a constant and validates nothing). The fields
// of kerf_process that its own validate() leaves out (the nozzle, the coefficients, the grain)
// are validated where they are used, by the jet-speed formulas (through tube_inputs_of) and the
// tube ODE (through run_kerf_case): the last rows give one of each.
#include <doctest/doctest.h>

#include "../bad_input.hpp"

#include <awj/cases/kerf_case.hpp>
#include <awj/models.hpp>
#include <awj/wear.hpp>
#include <cstddef>
#include <functional>
#include <limits>
#include <string>
#include <vector>

using namespace awj;
using namespace awj::models;

namespace {
constexpr double nan_ = std::numeric_limits<double>::quiet_NaN();
constexpr double inf_ = std::numeric_limits<double>::infinity();
using awj::test::bad_input;
using awj::test::with_bad;
template <class F>
std::function<void()> water_of(F set) {
  return with_bad(water{}, set, [](const water& w) { (void)bernoulli_speed_m_s(1e6, w); });
}
template <class F>
std::function<void()> tube(F set) {
  return with_bad(tube_flow_inputs{}, set, [](const tube_flow_inputs& in) { (void)accelerate_grains(in, coupling::SchillerNaumann1933{}); });
}
template <class F>
std::function<void()> tube_options(F set) {
  return with_bad(tube_flow_options{}, set, [](const tube_flow_options& o) { (void)accelerate_grains(tube_flow_inputs{}, coupling::SchillerNaumann1933{}, o); });
}
using Section = KerfSection<wear::FinnieBitter, ParabolicProfile, LinearSpeedLoss>;
template <class F>
std::function<void()> grid(F set) {
  return with_bad(kerf_grid{}, set, [](const kerf_grid& g) { (void)Section(wear::FinnieBitter{}, {}, LinearSpeedLoss(1e3), g); });
}
template <class F>
std::function<void()> pass(F set) {
  return with_bad(kerf_pass{}, set, [](const kerf_pass& p) {
    Section s(wear::FinnieBitter{}, {}, LinearSpeedLoss(1e3), kerf_grid{});
    (void)s.cut(p);
  });
}
template <class F>
std::function<void()> sheet(F set) {
  return with_bad(kerf_water_inputs{}, set, [](const kerf_water_inputs& w) { (void)KerfWaterSheet(w); });
}
dem::recorded_exits two_exits() {
  dem::recorded_exits e;
  e.grains.push_back({0.0, 1e-4, 0.0, vec3(0, 0, 600), 1.8e-4});
  e.grains.push_back({0.0, -1e-4, 2e-4, vec3(1, 0, 600), 1.8e-4});
  return e;
}
template <class F>
std::function<void()> exits(F set) {
  return with_bad(two_exits(), set, [](const dem::recorded_exits& e) { (void)NozzleJet(e, 3e-3); });
}
auto no_flux = [](double, double) { return 0.0; };
template <class F>
std::function<void()> process(F set) {
  return with_bad(cases::kerf_process{}, set, [](const cases::kerf_process& p) { (void)cases::tube_inputs_of(p); });
}
}  // namespace

TEST_CASE("models: every validated parameter refuses a bad value with a message naming it and its value and range") {
  const std::vector<bad_input> table{
      // the water of the jet-speed formulas (jet_speed.hpp)
      {"water.rho0_kg_m3", "0", "finite and > 0", water_of([](water& w) { w.rho0_kg_m3 = 0; })},
      {"water.c0_m_s", "-1500", "finite and > 0", water_of([](water& w) { w.c0_m_s = -1500; })},
      {"water.tait_exponent", "1", "finite and > 1", water_of([](water& w) { w.tait_exponent = 1; })},
      // the jet speed and the orifice mass flow (jet_speed.hpp)
      {"pressure_Pa", "-5e+06", "finite and >= 0", [] { (void)bernoulli_speed_m_s(-5e6); }},
      {"Cv (velocity coefficient)", "1.5", "[0, 1]", [] { (void)bernoulli_speed_m_s(1e8, {}, 1.5); }},
      {"pressure_Pa", "nan", "finite and >= 0", [] { (void)compressible_speed_m_s(nan_); }},
      {"Cv (velocity coefficient)", "-0.5", "[0, 1]", [] { (void)compressible_speed_m_s(1e8, {}, -0.5); }},
      {"orifice_diameter_m", "0", "finite and > 0", [] { (void)orifice_mass_flow_kg_s(1e8, 0, 0.7); }},
      {"Cd (discharge coefficient)", "1.25", "[0, 1]", [] { (void)orifice_mass_flow_kg_s(1e8, 3.3e-4, 1.25); }},
      // the focusing-tube ODE (grain_acceleration.hpp)
      {"tube_length_m", "0", "finite and > 0", tube([](tube_flow_inputs& in) { in.tube_length_m = 0; })},
      {"tube_diameter_m", "-0.001", "finite and > 0", tube([](tube_flow_inputs& in) { in.tube_diameter_m = -1e-3; })},
      {"water_speed_m_s", "inf", "finite and > 0", tube([](tube_flow_inputs& in) { in.water_speed_m_s = inf_; })},
      {"water_mass_flow_kg_s", "0", "finite and > 0", tube([](tube_flow_inputs& in) { in.water_mass_flow_kg_s = 0; })},
      {"grain_diameter_m", "-0.00018", "finite and > 0", tube([](tube_flow_inputs& in) { in.grain_diameter_m = -1.8e-4; })},
      {"grain_diameter_m", "0.75", "(0, tube_diameter_m = 0.5)", tube([](tube_flow_inputs& in) {
         in.tube_diameter_m = 0.5;
         in.grain_diameter_m = 0.75;
       })},
      {"grain_density_kg_m3", "0", "finite and > 0", tube([](tube_flow_inputs& in) { in.grain_density_kg_m3 = 0; })},
      {"abrasive_mass_flow_kg_s", "-0.003", "finite and >= 0", tube([](tube_flow_inputs& in) { in.abrasive_mass_flow_kg_s = -0.003; })},
      {"initial_grain_speed_m_s", "700", "(0, water_speed_m_s = 600]", tube([](tube_flow_inputs& in) { in.initial_grain_speed_m_s = 700; })},
      {"water_density_kg_m3", "nan", "finite and > 0", tube([](tube_flow_inputs& in) { in.water_density_kg_m3 = nan_; })},
      {"water_viscosity_Pa_s", "0", "finite and > 0", tube([](tube_flow_inputs& in) { in.water_viscosity_Pa_s = 0; })},
      {"profile_points", "1", ">= 2", tube_options([](tube_flow_options& o) { o.profile_points = 1; })},
      {"abs_tol", "0", "finite and > 0", tube_options([](tube_flow_options& o) { o.abs_tol = 0; })},
      {"rel_tol", "-1e-10", "finite and > 0", tube_options([](tube_flow_options& o) { o.rel_tol = -1e-10; })},
      // the jet structure (jet_structure.hpp)
      {"exit_diameter_m", "0", "finite and > 0", [] { (void)yanaida_radius_m(0, 0.03, 3e-3); }},
      {"spreading_coefficient", "-0.03", "finite and >= 0", [] { (void)yanaida_radius_m(1e-3, -0.03, 3e-3); }},
      {"standoff_m", "-0.003", "finite and >= 0", [] { (void)yanaida_radius_m(1e-3, 0.03, -3e-3); }},
      {"density_kg_m3", "-1000", "finite and > 0", [] { (void)momber_impact_force_N(-1000, 1e-3, 600); }},
      {"jet_diameter_m", "inf", "finite and > 0", [] { (void)momber_impact_force_N(1000, inf_, 600); }},
      {"speed_m_s", "-600", "finite and >= 0", [] { (void)momber_impact_force_N(1000, 1e-3, -600); }},
      // the kerf section's grain diameter (kerf.hpp)
      {"grain_diameter_m", "0", "finite and > 0",
       [] { (void)KerfSection<wear::Finnie1960>(wear::Finnie1960(6e9), {}, LinearSpeedLoss(1e3), kerf_grid{}, 0); }},
      // the speed losses, the grid and the pass of the kerf height field (kerf.hpp)
      {"beta_per_s", "0", "finite and > 0", [] { (void)LinearSpeedLoss(0); }},
      {"length_m", "-0.001", "finite and > 0", [] { (void)ExponentialSpeedLoss(-1e-3); }},
      {"half_width_m", "0", "finite and > 0", grid([](kerf_grid& g) { g.half_width_m = 0; })},
      {"cell_m", "nan", "finite and > 0", grid([](kerf_grid& g) { g.cell_m = nan_; })},
      {"half_width_m / cell_m", "2", "[4, 1e6]", grid([](kerf_grid& g) {
         g.half_width_m = 1e-3;
         g.cell_m = 0.5e-3;
       })},
      {"cfl", "2", "[0.001, 1]", grid([](kerf_grid& g) { g.cfl = 2; })},
      {"depth_step", "0", "[0.001, 1]", grid([](kerf_grid& g) { g.depth_step = 0; })},
      {"edge_depth_m", "-1e-05", "finite and > 0", grid([](kerf_grid& g) { g.edge_depth_m = -1e-5; })},
      {"grain_speed_m_s", "0", "finite and > 0", pass([](kerf_pass& p) { p.grain_speed_m_s = 0; })},
      {"abrasive_mass_flow_kg_s", "-0.003", "finite and >= 0", pass([](kerf_pass& p) { p.abrasive_mass_flow_kg_s = -0.003; })},
      {"traverse_speed_m_s", "0", "finite and > 0", pass([](kerf_pass& p) { p.traverse_speed_m_s = 0; })},
      {"jet_radius_m", "inf", "finite and > 0", pass([](kerf_pass& p) { p.jet_radius_m = inf_; })},
      {"grain speed v0", "-500", "finite and > 0", [] {
         Section s(wear::FinnieBitter{}, {}, LinearSpeedLoss(1e3), kerf_grid{});
         (void)s.advance(no_flux, -500, 0, 1);
       }},
      {"tau1 - tau0", "-1", "> 0", [] {
         Section s(wear::FinnieBitter{}, {}, LinearSpeedLoss(1e3), kerf_grid{});
         (void)s.advance(no_flux, 500, 1, 0);
       }},
      // the kerf process and the calibration (cases/kerf_case.hpp)
      {"pressure_Pa", "2e+09", "[1e+06, 1e+09]", process([](cases::kerf_process& p) { p.pressure_Pa = 2e9; })},
      {"standoff_m", "-0.003", "finite and >= 0", process([](cases::kerf_process& p) { p.standoff_m = -3e-3; })},
      {"traverse_speed_m_s", "0", "finite and > 0", process([](cases::kerf_process& p) { p.traverse_speed_m_s = 0; })},
      {"abrasive_mass_flow_kg_s", "0", "finite and > 0", process([](cases::kerf_process& p) { p.abrasive_mass_flow_kg_s = 0; })},
      {"orifice_diameter_m", "nan", "finite and > 0", process([](cases::kerf_process& p) { p.orifice_diameter_m = nan_; })},
      {"kerf_wall_roughness_Ra_m", "-1e-06", "finite and >= 0", process([](cases::kerf_process& p) { p.kerf_wall_roughness_Ra_m = -1e-6; })},
      {"standoff_m", "0.2", "[0, 0.1]", process([](cases::kerf_process& p) { p.standoff_m = 0.2; })},
      {"traverse_speed_m_s", "-0.001", "finite and > 0", process([](cases::kerf_process& p) { p.traverse_speed_m_s = -1e-3; })},
      {"target_depth_m", "0", "finite and > 0", [] { (void)cases::calibrate_erosion_flow_stress_Pa(cases::kerf_process{}, 0); }},
      {"rel_tol", "0", "[1e-12, 0.1]", [] { (void)cases::calibrate_erosion_flow_stress_Pa(cases::kerf_process{}, 0.01, 0); }},
      {"water_speed_m_s", "0", "finite and > 0", sheet([](kerf_water_inputs& w) { w.water_speed_m_s = 0; })},
      {"grain_speed_m_s", "nan", "finite and > 0", sheet([](kerf_water_inputs& w) { w.grain_speed_m_s = nan_; })},
      {"water_mass_flow_kg_s", "-1", "finite and > 0", sheet([](kerf_water_inputs& w) { w.water_mass_flow_kg_s = -1; })},
      {"abrasive_mass_flow_kg_s", "-1", "finite and >= 0", sheet([](kerf_water_inputs& w) { w.abrasive_mass_flow_kg_s = -1; })},
      {"sheet_width_m", "0", "finite and > 0", sheet([](kerf_water_inputs& w) { w.sheet_width_m = 0; })},
      {"wall_roughness_Ra_m", "inf", "finite and >= 0", sheet([](kerf_water_inputs& w) { w.wall_roughness_Ra_m = inf_; })},
      {"grain_diameter_m", "0", "finite and > 0", sheet([](kerf_water_inputs& w) { w.grain_diameter_m = 0; })},
      {"grain_density_kg_m3", "0", "finite and > 0", sheet([](kerf_water_inputs& w) { w.grain_density_kg_m3 = 0; })},
      {"water_density_kg_m3", "0", "finite and > 0", sheet([](kerf_water_inputs& w) { w.water_density_kg_m3 = 0; })},
      {"water_viscosity_Pa_s", "0", "finite and > 0", sheet([](kerf_water_inputs& w) { w.water_viscosity_Pa_s = 0; })},
      {"max_depth_m", "0", "finite and > 0", [] { (void)KerfWaterSheet(kerf_water_inputs{}, coupling::SchillerNaumann1933{}, 0.0); }},
      {"step_m", "-1", "finite and > 0", [] { (void)KerfWaterSheet(kerf_water_inputs{}, coupling::SchillerNaumann1933{}, 0.1, -1.0); }},
      {"max_depth_m / step_m", "1e+08", "<= 1e7", [] { (void)KerfWaterSheet(kerf_water_inputs{}, coupling::SchillerNaumann1933{}, 1.0, 1e-8); }},
      {"reynolds", "0", "finite and > 0", [] { (void)haaland_darcy_friction(0, 0.01); }},
      {"relative_roughness", "-1", "finite and >= 0", [] { (void)haaland_darcy_friction(1e5, -1); }},
      {"Ra_m", "-1", "finite and >= 0", [] { (void)sand_grain_roughness_m(-1); }},
      {"front_depth_m.size()", "1", "behind_jet_m.size() = 2", [] { (void)jet_lag_deg({0, 1}, {0}); }},
      {"recorded exits: grains", "0", ">= 2 recorded exits", [] { (void)NozzleJet(dem::recorded_exits{}, 3e-3); }},
      {"recorded exits: grain 1 position velocity or diameter", "nan", "finite", exits([](dem::recorded_exits& e) { e.grains[1].offset_x_m = nan_; })},
      {"recorded exits: grain 0 axial velocity vz_m_s", "-600", "> 0", exits([](dem::recorded_exits& e) { e.grains[0].velocity_m_s.z() = -600; })},
      {"recorded exits: grain 1 diameter_m", "0", "> 0", exits([](dem::recorded_exits& e) { e.grains[1].diameter_m = 0; })},
      {"recorded exits: spread of the landing points (m)", "0", "> 0 (grains at distinct points)",
       exits([](dem::recorded_exits& e) { e.grains[1] = e.grains[0]; })},
      {"standoff_m", "-0.001", "finite and >= 0", [] { (void)NozzleJet(two_exits(), -1e-3); }},
      {"density_kg_m3", "0", "finite and > 0", [] { (void)NozzleJet(two_exits(), 3e-3, 0); }},
      {"bandwidth_m", "-1", "finite and >= 0", [] { (void)NozzleJet(two_exits(), 3e-3, 4100, -1); }},
      {"points", "8", "[16, 100000]", [] { (void)NozzleJet(two_exits(), 3e-3, 4100, 0, 8); }},
      // kerf_process fields validated downstream
      {"Cv (velocity coefficient)", "1.25", "[0, 1]", process([](cases::kerf_process& p) { p.velocity_coefficient = 1.25; })},
      {"grain_diameter_m", "0.002", "(0, tube_diameter_m = 0.00102)",
       with_bad(cases::kerf_process{}, [](cases::kerf_process& p) { p.grain_diameter_m = 2e-3; }, [](const cases::kerf_process& p) { (void)cases::run_kerf_case(p); })},
  };
  awj::test::check_bad_inputs(table);
}
