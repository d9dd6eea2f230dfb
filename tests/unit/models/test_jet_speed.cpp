#include <doctest/doctest.h>

#include <awj/core/units.hpp>
#include <awj/models/jet_speed.hpp>

#include "../approx.hpp"

using namespace awj;

// docs/reference-data.md, "Jet speed from pressure": ideal (Cv = 1) speeds with rho0 = 998.2,
// c0 = 1480, n = 7. The table is rounded to 1 m/s, so we check within 1 m/s.
TEST_CASE("models: jet speed table reproduced to 1 m/s (Bernoulli and compressible Tait)" * doctest::test_suite("validation")) {
  CHECK(std::abs(models::bernoulli_speed_m_s(units::MPa(200)) - 633.0) <= 1.0);
  CHECK(std::abs(models::bernoulli_speed_m_s(units::MPa(360)) - 849.0) <= 1.0);
  CHECK(std::abs(models::compressible_speed_m_s(units::MPa(200)) - 621.0) <= 1.0);
  CHECK(std::abs(models::compressible_speed_m_s(units::MPa(360)) - 824.0) <= 1.0);
}

TEST_CASE("models: compressible jet speed tends to Bernoulli at low pressure") {
  // The Tait correction is O(p/B): at 1 MPa (p/B = 3e-3) the two agree to about 0.1 %.
  const double p = units::MPa(1.0);
  CHECK(models::compressible_speed_m_s(p) == doctest::Approx(models::bernoulli_speed_m_s(p)).epsilon(2e-3));
  CHECK(models::compressible_speed_m_s(p) < models::bernoulli_speed_m_s(p));
}

TEST_CASE("models: jet speed rejects bad input by name") {
  CHECK_THROWS_WITH_AS(models::bernoulli_speed_m_s(-1.0), doctest::Contains("pressure_Pa"), awj::invalid_argument);
  CHECK_THROWS_WITH_AS(models::compressible_speed_m_s(1e6, {}, 1.2), doctest::Contains("Cv"), awj::invalid_argument);
  CHECK_THROWS_AS(models::orifice_mass_flow_kg_s(1e8, 0.0, 0.7), awj::invalid_argument);
  // mass flow = Cd * area * rho0 * v: linear in Cd and in the orifice area.
  const double m1 = models::orifice_mass_flow_kg_s(units::MPa(360), units::mm(0.33), 0.7);
  CHECK(models::orifice_mass_flow_kg_s(units::MPa(360), units::mm(0.66), 0.7) == doctest::Approx(4 * m1));
  CHECK(models::orifice_mass_flow_kg_s(units::MPa(360), units::mm(0.33), 0.35) == awj::test::rel(m1 / 2));
}
