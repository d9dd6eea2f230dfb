// Kerf case against the reference study (validation) and the trends of Table 2.
#include <doctest/doctest.h>

#include <awj/core/units.hpp>
#include <awj/cases/kerf_case.hpp>
#include <cmath>
#include <string>

#include "../approx.hpp"

using namespace awj;

namespace {
cases::kerf_case_result cut(double MPa, double kg_min, double mm_min = 80, double standoff_mm = 3) {
  cases::kerf_process p;
  p.pressure_Pa = units::MPa(MPa);
  p.abrasive_mass_flow_kg_s = units::kg_per_min(kg_min);
  p.traverse_speed_m_s = units::mm_per_min(mm_min);
  p.standoff_m = units::mm(standoff_mm);
  return cases::run_kerf_case(p);
}
}  // namespace

TEST_SUITE("validation") {
  TEST_CASE("models: the stored kerf calibration reproduces the base-point depth") {
    // kerf_calibration.hpp: the erosion flow stress is bisected to 1e-5 relative so that the
    // base point cuts the study's 19.198 mm; the depth moves by about 0.45 % per 1 % of the flow
    // stress, so 1e-3 relative on the depth checks that the stored constant (6 digits) and
    // today's model still agree.
    const auto r = cut(360, 0.18);
    CHECK(units::to_mm(r.kerf.max_depth_m) == awj::test::rel(cases::kerf_calibration_depth_mm).epsilon(1e-3));
  }

  // The study (docs/reference-study.md) gives each series' end points only; we compare those four
  // cuts (no interpolation). Tolerances: the study's own error against its experiments: 20 % on
  // depth and 30 % on top width. The base point's depth (360 MPa, 0.18 kg/min) is the calibration
  // (one constant, the erosion flow stress, fitted there): it is not scored as a prediction. The
  // depth at 360 MPa and 0.045 kg/min is outside 20 % and is asserted as a known disagreement
  // below; the other two depths and all four widths are predictions within the bands.
  struct study_point {
    double MPa, kg_min, depth_mm, width_mm;
    bool score_depth = true;
  };
  void compare(const study_point& q) {
    const auto r = cut(q.MPa, q.kg_min);
    const double d = units::to_mm(r.kerf.max_depth_m), w = units::to_mm(r.kerf.top_width_m);
    MESSAGE(q.MPa, " MPa ", q.kg_min, " kg/min: depth ", d, " mm (study ", q.depth_mm, ", ", 100 * (d / q.depth_mm - 1),
            std::string(q.score_depth ? " %" : " %, not scored here"), "), top width ", w, " mm (study ", q.width_mm, ", ",
            100 * (w / q.width_mm - 1), " %), jet lag ", r.kerf.jet_lag_deg, " deg");
    if (q.score_depth) CHECK(std::abs(d / q.depth_mm - 1) <= 0.20);
    CHECK(std::abs(w / q.width_mm - 1) <= 0.30);
  }

  TEST_CASE("models: kerf depth (20 %) and top width (30 %) at the study's points") {
    compare({360, 0.18, 19.198, 1.563, false});  // calibration point: the width only
    compare({360, 0.045, 17.896, 1.462, false});  // its depth: the known disagreement below
    compare({360, 0.12, 19.198, 1.652});          // pressure series end
    compare({200, 0.12, 15.198, 1.410});          // pressure series start
  }

  // Known disagreement (docs/validation/kerf.md): the study's abrasive series is nearly flat
  // (+7 % depth for 4x the abrasive, d(0.045) / d(0.18) = 0.932); the energy-based depth grows
  // about as M^0.42 (close to the exponents of experiments and of Zeng & Kim's relation, 0.3-0.5),
  // so the depth at 0.045 kg/min is about 40 % shallower than the study's. Grain-grain
  // interference, modelled (the sheet's grains intercept 3 % of the arrivals at the surface and
  // 7 % at 19 mm at 0.18 kg/min, a quarter of that at 0.045), flattens it by 2 % only. Asserted as what the
  // model does (the ratio below 0.75, i.e. d(0.045) more than 20 % below the study's with d(0.18)
  // at its calibrated 19.198 mm), so that a change that makes the depth saturate shows up here.
  TEST_CASE("models: known disagreement: kerf depth does not saturate with abrasive flow as the study's does") {
    const double r = cut(360, 0.045).kerf.max_depth_m / cut(360, 0.18).kerf.max_depth_m;
    MESSAGE("d(0.045) / d(0.18) = ", r, " (study 0.932)");
    CHECK(r < 0.75);
    CHECK(r > 0.25);  // and not the pure-energy ratio 1/4: the sheet's losses saturate it partly
  }

  // Known disagreement (docs/validation/kerf.md): the top edge is where the grains in the jet's
  // Gaussian fringe have removed the edge depth (divergent_jet.hpp), so the width grows with the
  // energy per unit length, but only logarithmically: the edge lies where the fringe's flux is
  // about 1e-4 of the axis's, about 4.3 spreads s beyond the bore, and 1.8 times the energy per
  // kg (200 -> 360 MPa) moves it out by (sqrt(2 ln(1.8e4)) - sqrt(2 ln 1e4)) s = 0.14 s, 7 um a
  // side at s = 52 um: about +1 %, where the study's width grows by 17 %. Asserted as what the
  // model does (wider, by less than half the study's growth), so that a mechanism that makes the
  // width follow the study's shows up here and the docs get updated.
  TEST_CASE("models: known disagreement: kerf top width grows with pressure far less than the study's (+17 %)") {
    const double w200 = cut(200, 0.12).kerf.top_width_m, w360 = cut(360, 0.12).kerf.top_width_m;
    MESSAGE("w(360 MPa) / w(200 MPa) = ", w360 / w200, " (study 1.172)");
    CHECK(w360 > w200);
    CHECK(w360 / w200 < 1.08);
  }
}

TEST_CASE("models: kerf trends: deeper with pressure and abrasive flow and slower traverse and wider with standoff pressure and abrasive flow and narrower with traverse and the depth little changed by standoff" * doctest::test_suite("validation slow")) {  // 17 cuts: 3 s Release, 5.5 s ASan
  // The Table 2 series on a 20 um grid (the same grid for every run of a series, so the
  // comparison is at fixed discretisation; 20 um is 0.03 mm from 10 um at the base point). The
  // depth trends are scored over predicted points only: the abrasive series without its
  // 0.18 kg/min end and the traverse series without its 80 mm/min start (the base point, whose
  // depth is the calibration); the pressure series runs at 0.12 kg/min and is predicted
  // throughout, and so are the widths at every standoff.
  auto run = [](double MPa, double kg_min, double mm_min, double standoff_mm) {
    cases::kerf_process p;
    p.pressure_Pa = units::MPa(MPa);
    p.abrasive_mass_flow_kg_s = units::kg_per_min(kg_min);
    p.traverse_speed_m_s = units::mm_per_min(mm_min);
    p.standoff_m = units::mm(standoff_mm);
    return cases::run_kerf_case(p, units::um(20)).kerf;
  };
  double prev = 0;
  for (double MPa : {200.0, 240.0, 280.0, 320.0, 360.0}) {
    const double d = run(MPa, 0.12, 80, 3).max_depth_m;
    CHECK(d > prev);
    prev = d;
  }
  prev = 0;
  for (double kg_min : {0.045, 0.090, 0.135}) {
    const double d = run(360, kg_min, 80, 3).max_depth_m;
    CHECK(d > prev);
    prev = d;
  }
  prev = 1;
  for (double mm_min : {120.0, 160.0, 200.0, 240.0}) {
    const double d = run(360, 0.18, mm_min, 3).max_depth_m;
    CHECK(d < prev);
    prev = d;
  }
  prev = 0;
  for (double mm : {2.0, 3.0, 4.0, 5.0, 6.0}) {
    const double w = run(360, 0.18, 80, mm).top_width_m;
    CHECK(w > prev);
    prev = w;
  }
  // The top width's other trends, the study's directions (wider with pressure and abrasive flow)
  // and the experiments' (narrower at faster traverse), at the series' ends: the edge moves by
  // 15-40 um between them, one to four cells, with no noise (the runs are deterministic and the
  // edge is interpolated between nodes, continuous in the parameters).
  CHECK(run(360, 0.12, 80, 3).top_width_m > run(200, 0.12, 80, 3).top_width_m);
  CHECK(run(360, 0.18, 80, 3).top_width_m > run(360, 0.045, 80, 3).top_width_m);
  CHECK(run(360, 0.18, 240, 3).top_width_m < run(360, 0.18, 80, 3).top_width_m);
  // The depth changes little with standoff (the study's word): the bore's core keeps the
  // grains, only the fringe (its share about 0.8 s / a, 16 % at 6 mm) spreads with h. Bound:
  // 10 % from 2 to 6 mm (the Yanaida cone, spreading all the grains, loses 16 %).
  const double d2 = run(360, 0.18, 80, 2).max_depth_m, d6 = run(360, 0.18, 80, 6).max_depth_m;
  MESSAGE("depth 6 mm / 2 mm standoff = ", d6 / d2);
  CHECK(std::abs(d6 / d2 - 1) < 0.10);
}
