// awj-test: sanitizer-only
// The reference study's coupled scenes (awj/cases/) on tiny settings, for the sanitizer builds.
// In the Release suite the examples' CTest runs execute this code (nozzle_mixing, whole_stage:
// examples/CMakeLists.txt); the sanitizer builds compile no examples, so these tests run the same
// case functions there: the nozzle's one-way rung (injector, drag on the jet field, mesh walls,
// breakage, tracker, wear map, outputs), its two-way window (SPH water with revolution walls, the
// penalty contact, the spray edge, the first-water marker, the staged hand-overs) and the whole
// stage's two rungs (recorded grains on the Johnson-Cook block, SPH water on it). Each asserts the
// conservation law the case books, which the scene's arithmetic must close whatever its settings.
#include <doctest/doctest.h>

#include <awj/cases/nozzle_mixing.hpp>
#include <awj/cases/whole_stage.hpp>
#include <awj/io/json.hpp>
#include <cmath>
#include <filesystem>
#include <string>
#include <unistd.h>

namespace {

std::filesystem::path scratch(const std::string& name) {
  return std::filesystem::temp_directory_path() / ("awj_test_scenes_" + std::to_string(::getpid())) / name;
}

// A mass balance of n sums of positive terms closes to round-off: each term carries a relative
// error of about n * 1.1e-16 of the total; 1e-12 of the injected mass is 10^4 times that for
// n = 1000 additions, and far below one grain (1e-8 kg of a 5e-6 kg feed: 2e-3).
constexpr double balance_tolerance = 1e-12;

}  // namespace

TEST_CASE("cases: the nozzle's one-way rung on tiny settings closes its grain mass balance" * doctest::test_suite("sanitizer")) {
  awj::cases::nozzle_mixing_case c;
  c.quick = true;
  c.quiet = true;
  c.plots = false;
  c.frames = 1;
  c.end_us = 40;                // grains fed at 100 m/s reach the jet and the walls in this time
  c.feed_speed_m_s = 100;
  c.abrasive_kg_min = 1;
  c.out = scratch("nozzle_one_way").string();
  (void)awj::cases::run_nozzle_mixing(c);
  const auto s = awj::io::read_json(std::filesystem::path(c.out) / "summary.json");
  const auto& g = s.at("grain_mass_balance");
  const double injected = g.at("injected_kg").get<double>();
  CHECK(g.at("injected_count").get<long long>() > 0);
  CHECK(std::abs(g.at("balance_error_kg").get<double>()) <= balance_tolerance * injected);
  std::filesystem::remove_all(scratch(""));
}

TEST_CASE("cases: the nozzle's two-way window on tiny settings closes its grain and mist mass balances" * doctest::test_suite("sanitizer")) {
  awj::cases::nozzle_mixing_case c;
  c.fidelity = "two-way";
  c.quick = true;
  c.quiet = true;
  c.plots = false;
  c.frames = 1;
  c.spinup_us = 20;  // the grains fed at 100 m/s at the junction are in the chamber when the window opens
  c.two_way_us = 3;
  c.tail_us = 5;
  c.feed_speed_m_s = 100;
  c.abrasive_kg_min = 1;
  c.out = scratch("nozzle_two_way").string();
  (void)awj::cases::run_nozzle_mixing(c);
  const auto s = awj::io::read_json(std::filesystem::path(c.out) / "summary.json");
  const auto& g = s.at("grain_mass_balance");
  CHECK(std::abs(g.at("balance_error_kg").get<double>()) <= balance_tolerance * g.at("injected_kg").get<double>());
  const auto& mist = s.at("two_way").at("spray_edge").at("mist_mass_balance");
  const double emitted = mist.at("emitted_kg").get<double>();
  CHECK(emitted > 0);
  CHECK(std::abs(mist.at("balance_error_kg").get<double>()) <= balance_tolerance * emitted);
  std::filesystem::remove_all(scratch(""));
}

TEST_CASE("cases: the whole stage's two rungs on tiny settings close their mass and momentum balances" * doctest::test_suite("sanitizer")) {
  for (const std::string fidelity : {"replayed", "grains-and-water"}) {
    CAPTURE(fidelity);
    awj::cases::whole_stage_case c;
    c.fidelity = fidelity;
    c.quick = true;
    c.quiet = true;
    c.plots = false;
    c.frames = 1;
    // the quick run made smaller still: a 1.6 x 1.6 x 0.4 mm block of 200 um elements (98), 1 mm
    // standoff, 6 us (past the start of the steady part the case requires: about 3 us replayed,
    // 5 us with water); at -O3 0.1 s replayed and 0.9 s with water on one thread
    c.standoff_mm = 1;
    c.end_us = 6;
    c.width_mm = 1.6;
    c.core_mm = 1.0;
    c.core_element_um = 200;
    c.n_outer = 1;
    c.thickness_mm = 0.4;
    c.nz = 2;
    c.water_outflow_mm = 0.5;
    c.exits = std::string(AWJ_SOURCE_DIR) + "/examples/whole_stage/exits.csv";
    c.out = scratch("whole_stage_" + fidelity).string();
    (void)awj::cases::run_whole_stage(awj::cases::resolved(c));  // with the quick block and water
    const auto s = awj::io::read_json(std::filesystem::path(c.out) / "summary.json");
    const auto& b = s.at("balance");
    // the grains' mass and momentum: what the source fed = present + left (round-off, above)
    CHECK(std::abs(b.at("grain_mass_error_kg").get<double>()) <= balance_tolerance * b.at("injected_kg").get<double>());
    CHECK(std::abs(b.at("momentum_error_relative").get<double>()) <= balance_tolerance);
    if (fidelity == "grains-and-water") {
      const auto& w = s.at("water");
      CHECK(std::abs(w.at("mass_error_kg").get<double>()) <= balance_tolerance * w.at("injected_kg").get<double>());
    }
  }
  std::filesystem::remove_all(scratch(""));
}
