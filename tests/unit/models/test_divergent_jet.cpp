// Tests of the divergent bore jet (models/divergent_jet.hpp): its flux against closed forms and a
// Monte Carlo sample of the same ballistic spread, and the kerf's top edge it sets against the
// edge criterion solved independently.
#include <doctest/doctest.h>

#include <awj/cases/kerf_case.hpp>
#include <awj/core/units.hpp>
#include <awj/models.hpp>
#include <awj/wear.hpp>
#include <cmath>
#include <cstddef>
#include <random>
#include <vector>

#include "../approx.hpp"

using namespace awj;

namespace divergent_jet_test {
// Trapezoidal moments integral 2 pi r^k f(r) r dr of the jet's flux over its support, on m panels.
double moment(const models::DivergentBoreJet& jet, int k, int m = 20000) {
  const double S = jet.support_radius_m(0);
  double sum = 0;
  for (int i = 0; i < m; ++i) {
    const double r0 = S * i / m, r1 = S * (i + 1) / m;
    sum += 0.5 * (r1 - r0) * 2 * units::pi * (std::pow(r0, k + 1) * jet.flux_per_m2(r0, 0) + std::pow(r1, k + 1) * jet.flux_per_m2(r1, 0));
  }
  return sum;
}

// A law that removes c m^3 per kg whatever the speed and angle: the kerf equation is then linear,
// dd/dx_c = Phi c, and the depth after a pass is c times the mass per unit area the pass brings.
struct constant_volume_law {
  static constexpr const char* name = "constant volume per kg";
  double c = 0;
  double volume_m3(const wear::impact& e) const { return c * e.mass_kg; }
};
}  // namespace divergent_jet_test

TEST_SUITE("validation") {
  TEST_CASE("models: a divergent bore jet's flux integrates to one with the mean square radius of the bore plus twice the spread's variance") {
    // The landing points are the exit point (uniform on the bore's disc: mean square radius
    // a^2 / 2) plus an independent 2-D Gaussian displacement (variance s^2 per direction): the
    // mass is one and the mean square radius a^2 / 2 + 2 s^2 exactly. The table's linear
    // interpolation (dr = (a + 8 s) / 399) and the trapezoidal sum here err by O(dr^2 f'' / f),
    // about (dr / s)^2 / 8 = 3e-3 at s = a / 10 at the fringe's curvature, which holds a few % of
    // the mass, and the mass outside a + 8 s is dropped (under 1e-14): measured 4e-5 on the
    // mass and 1.1e-4 on the second moment at most; 4e-4 and 1e-3.
    const double a = units::mm(0.51);
    for (double s : {0.1 * a, 0.5 * a, 2.0 * a}) {
      const models::DivergentBoreJet jet(a, s);
      const double m0 = divergent_jet_test::moment(jet, 0), m2 = divergent_jet_test::moment(jet, 2);
      MESSAGE("s / a = ", s / a, ": mass ", m0, ", mean square radius / (a^2/2 + 2 s^2) ", m2 / (0.5 * a * a + 2 * s * s));
      CHECK(m0 == awj::test::rel(1.0).epsilon(4e-4));
      CHECK(m2 == awj::test::rel(0.5 * a * a + 2 * s * s).epsilon(1e-3));
      CHECK(jet.equivalent_radius_m() == awj::test::rel(std::sqrt(3 * (0.5 * a * a + 2 * s * s))).epsilon(1e-12));
    }
  }

  TEST_CASE("models: a divergent bore jet's axis flux is the share of a Gaussian that the bore holds") {
    // On the axis the convolution of the disc with the Gaussian is closed-form:
    // f(0) = (1 - exp(-a^2 / (2 s^2))) / (pi a^2). The table's value at r = 0 is the
    // Gauss-Legendre quadrature itself (8 nodes per panel of at most s / 4 on a smooth
    // integrand: converged to round-off): 1e-10.
    const double a = units::mm(0.51);
    for (double s : {0.05 * a, 0.3 * a, 3.0 * a}) {
      const models::DivergentBoreJet jet(a, s);
      const double exact = -std::expm1(-a * a / (2 * s * s)) / (units::pi * a * a);
      CHECK(jet.flux_per_m2(0.0, 0) == awj::test::rel(exact).epsilon(1e-10));
    }
    // no spread: the bore's disc, with its hard edge
    const models::DivergentBoreJet disc(a, 0.0);
    CHECK(disc.flux_per_m2(0.9 * a, 0) == awj::test::rel(1 / (units::pi * a * a)).epsilon(1e-15));
    CHECK(disc.flux_per_m2(1.01 * a, 0) == 0.0);
    CHECK(disc.support_radius_m(0) == a);
  }

  TEST_CASE("models: a divergent bore jet's radial flux matches a Monte Carlo sample of grains leaving the bore with Gaussian directions") {
    // A second implementation of the same jet: 10^6 grains, exit points uniform on the disc
    // (radius a sqrt(U), azimuth 2 pi U), each displaced by two independent Gaussians of standard
    // deviation s (the ballistic flight of a grain whose transverse velocity components are
    // Gaussian), binned in 12 annuli from 0 to a + 3 s. Each annulus' mass fraction is binomial:
    // its relative standard error is sqrt((1 - p) / (N p)), under 1 % for every annulus here
    // (p > 1e-4); the check is at 5 standard errors plus the table's 1e-3 (first test).
    const double a = units::mm(0.51), s = units::mm(0.052);  // the kerf case's spread at 3 mm
    const models::DivergentBoreJet jet(a, s);
    std::mt19937_64 rng(20240601);
    std::uniform_real_distribution<double> U(0.0, 1.0);
    std::normal_distribution<double> G(0.0, s);
    const std::size_t N = 1000000, bins = 12;
    const double rmax = a + 3 * s, dr = rmax / bins;
    std::vector<double> count(bins, 0.0);
    for (std::size_t i = 0; i < N; ++i) {
      const double r0 = a * std::sqrt(U(rng)), th = 2 * units::pi * U(rng);
      const double x = r0 * std::cos(th) + G(rng), y = r0 * std::sin(th) + G(rng);
      const double r = std::hypot(x, y);
      if (r < rmax) count[static_cast<std::size_t>(r / dr)] += 1;
    }
    for (std::size_t k = 0; k < bins; ++k) {
      // the table's mass in the annulus, by Simpson's rule on 200 panels
      const double lo = dr * static_cast<double>(k);
      const int m = 200;
      double table = 0;
      for (int i = 0; i <= m; ++i) {
        const double r = lo + dr * i / m, wgt = (i == 0 || i == m) ? 1 : (i % 2 ? 4 : 2);
        table += wgt * 2 * units::pi * r * jet.flux_per_m2(r, 0);
      }
      table *= dr / m / 3;
      const double p = count[k] / static_cast<double>(N), se = std::sqrt((1 - p) / (static_cast<double>(N) * p));
      CHECK(p == awj::test::rel(table).epsilon(5 * se + 1e-3));
    }
  }

  TEST_CASE("models: the top width of a kerf cut by a divergent bore jet is where the fringe's grains remove the edge depth") {
    // With a law that removes c per kg at any speed and angle and no speed loss, the depth after
    // a pass is d(y) = c (m_dot / u) F(y), F(y) the jet's flux integrated along the cut. For the
    // bore's disc convolved with a Gaussian, F is the disc's chord 2 sqrt(a^2 - y'^2) / (pi a^2)
    // convolved with the 1-D Gaussian of the same s (computed here by quadrature, not from the
    // jet's table). The top edge y_e solves d(y_e) = edge depth (10 um), found by bisection. The
    // section's width is the same edge found by linear interpolation between 10 um nodes of a
    // depth the explicit march integrates along the cut (200 steps or more over the footprint):
    // the interpolation's error is (dy^2 / 8) d'' / d' at the edge, under 1 um on this Gaussian
    // fringe (measured 0.6 and 0.9 um on the width); 3 um (0.3 cell) on the width. The width is then checked to grow with the mass per
    // unit length as the edge criterion says, by the same amount within the same 3 um.
    const double a = units::mm(0.51), s = units::mm(0.07);
    const models::DivergentBoreJet jet(a, s);
    const divergent_jet_test::constant_volume_law law{1e-5};  // m^3 per kg
    auto F = [&](double y) {  // line-integrated flux, 1 / m
      const int m = 4000;
      double sum = 0;
      const double h = 2 * a / m;
      for (int i = 0; i < m; ++i) {
        const double yp = -a + h * (i + 0.5), chord = 2 * std::sqrt(a * a - yp * yp) / (units::pi * a * a);
        sum += chord * std::exp(-(y - yp) * (y - yp) / (2 * s * s)) / (std::sqrt(2 * units::pi) * s) * h;
      }
      return sum;
    };
    auto edge = [&](double line_mass) {  // y_e with c line_mass F(y_e) = 10 um, beyond the bore
      double lo = 0, hi = a + 8 * s;
      for (int it = 0; it < 100; ++it) {
        const double mid = 0.5 * (lo + hi);
        (law.c * line_mass * F(mid) > units::um(10) ? lo : hi) = mid;
      }
      return 0.5 * (lo + hi);
    };
    double widths[2] = {0, 0}, expected[2] = {0, 0};
    const double flows[2] = {units::kg_per_min(0.045), units::kg_per_min(0.18)};
    for (int k = 0; k < 2; ++k) {
      models::kerf_pass pass;
      pass.abrasive_mass_flow_kg_s = flows[k];
      pass.traverse_speed_m_s = units::mm_per_min(800);
      pass.grain_speed_m_s = 500;
      models::KerfSection<divergent_jet_test::constant_volume_law, models::DivergentBoreJet, models::NoSpeedLoss> section(
          law, jet, {}, cases::kerf_grid_for(jet.support_radius_m(0), units::um(10)));
      const auto r = section.cut(pass);
      widths[k] = r.top_width_m;
      expected[k] = 2 * edge(pass.abrasive_mass_flow_kg_s / pass.traverse_speed_m_s);
      const double kg_min = units::to_kg_per_min(flows[k]);
      MESSAGE(kg_min, " kg/min: top width ", r.top_width_m * 1e3, " mm, edge criterion ", expected[k] * 1e3, " mm, centre depth ",
              r.max_depth_m * 1e3, " mm");
      CHECK(std::abs(widths[k] - expected[k]) <= units::um(3));
    }
    CHECK(widths[1] > expected[0] + units::um(20));  // fourfold mass: the edge moves out by tens of um
    CHECK(std::abs((widths[1] - widths[0]) - (expected[1] - expected[0])) <= units::um(3));
  }
}
