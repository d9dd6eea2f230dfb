// FEM grain-stream and crater tests: the force of a stream of grains on a plate is their momentum
// flux; the crater measure counts the live surface only; the mesh helpers of the plate.
#include <doctest/doctest.h>

#include <awj/fem.hpp>
#include <awj/fem/crater.hpp>
#include <awj/cases/plate_stream.hpp>
#include <cmath>

#include "../approx.hpp"

using namespace awj;
using namespace awj::fem;
using namespace awj::cases;
using namespace awj::eos;

namespace {
// A small version of the study's plate (cases/plate_stream.hpp): 1.2 x 1.2 x 0.4 mm, 60 um elements
// under a 0.5 mm footprint, non-reflecting sides and bottom; grains 180 um, 600 m/s. The mass
// flow is 4 x the study's 0.18 kg/min so that six grains arrive in 6.2 us (one every 1.04 us,
// each contact about 0.3 us): the balance below holds for any flow, this one keeps the test cheap.
plate_stream_case small_plate() {
  plate_stream_case c;
  c.width_m = 1.2e-3;
  c.thickness_m = 0.4e-3;
  c.footprint_diameter_m = 0.5e-3;
  c.core_width_m = 0.6e-3;
  c.core_element_m = 60e-6;
  c.n_outer = 2;
  c.nz = 4;
  c.mass_flow_kg_s = 4 * 0.18 / 60.0;
  // 60 um elements do not resolve a 90 um grain's contact (it loads a few nodes and feeds the
  // one-point elements' hourglass modes); this test is about the momentum balance, so the
  // hourglass check is relaxed (the example runs the study's plate with 40 um elements).
  c.hourglass_limit = 10.0;
  return c;
}
}  // namespace

// ~3 s of CPU in Release (1100 steps of 1400 elements with contact), over 10 s of wall time on the
// loaded machine: "slow" (skipped under ASan)
TEST_CASE("fem: the mean force of a grain stream on the plate is the momentum flux mdot (1 + e) v" * doctest::test_suite("validation slow")) {
  auto c = small_plate();
  const real R = 0.5 * c.grain_diameter_m, m = c.grain_density_kg_m3 * 4.0 / 3.0 * units::pi * R * R * R;
  const index_t N = 6;
  c.end_time_s = real(N) * m / c.mass_flow_kg_s;  // exactly N release intervals
  const auto r = run_plate_stream(c);
  MESSAGE("grains " << r.grains_released << " (done " << r.grains_completed << "), e_eff " << r.e_eff << ", mean grain force "
                    << r.mean_grain_force_N << " N, mdot (1 + e) v " << r.predicted_mean_grain_force_N << " N, mdot v "
                    << r.momentum_flux_N << " N, peak " << r.peak_force_N << " N, peak von Mises " << r.peak_von_mises_Pa * 1e-6
                    << " MPa (125 um cells " << r.peak_von_mises_study_cells_Pa * 1e-6 << " MPa), steps " << r.steps);
  REQUIRE(r.status == "ok");
  // every grain released in the N intervals has hit and left (contact 0.3 us << interval 1.04 us)
  CHECK(r.grains_released == N);
  CHECK(r.grains_completed == N);
  // Over exactly N release intervals the N grains' impulse on the plate is sum m v (1 + e_i), so
  // the mean force is mdot (1 + e_eff) v with mdot = N m / T the nominal flow. What can differ:
  // the impulse is booked as force x step while the spheres are advanced with the average of two
  // steps (a relative difference of the order of the step change, < 1e-3 here), and a grain
  // released between steps starts up to one step late (it is placed where it would be, so its
  // impulse is unchanged). Bound 1 %: a force applied to one side only, a lost or double-counted
  // contact, or a release schedule off by one grain (17 %) is far outside it.
  CHECK(r.mean_grain_force_N == doctest::Approx(r.predicted_mean_grain_force_N).epsilon(0.01));
  // A plastic impact: 1/2 rho_g v^2 = 0.74 GPa is above the C45 flow stress, the grains lose most
  // of their normal momentum (Johnson's fully plastic estimate, e ~ 1.7 sqrt(Y / E*) (rho v^2 /
  // 2Y)^(-1/8), gives about 0.12); 0 < e < 0.5 brackets it with room for the coarse mesh.
  CHECK(r.e_eff > 0);
  CHECK(r.e_eff < 0.5);
  CHECK(r.max_plastic_strain > 0);
  // von Mises is a norm of the deviator, so the von Mises of a cell average is at most the
  // average (and the maximum) of the elements' values: the study-resolution peak cannot exceed
  // the element peak.
  CHECK(r.peak_von_mises_study_cells_Pa <= r.peak_von_mises_Pa * (1 + 1e-12));
  CHECK(r.peak_von_mises_study_cells_Pa > 0);
}

TEST_CASE("fem: the water pressure load integrates to the jet momentum flux rho A v^2" * doctest::test_suite("validation")) {
  // Gaussian p0 exp(-2 r^2 / d^2), p0 = rho v^2 / 2: its integral over the plane is rho (pi d^2 /
  // 4) v^2, over the square |x|, |y| < W / 2 that times erf(sqrt 2 (W / 2) / d)^2 (0.9994 for
  // the 1.2 mm plate). The nodal loads are the exact integrals over the nodes' tributary
  // rectangles, which must tile the top face, so their sum is the square's integral to
  // round-off; a gap or overlap of one tributary strip of the 60 um core would be several %.
  // Bound 1e-9 (sums of ~200 terms in double precision).
  auto c = small_plate();
  c.water_speed_m_s = 600;
  c.end_time_s = 1e-9;
  const auto r = run_plate_stream(c);
  const real F = c.water_density_kg_m3 * units::pi * c.water_diameter_m * c.water_diameter_m / 4 * 600.0 * 600.0 *
                 std::pow(std::erf(std::sqrt(2.0) * 0.5 * c.width_m / c.water_diameter_m), 2);
  MESSAGE("water force " << r.water_force_N << " N, rho A v^2 erf^2 " << F << " N");
  CHECK(r.water_force_N == doctest::Approx(F).epsilon(1e-9));
}

namespace {
// One 180 um garnet grain at 600 m/s, 30 degrees from the normal, on a coarse C45 block of
// n_xy x n_xy x n_z elements with an erosion cap at plastic strain 1: elements under the grain
// erode and their nodes that belong to no live element fly free (they keep mass and momentum).
// The crater depth is measured on the live surface: its floor can lie below the grain's deepest
// point only by the layer the grain exposed by eroding it (one element height at most, 2
// elements with the compression of the layers above), plus the penalty's node overlap (< 1 um).
void check_crater_measure(index_t n_xy, index_t n_z) {
  solver_options opt;
  opt.erosion_plastic_strain = 1.0;
  opt.hourglass_energy_limit = 10.0;  // coarse contact: this test is about the measure
  const real block = 0.4e-3;
  const grading g_c{4.0, grading::end::centre}, g_z{4.0, grading::end::max};
  auto mesh = box_mesh(vec3(-0.5 * block, -0.5 * block, -0.5 * block), vec3(block, block, 0.5 * block), {n_xy, n_xy, n_z}, {g_c, g_c, g_z});
  const auto zs = graded_coordinates(0.5 * block, n_z, g_z);
  const real h_top = zs[static_cast<std::size_t>(n_z)] - zs[static_cast<std::size_t>(n_z) - 1];
  Solver<JohnsonCook1983, MieGruneisen, FlanaganBelytschkoStiffness1981, JohnsonCookDamage1985> s(
      std::move(mesh), JohnsonCook1983(plate_stream_case::c45()), MieGruneisen(7850, 4569, 1.49, 2.17),
      FlanaganBelytschkoStiffness1981(0.05), JohnsonCookDamage1985(JohnsonCookDamage1985::steel_1045()), opt);
  s.non_reflecting_faces([](const vec3&, const vec3& n) { return n.z() < 0.5; });
  rigid_sphere g;
  g.radius_m = 90e-6;
  g.mass_kg = 4100 * 4.0 / 3.0 * units::pi * std::pow(g.radius_m, 3);
  const real a = units::deg(30.0);
  g.velocity_m_s = vec3(600 * std::sin(a), 0, -600 * std::cos(a));
  g.position_m = vec3(0, 0, g.radius_m + 0.5e-6);
  s.add_sphere(g);
  real deepest = 0;  // deepest point of the grain below the top plane
  for (int k = 0; k < 20000; ++k) {
    s.step();
    deepest = std::max(deepest, -(s.spheres()[0].position_m.z() - g.radius_m));
    if (!s.impacts().empty() && !s.impacts()[0].active && s.time_s() > s.impacts()[0].end_s + 0.05e-6) break;
  }
  REQUIRE(!s.impacts().empty());
  CHECK(!s.impacts()[0].active);
  // free nodes: in no live element
  std::vector<int> live(static_cast<std::size_t>(s.node_count()), 0);
  for (index_t e = 0; e < s.element_count(); ++e)
    if (s.alive(e))
      for (index_t id : s.conn(e)) ++live[static_cast<std::size_t>(id)];
  real free_depth = 0;
  index_t free_nodes = 0;
  for (index_t i = 0; i < s.node_count(); ++i)
    if (!live[static_cast<std::size_t>(i)]) {
      ++free_nodes;
      free_depth = std::max(free_depth, -s.positions()[i].z());
    }
  const crater_measure cm = measure_crater(s, 0.0);
  MESSAGE("eroded " << s.eroded().elements << " elements, " << free_nodes << " free nodes (deepest " << free_depth * 1e6
                    << " um), crater depth " << cm.depth_m * 1e6 << " um, grain deepest " << deepest * 1e6 << " um, top layer "
                    << h_top * 1e6 << " um, crater volume " << cm.volume_m3 * 1e18 << " um3, eroded " << s.eroded().volume_m3 * 1e18
                    << " um3, pile-up " << cm.pile_up_m3 * 1e18 << " um3");
  REQUIRE(s.eroded().elements > 0);
  CHECK(free_nodes > 0);
  CHECK(cm.depth_m > 0);
  CHECK(cm.depth_m <= deepest + 2 * h_top + 1e-6);
  // the cavity holds at least the room of the elements it lost minus their compression before
  // deletion (plastic flow is isochoric; the elastic volume change at GPa pressures is < 1 %),
  // here bounded loosely by half of their reference volume
  CHECK(cm.volume_m3 > 0.5 * s.eroded().volume_m3);
}
}  // namespace

TEST_CASE("fem: the crater measure counts only the live surface and not the free nodes of eroded elements" *
          doctest::test_suite("slow")) {
  check_crater_measure(16, 8);
}

TEST_CASE("fem: the crater measure on a coarse block counts only the live surface (a small scene)") {
  // 8 x 8 x 4 elements: an eighth of the slow case's, twice their size, so that the sanitizer
  // build, which skips slow tests, runs the crater measure, erosion and the free nodes
  check_crater_measure(8, 4);
}

TEST_CASE("fem: core-graded coordinates have a uniform core and sizes growing from it to the ends") {
  const auto x = core_graded_coordinates(10e-3, 1.12e-3, 28, 6);
  REQUIRE(x.size() == 41);
  CHECK(x.front() == 0.0);
  CHECK(x.back() == awj::test::rel(10e-3).epsilon(1e-14));
  const real h = 1.12e-3 / 28;
  for (std::size_t i = 6; i < 34; ++i) CHECK(x[i + 1] - x[i] == awj::test::rel(h).epsilon(1e-9));
  for (std::size_t i = 34; i + 1 < x.size(); ++i) CHECK(x[i + 1] - x[i] > x[i] - x[i - 1]);
  for (std::size_t i = 0; i < 20; ++i) CHECK(x[i + 1] - x[i] == awj::test::rel(x[40 - i] - x[39 - i]).epsilon(1e-9));
  CHECK_THROWS_AS(core_graded_coordinates(1e-3, 0.9e-3, 10, 6), awj::invalid_argument);  // outer cells smaller than the core's
  const real r = geometric_ratio_for(2e-3, 40e-6, 10);
  real sum = 0, t = 40e-6;
  for (int k = 0; k < 10; ++k, t *= r) sum += t;
  CHECK(sum == awj::test::rel(2e-3).epsilon(1e-10));
}
