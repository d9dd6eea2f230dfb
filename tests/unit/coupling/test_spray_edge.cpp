// The jet's spray edge (coupling::SprayEdge): a grain in a uniform mist against the droplet-
// impaction ODE, momentum between mist and grains to round-off, the mist's emitted mass and its
// profile against the one-way rung's Gaussian spray (coupling::NozzleJetField), bad input.
#include <doctest/doctest.h>

#include <awj/coupling/prescribed_flow.hpp>
#include <awj/coupling/spray_edge.hpp>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "../approx.hpp"
#include "../bad_input.hpp"

using namespace awj;
using namespace awj::coupling;

namespace {
/// A mist without inflow, wall or domain limit (tests that place their own parcels).
spray_edge_options free_mist() {
  spray_edge_options p;
  p.z_orifice_exit_m = -1, p.z_inflow_m = -1, p.z_end_m = 1;
  p.domain_radius_m = 1;
  p.mist_mass_flow_kg_s = 0;
  return p;
}
}  // namespace

TEST_CASE("coupling: spray edge - a grain at rest in a uniform 600 m/s mist follows the droplet-impaction ODE" * doctest::test_suite("validation")) {
  // A 180 um garnet grain at rest in a mist of volume fraction alpha = 0.1 moving at U = 600 m/s
  // along z. DropletImpaction: m dv/dt = alpha rho (pi R^2) (U - v)^2, so
  //   v(t) = U - U / (1 + k U t),  k = alpha rho pi R^2 / m.
  // The parcels are placed at random (uniform) in a column wide enough to cover the grain's
  // cross-section, with none inside the grain (its own volume), upstream far enough to feed it
  // for the whole run. The momentum the grain gains is a sum over the N parcels it sweeps
  // (about 4e4 here): Poisson noise 1/sqrt(N) = 0.5 %; the step's detection lag (a parcel is
  // swept up to w dt = 1.2 um inside the surface, 1.3 % of R, on both the front and back of the
  // stream alike) shifts nothing at first order. Tolerance 2 % (4 sigma).
  const real R = 90e-6, rho_g = 4100, m = 4.0 / 3.0 * units::pi * R * R * R * rho_g;
  const real U = 600, alpha = 0.1, rho = 998.2, T = 3e-6, dt = 2e-9;
  const real half = 0.1e-3, z0 = -2.0e-3, z1 = 0.4e-3;  // column x, y in [-half, half], z in [z0, z1]
  const real Vp = 1e-16;                                // parcel volume
  const real Vbox = 4 * half * half * (z1 - z0) - 4.0 / 3.0 * units::pi * R * R * R;
  const auto N = static_cast<std::size_t>(std::llround(alpha * Vbox / Vp));
  SprayEdge mist(free_mist());
  mist.set_max_grain_radius_m(R);
  std::mt19937_64 gen(7);
  std::uniform_real_distribution<real> ux(-half, half), uz(z0, z1);
  for (std::size_t k = 0; k < N;) {
    const vec3 x(ux(gen), ux(gen), uz(gen));
    if (x.squaredNorm() < R * R) continue;
    mist.add_parcel(x, vec3(0, 0, U), rho * Vp);
    ++k;
  }
  const vec3 P0 = mist.momentum_kg_m_s();
  std::vector<vec3> xg{vec3::Zero()}, vg{vec3::Zero()}, f(1);
  const std::vector<real> rg{R};
  const std::vector<awj::id_t> id{0};
  real t = 0;
  for (int s = 0; s < static_cast<int>(std::lround(T / dt)); ++s) {
    mist.advance(dt);
    f[0].setZero();
    mist.sweep(xg, vg, rg, id, f, dt, t);
    vg[0] += f[0] / m * dt;
    xg[0] += vg[0] * dt;
    t += dt;
  }
  const real k = alpha * rho * units::pi * R * R / m;
  const real v_ode = U - U / (1 + k * U * T);  // 159.8 m/s
  CHECK(mist.swept_total() > 30000);
  CHECK(vg[0].z() == test::rel(v_ode).epsilon(0.02));
  // the first contact is at the start (parcels touch the grain's surface)
  CHECK(mist.first_contact_s(0) < 2 * dt);
  // momentum: the grain's gain is the mist's loss less what the shed water carries, to round-off
  // (sums of 4e4 terms of one sign: relative error of order 1e-16 x sqrt(N))
  const vec3 P1 = mist.momentum_kg_m_s() + mist.shed_momentum_kg_m_s() + m * vg[0];
  CHECK((P1 - P0).norm() <= 1e-12 * P0.norm());
  // the mass: what the grain swept left the mist
  const auto b = mist.balance();
  CHECK(std::abs(b.error_kg()) <= 1e-12 * b.emitted_kg);
}

TEST_CASE("coupling: spray edge - the impulse on grains is minus the change of the mist's and the shed water's momentum" * doctest::test_suite("validation")) {
  // Three grains of different sizes and velocities among parcels of random velocities: one sweep.
  SprayEdge mist(free_mist());
  mist.set_max_grain_radius_m(120e-6);
  std::mt19937_64 gen(3);
  std::uniform_real_distribution<real> u(-0.4e-3, 0.4e-3), w(-300, 300);
  for (int k = 0; k < 20000; ++k) mist.add_parcel(vec3(u(gen), u(gen), u(gen)), vec3(w(gen), w(gen), 600 + w(gen)), 1e-12 * (1 + 0.5 * std::sin(k)));
  std::vector<vec3> xg{vec3(0, 0, 0), vec3(0.25e-3, 0, 0.1e-3), vec3(-0.2e-3, 0.2e-3, -0.2e-3)};
  std::vector<vec3> vg{vec3(0, 0, 10), vec3(30, -5, 200), vec3(-10, 0, 400)};
  const std::vector<real> rg{90e-6, 120e-6, 75e-6}, mg{1.2e-8, 2.9e-8, 7.2e-9};
  const std::vector<awj::id_t> id{0, 1, 2};
  std::vector<vec3> f(3, vec3::Zero());
  const real dt = 5e-9;
  mist.advance(dt);
  vec3 before = mist.momentum_kg_m_s() + mist.shed_momentum_kg_m_s();
  for (int i = 0; i < 3; ++i) before += mg[i] * vg[i];
  mist.sweep(xg, vg, rg, id, f, dt, 0);
  CHECK(mist.swept_last_step() > 100);
  vec3 after = mist.momentum_kg_m_s() + mist.shed_momentum_kg_m_s(), J = vec3::Zero();
  for (int i = 0; i < 3; ++i) after += mg[i] * (vg[i] + f[i] / mg[i] * dt), J += f[i] * dt;
  CHECK((J - mist.impulse_on_grains_N_s()).norm() <= 1e-14 * J.norm());
  CHECK((after - before).norm() <= 1e-13 * before.norm());
}

TEST_CASE("coupling: spray edge - the mist carries the one-way Gaussian spray's water outside the core at every height" * doctest::test_suite("validation")) {
  // The inflow's split: the share of the one-way field's mass flow outside the core radius at the
  // inflow plane, integrated from NozzleJetField's own spray fraction (alpha(r) rho U 2 pi r dr,
  // midpoint rule on 4000 rings to 6 b, error below 1e-6, plus the 1e-4 of the flow the field
  // drops beyond its cut-off, where alpha = 1e-4 alpha_0), is the mist's share; the core's inlet
  // radius carries the rest at the jet speed.
  nozzle_jet_options jo;
  jo.z_orifice_exit_m = 1e-3, jo.z_tube_start_m = 20e-3, jo.z_exit_m = 30e-3;
  jo.jet_profile = nozzle_jet_options::jet_profile_model::gaussian;
  const NozzleJetField field(jo);
  spray_edge_options p;
  p.z_orifice_exit_m = 1e-3, p.z_inflow_m = 5e-3, p.z_end_m = 20e-3, p.domain_radius_m = 5e-3;
  p.jet_speed_m_s = jo.jet_speed_m_s, p.spreading_half_angle_rad = jo.spreading_half_angle_rad, p.orifice_radius_m = jo.orifice_radius_m;
  p.core_radius_m = jo.orifice_radius_m, p.water_density_kg_m3 = jo.water_density_kg_m3;
  const real m_w = field.water_mass_flow_kg_s(), U = jo.jet_speed_m_s, rho = jo.water_density_kg_m3;
  auto mist_flux = [&](real z, real r_from, real r_to) {  // the field's water flow between two radii at z (kg/s)
    const int n = 4000;
    real q = 0;
    for (int k = 0; k < n; ++k) {
      const real r = r_from + (k + 0.5) * (r_to - r_from) / n;
      q += field.sample(vec3(r, 0, z)).spray_fraction * rho * U * 2 * units::pi * r * (r_to - r_from) / n;
    }
    return q;
  };
  const inflow_split s = split_inflow(p, m_w);
  const real b_in = field.gaussian_width_m(p.z_inflow_m);
  CHECK(s.mist_share == test::rel(mist_flux(p.z_inflow_m, p.core_radius_m, 6 * b_in) / m_w + 1e-4).epsilon(1e-5));
  CHECK(rho * U * units::pi * s.core_inlet_radius_m * s.core_inlet_radius_m + s.mist_share * m_w == test::rel(m_w).epsilon(1e-12));

  // Emitted mass: the mass flow times the time, to within one parcel, over steps of uneven length.
  p.mist_mass_flow_kg_s = s.mist_share * m_w;
  p.parcels_per_s = 2e11;
  {
    SprayEdge em(p);
    real t = 0;
    for (int k = 0; k < 300; ++k) {
      const real dt = 1e-9 * (1 + 0.7 * std::sin(0.3 * k));
      em.advance(dt);
      t += dt;
    }
    CHECK(std::abs(em.balance().emitted_kg - p.mist_mass_flow_kg_s * t) <= em.parcel_mass_kg());
    CHECK(std::abs(em.balance().error_kg()) <= 1e-12 * em.balance().emitted_kg);
  }

  // Profile downstream: the parcels of a steady mist (prefill over 12 us, 7.2 mm) in a slab
  // 5.5-6.5 mm above the inflow, counted in rings beyond the core's self-similar radius
  // r_c r_j(z) / r_j(z_in), against the field's alpha integrated over the same ring and slab
  // (its Gaussian widens with r_j(z); ballistic parcels with the self-similar radial velocity
  // keep r / r_j: the same profile if the split and the spreading are right). Each ring holds
  // 9e3-7e4 parcels: Poisson noise 1/sqrt(n), tolerance 4/sqrt(n) (1.5-4.3 %). Both cut the
  // Gaussian at the same r / b.
  p.parcels_per_s = 6.7e10;
  SprayEdge mist(p);
  mist.prefill(12e-6);
  const real za = p.z_inflow_m + 5.5e-3, zb = p.z_inflow_m + 6.5e-3, zm = 0.5 * (za + zb);
  const real rc = p.core_radius_m * field.jet_radius_m(zm) / field.jet_radius_m(p.z_inflow_m), bz = field.gaussian_width_m(zm);
  const real edges[] = {rc, rc + 0.5 * bz, rc + bz, rc + 3 * bz};
  for (int ring = 0; ring < 3; ++ring) {
    CAPTURE(ring);
    const real r0 = edges[ring], r1 = edges[ring + 1];
    real vol = 0;
    long long n = 0;
    for (std::size_t k = 0; k < mist.size(); ++k) {
      const vec3& x = mist.positions()[k];
      const real r = std::hypot(x.x(), x.y());
      if (x.z() >= za && x.z() < zb && r >= r0 && r < r1) vol += mist.masses()[k] / rho, ++n;
    }
    // the field's water volume in the ring and slab: its mass flow through the ring over the
    // slab's transit time (1 mm at U), the slab's three heights by Simpson's rule (alpha varies
    // smoothly with z)
    const real tr = (zb - za) / U;
    const real expected = tr / rho * (mist_flux(za, r0, r1) + 4 * mist_flux(zm, r0, r1) + mist_flux(zb, r0, r1)) / 6;
    CAPTURE(n);
    REQUIRE(n > 5000);
    CHECK(vol == test::rel(expected).epsilon(4 / std::sqrt(static_cast<real>(n))));
  }
}

TEST_CASE("coupling: spray edge - every validated parameter refuses a bad value with a message naming it and its value and range") {
  using awj::test::with_bad;
  auto opt = [](auto set) {
    spray_edge_options base;
    base.z_orifice_exit_m = 1e-3, base.z_inflow_m = 5e-3, base.z_end_m = 17e-3;
    return with_bad(base, set, [](const spray_edge_options& p) { (void)SprayEdge(p); });
  };
  const real nan_ = std::numeric_limits<real>::quiet_NaN();
  const std::vector<awj::test::bad_input> table{
      {"z_inflow_m", "nan", "finite", opt([=](spray_edge_options& p) { p.z_inflow_m = nan_; })},
      {"z_end_m", "0.004", "> z_inflow_m = 0.005", opt([](spray_edge_options& p) { p.z_end_m = 4e-3; })},
      {"z_inflow_m", "5e-04", ">= z_orifice_exit_m = 0.001", opt([](spray_edge_options& p) { p.z_inflow_m = 0.5e-3; })},
      {"orifice_radius_m", "0", "finite and > 0", opt([](spray_edge_options& p) { p.orifice_radius_m = 0; })},
      {"jet_speed_m_s", "-600", "finite and > 0", opt([](spray_edge_options& p) { p.jet_speed_m_s = -600; })},
      {"spreading_half_angle_rad", "0.6", "[0, 0.5]", opt([](spray_edge_options& p) { p.spreading_half_angle_rad = 0.6; })},
      {"core_radius_m", "0", "finite and > 0", opt([](spray_edge_options& p) { p.core_radius_m = 0; })},
      {"mist_mass_flow_kg_s", "-1", "finite and >= 0", opt([](spray_edge_options& p) { p.mist_mass_flow_kg_s = -1; })},
      {"parcels_per_s", "10", "[1000, 1e+13]", opt([](spray_edge_options& p) { p.parcels_per_s = 10; })},
      {"water_density_kg_m3", "0", "finite and > 0", opt([](spray_edge_options& p) { p.water_density_kg_m3 = 0; })},
      {"domain_radius_m", "-0.001", "finite and > 0", opt([](spray_edge_options& p) { p.domain_radius_m = -1e-3; })},
      {"wall_profile radius", "0", "finite and > 0", opt([](spray_edge_options& p) { p.wall_profile = {{0.0, 1e-3}}; })},
      {"wall_profile z", "0.001", "strictly increasing", opt([](spray_edge_options& p) { p.wall_profile = {{1e-3, 2e-3}, {1e-3, 1e-3}}; })},
      {"jet_mass_flow_kg_s", "0", "finite and > 0", [] {
         spray_edge_options p;
         p.z_orifice_exit_m = 1e-3, p.z_inflow_m = 5e-3, p.z_end_m = 17e-3;
         (void)split_inflow(p, 0);
       }},
      {"duration_s", "-1", "finite and >= 0", [] { SprayEdge(free_mist()).prefill(-1); }},
      {"max_grain_radius_m", "0", "finite and > 0", [] { SprayEdge(free_mist()).set_max_grain_radius_m(0); }},
      {"mass_kg", "0", "finite and > 0", [] { SprayEdge(free_mist()).add_parcel(vec3::Zero(), vec3::Zero(), 0); }},
      {"dt", "0", "finite and > 0", [] {
         SprayEdge m(free_mist());
         std::vector<vec3> x, v, f;
         std::vector<real> r;
         std::vector<awj::id_t> id;
         m.sweep(x, v, r, id, f, 0, 0);
       }},
  };
  awj::test::check_bad_inputs(table);
}
