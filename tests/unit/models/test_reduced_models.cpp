// Tests of the reduced models: grain-acceleration ODE, jet structure, erosion law, kerf height field.
#include <doctest/doctest.h>

#include <array>
#include <awj/cases/kerf_case.hpp>
#include <awj/core/units.hpp>
#include <awj/models.hpp>
#include <awj/wear.hpp>
#include <cmath>

#include "../approx.hpp"

using namespace awj;

namespace {
// Independent fixed-step classical RK4 of the same ODE in x (written out here, not Odeint):
// du/dx = F(v - u) / (m u), dv/dx = -R du/dx, F from the same drag law.
template <class D>
std::array<double, 2> rk4_tube(const models::tube_flow_inputs& in, D drag, int steps) {
  const double m = in.grain_density_kg_m3 * units::pi * std::pow(in.grain_diameter_m, 3) / 6.0;
  const double R = in.abrasive_mass_flow_kg_s / in.water_mass_flow_kg_s;
  const coupling::drag_state ds{in.water_density_kg_m3, in.water_viscosity_Pa_s, 1.0, in.grain_diameter_m};
  auto f = [&](double u, double v) { return drag.force_N(ds, vec3(v - u, 0, 0)).x() / (m * u); };
  double u = in.initial_grain_speed_m_s, v = in.water_speed_m_s;
  const double h = in.tube_length_m / steps;
  for (int i = 0; i < steps; ++i) {
    const double k1 = f(u, v);
    const double k2 = f(u + 0.5 * h * k1, v - 0.5 * h * R * k1);
    const double k3 = f(u + 0.5 * h * k2, v - 0.5 * h * R * k2);
    const double k4 = f(u + h * k3, v - h * R * k3);
    const double du = h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4);
    u += du;
    v -= R * du;
  }
  return {u, v};
}

models::tube_flow_inputs study_tube() {
  // Table 1 tube, water at 600 m/s (the study's orifice speed), 0.18 kg/min of mesh-80 garnet,
  // grains entering the tube at 164 m/s (the study's "part a" grains after the chamber wall).
  models::tube_flow_inputs in;
  in.water_speed_m_s = 600.0;
  in.water_mass_flow_kg_s = 998.2 * 600.0 * units::pi * std::pow(units::mm(0.33), 2) / 4.0;
  in.initial_grain_speed_m_s = 164.0;
  in.water_as_spray = false;  // the filled-bore continuum that Schiller-Naumann and Di Felice describe
  return in;
}
}  // namespace

TEST_CASE("models: grain ODE (Odeint dopri5) agrees with an independent fixed-step RK4" * doctest::test_suite("validation")) {
  const auto in = study_tube();
  for (int which = 0; which < 2; ++which) {
    const auto r = which == 0 ? models::accelerate_grains(in, coupling::SchillerNaumann1933{})
                              : models::accelerate_grains(in, coupling::DiFelice1994{});
    const auto ref = which == 0 ? rk4_tube(in, coupling::SchillerNaumann1933{}, 200000) : rk4_tube(in, coupling::DiFelice1994{}, 200000);
    // RK4 with 2e5 steps has a global error ~ h^4 (h = 0.38 um) far below 1e-6 m/s, and dopri5
    // runs at rel_tol 1e-10; the Schiller-Naumann switch at Re = 1000 (a kink in Cd) costs both
    // at most a few 1e-6 relative. So 1e-6 relative is a real agreement, not a fitted one.
    CHECK(r.exit_grain_speed_m_s == doctest::Approx(ref[0]).epsilon(1e-6));
    CHECK(r.exit_water_speed_m_s == doctest::Approx(ref[1]).epsilon(1e-6));
    // The adaptive stepper needs far fewer evaluations than the fixed-step reference.
    CHECK(r.rhs_evaluations < 20000);
  }
}

TEST_CASE("models: grain ODE conserves momentum and keeps the grains behind the water" * doctest::test_suite("validation")) {
  const auto in = study_tube();
  const auto r = models::accelerate_grains(in, coupling::SchillerNaumann1933{});
  const double ma = in.abrasive_mass_flow_kg_s, mw = in.water_mass_flow_kg_s;
  const double p0 = mw * in.water_speed_m_s + ma * in.initial_grain_speed_m_s;
  REQUIRE(r.x_m.size() == 201);
  CHECK(r.x_m.back() == awj::test::rel(in.tube_length_m));
  for (std::size_t i = 0; i < r.x_m.size(); ++i) {
    // m_w v + m_a u is an exact invariant of the ODE; the integrator keeps it to round-off
    // times the tolerance (1e-10 relative).
    CHECK(mw * r.water_speed_m_s[i] + ma * r.grain_speed_m_s[i] == doctest::Approx(p0).epsilon(1e-9));
    CHECK(r.grain_speed_m_s[i] <= r.water_speed_m_s[i]);
    if (i) CHECK(r.grain_speed_m_s[i] >= r.grain_speed_m_s[i - 1]);
  }
  // The water is slowed and the grain speeds are bounded by the full-mixing speed
  // (m_w v0 + m_a u0) / (m_w + m_a), which neither may cross.
  const double v_mix = p0 / (mw + ma);
  CHECK(r.exit_water_speed_m_s < in.water_speed_m_s);
  CHECK(r.exit_water_speed_m_s > v_mix);
  CHECK(r.exit_grain_speed_m_s < v_mix);
}

TEST_CASE("models: grain ODE rejects bad input by name") {
  auto in = study_tube();
  in.grain_diameter_m = units::mm(2.0);
  CHECK_THROWS_WITH_AS(models::accelerate_grains(in, coupling::SchillerNaumann1933{}), doctest::Contains("grain_diameter_m"),
                       awj::invalid_argument);
  in = study_tube();
  in.initial_grain_speed_m_s = 0.0;
  CHECK_THROWS_WITH_AS(models::accelerate_grains(in, coupling::SchillerNaumann1933{}), doctest::Contains("initial_grain_speed_m_s"),
                       awj::invalid_argument);
  in = study_tube();
  in.water_mass_flow_kg_s = -1;
  CHECK_THROWS_AS(models::accelerate_grains(in, coupling::SchillerNaumann1933{}), awj::invalid_argument);
}

TEST_CASE("models: Momber force gives the study's stagnation pressure and the Yanaida radius is linear" * doctest::test_suite("validation")) {
  // docs/reference-study.md: with v = 600 m/s, F / (pi d^2 / 4) = rho v^2 / 2 = 179.676 MPa (rho 998.2).
  const double d = units::mm(1.02);
  const double F = models::momber_impact_force_N(998.2, d, 600.0);
  CHECK(F / (units::pi * d * d / 4.0) == doctest::Approx(179.676e6).epsilon(1e-6));
  CHECK(models::yanaida_radius_m(d, 0.05, units::mm(4)) == awj::test::rel(0.51e-3 + 0.2e-3));
  CHECK(models::yanaida_radius_m(d, 0.05, 0.0) == awj::test::rel(0.51e-3));
  CHECK_THROWS_AS(models::yanaida_radius_m(d, 0.05, -1.0), awj::invalid_argument);
}

TEST_CASE_TEMPLATE("models: jet flux profiles integrate to one over the plane" * doctest::test_suite("validation"), P, models::TopHatProfile,
                   models::ParabolicProfile, models::GaussianProfile) {
  const P prof{};
  const double R = units::mm(0.6);
  const double rmax = prof.support_radius_m(R);
  // Midpoint rule in r on 2e5 cells: error O(h^2) ~ 1e-10 for the smooth profiles; the top-hat's
  // jump costs one cell, 2/2e5 = 1e-5 relative.
  const int n = 200000;
  double sum = 0;
  for (int i = 0; i < n; ++i) {
    const double r = (i + 0.5) * rmax / n;
    sum += 2 * units::pi * r * prof.flux_per_m2(r, R) * rmax / n;
  }
  CHECK(sum == doctest::Approx(1.0).epsilon(2e-5));
  CHECK(prof.flux_per_m2(1.01 * rmax, R) == 0.0);
}

namespace {
// The volume a wear law removes for grains of mass m at speed v and angle a from the surface.
template <class L>
real vol(const L& law, real m, real v, real a) {
  wear::impact e;
  e.mass_kg = m;
  e.speed_m_s = v;
  e.angle_rad = a;
  e.diameter_m = units::mm(0.18);
  return law.volume_m3(e);
}
}  // namespace

TEST_CASE("models: Finnie-Bitter erosion law follows Finnie's angle function and Bitter's normal term") {
  const wear::FinnieBitter w(1e9, 2e9);
  const real m = 1e-6, v = 500;
  // Finnie's peak at tan 2a = 2/3 (16.845 deg) with value 0.30278; continuity at tan a = 1/3.
  CHECK(w.cutting().angle_function(0.5 * std::atan(2.0 / 3.0)) == doctest::Approx(0.3027756377));
  const real a3 = std::atan(1.0 / 3.0);
  CHECK(w.cutting().angle_function(a3 - 1e-9) == doctest::Approx(w.cutting().angle_function(a3 + 1e-9)));
  // normal impact: Finnie removes nothing (to the round-off of cos(pi/2): 1e-20 m^3, against the
  // 6e-11 m^3 that Bitter removes), Bitter m v^2 / (2 eps).
  CHECK(std::abs(vol(w.cutting(), m, v, units::pi / 2)) <= 1e-20);
  CHECK(vol(w, m, v, units::pi / 2) == awj::test::rel(m * v * v / (2 * 2e9)));
  // linear in the mass, quadratic in the speed
  CHECK(vol(w, 2 * m, v, 0.3) == awj::test::rel(2 * vol(w, m, v, 0.3)));
  CHECK(vol(w, m, 2 * v, 0.3) == awj::test::rel(4 * vol(w, m, v, 0.3)));
  // the Hutchings-ratio variant keeps a third of the cutting peak at normal incidence
  const auto h = wear::FinnieBitter::c45_hutchings_ratio();
  const real peak = vol(h.cutting(), m, v, 0.5 * std::atan(2.0 / 3.0));
  CHECK(vol(h, m, v, units::pi / 2) == awj::test::rel(peak / 3.0));
  CHECK_THROWS_WITH_AS(wear::FinnieBitter(-1.0, 1e9), doctest::Contains("flow_stress_Pa"), awj::invalid_argument);
}

TEST_CASE("models: repeated impacts spend exactly the grain's kinetic energy and tend to m v^2/(8p) at grazing incidence" * doctest::test_suite("validation")) {
  // FinnieBitter with eps = p and K = 0: one impact spends the normal energy on deformation
  // (eps Q_d = m (v sin a)^2 / 2) and the cutting work 4 p Q_c = m v^2 F(a) / 2 (psi' = 4, see
  // wear/bitter1963.hpp), and keeps r = cos^2 a - F. Summing the geometric series of impacts, the
  // work of all of them must be the whole m v^2 / 2 at every angle: an identity of the law, so
  // round-off only.
  const real p = wear::FinnieBitter::c45_flow_stress_Pa, m = 1e-8, v = 700;
  const wear::FinnieBitter one{};
  const wear::RepeatedImpacts<wear::FinnieBitter> rep(one);
  static_assert(wear::WearLaw<wear::RepeatedImpacts<wear::FinnieBitter>>);
  for (int i = 1; i <= 90; ++i) {
    const real a = units::deg(i), r = one.retained_energy_fraction(a);
    REQUIRE(r >= 0.0);
    REQUIRE(r < 1.0);
    const real Qc = vol(one.cutting(), m, v, a) / (1 - r), Qd = vol(one.deformation(), m, v, a) / (1 - r);
    CHECK(vol(rep, m, v, a) == awj::test::rel(Qc + Qd).epsilon(1e-12));
    CHECK(p * Qd + 4 * p * Qc == awj::test::rel(0.5 * m * v * v).epsilon(1e-12));
  }
  // Grazing: one impact removes ~ m v^2 2a / (8p) -> 0 but costs ~2a of the energy, so the series
  // tends to m v^2 / (8p); the relative error is ~a/2 (5e-6 at a = 1e-5).
  CHECK(vol(rep, m, v, 1e-5) == awj::test::rel(m * v * v / (8 * p)).epsilon(1e-4));
  CHECK(std::isfinite(vol(rep, m, v, 0.0)));
  // Normal impact keeps nothing (r = 0): one impact is all.
  CHECK(vol(rep, m, v, units::pi / 2) == awj::test::rel(vol(one, m, v, units::pi / 2)).epsilon(1e-12));
}

namespace {
models::kerf_grid small_grid() {
  models::kerf_grid g;
  g.half_width_m = units::mm(1);
  g.cell_m = units::um(20);
  return g;
}
}  // namespace

TEST_CASE("models: flat surface under a uniform normal stream loses the wear-law volume" * doctest::test_suite("validation")) {
  const wear::FinnieBitter w{};
  models::KerfSection<wear::FinnieBitter, models::ParabolicProfile, models::NoSpeedLoss> s(w, {}, {}, small_grid());
  const double flux = 5.0, v = 600.0;  // 5 kg/m^2 over the pass
  s.advance([flux](double, double) { return flux; }, v, 0.0, 1.0);
  // A flat surface stays flat (all slopes zero, no dissipation): every node recedes by
  // flux * e(v, 90 deg) per kg, so the volume removed per unit length over the width is exactly
  // the wear law's volume for the mass that fell on it (round-off only).
  const double expected = flux * vol(w, 1.0, v, units::pi / 2);
  for (std::size_t j = 0; j < s.nodes(); j += 7) CHECK(s.depth_m(j) == awj::test::rel(expected).epsilon(1e-12));
}

TEST_CASE("models: inclined plane under a uniform stream recedes by the wear law at its impact angle" * doctest::test_suite("validation")) {
  const wear::FinnieBitter w{};
  models::KerfSection<wear::FinnieBitter, models::ParabolicProfile, models::NoSpeedLoss> s(w, {}, {}, small_grid());
  const double slope = 0.25, flux = 3.0, v = 600.0;  // impact angle atan(4) = 76 deg
  s.set_depth([slope](double y) { return slope * (y + 1e-3); });
  s.advance([flux](double, double) { return flux; }, v, 0.0, 1.0);
  // The plane translates vertically by flux * e(v, atan(1/slope)) (the area factor cancels, see
  // kerf.hpp); the linear extrapolation at the edges keeps it a plane, so every node agrees.
  const double expected = flux * vol(w, 1.0, v, std::atan2(1.0, slope));
  for (std::size_t j = 0; j < s.nodes(); j += 7)
    CHECK(s.depth_m(j) - slope * (s.y_m(j) + 1e-3) == awj::test::rel(expected).epsilon(1e-9));
}

TEST_CASE("models: inclined plane recedes by the repeated-impact law at its impact angle" * doctest::test_suite("validation")) {
  // Same construction as above with the kerf case's default law: a steep plane (slope 4, impact
  // angle 14 deg, where the series removes ~2.4x one impact) translates by flux * Q(v, a) per kg.
  const wear::RepeatedImpacts<wear::FinnieBitter> w(wear::FinnieBitter{});
  models::KerfSection<wear::RepeatedImpacts<wear::FinnieBitter>, models::ParabolicProfile, models::NoSpeedLoss> s(w, {}, {}, small_grid());
  const double slope = 4.0, flux = 3.0, v = 600.0;
  s.set_depth([slope](double y) { return slope * (y + 1e-3); });
  s.advance([flux](double, double) { return flux; }, v, 0.0, 1.0);
  const double expected = flux * vol(w, 1.0, v, std::atan2(1.0, slope));
  for (std::size_t j = 0; j < s.nodes(); j += 7)
    CHECK(s.depth_m(j) - slope * (s.y_m(j) + 1e-3) == awj::test::rel(expected).epsilon(1e-9));
}

TEST_CASE("models: linear speed loss on a flat surface follows the analytic depth" * doctest::test_suite("validation")) {
  // Normal impact, pure Bitter term (Finnie is zero at 90 deg): dd/dM = c (v0 - beta d)^2 with
  // c = 1/(2 eps), so d(M) = (v0/beta) (1 - 1/(1 + c beta v0 M)). Explicit Euler with the step
  // held to a quarter cell per step has a relative error ~ (step / L) ~ 1e-4 here.
  const double eps = 1e9, beta = 2e4, v0 = 600, M = 20.0;
  models::KerfSection<wear::FinnieBitter, models::ParabolicProfile, models::LinearSpeedLoss> s(
      wear::FinnieBitter(1e9, eps), {}, models::LinearSpeedLoss(beta), small_grid());
  s.advance([M](double, double) { return M; }, v0, 0.0, 1.0);
  const double c = 1.0 / (2 * eps), L = v0 / beta;
  const double expected = L * (1.0 - 1.0 / (1.0 + c * beta * v0 * M));
  CHECK(s.depth_m(s.nodes() / 2) == awj::test::rel(expected).epsilon(2e-3));
}

TEST_CASE("models: kerf height field converges under grid refinement (first order)" * doctest::test_suite("validation slow")) {  // 15 s Release (the 5 um cut)
  cases::kerf_process p;  // base point, calibrated flow stress
  double depth[3], width[3];
  const double cells_um[3] = {20, 10, 5};
  for (int k = 0; k < 3; ++k) {
    const auto r = cases::run_kerf_case(p, units::um(cells_um[k]));
    depth[k] = r.kerf.max_depth_m;
    width[k] = r.kerf.top_width_m;
  }
  // Observed order log2(|d20 - d10| / |d10 - d5|). The scheme is first order (Lax-Friedrichs,
  // explicit Euler). The grids are past the pre-asymptotic one (80/40/20 um gives 1.35: the
  // 80 um grid has 15 nodes across the kerf); in the asymptotic range the kerf walls' edges
  // cross nodes as the grid halves, so the error's first-order coefficient changes from grid to
  // grid and the local order sits near 1 (1.14 on 40/20/10, 0.99 on 20/10/5 with the divergent bore jet;
  // docs/validation/kerf.md). Band 0.5-1.5: an order outside it is not the scheme's (a
  // non-converging part below, a cancellation of errors above).
  const double order = std::log2(std::abs(depth[0] - depth[1]) / std::abs(depth[1] - depth[2]));
  MESSAGE("depth mm: ", depth[0] * 1e3, " ", depth[1] * 1e3, " ", depth[2] * 1e3, " order ", order);
  MESSAGE("width mm: ", width[0] * 1e3, " ", width[1] * 1e3, " ", width[2] * 1e3);
  CHECK(order >= 0.5);
  CHECK(order <= 1.5);
  CHECK(std::abs(width[1] - width[2]) < std::abs(width[0] - width[1]) + 1e-12);
}

TEST_CASE("models: kerf solver rejects bad input and a bad grid by name") {
  models::kerf_grid g = small_grid();
  g.cell_m = -1;
  CHECK_THROWS_WITH_AS((models::KerfSection<wear::FinnieBitter>(wear::FinnieBitter{}, {}, models::LinearSpeedLoss(1e4), g)),
                       doctest::Contains("cell_m"), awj::invalid_argument);
  models::KerfSection<wear::FinnieBitter> s(wear::FinnieBitter{}, {}, models::LinearSpeedLoss(1e4), small_grid());
  models::kerf_pass pass;
  pass.traverse_speed_m_s = 0;
  CHECK_THROWS_WITH_AS(s.cut(pass), doctest::Contains("traverse_speed_m_s"), awj::invalid_argument);
  CHECK_THROWS_WITH_AS(models::LinearSpeedLoss(0.0), doctest::Contains("beta_per_s"), awj::invalid_argument);
}

TEST_CASE("models: the kerf runs on wear::Finnie1960 alone and cuts shallower than with Bitter's normal term") {
  const real p = wear::FinnieBitter::c45_flow_stress_Pa;
  // Finnie alone removes nothing at normal incidence, where only Bitter's deformation term
  // removes: the same pass with the sum must cut deeper.
  models::kerf_grid g;
  g.half_width_m = units::mm(1);
  g.cell_m = units::um(20);
  models::KerfSection<wear::Finnie1960> s1(wear::Finnie1960(p), {}, models::LinearSpeedLoss(4000), g);
  models::KerfSection<wear::FinnieBitter> s2(wear::FinnieBitter{}, {}, models::LinearSpeedLoss(4000), g);
  models::kerf_pass pass;
  pass.grain_speed_m_s = 700;
  const auto r1 = s1.cut(pass), r2 = s2.cut(pass);
  CHECK(r1.max_depth_m > 0);
  CHECK(r1.max_depth_m < r2.max_depth_m);
}

TEST_CASE("models: exponential speed loss on a flat surface follows the analytic depth" * doctest::test_suite("validation")) {
  // Normal impact, pure Bitter term: dd/dM = c v0^2 exp(-2 d / lambda), so
  // d(M) = (lambda / 2) ln(1 + 2 c v0^2 M / lambda). Same Euler-error argument as the linear case.
  const double eps = 1e9, lambda = 0.01, v0 = 600, M = 20.0;
  models::KerfSection<wear::FinnieBitter, models::ParabolicProfile, models::ExponentialSpeedLoss> s(
      wear::FinnieBitter(1e9, eps), {}, models::ExponentialSpeedLoss(lambda), small_grid());
  s.advance([M](double, double) { return M; }, v0, 0.0, 1.0);
  const double c = 1.0 / (2 * eps);
  CHECK(s.depth_m(s.nodes() / 2) == awj::test::rel(0.5 * lambda * std::log(1 + 2 * c * v0 * v0 * M / lambda)).epsilon(2e-3));
}

TEST_CASE("models: a non-finite erosion raises instability_error and never a silent NaN" * doctest::test_suite("validation")) {
  const auto bad = wear::law_from([](const wear::impact& e) { return e.angle_rad > 1.5 ? std::nan("") : e.mass_kg * e.speed_m_s * 1e-12; });
  models::KerfSection<decltype(bad), models::ParabolicProfile, models::NoSpeedLoss> s(bad, {}, {}, small_grid());
  CHECK_THROWS_AS(s.advance([](double, double) { return 1.0; }, 600.0, 0.0, 1.0), awj::instability_error);
}
