#include <doctest/doctest.h>

#include <awj/core/units.hpp>
#include <initializer_list>

#include "../approx.hpp"

using namespace awj::units;

// Each conversion is a single correctly rounded operation, so it must equal the same literal
// written in SI exactly (the compiler rounds the literal; the multiplication rounds the same
// exact product), not just within a tolerance.
TEST_CASE("core: unit conversions to SI are exact") {
  CHECK(mm(1.0) == 1e-3);
  CHECK(um(1.0) == 1e-6);
  CHECK(MPa(360.0) == 360e6);   // 360e6 is exactly representable and so is the product
  CHECK(GPa(550.0) == 550e9);
  CHECK(kg_per_min(0.18) == 0.18 / 60.0);
  CHECK(kg_per_min(60.0) == 1.0);
  CHECK(us(1.0) == 1e-6);
  CHECK(celsius(0.0) == 273.15);
  CHECK(deg(180.0) == doctest::Approx(pi).epsilon(1e-16));
  static_assert(MPa(1.0) == 1e6, "constexpr");
}

TEST_CASE("core: unit conversions round-trip") {
  for (double v : {0.045, 0.09, 0.135, 0.18, 80.0, 240.0, 3.0, 360.0}) {
    CHECK(to_kg_per_min(kg_per_min(v)) == awj::test::rel(v).epsilon(1e-15));
    CHECK(to_mm_per_min(mm_per_min(v)) == awj::test::rel(v).epsilon(1e-15));
    CHECK(to_mm(mm(v)) == awj::test::rel(v).epsilon(1e-15));
    CHECK(to_MPa(MPa(v)) == awj::test::rel(v).epsilon(1e-15));
    CHECK(to_deg(deg(v)) == awj::test::rel(v).epsilon(1e-15));
  }
  CHECK(mm_per_min(60000.0) == 1.0);  // 60 000 mm/min = 1 m/s
}
