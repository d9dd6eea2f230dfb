// The grain-impact case (awj/cases/grain_impact.hpp): one rigid garnet grain on the C45 block.
#include <doctest/doctest.h>

#include <awj/cases/grain_impact.hpp>
#include <awj/core/units.hpp>
#include <cmath>
#include <string>
#include <vector>

#include "../approx.hpp"

using namespace awj;

namespace {
// runs a case to its end as examples/grain_impact does
cases::grain_impact_result run_case(const cases::grain_impact& c, bool& gone) {
  cases::grain_impact_run run(c);
  while (run.solver().time_s() < c.end_s() && !run.grain_gone()) run.solver().step();
  gone = run.grain_gone();
  return run.measure();
}
}  // namespace

TEST_CASE("cases: a grain on the C45 block conserves energy and rebounds slower than it came") {
  // A coarse block (12 x 12 x 6 elements) at 100 m/s, normal and at 30 degrees. Energy: what the
  // grain lost (its speeds before and after) is what the block holds (internal, kinetic,
  // hourglass), what the absorbing faces took and what left with eroded elements. The contact
  // work is booked step by step with first-order accuracy in the step (a few hundred steps per
  // contact), an error of the order of 1/N of the work; measured 0.05 % (normal) and 0.14 %
  // (30 degrees): bound 0.5 %.
  for (double angle : {0.0, 30.0}) {
    CAPTURE(angle);
    const cases::grain_impact c{.n = 12, .nz = 6, .hourglass_energy_limit = 0.3, .speed_m_s = 100, .angle_deg = angle};
    bool gone = false;
    const cases::grain_impact_result r = run_case(c, gone);
    CHECK(gone);  // the grain left the block before end_s()
    const double lost = r.grain_energy_lost_J;
    const double held = r.internal_energy_J + r.block_kinetic_J + r.boundary_absorbed_J + r.hourglass_J + r.eroded_kinetic_J;
    MESSAGE("grain lost " << lost << " J, block and faces hold " << held << " J");
    REQUIRE(lost > 0);
    CHECK(std::abs(held - lost) < 0.005 * lost);
    // an elastic-plastic impact: the grain comes back, slower
    CHECK(r.impact.rebound_velocity_m_s.norm() > 0);
    CHECK(r.impact.rebound_velocity_m_s.norm() < c.speed_m_s);
    // the crater is there and within the block's top elements' reach (a positive depth below the
    // top plane, smaller than the grain's radius at 100 m/s)
    CHECK(r.crater_depth_m > 0);
    CHECK(r.crater_depth_m < 0.5 * c.grain_diameter_m);
  }
}

TEST_CASE("cases: the grain-impact row holds every column and its estimate is m v^2 over 2 H") {
  const cases::grain_impact c{.speed_m_s = 300, .angle_deg = 30};
  // the estimate from the grain's mass rho pi d^3 / 6 (4100 kg/m3, 180 um): 1.252e-8 kg
  const double m = 4100 * units::pi * std::pow(180e-6, 3) / 6;
  CHECK(c.grain_mass_kg() == awj::test::rel(m).epsilon(1e-14));
  cases::grain_impact_result r;
  r.estimate_m3 = 1e-15;
  r.crater_volume_m3 = 2e-15;
  r.internal_energy_J = 4e-6;
  const std::vector<std::string> cells = cases::grain_impact_cells(c, r, "stopped: a, b");
  REQUIRE(cells.size() == cases::grain_impact_columns().size());
  CHECK(cells[0] == "300");
  CHECK(cells[1] == "30");
  CHECK(cells[7] == "1000");   // um3
  CHECK(cells[20] == "2");     // GPa: 4e-6 J over 2e-15 m3
  CHECK(cells.back() == "stopped: a; b");  // no comma inside a csv cell
}
