// Tests of grain-grain interference in the kerf (models/kerf_water.hpp, intercepted_fraction):
// the Poisson shielding fraction against a Monte Carlo of random grains, the water sheet's value
// against its inputs, and the section's flux reduced by the intercepted fraction.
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

namespace kerf_interference_test {
struct constant_volume_law {
  static constexpr const char* name = "constant volume per kg";
  double c = 0;
  double volume_m3(const wear::impact& e) const { return c * e.mass_kg; }
};
// No speed loss, and a fixed fraction of the arriving grains intercepted.
struct fixed_interception {
  double phi = 0;
  double speed_m_s(double v0, double) const noexcept { return v0; }
  double intercepted_fraction(double) const noexcept { return phi; }
};
}  // namespace kerf_interference_test

TEST_SUITE("validation") {
  TEST_CASE("models: grains placed at random intercept the Poisson fraction one minus exp of minus n pi d squared of arrivals") {
    // The geometry behind KerfWaterSheet::intercepted_fraction: resident grain centres uniform at
    // n per unit area (a periodic square of side L), an arriving grain's centre at a random point;
    // it is intercepted when a resident centre lies within d_p. For a Poisson field the fraction
    // is 1 - exp(-n pi d_p^2). With N resident grains fixed (binomial, not Poisson) the exact
    // fraction is 1 - (1 - pi d^2 / L^2)^N, within 2e-4 of the Poisson one here. One field's
    // covered fraction fluctuates with its grains' placement (about 0.6 % at n pi d^2 = 1), so the
    // estimate averages 20 fields of 10^4 probes each; its standard error is the spread of the 20
    // fields' fractions over sqrt(20): 5 standard errors plus the 2e-4.
    const double d = 1.0, L = 100.0;
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> U(0.0, L);
    const std::size_t m = static_cast<std::size_t>(L / d);  // a cell list of side d
    for (double coverage : {0.05, 0.3, 1.0}) {  // n pi d^2
      const std::size_t N = static_cast<std::size_t>(std::llround(coverage * L * L / (units::pi * d * d)));
      const double n = static_cast<double>(N) / (L * L);
      const int fields = 20;
      const std::size_t probes = 10000;
      double sum = 0, sum2 = 0;
      for (int f = 0; f < fields; ++f) {
        std::vector<std::vector<std::pair<double, double>>> cells(m * m);
        for (std::size_t i = 0; i < N; ++i) {
          const double x = U(rng), y = U(rng);
          cells[static_cast<std::size_t>(x / d) % m * m + static_cast<std::size_t>(y / d) % m].push_back({x, y});
        }
        std::size_t hit = 0;
        for (std::size_t k = 0; k < probes; ++k) {
          const double x = U(rng), y = U(rng);
          const long cx = static_cast<long>(x / d), cy = static_cast<long>(y / d), M = static_cast<long>(m);
          bool found = false;
          for (long dx = -1; dx <= 1 && !found; ++dx)
            for (long dy = -1; dy <= 1 && !found; ++dy) {
              const long ix = (cx + dx + M) % M, iy = (cy + dy + M) % M;
              for (const auto& [px, py] : cells[static_cast<std::size_t>(ix) * m + static_cast<std::size_t>(iy)]) {
                double ex = std::abs(px - x), ey = std::abs(py - y);
                ex = std::min(ex, L - ex);
                ey = std::min(ey, L - ey);
                if (ex * ex + ey * ey < d * d) {
                  found = true;
                  break;
                }
              }
            }
          hit += found;
        }
        const double p = static_cast<double>(hit) / static_cast<double>(probes);
        sum += p;
        sum2 += p * p;
      }
      const double mean = sum / fields, sd = std::sqrt(std::max(sum2 / fields - mean * mean, 0.0) * fields / (fields - 1));
      const double se = sd / std::sqrt(static_cast<double>(fields)), expected = -std::expm1(-n * units::pi * d * d);
      MESSAGE("n pi d^2 = ", coverage, ": intercepted ", mean, " +- ", se, " (Poisson ", expected, ")");
      CHECK(std::abs(mean - expected) <= 5 * se + 2e-4);
    }
  }

  TEST_CASE("models: the kerf water sheet intercepts the fraction its grains' cross-sections cover at the surface") {
    // At the surface the sheet's grains move at the tube-exit speed v0 they start with, so
    // phi(0) = 1 - exp(-6 (m_dot_a / w) / (rho_p d_p v0)), computed here from the inputs (1e-12:
    // round-off). It grows with the abrasive flow (fourfold flow: 1 - (1 - phi)^4, the same
    // identity), and is zero with interference off.
    models::kerf_water_inputs in;
    in.sheet_width_m = units::mm(1.27);
    in.grain_speed_m_s = 697;
    in.abrasive_mass_flow_kg_s = units::kg_per_min(0.18);
    const models::KerfWaterSheet sheet(in);
    const double g = in.abrasive_mass_flow_kg_s / in.sheet_width_m;
    const double phi = -std::expm1(-6 * g / (in.grain_density_kg_m3 * in.grain_diameter_m * in.grain_speed_m_s));
    MESSAGE("phi(0) = ", sheet.intercepted_fraction(0), ", at 10 mm ", sheet.intercepted_fraction(units::mm(10)), ", at 19 mm ",
            sheet.intercepted_fraction(units::mm(19)));
    CHECK(sheet.intercepted_fraction(0) == awj::test::rel(phi).epsilon(1e-12));
    models::kerf_water_inputs low = in;
    low.abrasive_mass_flow_kg_s = in.abrasive_mass_flow_kg_s / 4;
    const models::KerfWaterSheet sheet_low(low);
    CHECK(1 - sheet.intercepted_fraction(0) == awj::test::rel(std::pow(1 - sheet_low.intercepted_fraction(0), 4)).epsilon(1e-12));
    models::KerfWaterSheet off(in);
    off.set_interference(false);
    CHECK(off.intercepted_fraction(units::mm(5)) == 0.0);
  }

  TEST_CASE("models: a kerf section loses the intercepted fraction of its grains' removal") {
    // A law with constant volume per kg makes the kerf equation linear (dd/dx_c = (1 - phi) Phi c),
    // so a fifth of the grains intercepted leaves 0.8 of every node's depth. The pass is shallow
    // enough that both runs take the same 200 steps (the footprint's resolution, not the depth
    // step, limits them), so the sums are the same up to round-off: 1e-12.
    const models::DivergentBoreJet jet(units::mm(0.51), units::mm(0.05));
    const kerf_interference_test::constant_volume_law law{1e-6};
    const models::kerf_grid g = cases::kerf_grid_for(jet.support_radius_m(0), units::um(10));
    models::kerf_pass pass;
    pass.abrasive_mass_flow_kg_s = units::kg_per_min(0.045);
    pass.traverse_speed_m_s = units::mm_per_min(800);
    models::KerfSection<kerf_interference_test::constant_volume_law, models::DivergentBoreJet, kerf_interference_test::fixed_interception> a(
        law, jet, {0.2}, g), b(law, jet, {0.0}, g);
    const auto ra = a.cut(pass), rb = b.cut(pass);
    CHECK(ra.steps == rb.steps);
    CHECK(rb.max_depth_m > units::um(20));
    for (std::size_t j = 0; j < ra.depth_m.size(); j += 10) CHECK(std::abs(ra.depth_m[j] - 0.8 * rb.depth_m[j]) <= 1e-12 * rb.max_depth_m);
  }
}
