// Relative comparison for the tests: awj::test::rel(x).
//
// doctest::Approx(x).epsilon(e) passes when |a - x| < e * (scale + max(|a|, |x|)), and its scale is
// 1 unless set: an absolute floor of e in the unit of x. awj computes in SI units, where many
// quantities are far below 1 (a grain's volume 1e-12 m^3, its mass 1e-8 kg, a time step 1e-7 s,
// an overlap 1e-9 m, a contact force 1e-4 N): there the floor e can exceed the quantity itself and
// the check cannot fail. rel(x) sets the scale to 0, so that the check passes when
// |a - x| < e * max(|a|, |x|): a tolerance relative to the magnitude whatever the unit.
//
//   CHECK(volume_m3 == awj::test::rel(expected_m3).epsilon(1e-12));
//
// Where the expected value is 0 no relative tolerance exists: state the absolute one in the unit of
// the quantity, CHECK(std::abs(a - b) <= tol).
#pragma once

#include <doctest/doctest.h>

namespace awj::test {

inline doctest::Approx rel(double x) { return doctest::Approx(x).scale(0.0); }

}  // namespace awj::test
