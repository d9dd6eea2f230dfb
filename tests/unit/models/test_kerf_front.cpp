// Tests of the kerf's physics: the inclined cutting front, the water sheet that carries the
// grains down it, and the limits the kerf case must obey (energy, the energy-limited depth, grid
// convergence).
#include <doctest/doctest.h>

#include <awj/cases/kerf_case.hpp>
#include <awj/core/units.hpp>
#include <awj/models.hpp>
#include <awj/wear.hpp>
#include <cmath>
#include <vector>

#include "../approx.hpp"

using namespace awj;

namespace {
models::kerf_grid front_grid() {
  models::kerf_grid g;
  g.half_width_m = units::mm(1);
  g.cell_m = units::um(20);
  return g;
}

// Colebrook's implicit equation 1/sqrt(f) = -2 log10(k/(3.7 D) + 2.51/(Re sqrt(f))), solved by
// fixed-point iteration on 1/sqrt(f) (converges in a few dozen steps for turbulent Re).
double colebrook(double Re, double rel) {
  double x = 8.0;
  for (int i = 0; i < 200; ++i) x = -2.0 * std::log10(rel / 3.7 + 2.51 * x / Re);
  return 1.0 / (x * x);
}
}  // namespace

TEST_SUITE("validation") {
  TEST_CASE("models: a uniform stream cuts a straight front whose slope and drag-back angle solve the implicit impact-angle relation") {
    // A wear law with volume c sin(a) per kg (a from the surface) under a flux f per unit length
    // of cut, uniform across the section: the section stays flat across, and along the cut the
    // front's slope q = dd/dx is the recession rate, so q = f c sin(a) with sin a = 1/sqrt(1+q^2),
    // i.e. q^4 + q^2 = (f c)^2, q^2 = (sqrt(1 + 4 (f c)^2) - 1) / 2 (solved here in closed form,
    // not by the section's root finder). The front is then a straight line of slope q over the
    // stream's length L: depth q L, drag-back angle atan(1/q) from the vertical.
    const double c = 2e-5;  // m^3/kg
    const auto law = wear::law_from([c](const wear::impact& e) { return e.mass_kg * c * std::sin(e.angle_rad); });
    models::KerfSection<decltype(law), models::ParabolicProfile, models::NoSpeedLoss> s(law, {}, {}, front_grid());
    const double f = 2.0e5, L = units::mm(1);  // kg/m^3: flux per unit area per unit length of cut
    std::vector<double> x{0.0}, d{0.0};
    s.advance([f](double, double) { return f; }, 600.0, 0.0, L, true, [&](double tau, double depth) {
      x.push_back(tau);
      d.push_back(depth);
    });
    const double fc = f * c, q = std::sqrt(0.5 * (std::sqrt(1 + 4 * fc * fc) - 1));
    // The rate is the same at every step (a flat section, constant flux), so explicit Euler is
    // exact and the root finder's 1e-12 relative tolerance is the error: 1e-9 is round-off plus it.
    CHECK(s.depth_m(s.nodes() / 2) == awj::test::rel(q * L).epsilon(1e-9));
    CHECK(models::jet_lag_deg(x, d) == awj::test::rel(std::atan(1.0 / q) * 180.0 / units::pi).epsilon(1e-9));
    // Without the front's slope the same stream strikes at normal incidence and cuts f c L.
    models::KerfSection<decltype(law), models::ParabolicProfile, models::NoSpeedLoss> flat(law, {}, {}, front_grid());
    flat.advance([f](double, double) { return f; }, 600.0, 0.0, L);
    CHECK(flat.depth_m(flat.nodes() / 2) == awj::test::rel(fc * L).epsilon(1e-12));
  }

  TEST_CASE("models: Haaland's friction factor agrees with Colebrook's equation and Blasius's smooth-wall law") {
    // Haaland (1983) states his explicit form within 1.5 % of Colebrook's; Blasius's
    // f = 0.316 Re^-0.25 fits smooth pipes to a few % for Re up to 1e5.
    for (double Re : {1e4, 1.6e5, 1e6})
      for (double rel : {0.0, 1e-3, 0.05, 0.14})
        CHECK(models::haaland_darcy_friction(Re, rel) == awj::test::rel(colebrook(Re, rel)).epsilon(0.015));
    CHECK(models::haaland_darcy_friction(1e5, 0.0) == awj::test::rel(0.316 * std::pow(1e5, -0.25)).epsilon(0.03));
  }

  TEST_CASE("models: the kerf water sheet without grains on a smooth wall slows as U0 over one plus s over l") {
    // Smooth wall: c_f depends on Re = 4 q / mu alone, which does not change along the sheet, so
    // q dU/ds = -(c_f/2) rho U^2 has the solution U0 / (1 + s / l), l = 2 q / (rho c_f U0). RK4 on
    // 20 um steps of a solution varying over millimetres: error far below 1e-6.
    models::kerf_water_inputs in;
    in.abrasive_mass_flow_kg_s = 0;
    in.wall_roughness_Ra_m = 0;
    const models::KerfWaterSheet sheet(in);
    const double l = sheet.decay_length_m();
    for (double s_mm : {1.0, 5.0, 20.0, 60.0}) {
      const double s = units::mm(s_mm);
      CHECK(sheet.water_speed_m_s(s) == awj::test::rel(in.water_speed_m_s / (1 + s / l)).epsilon(1e-6));
    }
  }

  TEST_CASE("models: the kerf water sheet conserves momentum between the water the grains and the wall") {
    // q (U0 - U(s)) + g (v0 - v(s)) = integral of tau_w = (c_f/2) rho U^2 over the path, with the
    // integral taken here by the trapezoidal rule on the table's own points (h = 20 um): its
    // error is O(h^2 U'') ~ 1e-6 of the total over 20 mm.
    const models::kerf_water_inputs in;  // base-point-like sheet with 0.18 kg/min of grains
    const models::KerfWaterSheet sheet(in);
    const double h = sheet.table_step_m(), S = units::mm(20), rho = in.water_density_kg_m3;
    double wall = 0;
    auto tau = [&](double s) {
      const double U = sheet.water_speed_m_s(s);
      return 0.5 * sheet.fanning_friction(U) * rho * U * U;
    };
    for (double s = 0; s < S - 0.5 * h; s += h) wall += 0.5 * h * (tau(s) + tau(s + h));
    const double q = sheet.water_per_width_kg_s_m(), g = sheet.grains_per_width_kg_s_m();
    const double lost = q * (in.water_speed_m_s - sheet.water_speed_m_s(S)) + g * (in.grain_speed_m_s - sheet.grain_speed_m_s(S));
    CHECK(lost == awj::test::rel(wall).epsilon(1e-4));
    // Drag acts along the slip: wherever the grains are slower than the water they gain speed,
    // wherever faster they lose it (they start slower and, the water slowing over a few mm while
    // their drag relaxation length is about 2 mm, end faster), and no grain ever passes the
    // water's surface speed.
    int gaining = 0, losing = 0;
    for (double s = 0; s < S; s += units::mm(0.5)) {
      const double v = sheet.grain_speed_m_s(s), U = sheet.water_speed_m_s(s), dv = sheet.grain_speed_m_s(s + h) - v;
      if (std::abs(U - v) < 1.0) continue;  // where they cross, the sign is round-off
      CHECK(dv * (U - v) > 0);
      (U > v ? gaining : losing) += 1;
      CHECK(v <= in.water_speed_m_s);
    }
    CHECK(gaining > 0);
    CHECK(losing > 0);
  }

  TEST_CASE("models: the kerf case never removes more material than the grains' kinetic energy can") {
    // With Bitter's eps = p, the repeated-impact law removes at most v^2 / (2 p) per kg (all of
    // the energy at the deformation energy p; grazing cuts spend 4 p per unit volume), and the
    // water sheet never makes a grain faster than the fastest it is in the table. So the
    // cross-section A obeys A u <= m_dot v_max^2 / (2 p) for every process point.
    for (double kg_min : {0.045, 0.18})
      for (double mm_min : {80.0, 1000.0}) {
        cases::kerf_process p;
        p.abrasive_mass_flow_kg_s = units::kg_per_min(kg_min);
        p.traverse_speed_m_s = units::mm_per_min(mm_min);
        const auto r = cases::run_kerf_case(p, units::um(20));
        double A = 0;
        for (std::size_t j = 1; j < r.kerf.y_m.size(); ++j)
          A += 0.5 * (r.kerf.depth_m[j] + r.kerf.depth_m[j - 1]) * (r.kerf.y_m[j] - r.kerf.y_m[j - 1]);
        const double v = std::max(r.tube.exit_grain_speed_m_s, r.tube.exit_water_speed_m_s);  // the sheet's grains never pass its water
        const double bound = p.abrasive_mass_flow_kg_s * v * v / (2 * p.erosion.flow_stress_Pa());
        MESSAGE(kg_min, " kg/min ", mm_min, " mm/min: A u / bound = ", A * p.traverse_speed_m_s / bound);
        CHECK(A * p.traverse_speed_m_s <= bound);
        CHECK(A > 0);
      }
  }

  TEST_CASE("models: at high traverse the kerf is energy-limited and its cross-section tends to the grains' energy over the specific energy") {
    // A fast pass cuts a shallow groove: the surface stays nearly flat, grains strike it at nearly
    // normal incidence at their surface speed (the groove is far shallower than the sheet's decay
    // length), and with eps = p each kg removes v^2 / (2 p). So A u / (m_dot v^2 / (2 p)) -> 1
    // as u grows; its defect is the slopes' O(s^2) and the few-um groove's speed loss. At
    // 20 m/min the groove is about 0.5 mm deep over a 1.2 mm jet (slopes up to 2 near the edges):
    // the ratio must exceed 0.7 and grow towards 1 from 20 to 80 m/min.
    auto ratio = [](double m_min) {
      cases::kerf_process p;
      p.traverse_speed_m_s = m_min / 60.0;
      const auto r = cases::run_kerf_case(p, units::um(10));
      double A = 0;
      for (std::size_t j = 1; j < r.kerf.y_m.size(); ++j)
        A += 0.5 * (r.kerf.depth_m[j] + r.kerf.depth_m[j - 1]) * (r.kerf.y_m[j] - r.kerf.y_m[j - 1]);
      const double v = r.tube.exit_grain_speed_m_s;
      return A * p.traverse_speed_m_s / (p.abrasive_mass_flow_kg_s * v * v / (2 * p.erosion.flow_stress_Pa()));
    };
    const double r20 = ratio(20), r80 = ratio(80);
    MESSAGE("A u / energy bound: ", r20, " at 20 m/min, ", r80, " at 80 m/min");
    CHECK(r20 > 0.7);
    CHECK(r80 > r20);
    CHECK(r80 <= 1.0);
  }
}

namespace {
// n grains of equal size and speed whose landing points, with vertical paths, sample the parabolic
// profile 2/(pi R^2) (1 - r^2/R^2): radius by the inverse of its cumulative mass
// F(r) = 1 - (1 - r^2/R^2)^2 at the midpoints (k + 1/2)/n, azimuth by the golden angle.
dem::recorded_exits parabolic_exits(std::size_t n, double R, double speed) {
  dem::recorded_exits e;
  for (std::size_t k = 0; k < n; ++k) {
    const double u = (static_cast<double>(k) + 0.5) / static_cast<double>(n);
    const double r = R * std::sqrt(1 - std::sqrt(1 - u)), th = 2.399963229728653 * static_cast<double>(k);
    e.grains.push_back({0.0, r * std::cos(th), r * std::sin(th), vec3(0, 0, speed), units::mm(0.18)});
  }
  return e;
}
}  // namespace

TEST_SUITE("validation") {
  TEST_CASE("models: a nozzle jet's flux integrates to one over the plane") {
    // The azimuthally averaged 2-D Gaussian kernel estimate integrates to one by construction;
    // the check is of the tabulation (400 radial points, trapezoidal rule here): 1e-3.
    const auto ex = parabolic_exits(2000, units::mm(0.5), 600);
    const models::NozzleJet jet(ex, units::mm(3));
    const double S = jet.support_radius_m(0);
    double sum = 0;
    const int m = 4000;
    for (int i = 0; i < m; ++i) {
      const double r0 = S * i / m, r1 = S * (i + 1) / m;
      sum += 0.5 * (r1 - r0) * 2 * units::pi * (r0 * jet.flux_per_m2(r0, 0) + r1 * jet.flux_per_m2(r1, 0));
    }
    CHECK(sum == awj::test::rel(1.0).epsilon(1e-3));
  }

  TEST_CASE("models: grains leaving the axis with a radial speed land on the ring their ballistic paths give") {
    // 64 grains leave the axis at 600 m/s axially and 30 m/s radially in 64 directions: each lands
    // at r = h vr / vz = 0.3 mm after h = 6 mm, so the mass-weighted r.m.s. landing radius is
    // 0.3 mm and the equivalent parabolic radius sqrt(3) x 0.3 mm (round-off), and with a kernel
    // of b = 0.03 mm the flux estimate peaks on the ring, ten kernel widths from the axis.
    dem::recorded_exits ex;
    for (int k = 0; k < 64; ++k) {
      const double th = 2 * units::pi * k / 64.0;
      ex.grains.push_back({0.0, 0.0, 0.0, vec3(30 * std::cos(th), 30 * std::sin(th), 600), units::mm(0.18)});
    }
    const models::NozzleJet jet(ex, units::mm(6), 4100, units::mm(0.03));
    CHECK(jet.equivalent_radius_m() == awj::test::rel(std::sqrt(3.0) * units::mm(0.3)).epsilon(1e-12));
    CHECK(jet.flux_per_m2(units::mm(0.3), 0) > 10 * jet.flux_per_m2(0.0, 0));
    CHECK(jet.mean_speed_m_s() == awj::test::rel(std::hypot(600.0, 30.0)).epsilon(1e-12));
  }

  TEST_CASE("models: a kerf cut by a nozzle jet sampled from the parabolic profile matches the parabolic profile's kerf") {
    // Two implementations of the same jet: 20 000 grains sampled from the parabolic profile
    // (R = 0.6 mm) and smoothed by the kernel estimate, against the closed-form profile, on the
    // same section (no speed loss, FinnieBitter with repeated impacts, the inclined front). The
    // kernel (b = 0.079 R by Silverman's rule) lowers the axis flux by about 2 b^2 / R^2 = 1.2 %
    // (the smoothing of a quadratic peak) and the depth follows the flux sub-linearly: 3 %. The
    // kernel spreads the jet's sharp edge over a few b, so the widths agree to 6 b.
    const double R = units::mm(0.6);
    const auto ex = parabolic_exits(20000, R, 650);
    const models::NozzleJet jet(ex, 0.0);
    using L = wear::RepeatedImpacts<wear::FinnieBitter>;
    const L law(wear::FinnieBitter(3e9, 3e9, 0));
    models::kerf_pass pass;
    pass.grain_speed_m_s = 650;
    pass.traverse_speed_m_s = units::mm_per_min(800);
    pass.jet_radius_m = R;
    models::kerf_grid g = cases::kerf_grid_for(jet.support_radius_m(R), units::um(10));
    models::KerfSection<L, models::NozzleJet, models::NoSpeedLoss> a(law, jet, {}, g);
    models::KerfSection<L, models::ParabolicProfile, models::NoSpeedLoss> b(law, {}, {}, g);
    const auto ra = a.cut(pass), rb = b.cut(pass);
    MESSAGE("nozzle jet: depth ", ra.max_depth_m * 1e3, " mm width ", ra.top_width_m * 1e3, " mm; parabolic: depth ", rb.max_depth_m * 1e3,
            " mm width ", rb.top_width_m * 1e3, " mm; b = ", jet.bandwidth_m() * 1e3, " mm");
    CHECK(ra.max_depth_m == awj::test::rel(rb.max_depth_m).epsilon(0.03));
    CHECK(std::abs(ra.top_width_m - rb.top_width_m) <= 6 * jet.bandwidth_m());
  }
}
