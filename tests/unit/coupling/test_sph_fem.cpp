// SPH water against the live surface of an FEM body (coupling::SphFemPenalty): the momentum of
// water and body, and the water-hammer pressure on an elastic steel plate.
#include <doctest/doctest.h>

#include <awj/coupling/sph_fem_penalty.hpp>
#include <awj/fem.hpp>
#include <awj/simulation.hpp>
#include <awj/sph.hpp>
#include <cmath>

using namespace awj;

namespace {
using Water = sph::Solver<3, sph::WendlandC2<3>, sph::Tait, sph::MolteniColagrossi2009>;
using HG = fem::FlanaganBelytschkoStiffness;
using Plate = fem::Solver<fem::LinearElastic, fem::LinearBulk, HG>;
constexpr real dx = 50e-6, rho_w = 1000, c0 = 1480, E_s = 210e9, nu_s = 0.30, rho_s = 7850, h_el = 50e-6;

// a block of water, n x n x nz particles on a dx lattice, its lowest particles gap above z = 0
Water column(int n, int nz, const vec3& v, real gap) {
  sph::Settings<3> s;
  s.dx_m = dx;
  s.h_m = 1.3 * dx;
  s.alpha = 0.1;
  Water w({}, sph::Tait(rho_w, c0), sph::MolteniColagrossi2009(0.1), s);
  const real x0 = 0.5 * (16 * h_el - n * dx);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < nz; ++k) w.add_fluid_particle(vec3(x0 + (i + 0.5) * dx, x0 + (j + 0.5) * dx, gap + k * dx), v);
  return w;
}
// a steel block [0, 16 h] x [0, 16 h] x [-4 h, 0]; the water's point loads are under-resolved on
// its elements as the grains' are (tests/unit/coupling/test_dem_fem.cpp): stiffness-form
// hourglass control, hourglass checks lifted, energy balance on
Plate plate() {
  fem::solver_options o;
  o.hourglass_energy_limit = o.hourglass_kinetic_limit = 1e6;
  return Plate(fem::box_mesh(vec3(0, 0, -4 * h_el), vec3(16 * h_el, 16 * h_el, 4 * h_el), {16, 16, 4}), fem::LinearElastic(E_s, nu_s),
               fem::LinearBulk::from_E_nu(rho_s, E_s, nu_s), HG{}, fem::NoDamage{}, o);
}
template <class Sim>
vec3 momentum(Sim& sim) {
  vec3 p = sim.fem().momentum_kg_m_s();
  const auto& w = sim.sph();
  for (std::size_t j = 0; j < w.size(); ++j)
    if (w.kinds()[j] == static_cast<std::uint8_t>(sph::kind::fluid)) p += w.masses()[j] * w.velocities()[j];
  return p;
}
}  // namespace

TEST_CASE("coupling: SPH-FEM penalty: water striking a free block obliquely conserves the momentum of water and body to round-off") {
  // No gravity, no wall particles, no constraint: the SPH pair forces are antisymmetric, the
  // FEM's internal forces sum to zero, and each contact force enters both sides as the same
  // impulse h F. So water + block momentum keeps its initial value to round-off at every step
  // (1e-12 of |p0|: sums of ~10^3 terms of up to |p0|), while the water is turned.
  Simulation sim(column(6, 6, vec3(10, 5, -60), 0.6 * dx), none{}, plate(), coupling::SphFemPenalty{});
  const vec3 p0 = momentum(sim);
  real worst = 0;
  int touching = 0;
  while (sim.time_s() < 0.4e-6) {
    sim.step();
    worst = std::max(worst, (momentum(sim) - p0).norm() / p0.norm());
    if (sim.coupling<0>().contacts() > 0) ++touching;
  }
  CHECK(touching > 10);
  CHECK(sim.fem().momentum_kg_m_s().z() < -0.01 * std::abs(p0.z()));  // the block was pushed
  CHECK(worst <= 1e-12);
}

TEST_CASE("coupling: SPH-FEM penalty: a water column on a steel plate loads it with the water-hammer pressure to within the present disagreement") {
  // A column 12 dx wide at U = 50 m/s. At first impact the water and the plate meet as two
  // acoustic half-spaces (Cole 1948, the water-hammer relation): the interface pressure is
  // p = Z_w U / (1 + Z_w / Z_s), Z_w = rho0 Us with the water's shock speed Us from its own Tait
  // law (rho1 (Us - U) = rho0 Us, p1 = rho0 Us U), Z_s = rho_s c_p the steel's longitudinal
  // impedance (c_p from E and nu, written out). It holds at the column's centre until the
  // release from its edges arrives, (6 dx) / c0 = 0.2 us (about 24 SPH steps). Measured: the
  // normal stress of the plate's top element under the centre, its largest value before the
  // plate's own wave comes back from its free base (2 x 200 um / c_p = 68 ns after the first
  // contact; the element averages 50 um of depth, which the wave crosses in 8 ns).
  // Present result: 0.889 of the reference at dx = 50 um, 0.862 at dx = 25 um (the same column
  // and plate), the column's mean pressure (total force over its area) 0.87 and 0.85: the water
  // loads the plate about 12 % below the water-hammer relation, and the gap does not close with
  // resolution, so it is not the SPH shock's smearing. Not understood yet (docs/coupling.md lists
  // it as open). The bound [0.8, 1.05] holds the present result against a regression; it does
  // not claim agreement.
  const real U = 50;
  Simulation sim(column(12, 16, vec3(0, 0, -U), 0.55 * dx), none{}, plate(), coupling::SphFemPenalty{});
  // the top element under the centre: x, y in [7 h, 8 h] or [8 h, 9 h]: take the one at (7, 7)
  index_t centre = -1;
  for (index_t e = 0; e < sim.fem().element_count(); ++e) {
    vec3 c = vec3::Zero();
    for (index_t n : sim.fem().conn(e)) c += sim.fem().reference_positions()[n] / 8.0;
    if (std::abs(c.x() - 7.5 * h_el) < 0.1 * h_el && std::abs(c.y() - 7.5 * h_el) < 0.1 * h_el && c.z() > -h_el) centre = e;
  }
  REQUIRE(centre >= 0);
  real peak = 0, t_contact = -1;
  const real cp_steel = std::sqrt(E_s * (1 - nu_s) / ((1 + nu_s) * (1 - 2 * nu_s) * rho_s));
  while (t_contact < 0 || sim.time_s() < t_contact + 2 * 4 * h_el / cp_steel) {
    sim.step();
    if (t_contact < 0 && sim.coupling<0>().contacts() > 0) t_contact = sim.time_s();
    if (t_contact >= 0) peak = std::max(peak, -sim.fem().stress_Pa(centre)(2, 2));
  }
  const sph::Tait eos(rho_w, c0);
  real lo = U * 1.0001, hi = 5 * c0;
  for (int it = 0; it < 200; ++it) {
    const real us = 0.5 * (lo + hi);
    (eos.pressure(rho_w * us / (us - U)) > rho_w * us * U ? lo : hi) = us;
  }
  const real Zw = rho_w * lo;
  const real cp = std::sqrt(E_s * (1 - nu_s) / ((1 + nu_s) * (1 - 2 * nu_s) * rho_s));
  const real p_ref = Zw * U / (1 + Zw / (rho_s * cp));
  MESSAGE("peak normal stress " << peak / 1e6 << " MPa, water hammer on steel " << p_ref / 1e6 << " MPa");
  CHECK(peak > 0.8 * p_ref);
  CHECK(peak < 1.05 * p_ref);
  CHECK(sim.coupling<0>().max_overlap_ratio() < 1);
}

TEST_CASE("coupling: SPH-FEM penalty: bad parameters are refused with their name, value and range") {
  CHECK_THROWS_WITH_AS(coupling::SphFemPenalty({.gap_factor = 3}), doctest::Contains("gap_factor"), invalid_argument);
  CHECK_THROWS_WITH_AS(coupling::SphFemPenalty({.smooth_angle_deg = 95}), doctest::Contains("smooth_angle_deg"), invalid_argument);
}
