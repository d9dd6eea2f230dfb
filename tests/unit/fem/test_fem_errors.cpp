// FEM bad input: every user-reachable validated parameter of the solver options, the solver's
// set-up calls, the materials, equations of state, damage, hourglass controls, meshers and the
// Taylor-bar and plate-stream scenes, each given one bad value (all else valid). Each must raise
// awj::invalid_argument whose message names the parameter, the value and the valid range.
#include <doctest/doctest.h>

#include "../bad_input.hpp"

#include <awj/fem.hpp>
#include <awj/cases/plate_stream.hpp>
#include <awj/cases/taylor_bar.hpp>
#include <functional>
#include <string>
#include <vector>

using namespace awj;
using namespace awj::fem;
using namespace awj::cases;
using namespace awj::eos;

namespace {
constexpr real E = 210e9, nu = 0.3, rho0 = 7850;
using Elastic = Solver<LinearElastic, LinearBulk, FlanaganBelytschkoViscous1981>;
hex_mesh cube() { return box_mesh(vec3::Zero(), vec3(1e-3, 1e-3, 1e-3), {1, 1, 1}); }
Elastic solver_with(solver_options o) {
  return Elastic(cube(), LinearElastic(E, nu), LinearBulk::from_E_nu(rho0, E, nu), FlanaganBelytschkoViscous1981(0.1), NoDamage{}, o);
}
Elastic solver() { return solver_with({}); }
using awj::test::with_bad;
template <class F>
std::function<void()> options(F set) {
  return with_bad(solver_options{}, set, [](const solver_options& o) { (void)solver_with(o); });
}
template <class F>
std::function<void()> jc(F set) {
  return with_bad(JohnsonCook1983::parameters{}, set, [](const auto& p) { (void)JohnsonCook1983(p); });
}
template <class F>
std::function<void()> jc_damage(F set) {
  return with_bad(JohnsonCookDamage1985::steel_4340(), set, [](const auto& p) { (void)JohnsonCookDamage1985(p); });
}
template <class F>
std::function<void()> taylor(F set) {
  return with_bad(taylor_bar_case{}, set, [](const taylor_bar_case& c) { (void)run_taylor_bar(c); });
}
template <class F>
std::function<void()> plate(F set) {
  return with_bad(plate_stream_case{}, set, [](const plate_stream_case& c) { (void)run_plate_stream(c); });
}
using awj::test::bad_input;
}  // namespace

TEST_CASE("fem: every validated parameter rejects a bad value with a message naming it, the value and the valid range") {
  const std::vector<vec3> nodes8 = cube().nodes;
  auto mirrored = cube().elements;
  std::swap(mirrored[0][1], mirrored[0][3]);
  std::swap(mirrored[0][5], mirrored[0][7]);
  auto out_of_range = cube().elements;
  out_of_range[0][6] = 8;
  const std::vector<bad_input> table{
      // solver_options (solver.hpp)
      {"safety", "0", "[0.001, 1]", options([](solver_options& o) { o.safety = 0; })},
      {"q_quadratic", "-1", "finite and >= 0", options([](solver_options& o) { o.q_quadratic = -1; })},
      {"q_linear", "-0.5", "finite and >= 0", options([](solver_options& o) { o.q_linear = -0.5; })},
      {"hourglass_energy_limit", "0", "finite and > 0", options([](solver_options& o) { o.hourglass_energy_limit = 0; })},
      {"hourglass_check_floor", "1.5", "[0, 1]", options([](solver_options& o) { o.hourglass_check_floor = 1.5; })},
      {"hourglass_kinetic_limit", "-0.1", "finite and > 0", options([](solver_options& o) { o.hourglass_kinetic_limit = -0.1; })},
      {"energy_balance_limit", "-0.05", "finite and > 0", options([](solver_options& o) { o.energy_balance_limit = -0.05; })},
      {"penalty_scale", "-2", "finite and > 0", options([](solver_options& o) { o.penalty_scale = -2; })},
      {"erosion_plastic_strain", "-0.5", "> 0", options([](solver_options& o) { o.erosion_plastic_strain = -0.5; })},
      // the solver's set-up and stepping calls
      {"symmetry axis", "3", "0, 1 or 2", [] { solver().symmetry_plane(3, 0.0); }},
      {"wall axis", "-1", "0, 1 or 2", [] { solver().rigid_wall(-1, 0.0, 1); }},
      {"wall side", "0", "+1 or -1", [] { solver().rigid_wall(2, 0.0, 0); }},
      {"node index", "99", "[0, 7]", [] { solver().fix({99}, dof_all); }},
      {"node index", "-1", "[0, 7]", [] { solver().set_velocity({-1}, vec3::Zero()); }},
      {"node index", "8", "[0, 7]", [] { solver().prescribe_velocity({8}, dof_x, vec3::Zero()); }},
      {"node index", "12", "[0, 7]", [] { solver().set_external_force(12, vec3::Zero()); }},
      {"sphere radius_m", "-0.001", "finite and > 0", [] { solver().add_sphere(rigid_sphere{vec3::Zero(), vec3::Zero(), -1e-3, 1e-8}); }},
      {"sphere mass_kg", "0", "finite and > 0", [] { solver().add_sphere(rigid_sphere{vec3::Zero(), vec3::Zero(), 1e-4, 0.0}); }},
      {"dt_s", "-1", "finite and > 0", [] { solver().step(-1.0); }},
      // hourglass controls (hourglass.hpp)
      {"hourglass kappa", "1.5", "[0, 1]", [] { (void)FlanaganBelytschkoViscous1981(1.5); }},
      {"hourglass kappa", "-0.1", "[0, 1]", [] { (void)FlanaganBelytschkoStiffness1981(-0.1); }},
      // constitutive models (material.hpp)
      {"E_Pa", "-1", "finite and > 0", [] { (void)LinearElastic(-1, nu); }},
      {"poisson", "0.6", "[0, 0.499]", [] { (void)LinearElastic(E, 0.6); }},
      {"E_Pa", "0", "finite and > 0", [] { (void)BilinearPlastic(0, nu, 500e6); }},
      {"poisson", "-0.1", "[0, 0.499]", [] { (void)BilinearPlastic(E, -0.1, 500e6); }},
      {"yield_Pa", "-5", "finite and > 0", [] { (void)BilinearPlastic(E, nu, -5); }},
      {"hardening_Pa", "-1", "finite and >= 0", [] { (void)BilinearPlastic(E, nu, 500e6, -1); }},
      {"E_Pa", "-2", "finite and > 0", jc([](JohnsonCook1983::parameters& p) { p.E_Pa = -2; })},
      {"poisson", "0.5", "[0, 0.499]", jc([](JohnsonCook1983::parameters& p) { p.poisson = 0.5; })},
      {"A_Pa", "0", "finite and > 0", jc([](JohnsonCook1983::parameters& p) { p.A_Pa = 0; })},
      {"B_Pa", "-1", "finite and >= 0", jc([](JohnsonCook1983::parameters& p) { p.B_Pa = -1; })},
      {"n", "1.5", "[0, 1]", jc([](JohnsonCook1983::parameters& p) { p.n = 1.5; })},
      {"C", "-0.1", "finite and >= 0", jc([](JohnsonCook1983::parameters& p) { p.C = -0.1; })},
      {"m", "0", "finite and > 0", jc([](JohnsonCook1983::parameters& p) { p.m = 0; })},
      {"reference_rate_1_s", "0", "finite and > 0", jc([](JohnsonCook1983::parameters& p) { p.reference_rate_1_s = 0; })},
      {"room_K", "-1", "finite and > 0", jc([](JohnsonCook1983::parameters& p) { p.room_K = -1; })},
      {"melt_K", "200", "> room_K = 293.15", jc([](JohnsonCook1983::parameters& p) { p.melt_K = 200; })},
      {"specific_heat_J_kgK", "0", "finite and > 0", jc([](JohnsonCook1983::parameters& p) { p.specific_heat_J_kgK = 0; })},
      {"taylor_quinney", "1.2", "[0, 1]", jc([](JohnsonCook1983::parameters& p) { p.taylor_quinney = 1.2; })},
      // equations of state
      {"LinearBulk rho0_kg_m3", "0", "finite and > 0", [] { (void)LinearBulk(0, 1e11); }},
      {"LinearBulk K_Pa", "-1", "finite and > 0", [] { (void)LinearBulk(rho0, -1); }},
      {"LinearBulk E_Pa", "-3", "finite and > 0", [] { (void)LinearBulk::from_E_nu(rho0, -3, nu); }},
      {"LinearBulk poisson", "0.7", "[0, 0.499]", [] { (void)LinearBulk::from_E_nu(rho0, E, 0.7); }},
      {"MieGruneisen rho0_kg_m3", "-1", "finite and > 0", [] { (void)MieGruneisen(-1, 4569, 1.49, 2.17); }},
      {"MieGruneisen c0_m_s", "0", "finite and > 0", [] { (void)MieGruneisen(rho0, 0, 1.49, 2.17); }},
      {"MieGruneisen s", "6", "[1, 5]", [] { (void)MieGruneisen(rho0, 4569, 6, 2.17); }},
      {"MieGruneisen gamma0", "-1", "[0, 5]", [] { (void)MieGruneisen(rho0, 4569, 1.49, -1); }},
      // damage
      {"D1", "nan", "finite", jc_damage([](JohnsonCookDamage1985::parameters& p) { p.D1 = std::nan(""); })},
      {"D2", "inf", "finite", jc_damage([](JohnsonCookDamage1985::parameters& p) { p.D2 = std::numeric_limits<real>::infinity(); })},
      {"D3", "-inf", "finite", jc_damage([](JohnsonCookDamage1985::parameters& p) { p.D3 = -std::numeric_limits<real>::infinity(); })},
      {"D4", "nan", "finite", jc_damage([](JohnsonCookDamage1985::parameters& p) { p.D4 = std::nan(""); })},
      {"D5", "inf", "finite", jc_damage([](JohnsonCookDamage1985::parameters& p) { p.D5 = std::numeric_limits<real>::infinity(); })},
      {"reference_rate_1_s", "-1", "finite and > 0", jc_damage([](JohnsonCookDamage1985::parameters& p) { p.reference_rate_1_s = -1; })},
      {"room_K", "0", "finite and > 0", jc_damage([](JohnsonCookDamage1985::parameters& p) { p.room_K = 0; })},
      {"melt_K", "100", "> room_K = 293.15", jc_damage([](JohnsonCookDamage1985::parameters& p) { p.melt_K = 100; })},
      // meshes (mesh.hpp)
      {"mesh nodes", "0 nodes", ">= 8 nodes", [&] { (void)hex_mesh({}, cube().elements); }},
      {"mesh elements", "0 elements", ">= 1 element", [&] { (void)hex_mesh(nodes8, {}); }},
      {"mesh element 0 node index", "8", "[0, 7]", [&] { (void)hex_mesh(nodes8, out_of_range); }},
      {"mesh element 0 corner Jacobian", "-1e-09", "> 0 (node order as in corner_sign)", [&] { (void)hex_mesh(nodes8, mirrored); }},
      {"box length_m", "-1", "finite and > 0", [] { (void)box_mesh(vec3::Zero(), vec3(1, -1, 1), {1, 1, 1}); }},
      {"box element count", "0", ">= 1", [] { (void)box_mesh(vec3::Zero(), vec3(1, 1, 1), {1, 0, 1}); }},
      {"grading ratio", "0.5", "[1, 1000]", [] { (void)graded_coordinates(1.0, 4, grading{0.5, grading::end::min}); }},
      {"box coordinates per axis", "1", ">= 2", [] { (void)box_mesh(vec3::Zero(), {std::vector<real>{0.0}, {0.0, 1.0}, {0.0, 1.0}}); }},
      {"box coordinate 2 on axis 1", "1", "> the previous one", [] { (void)box_mesh(vec3::Zero(), {std::vector<real>{0.0, 1.0}, {0.0, 1.0, 1.0}, {0.0, 1.0}}); }},
      {"progression total_m", "-1", "finite and > 0", [] { (void)geometric_ratio_for(-1, 0.1, 4); }},
      {"progression first_m", "0", "finite and > 0", [] { (void)geometric_ratio_for(1, 0, 4); }},
      {"progression element count", "0", ">= 1", [] { (void)geometric_ratio_for(1, 0.1, 0); }},
      {"progression first_m", "0.6", "<= total / n = 0.5 m (sizes must grow)", [] { (void)geometric_ratio_for(1, 0.6, 2); }},
      {"length_m", "-1", "finite and > 0", [] { (void)core_graded_coordinates(-1, 0.5, 2, 2); }},
      {"core_m", "2", "[1e-12, 1]", [] { (void)core_graded_coordinates(1, 2, 2, 2); }},
      {"core element count", "0", ">= 1", [] { (void)core_graded_coordinates(1, 0.5, 0, 2); }},
      {"outer element count", "-1", ">= 0", [] { (void)core_graded_coordinates(1, 0.5, 2, -1); }},
      {"core element size", "0.5", "<= (length - core) / (2 n_outer) = 0.125 m", [] { (void)core_graded_coordinates(1, 0.5, 1, 2); }},
      {"outer element count", "0", ">= 1 when the core is shorter than the axis", [] { (void)core_graded_coordinates(1, 0.5, 2, 0); }},
      {"radius_m", "0", "finite and > 0", [] { (void)quarter_cylinder_mesh(0, 1, 2, 2, 4); }},
      {"length_m", "-2", "finite and > 0", [] { (void)quarter_cylinder_mesh(1, -2, 2, 2, 4); }},
      {"n_r", "0", ">= 1", [] { (void)quarter_cylinder_mesh(1, 1, 0, 2, 4); }},
      {"n_o", "-1", ">= 1", [] { (void)quarter_cylinder_mesh(1, 1, 2, -1, 4); }},
      {"box element count", "0", ">= 1", [] { (void)quarter_cylinder_mesh(1, 1, 2, 2, 0); }},
      // scenes: the Taylor bar (taylor_bar.hpp) and the plate under a grain stream (plate_stream.hpp)
      {"length_m", "0", "finite and > 0", taylor([](taylor_bar_case& c) { c.length_m = 0; })},
      {"diameter_m", "-1", "finite and > 0", taylor([](taylor_bar_case& c) { c.diameter_m = -1; })},
      {"speed_m_s", "0", "finite and > 0", taylor([](taylor_bar_case& c) { c.speed_m_s = 0; })},
      {"density_kg_m3", "-7830", "finite and > 0", taylor([](taylor_bar_case& c) { c.density_kg_m3 = -7830; })},
      {"checkpoint_every", "-1", ">= 0 steps", taylor([](taylor_bar_case& c) { c.checkpoint_every = -1; })},
      {"stop_after_steps", "-5", ">= 0 steps", taylor([](taylor_bar_case& c) { c.stop_after_steps = -5; })},
      {"checkpoint_dir", "(empty)", "a folder, needed by checkpoint_every and stop_after_steps", taylor([](taylor_bar_case& c) { c.checkpoint_every = 10; })},
      {"width_m", "0", "finite and > 0", plate([](plate_stream_case& c) { c.width_m = 0; })},
      {"thickness_m", "-0.002", "finite and > 0", plate([](plate_stream_case& c) { c.thickness_m = -2e-3; })},
      {"footprint_diameter_m", "0.02", "[1e-06, 0.01]", plate([](plate_stream_case& c) { c.footprint_diameter_m = 0.02; })},
      {"core_width_m", "5e-04", "[0.00102, 0.01]", plate([](plate_stream_case& c) { c.core_width_m = 0.5e-3; })},
      {"core_element_m", "0", "finite and > 0", plate([](plate_stream_case& c) { c.core_element_m = 0; })},
      {"grain_diameter_m", "-1", "finite and > 0", plate([](plate_stream_case& c) { c.grain_diameter_m = -1; })},
      {"grain_density_kg_m3", "0", "finite and > 0", plate([](plate_stream_case& c) { c.grain_density_kg_m3 = 0; })},
      {"grain_speed_m_s", "-600", "finite and > 0", plate([](plate_stream_case& c) { c.grain_speed_m_s = -600; })},
      {"mass_flow_kg_s", "0", "finite and > 0", plate([](plate_stream_case& c) { c.mass_flow_kg_s = 0; })},
      {"end_time_s", "-1", "finite and > 0", plate([](plate_stream_case& c) { c.end_time_s = -1; })},
      {"water_speed_m_s", "-1", "finite and >= 0", plate([](plate_stream_case& c) { c.water_speed_m_s = -1; })},
      {"study_cell_m", "0", "finite and > 0", plate([](plate_stream_case& c) { c.study_cell_m = 0; })},
      {"nz", "0", ">= 1", plate([](plate_stream_case& c) { c.nz = 0; })},
      {"outer element count", "-1", ">= 0", plate([](plate_stream_case& c) { c.n_outer = -1; })},
      {"hourglass_energy_limit", "-1", "finite and > 0", plate([](plate_stream_case& c) { c.hourglass_limit = -1; })},
      {"hourglass_kinetic_limit", "0", "finite and > 0", plate([](plate_stream_case& c) { c.hourglass_kinetic_limit = 0; })},
  };
  awj::test::check_bad_inputs(table);
}
