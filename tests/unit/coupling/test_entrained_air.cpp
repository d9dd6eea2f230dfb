// The air a water jet entrains (coupling::EntrainedAir): the field's mass fluxes through cylinders
// and discs, integrated numerically, against Ricou & Spalding's entrainment law written out here
// (free jet) and against the through-flow (confined: the air drawn in over the chamber leaves
// through the tube); a grain at rest in the field's uniform co-flow against the Schiller-Naumann
// ODE integrated here by RK4; bad input.
#include <doctest/doctest.h>

#include <awj/coupling/drag.hpp>
#include <awj/coupling/entrained_air.hpp>
#include <awj/coupling/prescribed_flow.hpp>
#include <awj/dem.hpp>
#include <awj/simulation.hpp>
#include <cmath>
#include <iomanip>
#include <limits>
#include <vector>

#include "../approx.hpp"
#include "../bad_input.hpp"

using namespace awj;
using namespace awj::coupling;

namespace {
constexpr double pi = 3.14159265358979323846;
constexpr double rho_a = 1.2, rho_w = 998.2, U = 600, r_o = 0.165e-3;

/// Mass flux (kg/s) out of the cylinder of radius R between z1 and z2 through its side: midpoint
/// rule, nphi x nz points, of rho_a u . n R dphi dz.
double side_flux(const EntrainedAir& air, double R, double z1, double z2, int nphi, int nz) {
  double sum = 0;
  const double dphi = 2 * pi / nphi, dz = (z2 - z1) / nz;
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < nphi; ++j) {
      const double phi = (j + 0.5) * dphi, z = z1 + (k + 0.5) * dz;
      const vec3 n(std::cos(phi), std::sin(phi), 0);
      sum += rho_a * air.velocity_m_s(R * n + vec3(0, 0, z)).dot(n) * R * dphi * dz;
    }
  return sum;
}
/// Axial mass flux (kg/s) through the disc r < R at height z: midpoint rule in r (nr rings) and phi.
double disc_flux(const EntrainedAir& air, double R, double z, int nr, int nphi) {
  double sum = 0;
  const double dr = R / nr, dphi = 2 * pi / nphi;
  for (int i = 0; i < nr; ++i)
    for (int j = 0; j < nphi; ++j) {
      const double r = (i + 0.5) * dr, phi = (j + 0.5) * dphi;
      sum += rho_a * air.velocity_m_s(vec3(r * std::cos(phi), r * std::sin(phi), z)).z() * r * dr * dphi;
    }
  return sum;
}
}  // namespace

TEST_CASE("coupling: entrained air - a free jet draws air through every cylinder at the Ricou-Spalding rate and carries it downstream" * doctest::test_suite("validation")) {
  entrained_air_options p;
  p.confined = false;
  p.z_jet_start_m = 1e-3;
  const EntrainedAir air(p);
  // Ricou & Spalding (1961): m_e(z) / m_w = 0.32 (z - z0) / d sqrt(rho_a / rho_w), written out
  const double m_w = rho_w * U * pi * r_o * r_o, e_ref = 0.32 * std::sqrt(rho_a / rho_w) * m_w / (2 * r_o);
  CHECK(air.entrainment_rate_kg_s_m(5e-3) == awj::test::rel(e_ref).epsilon(1e-12));
  // radial inflow through cylinders outside the co-flow (r_m(z2) < R): the integrand -e / (2 pi R)
  // per unit length and angle is the same at every point, so the midpoint rule is exact and the sum
  // of 64 x 64 terms is off by round-off only (about 64^2 x 1e-16); tolerance 1e-11
  const double cyl[][3] = {{3e-3, 1.5e-3, 3e-3}, {5e-3, 1.2e-3, 6e-3}, {8e-3, 2e-3, 12e-3}};
  for (const auto& c : cyl) {
    CAPTURE(c[0]);
    REQUIRE(air.coflow_radius_m(c[2]) < c[0]);
    CHECK(-side_flux(air, c[0], c[1], c[2], 64, 64) == awj::test::rel(e_ref * (c[2] - c[1])).epsilon(1e-11));
  }
  // the co-flow through discs wider than it carries the law's m_e(z). The air moves at U inside
  // r_m and not at all outside (u_z = 0 there), so the rings' midpoint sum errs only in the ring
  // that straddles r_m, by at most rho_a U 2 pi r_m dr; plus the air counted in the core r < r_o
  // (the field moves at U there), rho_a U pi r_o^2, which a flux of entrained air leaves out
  for (double z : {2e-3, 4e-3, 9e-3}) {
    CAPTURE(z);
    const double R = 2 * air.coflow_radius_m(z), nr = 20000, dr = R / nr;
    const double core = rho_a * U * pi * r_o * r_o, m_ref = 0.32 * (z - 1e-3) / (2 * r_o) * std::sqrt(rho_a / rho_w) * m_w;
    const double tol = rho_a * U * 2 * pi * air.coflow_radius_m(z) * dr;
    CHECK(std::abs(disc_flux(air, R, z, static_cast<int>(nr), 16) - core - m_ref) <= tol);
  }
  // a closed control volume that the co-flow's edge crosses (R = 0.6 mm: r_m passes R at
  // z* = z0 + rho_a U pi (R^2 - r_o^2) / e): what comes in through the side below z* leaves through
  // the top, nothing through the side above it. Quadrature errors: one ring at each disc's edge
  // (rho_a U 2 pi R dr) and one z-interval at z* (e dz)
  {
    const double R = 0.6e-3, z1 = 1.05e-3, z2 = 1.6e-3, nr = 6000, nz = 2000;
    REQUIRE(air.coflow_radius_m(z1) < R);
    REQUIRE(air.coflow_radius_m(z2) > R);
    const double net = disc_flux(air, R, z2, static_cast<int>(nr), 16) - disc_flux(air, R, z1, static_cast<int>(nr), 16) +
                       side_flux(air, R, z1, z2, 16, static_cast<int>(nz));
    const double tol = 2 * rho_a * U * 2 * pi * R * (R / nr) + e_ref * (z2 - z1) / nz;
    CHECK(std::abs(net) <= tol);
    CHECK(std::abs(side_flux(air, R, z1, z2, 16, static_cast<int>(nz))) > 100 * tol);  // and air did come in
  }
}

TEST_CASE("coupling: entrained air - the air drawn in over a confined chamber leaves through the focusing tube" * doctest::test_suite("validation")) {
  entrained_air_options p;
  p.z_jet_start_m = 1e-3, p.z_tube_start_m = 14.45e-3, p.z_tube_exit_m = 90.65e-3;  // the Table 1 nozzle's
  const double R_t = 0.51e-3;
  // the tube's capacity, the bore around the water full of air at U, written out; the free jet over
  // the chamber would draw more (about 44 times), so the capacity is the through-flow
  const double cap = rho_a * U * pi * (R_t * R_t - r_o * r_o);
  const double m_w = rho_w * U * pi * r_o * r_o, free = 0.32 * std::sqrt(rho_a / rho_w) * m_w / (2 * r_o) * (14.45e-3 - 1e-3);
  REQUIRE(free > cap);
  for (double given : {0.0, 0.5 * cap}) {
    CAPTURE(given);
    p.air_mass_flow_kg_s = given;
    const EntrainedAir air(p);
    const double m_a = given > 0 ? given : cap;
    CHECK(air.air_mass_flow_kg_s() == awj::test::rel(m_a).epsilon(1e-12));
    // in: through the side of a cylinder of radius 2 mm over the whole chamber (exact integrand,
    // as above: round-off only); nothing through the tube part of the side (the tube's wall)
    CHECK(-side_flux(air, 2e-3, 1e-3, 14.45e-3, 64, 256) == awj::test::rel(m_a).epsilon(1e-11));
    CHECK(side_flux(air, 2e-3, 14.45e-3, 40e-3, 16, 64) == 0.0);
    // out: through discs across the tube at several heights (minus the core's U pi r_o^2, as
    // above; one ring straddles r_m: rho_a U 2 pi r_m dr) and halfway down the chamber, half of it
    for (double z : {15e-3, 40e-3, 90e-3}) {
      CAPTURE(z);
      const double nr = 20000, dr = R_t / nr;
      const double core = rho_a * U * pi * r_o * r_o, tol = rho_a * U * 2 * pi * R_t * dr;
      CHECK(std::abs(disc_flux(air, R_t, z, static_cast<int>(nr), 16) - core - m_a) <= tol);
    }
    const double zh = 0.5 * (1e-3 + 14.45e-3), dr = 2e-3 / 20000;
    CHECK(std::abs(disc_flux(air, 2e-3, zh, 20000, 16) - rho_a * U * pi * r_o * r_o - 0.5 * m_a) <= rho_a * U * 2 * pi * 2e-3 * dr);
    // no air beyond the tube's exit or outside the bore
    CHECK(air.velocity_m_s(vec3(0, 0, 91e-3)).norm() == 0.0);
    CHECK(air.velocity_m_s(vec3(0.6e-3, 0, 40e-3)).norm() == 0.0);
  }
}

namespace {
/// Sets every grain's external force to a fixed force (the coupling the air's drag adds to).
struct fixed_force {
  vec3 F_N;
  template <class Sim>
  void before_step(Sim& sim, real) {
    for (auto& f : sim.dem().external_force()) f = F_N;
  }
};
}  // namespace

TEST_CASE("coupling: entrained air - a grain at rest in the uniform co-flow follows the Schiller-Naumann ODE" * doctest::test_suite("validation")) {
  // A 180 um garnet grain at rest on the axis of a confined jet's tube, where the field is uniform
  // air at the jet speed (60 m/s: Re = 720 at rest, in Schiller & Naumann's range, falling as the
  // grain speeds up), PrescribedFlowDrag adding the air's drag to a fixed 1e-6 N along z set by the
  // coupling before it. Reference: m dv/dt = F_fixed + 1/2 rho_a Cd(Re) (pi d^2 / 4) (U - v)^2,
  // Cd = 24 / Re (1 + 0.15 Re^0.687), Re = rho_a (U - v) d / mu, written out here and integrated
  // by classical RK4 at 1 us steps (its error, of order (dt / tau)^4 with tau ~ 30 ms, is nil).
  // The DEM holds the force over each of its steps (explicit): an O(dt_DEM / tau) error, about
  // 1e-6 at dt_DEM ~ 2e-8 s and tau = v / a ~ 1 ms (measured: 2.2e-7). Tolerance 2e-6 on the speed
  // after 1 ms (4 % of U).
  const double Ua = 60, d = 180e-6, m = 4100 * pi * d * d * d / 6, mu = 1.8e-5, F0 = 1e-6, T = 1e-3;
  entrained_air_options p;
  p.z_jet_start_m = 0, p.z_tube_start_m = 1e-3, p.z_tube_exit_m = 1.0, p.jet_speed_m_s = Ua;
  dem::solver_options o;
  o.max_impact_speed_m_s = 100;
  using Law = dem::HertzMindlin;
  const dem::elastic_material garnet{250e9, 0.27};
  dem::Solver<Law> g(Law(garnet, garnet, 0.5, 0.3), Law(garnet, garnet, 0.5, 0.3), dem::NoRolling{}, o);
  g.add_grain(vec3(0, 0, 5e-3), vec3::Zero(), d / 2, 4100);
  using Air = PrescribedFlowDrag<EntrainedAir, SchillerNaumann1933>;
  Simulation sim(none{}, std::move(g), none{}, fixed_force{vec3(0, 0, F0)}, Air(EntrainedAir(p), {}, {.add_to_force = true}));
  sim.run(T, [](auto&) {}, T);
  const double v_dem = sim.dem().grains().template span<field::velocity<3>>()[0].z();
  auto accel = [&](double v) {
    const double w = Ua - v, Re = rho_a * w * d / mu, Cd = 24 / Re * (1 + 0.15 * std::pow(Re, 0.687));
    return (F0 + 0.5 * rho_a * Cd * pi * d * d / 4 * w * w) / m;
  };
  double v = 0;
  const int steps = 1000;
  const double h = sim.time_s() / steps;  // to the time the run reached
  REQUIRE(sim.time_s() >= T);
  for (int k = 0; k < steps; ++k) {
    const double k1 = accel(v), k2 = accel(v + 0.5 * h * k1), k3 = accel(v + 0.5 * h * k2), k4 = accel(v + h * k3);
    v += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
  }
  MESSAGE("speed after " << sim.time_s() << " s: DEM " << std::setprecision(10) << v_dem << " m/s, RK4 " << v << " m/s");
  CHECK(v_dem == awj::test::rel(v).epsilon(2e-6));
  CHECK(v > 1.0);                                  // the grain did speed up (about 2.3 m/s)
  CHECK(std::abs(v - F0 / m * T) > 0.5 * v);       // mostly by the air, not by the fixed force
}

TEST_CASE("coupling: entrained air - every validated parameter refuses a bad value with a message naming it and its value and range") {
  using awj::test::with_bad;
  entrained_air_options base;
  base.z_jet_start_m = 1e-3, base.z_tube_start_m = 14.45e-3, base.z_tube_exit_m = 90.65e-3;
  auto opt = [&](auto set) { return with_bad(base, set, [](const entrained_air_options& q) { (void)EntrainedAir(q); }); };
  const real nan_ = std::numeric_limits<real>::quiet_NaN();
  const std::vector<awj::test::bad_input> table{
      {"z_jet_start_m", "nan", "finite", opt([=](entrained_air_options& q) { q.z_jet_start_m = nan_; })},
      {"jet_radius_m", "0", "finite and > 0", opt([](entrained_air_options& q) { q.jet_radius_m = 0; })},
      {"jet_speed_m_s", "-1", "finite and > 0", opt([](entrained_air_options& q) { q.jet_speed_m_s = -1; })},
      {"water_density_kg_m3", "0", "finite and > 0", opt([](entrained_air_options& q) { q.water_density_kg_m3 = 0; })},
      {"air_density_kg_m3", "-1.2", "finite and > 0", opt([](entrained_air_options& q) { q.air_density_kg_m3 = -1.2; })},
      {"air_viscosity_Pa_s", "0", "finite and > 0", opt([](entrained_air_options& q) { q.air_viscosity_Pa_s = 0; })},
      {"entrainment_coefficient", "-0.32", "[0, 10]", opt([](entrained_air_options& q) { q.entrainment_coefficient = -0.32; })},
      {"z_tube_start_m", "5e-04", "> z_jet_start_m = 0.001", opt([](entrained_air_options& q) { q.z_tube_start_m = 0.5e-3; })},
      {"z_tube_exit_m", "0.01", "> z_tube_start_m = 0.01445", opt([](entrained_air_options& q) { q.z_tube_exit_m = 0.01; })},
      {"tube_radius_m", "1e-04", "> jet_radius_m = 0.000165", opt([](entrained_air_options& q) { q.tube_radius_m = 1e-4; })},
      {"air_mass_flow_kg_s", "0.001", "[0, " + awj::detail::to_text(base.tube_capacity_kg_s()) + "]",
       opt([](entrained_air_options& q) { q.air_mass_flow_kg_s = 1e-3; })},
      {"air_mass_flow_kg_s", "-1e-06", "[0, " + awj::detail::to_text(base.tube_capacity_kg_s()) + "]",
       opt([](entrained_air_options& q) { q.air_mass_flow_kg_s = -1e-6; })},
  };
  awj::test::check_bad_inputs(table);
}
