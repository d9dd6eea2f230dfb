// FEM scene tests: Taylor bar (validation), non-reflecting boundary, erosion bookkeeping, sphere
// contact.
#include <doctest/doctest.h>

#include <awj/fem.hpp>
#include <awj/cases/taylor_bar.hpp>
#include <cmath>

#include "../approx.hpp"

using namespace awj;
using namespace awj::fem;
using namespace awj::cases;
using namespace awj::eos;

TEST_SUITE("validation") {
  // suite "validation slow": the label matches both -L validation and -LE slow
  TEST_CASE("fem: Taylor bar 4340 at 208 m/s: final length within 2 % and foot diameter within 5 % of the measurement" *
            doctest::test_suite("validation slow")) {
    // docs/reference-data.md: L0 25.4 mm, D0 7.62 mm, 208 m/s on a rigid anvil: L/L0 = 0.885, foot
    // 11.1 mm (Johnson & Cook 1983). Quarter bar (exact symmetry of the axisymmetric problem),
    // frictionless rigid wall, Johnson-Cook 4340 with adiabatic heating, linear bulk response.
    // Mesh: the default taylor_bar_case (6 x 6 inner square + 5 radial outer layers per quarter
    // section, 60 axial layers graded 2:1 toward the impact end: 5760 hexahedra, smallest
    // element 0.29 mm axially, 0.35 mm across). Tolerances: the measurement
    // scatter of Taylor tests is a few percent.
    taylor_bar_case c;
    const auto r = run_taylor_bar(c);
    MESSAGE("L/L0 = " << r.final_length_ratio << " (measured 0.885), foot " << r.foot_diameter_m * 1e3
                      << " mm (measured 11.1), " << r.elements << " elements, " << r.steps << " steps, t = " << r.time_s * 1e6
                      << " us, hourglass/internal " << r.hourglass_to_internal);
    CHECK(std::abs(r.final_length_ratio / 0.885 - 1) < 0.02);
    CHECK(std::abs(r.foot_diameter_m / 11.1e-3 - 1) < 0.05);
    CHECK(r.hourglass_to_internal < 0.1);
  }
}

namespace {
constexpr real E = 210e9, nu = 0.30, rho0 = 7850;
using ElasticSolver = Solver<LinearElastic, LinearBulk, FlanaganBelytschkoViscous1981>;

// Largest |v_x| at the bar's centre station after the incident pulse has passed it and any
// reflection from the far end had time to come back, relative to the pulse amplitude.
real reflected_fraction(bool non_reflecting) {
  const real L = 0.1, side = 2e-3, v0 = 1.0, T = 5e-6;
  auto mesh = box_mesh(vec3::Zero(), vec3(L, side, side), {100, 2, 2});
  ElasticSolver s(std::move(mesh), LinearElastic(E, nu), LinearBulk::from_E_nu(rho0, E, nu));
  // uniaxial strain (lateral symmetry) makes a plane P wave, for which Lysmer-Kuhlemeyer is exact
  s.symmetry_plane(1, 0.0);
  s.symmetry_plane(1, side);
  s.symmetry_plane(2, 0.0);
  s.symmetry_plane(2, side);
  if (non_reflecting) {
    const index_t nf = s.non_reflecting_faces([&](const vec3& c, const vec3& n) { return c.x() > L - 1e-9 && n.x() > 0.9; });
    REQUIRE(nf == 4);
  }
  auto end0 = s.nodes_where([](const vec3& p) { return p.x() < 1e-12; });
  auto mid = s.nodes_where([&](const vec3& p) { return std::abs(p.x() - 0.5 * L) < 1e-9; });
  const real cp = 6001.0;
  const real t_pass = 0.5 * L / cp + T + 1e-6;  // incident pulse gone from the centre
  real after = 0;
  while (s.time_s() < 1.5 * L / cp + T) {  // the reflection would be back at the centre by then
    const real t = s.time_s();
    const real v = t < T ? v0 * std::pow(std::sin(units::pi * t / T), 2) : 0.0;
    s.prescribe_velocity(end0, dof_x, vec3(v, 0, 0));
    s.step();
    if (s.time_s() > t_pass) {
      real vm = 0;
      for (index_t i : mid) vm += s.velocities()[i].x();
      after = std::max(after, std::abs(vm / real(mid.size())));
    }
  }
  return after / v0;
}
}  // namespace

TEST_CASE("fem: a Lysmer-Kuhlemeyer face absorbs a plane P wave that a free end reflects" * doctest::test_suite("validation")) {
  // Free end: the pulse comes back whole (velocity doubled at the end, ~ v0 at the centre).
  // Viscous end: the dashpot rho c_p matches the impedance of a plane P wave exactly; what is
  // left is the discrete mismatch. On the lumped-mass chain (nodal mass m = rho A h, spring
  // E A / h, the end node's half mass and the dashpot C = rho c_p A) a harmonic wave of wavenumber
  // k satisfies at the end K sin(kh) (a - b) = w C (a + b) with w h / c_p = 2 sin(kh / 2), so the
  // reflected/incident amplitude is b / a = -tan^2(kh / 4) ~ (kh)^2 / 16. The sin^2 pulse of
  // T = 5 us spans c_p T = 30 elements; its spectrum's main lobe ends at 2 / T, wavelength 15
  // elements, kh = 2 pi / 15, where tan^2(kh / 4) = 1.1 %; below it the gain is smaller (0.27 % at
  // 1 / T). Bound 1.5 %: that edge with room for the explicit step (the dashpot's half-step
  // velocity, an error of order (w dt)^2 at a Courant number below 1).
  const real free_end = reflected_fraction(false);
  const real absorbing = reflected_fraction(true);
  MESSAGE("reflected amplitude: free end " << free_end << ", non-reflecting end " << absorbing);
  CHECK(free_end > 0.9);
  CHECK(absorbing < 0.015);
}

TEST_CASE("fem: erosion deletes failed elements and books their volume - mass and energy - mass and momentum stay exact" * doctest::test_suite("validation")) {
  // A free 4 x 1 x 1 mm C45 bar whose ends fly apart at 600 m/s (kinetic energy 3e8 J/m3, about
  // the plastic work of a strain of 0.3): it stretches plastically and its elements fail
  // (Johnson-Cook damage, 1045 constants, plus an erosion cap at plastic strain 0.3). No
  // external force acts, so the total momentum must stay zero to round-off and the nodal mass
  // is untouched; the booked mass must be rho0 times the booked reference volume.
  JohnsonCook1983::parameters p;
  p.E_Pa = E;
  p.poisson = nu;
  p.A_Pa = 553.1e6;
  p.B_Pa = 600.8e6;
  p.n = 0.234;
  p.C = 0.0134;
  p.m = 1.0;
  p.melt_K = 1733;
  p.specific_heat_J_kgK = 486;
  solver_options opt;
  opt.erosion_plastic_strain = 0.3;
  auto mesh = box_mesh(vec3::Zero(), vec3(4e-3, 1e-3, 1e-3), {16, 4, 4});
  Solver<JohnsonCook1983, MieGruneisen, FlanaganBelytschkoViscous1981, JohnsonCookDamage1985> s(
      std::move(mesh), JohnsonCook1983(p), MieGruneisen(rho0, 4569, 1.49, 2.17), FlanaganBelytschkoViscous1981(0.1),
      JohnsonCookDamage1985(JohnsonCookDamage1985::steel_1045()), opt);
  for (index_t i = 0; i < s.node_count(); ++i) s.set_velocity({i}, vec3(600.0 * (s.reference_positions()[i].x() / 2e-3 - 1.0), 0, 0));
  const real m0 = s.total_mass_kg();
  real pscale = 0;
  for (index_t i = 0; i < s.node_count(); ++i) pscale += s.nodal_masses()[i] * std::abs(s.velocities()[i].x());
  for (int k = 0; k < 3000 && s.eroded().elements == 0; ++k) s.step();
  for (int k = 0; k < 200; ++k) s.step();
  const auto& er = s.eroded();
  MESSAGE("eroded " << er.elements << " elements, " << er.volume_m3 << " m3, " << er.mass_kg << " kg, KE " << er.kinetic_energy_J
                    << " J, IE " << er.internal_energy_J << " J at t = " << s.time_s());
  REQUIRE(er.elements > 0);
  index_t dead = 0;
  real dead_volume = 0;
  for (index_t e = 0; e < s.element_count(); ++e)
    if (!s.alive(e)) {
      ++dead;
      dead_volume += s.reference_volume_m3(e);
    }
  CHECK(dead == er.elements);
  CHECK(er.volume_m3 == awj::test::rel(dead_volume).epsilon(1e-12));
  CHECK(er.mass_kg == awj::test::rel(rho0 * dead_volume).epsilon(1e-12));
  CHECK(er.kinetic_energy_J > 0);
  CHECK(er.internal_energy_J > 0);
  CHECK(s.total_mass_kg() == awj::test::rel(m0).epsilon(1e-14));
  CHECK(s.momentum_kg_m_s().norm() < 1e-10 * pscale);
  // a plastic run with erosion closes the energy balance (kinetic + internal + hourglass + what
  // erosion removed, no external work) within the solver's default 5 % (it would have thrown)
  MESSAGE("energy-balance error " << s.energy_balance_error_J() / s.energy_balance_scale_J() << " of " << s.energy_balance_scale_J() << " J");
  CHECK(std::abs(s.energy_balance_error_J()) < 0.05 * s.energy_balance_scale_J());
  // deleted elements are gone from the surface
  std::vector<std::array<index_t, 3>> tris;
  std::vector<index_t> owner;
  s.surface_triangles(tris, owner);
  for (index_t e : owner) CHECK(s.alive(e));
}

TEST_CASE("fem: a rigid sphere bouncing on a free block conserves momentum and is recorded as one impact" * doctest::test_suite("validation")) {
  // Penalty contact acts equal and opposite on the sphere and the block nodes, so the total
  // momentum is exact to round-off. Elastic block, 20 m/s: the sphere rebounds (upward velocity
  // after the impact) and one impact record with its start, end and peak force exists.
  // The Hertz contact radius here (~25 um) is below the 75 um elements, so the load sits on one
  // or two nodes and feeds the one-point elements' hourglass modes: the stiffness form is used
  // (the viscous form would absorb half the impact energy) and the hourglass check is relaxed,
  // because this cheap test is about the momentum balance, not about resolving the contact.
  solver_options opt;
  opt.hourglass_energy_limit = 10.0;
  auto mesh = box_mesh(vec3(-0.3e-3, -0.3e-3, -0.3e-3), vec3(0.6e-3, 0.6e-3, 0.3e-3), {8, 8, 4});
  Solver<LinearElastic, LinearBulk, FlanaganBelytschkoStiffness1981> s(std::move(mesh), LinearElastic(E, nu),
                                                                     LinearBulk::from_E_nu(rho0, E, nu),
                                                                     FlanaganBelytschkoStiffness1981(0.05), NoDamage{}, opt);
  rigid_sphere g;
  g.radius_m = 0.2e-3;
  g.mass_kg = 4100 * 4.0 / 3.0 * units::pi * std::pow(g.radius_m, 3);
  g.position_m = vec3(0, 0, g.radius_m + 1e-6);
  g.velocity_m_s = vec3(0, 0, -20.0);
  s.add_sphere(g);
  const vec3 p0 = g.mass_kg * g.velocity_m_s;
  for (int k = 0; k < 4000; ++k) {
    s.step();
    if (!s.impacts().empty() && !s.impacts()[0].active) break;
  }
  const vec3 p = s.momentum_kg_m_s() + s.spheres()[0].mass_kg * s.spheres()[0].velocity_m_s;
  CHECK((p - p0).norm() < 1e-9 * p0.norm());
  REQUIRE(s.impacts().size() == 1);
  const auto& r = s.impacts()[0];
  MESSAGE("contact " << (r.end_s - r.start_s) * 1e6 << " us, peak force " << r.max_force_N << " N, rebound "
                     << r.rebound_velocity_m_s.z() << " m/s");
  CHECK(!r.active);
  CHECK(r.rebound_velocity_m_s.z() > 0);
  CHECK(r.max_force_N > 0);
  // the work of the contact on the block is booked: balance within the default 5 % of it
  MESSAGE("contact work " << s.external_work_J() << " J, energy-balance error " << s.energy_balance_error_J() << " J");
  CHECK(s.external_work_J() > 0);
  CHECK(std::abs(s.energy_balance_error_J()) < 0.05 * s.energy_balance_scale_J());
}

TEST_CASE("fem: an elastic bar striking a rigid wall reverses its momentum over 2 L / c - converging at first order" * doctest::test_suite("validation")) {
  // One-dimensional impact (uniaxial strain: lateral symmetry planes, so the wave is a plane P
  // wave at c = sqrt((lambda + 2 mu) / rho) = 6001 m/s): a bar of length L touching a rigid wall
  // at x = 0 and moving onto it at v0. By the elementary wave solution the wall pushes with
  // rho c v0 A for exactly 2 L / c, so the bar's momentum rises linearly from -m v0, crosses zero
  // at L / c, and the bar leaves at +v0, stress-free (Johnson 1985, sec. 1.2; Graff 1975,
  // sec. 2.4). Bulk viscosity off (it takes part of a sharp front's energy by design). The
  // lumped-mass chain spreads the front over about one element, so the zero crossing and the
  // rebound momentum err by O(h / L): first order. Asserted: with 40 and 80 elements, the
  // rebound never above m v0 (energy), the errors within 2.5 % at 80 elements (twice one element
  // over the bar, 1.25 %), and the rebound deficit halving with h (ratio within [0.35, 0.65]:
  // orders 0.6-1.5). A small scene (a few hundred steps of at most 80 elements): the sanitizer
  // build runs the rigid wall's code path with it.
  const real L = 0.01, side = 0.5e-3, v0 = 1.0, cp = 6001.0;
  struct result {
    real t_zero, rebound;
  };
  auto run = [&](index_t n) {
    solver_options o;
    o.q_linear = 0, o.q_quadratic = 0;
    ElasticSolver s(box_mesh(vec3::Zero(), vec3(L, side, side), {n, 1, 1}), LinearElastic(E, nu), LinearBulk::from_E_nu(rho0, E, nu),
                    FlanaganBelytschkoViscous1981{}, NoDamage{}, o);
    s.symmetry_plane(1, 0.0);
    s.symmetry_plane(1, side);
    s.symmetry_plane(2, 0.0);
    s.symmetry_plane(2, side);
    s.rigid_wall(0, 0.0, +1);
    s.set_velocity(vec3(-v0, 0, 0));
    real m = 0;
    for (real mi : s.nodal_masses()) m += mi;
    auto momentum = [&] {
      real p = 0;
      for (std::size_t i = 0; i < s.velocities().size(); ++i) p += s.nodal_masses()[i] * s.velocities()[i].x();
      return p;
    };
    real t_zero = -1, p_prev = momentum(), t_prev = 0;
    while (s.time_s() < 4 * L / cp) {  // contact over by 2 L / c plus the front's spread
      s.step();
      const real p = momentum();
      if (t_zero < 0 && p_prev < 0 && p >= 0) t_zero = t_prev + (s.time_s() - t_prev) * (-p_prev) / (p - p_prev);
      p_prev = p, t_prev = s.time_s();
    }
    return result{t_zero * cp / L, momentum() / (m * v0)};
  };
  const auto a = run(40), b = run(80);
  MESSAGE("zero crossing at " << a.t_zero << " / " << b.t_zero << " L/c, rebound " << a.rebound << " / " << b.rebound << " m v0 (40 / 80 elements)");
  REQUIRE(a.t_zero > 0);
  REQUIRE(b.t_zero > 0);
  CHECK(a.rebound <= 1);
  CHECK(b.rebound <= 1);
  CHECK(std::abs(b.t_zero - 1) < 0.025);
  CHECK(1 - b.rebound < 0.025);
  const real ratio = (1 - b.rebound) / (1 - a.rebound);
  CHECK(ratio > 0.35);
  CHECK(ratio < 0.65);
}
