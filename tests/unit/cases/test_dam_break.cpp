// The dam-break scene (awj/cases/dam_break.hpp): Martin & Moyce's column in its channel.
#include <doctest/doctest.h>

#include <awj/cases/dam_break.hpp>
#include <awj/core/errors.hpp>
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "../approx.hpp"

using namespace awj;

TEST_CASE("cases: the dam-break column is a wide and 2a high and its front starts at a") {
  // 2D, 15 particles across a: a lattice of 15 x 30 fluid particles at dx / 2 from the column's
  // sides, so the front (the last column plus half a spacing) is at a exactly (round-off)
  cases::dam_break_run<2> scene(15);
  const auto& sim = scene.solver();
  std::size_t fluid = 0;
  const auto kd = sim.kinds();
  for (std::size_t i = 0; i < sim.size(); ++i) fluid += kd[i] == static_cast<std::uint8_t>(sph::kind::fluid);
  CHECK(fluid == 15 * 30);
  CHECK(scene.front_m() == awj::test::rel(0.05715).epsilon(1e-12));
  CHECK(scene.options().dx_m == awj::test::rel(0.05715 / 15).epsilon(1e-14));
  // the sound speed 20 sqrt(2 g a) = 21.18 m/s, ten times the largest free-fall speed sqrt(2 g 2a)
  CHECK(scene.c0_m_s() == awj::test::rel(20 * std::sqrt(2 * 9.81 * 0.05715)).epsilon(1e-14));
  // 3D: a slice 8 spacings deep, periodic across it
  cases::dam_break_run<3> slice(8);
  CHECK(slice.options().periodic_axis == 1);
  CHECK(slice.options().periodic_hi_m == awj::test::rel(0.05715).epsilon(1e-14));
  std::size_t fluid3 = 0;
  const auto kd3 = slice.solver().kinds();
  for (std::size_t i = 0; i < slice.solver().size(); ++i) fluid3 += kd3[i] == static_cast<std::uint8_t>(sph::kind::fluid);
  CHECK(fluid3 == 8 * 8 * 16);
}

TEST_CASE("cases: the dam break refuses a resolution outside 8 to 200 particles across a by name") {
  CHECK_THROWS_WITH_AS(cases::dam_break_run<2>(7), "awj: invalid dam break particles per a = 7; valid range: [8, 200]", awj::invalid_argument);
  CHECK_THROWS_WITH_AS(cases::dam_break_run<3>(201), "awj: invalid dam break particles per a = 201; valid range: [8, 200]", awj::invalid_argument);
}
