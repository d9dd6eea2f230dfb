#include <doctest/doctest.h>

#include <awj/coupling/sph_dem_penalty.hpp>
#include <awj/dem.hpp>
#include <awj/simulation.hpp>
#include <awj/sph.hpp>

using namespace awj;

namespace {
using Law = dem::HertzMindlin;
using Water = sph::Solver<3, sph::WendlandC2<3>, eos::Tait, sph::MolteniColagrossi2009>;
const dem::elastic_material garnet{250e9, 0.27};
constexpr double dx = 50e-6, rho_w = 998.2, c0 = 1480, R = 150e-6, rho_g = 4100;
const vec3 centre(0.4e-3, 0.4e-3, 0.4e-3);

// A still cube of water (0.8 mm, 16^3 lattice) with a spherical hole of radius R + dx/2 around
// the centre: the particle centres start one contact radius from the grain surface.
Water water_with_hole() {
  sph::solver_options<3> s;
  s.dx_m = dx;
  s.h_m = 1.3 * dx;
  Water w({}, eos::Tait(rho_w, c0), sph::MolteniColagrossi2009(0.1), s);
  const int n = 16;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < n; ++k) {
        const vec3 x((i + 0.5) * dx, (j + 0.5) * dx, (k + 0.5) * dx);
        if ((x - centre).norm() >= R + 0.5 * dx) w.add_fluid_particle(x, vec3::Zero());
      }
  return w;
}
dem::Solver<Law> one_grain(const vec3& v) {
  dem::solver_options o;
  o.max_impact_speed_m_s = 300;
  dem::Solver<Law> d(Law(garnet, garnet, 0.5, 0.3), Law(garnet, garnet, 0.5, 0.3), dem::NoRolling{}, o);
  d.add_grain(centre, v, R, rho_g);
  return d;
}
vec3 water_momentum(const Water& w) {
  vec3 p = vec3::Zero();
  for (std::size_t j = 0; j < w.size(); ++j)
    if (w.kinds()[j] == static_cast<std::uint8_t>(sph::kind::fluid)) p += w.masses()[j] * w.velocities()[j];
  return p;
}
}  // namespace

TEST_CASE("coupling: SPH-DEM penalty: a resolved sphere driven into still water decelerates and the water gains exactly its lost momentum" *
          doctest::test_suite("slow")) {
  // A garnet sphere of diameter 6 dx starts at 200 m/s inside a still, free cube of water (no
  // walls, no gravity) and travels 2.4 dx in 0.6 us. The only external force on the grain is the
  // penalty contact and the water's internal forces are pairwise antisymmetric, so grain + water
  // momentum is conserved; each contact force enters both sides once, so the sum holds to
  // round-off at every step.
  const vec3 v0(0, 0, 200);
  Simulation sim(water_with_hole(), one_grain(v0), none{}, coupling::SphDemPenalty{});
  const real mg = sim.dem().grains().span<field::mass>()[0];
  const vec3 p0 = mg * v0 + water_momentum(sim.sph());
  double worst_balance = 0, min_clearance = 1e9, max_overlap = 0;
  while (sim.time_s() < 0.6e-6) {
    sim.step();
    const vec3 xg = sim.dem().grains().span<field::position<3>>()[0];
    const vec3 vg = sim.dem().grains().span<field::velocity<3>>()[0];
    worst_balance = std::max(worst_balance, (mg * vg + water_momentum(sim.sph()) - p0).norm());
    const auto xs = sim.sph().positions();
    for (std::size_t j = 0; j < xs.size(); ++j) min_clearance = std::min(min_clearance, (xs[j] - xg).norm() - R);
    max_overlap = std::max(max_overlap, sim.coupling<0>().max_overlap_ratio());
  }
  const vec3 vg = sim.dem().grains().span<field::velocity<3>>()[0];
  const double lost = mg * (v0.z() - vg.z());
  // Potential-flow added mass of a sphere, m_a = rho_w V / 2: an impulsively started sphere in
  // still incompressible water keeps m / (m + m_a) of its speed, i.e. loses 0.109 v0 here.
  const double added_mass_loss = 1 - 1 / (1 + 0.5 * rho_w / rho_g);
  const double s = 0.5 * dx;
  MESSAGE("v/v0 " << vg.z() / v0.z() << " (added mass: " << 1 - added_mass_loss << "), max overlap / s " << max_overlap
                  << ", min clearance / dx " << min_clearance / dx << ", momentum balance " << worst_balance << " of " << lost);
  REQUIRE(lost > 0);
  CHECK((water_momentum(sim.sph()).z()) > 0);                  // the water gained what the grain lost...
  CHECK(worst_balance <= 1e-9 * lost);                         // ...exactly: round-off of ~4000 summed momenta
  CHECK(min_clearance > 0);                                    // no water particle centre inside the sphere
  // The elastic impact estimate of the overlap, (v0 / c0) dx (header): 0.27 s here; 1.5 x for the
  // water pushing from behind and the lattice's uneven first contact.
  CHECK(max_overlap < 1.5 * (v0.z() / c0) * dx / s);
  // The order of the deceleration: the added-mass loss is for an incompressible, attached flow;
  // here the impulse is delivered acoustically over several R / c0 (part carried off by the wave),
  // the penalty cannot pull so the wake separates, and the sphere is only 3 dx in radius on a
  // rough lattice hole: each changes the loss by tens of percent, so only [0.5, 1.5] of it.
  const double loss = 1 - vg.z() / v0.z();
  CHECK(loss > 0.5 * added_mass_loss);
  CHECK(loss < 1.5 * added_mass_loss);
}

TEST_CASE("coupling: SPH-DEM penalty rejects out-of-range parameters by name") {
  coupling::sph_dem_penalty_options p;
  p.stiffness_factor = 0;
  CHECK_THROWS_WITH_AS(coupling::SphDemPenalty{p}, doctest::Contains("stiffness_factor"), awj::invalid_argument);
  p = {};
  p.damping_ratio = 2;
  CHECK_THROWS_WITH_AS(coupling::SphDemPenalty{p}, doctest::Contains("damping_ratio"), awj::invalid_argument);
}

TEST_CASE("coupling: SPH-DEM penalty reaches grains larger than the SPH support through its own cell list") {
  // A grain of radius 0.3 mm (reach 0.325 mm > support 0.13 mm) overlapping a single still water
  // particle by 10 um: one contact, force k delta along the line of centres (no damping at rest).
  sph::solver_options<3> st;
  st.dx_m = dx;
  st.h_m = 1.3 * dx;
  Water w({}, eos::Tait(rho_w, c0), sph::MolteniColagrossi2009(0.1), st);
  const vec3 xg(0, 0, 0);
  w.add_fluid_particle(vec3(0, 0, 0.3e-3 + 0.5 * dx - 10e-6), vec3::Zero());
  w.add_fluid_particle(vec3(0, 0, 0.3e-3 + 0.5 * dx + 10e-6), vec3::Zero());  // just out of reach
  dem::solver_options o;
  dem::Solver<Law> d(Law(garnet, garnet, 0.5, 0.3), Law(garnet, garnet, 0.5, 0.3), dem::NoRolling{}, o);
  d.add_grain(xg, vec3::Zero(), 0.3e-3, rho_g);
  Simulation sim(std::move(w), std::move(d), none{}, coupling::SphDemPenalty{});
  sim.coupling<0>().before_step(sim, 0.0);
  const double k = rho_w * c0 * c0 * dx;
  CHECK(sim.coupling<0>().contacts() == 1);
  CHECK(sim.dem().external_force()[0].z() == doctest::Approx(-k * 10e-6).epsilon(1e-9));
  CHECK(sim.coupling<0>().force_on_water_N().z() == doctest::Approx(k * 10e-6).epsilon(1e-9));
}

namespace {
// A 600 m/s jet of the nozzle's orifice (0.33 mm) at the nozzle's two-way resolution and water
// (dx = 55 um, h = 1.3 dx, Tait at c0 = 1480 m/s with the -0.1 MPa cavitation floor), injected at
// z = 0 and pre-filled to z = 2 mm, with one 180 um garnet grain (m = 1.25e-8 kg) at (x0, 0, 0.8 mm)
// moving at v0 (awj/cases/nozzle_two_way.hpp builds its window the same way).
struct jet_case {
  static constexpr double dxj = 55e-6, U = 600, rjet = 165e-6, Rg = 90e-6;
  static Water water(const vec3& xg) {
    sph::solver_options<3> st;
    st.dx_m = dxj;
    st.h_m = 1.3 * dxj;
    st.density_ratio_max = 1.5;
    Water w({}, eos::Tait(rho_w, c0, 7, -1.0e5), sph::MolteniColagrossi2009(0.1), st);
    const int layers = static_cast<int>(std::ceil(w.support_radius_m() / dxj - 1e-9));
    w.add_inlet(sph::CircularInlet<3>(vec3(0, 0, -layers * dxj), vec3(0, 0, 1), rjet, U));
    for (double z = 0.5 * dxj; z < 2e-3; z += dxj)
      for (int a = 0; a < n(); ++a)
        for (int b = 0; b < n(); ++b) {
          const vec3 x(offset(a), offset(b), z);
          if (std::hypot(x.x(), x.y()) < rjet && (x - xg).norm() >= Rg + 0.5 * dxj) w.add_fluid_particle(x, vec3(0, 0, U));
        }
    sph::OutflowBox<3> ob{vec3(-1e-3, -1e-3, -(layers + 2) * dxj), vec3(1e-3, 1e-3, 2e-3)};
    ob.max_radius_m = 1e-3;
    w.set_outflow(ob);
    return w;
  }
  static int n() { return static_cast<int>(std::floor(2 * rjet / dxj + 1e-9)); }  // the inlet's lattice: 6 across
  static double offset(int a) { return (a - 0.5 * (n() - 1)) * dxj; }
  // The one-way rung's drag ODE at the jet speed: Schiller-Naumann at Re > 1000 (C_d = 0.44),
  // m dv/dt = k m (U - v)^2, k = 3 rho_w C_d / (4 rho_g d) = 446 1/m: v(t) = U - U / (1 + k U t).
  static double ode_speed(double t) {
    const double k = 3 * rho_w * 0.44 / (4 * rho_g * 2 * Rg);
    return U - U / (1 + k * U * t);
  }
};
}  // namespace

TEST_CASE("coupling: SPH-DEM penalty: a 600 m/s SPH jet carries a grain on its axis but turns back one arriving from the side at 10 m/s" * doctest::test_suite("validation slow")) {
  // Why the nozzle's SPH window entrains few grains (docs/validation/two-way-window.md): the grains
  // reach the jet from the side inlet at about 10 m/s and only touch it.
  const dem::elastic_material garnet_m{250e9, 0.27};
  auto run = [&](const vec3& x0, const vec3& v0, double t_end, double& x_first, double& x_min) {
    dem::solver_options o;
    o.max_impact_speed_m_s = 630;
    dem::Solver<Law> d(Law(garnet_m, garnet_m, 0.5, 0.3), Law(garnet_m, garnet_m, 0.5, 0.3), dem::NoRolling{}, o);
    d.add_grain(x0, v0, jet_case::Rg, rho_g);
    Simulation sim(jet_case::water(x0), std::move(d), none{}, coupling::SphDemPenalty{});
    x_first = NAN, x_min = 1e9;
    while (sim.time_s() < t_end) {
      sim.step();
      const real x = sim.dem().grains().span<field::position<3>>()[0].x();
      if (sim.coupling<0>().contacts() > 0 && std::isnan(x_first)) x_first = x;
      x_min = std::min<double>(x_min, x);
    }
    return vec3(sim.dem().grains().span<field::velocity<3>>()[0]);
  };
  const double t = 2e-6, v_ode = jet_case::ode_speed(t);  // 209 m/s
  double xf = 0, xm = 0;
  // 1. At rest on the axis: carried. The penalty's drag is the order of the drag law's, not
  // exactly it: the jet is only 1.8 grain diameters wide (water escapes sideways: less), the
  // contact shell of dx/2 widens the grain to R + dx/2 (more; measured at 3 us: 1.38 x the ODE's
  // speed at dx = 55 um, 1.15 x at 41 um, 1.00 x at 27.5 um), and the first impact is a water
  // hammer (more). So only the order: at least half the ODE's speed.
  const vec3 va = run(vec3(0, 0, 0.8e-3), vec3::Zero(), t, xf, xm);
  // 2. From the side at 10 m/s toward the axis, starting 1 um outside the contact reach of the
  // jet's outermost particles (lattice x = 137.5 um, reach R + dx/2): the deflected jet water
  // pushes it out. Continuum estimate of how deep it gets: the radial force at an overlap delta is
  // about rho U^2 times the jet section the grain intercepts, (4/3) sqrt(2 R delta) delta, whose
  // work (8/15) rho U^2 sqrt(2 R) delta^(5/2) takes the grain's radial energy m v^2 / 2 at
  // delta* = (15 m v^2 / (16 rho U^2 sqrt(2 R)))^(2/5) = 9.0 um = 0.10 R. A lattice surface is
  // harder than that (each contact intercepts a whole stream tube of dx^2), so the SPH grain
  // stops earlier (measured 3.5-4.6 um at dx = 82.5-27.5 um); we ask only that it stays out of the
  // jet: turned back within 0.25 R of its first contact. The axial speed it takes during the ~1 us
  // contact: rho U^2 A(delta*) t / m ~ 10 m/s, against the ODE's 209 m/s in the same 2 us.
  const double x0 = jet_case::offset(jet_case::n() - 1) + jet_case::Rg + 0.5 * jet_case::dxj + 1e-6;
  const vec3 vb = run(vec3(x0, 0, 0.8e-3), vec3(-10, 0, 0), t, xf, xm);
  const double depth = xf - xm;
  MESSAGE("on the axis: v_z " << va.z() << " m/s (drag ODE " << v_ode << "); from the side: v_x " << vb.x() << " m/s, v_z " << vb.z()
                              << " m/s, depth after first contact " << depth * 1e6 << " um (estimate 9.0 um)");
  CHECK(va.z() > 0.5 * v_ode);
  CHECK(std::hypot(va.x(), va.y()) < 1e-6 * va.z());  // a symmetric lattice about the grain: no side force
  REQUIRE(!std::isnan(xf));                             // it did touch the jet
  CHECK(vb.x() > 0);                                    // turned back, moving away from the axis
  CHECK(depth > 0);
  CHECK(depth < 0.25 * jet_case::Rg);
  CHECK(vb.z() < 0.1 * v_ode);  // bounced, not carried
}
