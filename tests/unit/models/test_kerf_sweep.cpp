// The Table 2 sweeps of the kerf case (awj/cases/kerf_sweep.hpp): the runs against the study's
// table, a result packed and unpacked bit for bit, the sweep's tables and the classical models
// beside the sweep with Hashish's friction fitted at the base point.
#include <doctest/doctest.h>

#include <awj/cases/kerf_sweep.hpp>
#include <awj/core/errors.hpp>
#include <awj/core/units.hpp>
#include <awj/models/grain_acceleration.hpp>
#include <cstddef>
#include <cstring>
#include <string>
#include <vector>

#include "../approx.hpp"

using namespace awj;

TEST_CASE("models: the kerf sweep varies one Table 2 parameter at a time around the base point") {
  // docs/reference-study.md, Table 2: pressure 200-360 MPa, standoff 2-6 mm, traverse 80-240
  // mm/min, abrasive flow 0.045-0.18 kg/min; the study's pressure series runs at 0.12 kg/min.
  struct series {
    const char* name;
    std::vector<double> values;
  };
  const series table2[] = {{"pressure", {200, 240, 280, 320, 360}},
                           {"standoff", {2, 3, 4, 5, 6}},
                           {"traverse", {80, 120, 160, 200, 240}},
                           {"abrasive", {0.045, 0.090, 0.135, 0.180}}};
  const cases::kerf_process base;
  const auto runs = cases::table2_sweeps(base);
  REQUIRE(runs.size() == 19);
  std::size_t i = 0;
  for (const auto& s : table2) {
    for (double v : s.values) {
      const cases::kerf_process& p = runs[i].p;
      CHECK(runs[i].sweep == s.name);
      // the swept parameter takes the table's value (unit conversions only: round-off, 1e-12);
      // every other one stays the base point's, exactly
      const std::string name = s.name;
      const double swept = name == "pressure"   ? units::to_MPa(p.pressure_Pa)
                           : name == "standoff" ? units::to_mm(p.standoff_m)
                           : name == "traverse" ? units::to_mm_per_min(p.traverse_speed_m_s)
                                                : units::to_kg_per_min(p.abrasive_mass_flow_kg_s);
      CHECK(swept == awj::test::rel(v).epsilon(1e-12));
      if (name != "pressure") CHECK(p.pressure_Pa == base.pressure_Pa);
      if (name != "standoff") CHECK(p.standoff_m == base.standoff_m);
      if (name != "traverse") CHECK(p.traverse_speed_m_s == base.traverse_speed_m_s);
      if (name == "pressure") CHECK(units::to_kg_per_min(p.abrasive_mass_flow_kg_s) == awj::test::rel(0.12).epsilon(1e-12));
      if (name != "pressure" && name != "abrasive") CHECK(p.abrasive_mass_flow_kg_s == base.abrasive_mass_flow_kg_s);
      CHECK(p.jet == base.jet);
      CHECK(p.erosion.flow_stress_Pa() == base.erosion.flow_stress_Pa());
      ++i;
    }
  }
}

TEST_CASE("models: a packed kerf case result unpacks to the same bits and a wrong count is refused by name") {
  // a cheap cut (the 40 um grid): the pack carries every field the sweep writes
  const cases::kerf_case_result r = cases::run_kerf_case(cases::kerf_process{}, units::um(40));
  REQUIRE(r.kerf.y_m.size() > 1);
  REQUIRE(r.kerf.behind_jet_m.size() > 1);
  const std::vector<double> v = cases::pack_kerf_result(r);
  CHECK(v.size() == 15 + 2 * r.kerf.y_m.size() + 2 * r.kerf.behind_jet_m.size());
  const cases::kerf_case_result u = cases::unpack_kerf_result(v.data(), v.size());
  auto same = [](double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; };
  for (auto [a, b] : {std::pair{r.water_speed_m_s, u.water_speed_m_s}, {r.water_mass_flow_kg_s, u.water_mass_flow_kg_s},
                      {r.tube.exit_grain_speed_m_s, u.tube.exit_grain_speed_m_s}, {r.tube.exit_water_speed_m_s, u.tube.exit_water_speed_m_s},
                      {r.tube.loading_ratio, u.tube.loading_ratio}, {r.jet_radius_m, u.jet_radius_m}, {r.impact_force_N, u.impact_force_N},
                      {r.kerf_water_decay_length_m, u.kerf_water_decay_length_m}, {r.kerf_water_friction, u.kerf_water_friction},
                      {r.kerf.max_depth_m, u.kerf.max_depth_m}, {r.kerf.top_width_m, u.kerf.top_width_m}, {r.kerf.jet_lag_deg, u.kerf.jet_lag_deg}})
    CHECK(same(a, b));
  CHECK(u.kerf.steps == r.kerf.steps);
  for (auto [a, b] : {std::pair{&r.kerf.y_m, &u.kerf.y_m}, {&r.kerf.depth_m, &u.kerf.depth_m}, {&r.kerf.behind_jet_m, &u.kerf.behind_jet_m},
                      {&r.kerf.front_depth_m, &u.kerf.front_depth_m}}) {
    REQUIRE(a->size() == b->size());
    CHECK(std::memcmp(a->data(), b->data(), a->size() * sizeof(double)) == 0);
  }
  CHECK_THROWS_WITH_AS(cases::unpack_kerf_result(v.data(), v.size() - 1), doctest::Contains("packed kerf result"), awj::invalid_argument);
  CHECK_THROWS_WITH_AS(cases::unpack_kerf_result(v.data(), 14), doctest::Contains(">= 15"), awj::invalid_argument);
}

TEST_CASE("models: the kerf sweep's tables hold every run and Hashish beside it cuts the study's depth at the base point") {
  // The runs with their tube-exit grain speeds only (the focusing-tube ODE, as in the kerf case)
  // and one short profile and front each: enough for the tables' layout and the classical models.
  auto runs = cases::table2_sweeps(cases::kerf_process{});
  for (auto& run : runs) {
    run.r.tube = models::accelerate_grains(cases::tube_inputs_of(run.p));
    run.r.kerf.y_m = {0.0, 1e-4, 2e-4}, run.r.kerf.depth_m = {1e-3, 5e-4, 0.0};
    run.r.kerf.behind_jet_m.assign(41, 0.0), run.r.kerf.front_depth_m.assign(41, 0.0);
  }
  const cases::kerf_sweep_tables t = cases::sweep_tables(runs);
  CHECK(t.runs.rows() == 19);
  CHECK(t.profiles.rows() == 19 * 3);
  CHECK(t.fronts.rows() == 19 * 3);  // every 20th of 41 points: 0, 20, 40

  const cases::kerf_process base;
  const real base_speed_m_s = models::accelerate_grains(cases::tube_inputs_of(base)).exit_grain_speed_m_s;
  const cases::kerf_sweep_classical c = cases::classical_beside(runs, base, base_speed_m_s);
  CHECK(c.table.rows() == 19);
  CHECK(c.hashish_friction_per_s > 0);
  // Run 6 (standoff 3 mm) and run 18 (0.18 kg/min) are the base point (Hashish's inputs do not
  // hold the standoff): there Hashish with the fitted C_f cuts the calibration depth, 19.198 mm
  // (the fit is closed-form: round-off, 1e-9 relative).
  for (std::size_t i : {std::size_t{6}, std::size_t{18}}) {
    models::classical_kerf_inputs in = cases::classical_inputs_of(runs[i].p, runs[i].r.tube.exit_grain_speed_m_s);
    in.hashish.friction_per_s = c.hashish_friction_per_s;
    CHECK(units::to_mm(models::hashish1989_depth_m(in).depth_m) == awj::test::rel(cases::kerf_calibration_depth_mm).epsilon(1e-9));
  }
  // and the table's row for run 6 begins with that depth
  const std::string text = c.table.str();
  CHECK(text.find("standoff,6,19.198") != std::string::npos);
}
