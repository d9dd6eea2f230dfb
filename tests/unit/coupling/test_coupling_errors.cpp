// Coupling bad input: every user-reachable validated parameter of the couplings (DEM-FEM contact,
// the FEM surface index, drag states, the SPH-DEM drag and penalty, the SPH-FEM penalty, the
// prescribed nozzle jet field, the nozzle tracker, the first-water marker and the exit and class
// statistics), each given one bad value (all else valid). Each must raise awj::invalid_argument
// whose message names the parameter, the value and the valid range.
//
// The table reaches all 52 validation sites of include/awj/coupling/ outside grain_sizes.hpp (whose
// one site tests/unit/dem/test_breakage.cpp reaches) and spray_edge.hpp (whose 18 sites
// tests/unit/coupling/test_spray_edge.cpp reaches). Some of them are also
// checked, by parameter name only, next to the behaviour they guard in the other coupling tests.
#include <doctest/doctest.h>

#include "../bad_input.hpp"

#include <awj/coupling.hpp>
#include <awj/dem.hpp>
#include <awj/fem.hpp>
#include <awj/geometry/nozzle.hpp>
#include <awj/wear/finnie1960.hpp>
#include <awj/wear/wear_map.hpp>
#include <cmath>
#include <functional>
#include <limits>
#include <string>
#include <utility>
#include <vector>

using namespace awj;
using namespace awj::coupling;

namespace {
constexpr real nan_ = std::numeric_limits<real>::quiet_NaN();
constexpr real inf_ = std::numeric_limits<real>::infinity();
const dem::elastic_material garnet{250e9, 0.27}, steel{210e9, 0.3};
using awj::test::with_bad;
template <class F>
std::function<void()> dem_fem(F set) {
  return with_bad(dem_fem_contact_options{}, set,
                  [](const dem_fem_contact_options& p) { (void)DemFemContact<>(dem::HertzMindlin(garnet, steel, 0.5, 0.3), p); });
}
template <class F>
std::function<void()> drag(F set) {
  return with_bad(drag_state{1000, 1e-3, 1, 2e-4}, set, [](const drag_state& s) { validate(s); });
}
template <class F>
std::function<void()> sph_dem_drag(F set) {
  return with_bad(sph_dem_drag_options{}, set, [](const sph_dem_drag_options& p) { (void)SphDemDrag<DropletImpaction>({}, p); });
}
template <class F>
std::function<void()> sph_dem(F set) {
  return with_bad(sph_dem_penalty_options{}, set, [](const sph_dem_penalty_options& p) { (void)SphDemPenalty(p); });
}
template <class F>
std::function<void()> sph_fem(F set) {
  return with_bad(sph_fem_penalty_options{}, set, [](const sph_fem_penalty_options& p) { (void)SphFemPenalty(p); });
}
// a valid jet field: orifice exit at 1 mm, tube from 5 mm to 80 mm
nozzle_jet_options valid_jet() {
  nozzle_jet_options p;
  p.z_orifice_exit_m = 1e-3;
  p.z_tube_start_m = 5e-3;
  p.z_exit_m = 80e-3;
  return p;
}
template <class F>
std::function<void()> jet(F set) {
  return with_bad(valid_jet(), set, [](const nozzle_jet_options& p) { (void)NozzleJetField(p); });
}
geometry::TriangleMesh triangle() {
  geometry::TriangleMesh m;
  m.vertices = {vec3(0, 0, 0), vec3(1e-3, 0, 0), vec3(0, 1e-3, 0)};
  m.triangles = {{0, 1, 2}};
  m.region = {0};
  m.region_names = {"wall"};
  return m;
}
template <class F>
std::function<void()> tracker(F set) {
  nozzle_tracker_options base;
  base.z_top_m = -1, base.z_exit_m = 1, base.max_radius_m = 1;
  return with_bad(base, set, [](const nozzle_tracker_options& p) {
    wear::WearMap<wear::Finnie1960> map(triangle(), wear::Finnie1960(6e9));
    auto dry = [](const vec3&) { return false; };
    (void)NozzleTracker<decltype(map), decltype(dry)>(map, dry, p);
  });
}
auto dry_water = [](const vec3&) { return false; };
template <class F>
std::function<void()> marker(F set) {
  return with_bad(first_water_options{-1e-3, 100.0, 1e-3, 6e-6}, set,
                  [](const first_water_options& p) { (void)FirstWaterMarker<decltype(dry_water)>(dry_water, p); });
}
grain_exit exit_at(real t_s) {
  grain_exit e{};
  e.time_s = t_s;
  e.speed_m_s = e.axial_speed_m_s = 100;
  e.mass_kg = 1e-8;
  return e;
}
using awj::test::bad_input;
}  // namespace

TEST_CASE("coupling: every validated parameter refuses a bad value with a message naming it and its value and range") {
  const geometry::Nozzle nz = geometry::make_nozzle({});
  const std::vector<double> x2{0.0, 76.2e-3}, v1{590.0};
  const std::vector<grain_exit> exits{exit_at(2.5e-7), exit_at(8e-6)};
  const std::vector<bad_input> table{
      // DemFemContact (dem_fem_contact.hpp) and the FEM surface index (fem_surface.hpp)
      {"dt_fraction", "0.9", "[1e-04, 0.5]", dem_fem([](dem_fem_contact_options& p) { p.dt_fraction = 0.9; })},
      {"smooth_angle_deg", "-1", "[0, 90)", dem_fem([](dem_fem_contact_options& p) { p.smooth_angle_deg = -1; })},
      {"element_region size", "2", "1 (one region per FEM element) or 0", [] {
         using Elastic = fem::Solver<fem::LinearElastic, eos::LinearBulk, fem::FlanaganBelytschkoViscous1981>;
         Elastic body(fem::box_mesh(vec3::Zero(), vec3(1e-3, 1e-3, 1e-3), {1, 1, 1}), fem::LinearElastic(210e9, 0.3),
                      eos::LinearBulk::from_E_nu(7850, 210e9, 0.3), fem::FlanaganBelytschkoViscous1981(0.1), fem::NoDamage{}, {});
         FemSurfaceIndex index;
         index.refresh(body, std::vector<int>{0, 0});
       }},
      // drag states (drag.hpp)
      {"fluid_density_kg_m3", "0", "finite and > 0", drag([](drag_state& s) { s.fluid_density_kg_m3 = 0; })},
      {"fluid_viscosity_Pa_s", "-0.001", "finite and > 0", drag([](drag_state& s) { s.fluid_viscosity_Pa_s = -1e-3; })},
      {"fluid_fraction", "1.5", "(0, 1]", drag([](drag_state& s) { s.fluid_fraction = 1.5; })},
      {"grain_diameter_m", "nan", "finite and > 0", drag([](drag_state& s) { s.grain_diameter_m = nan_; })},
      // SphDemDrag (sph_dem_drag.hpp)
      {"water_viscosity_Pa_s", "0", "finite and > 0", sph_dem_drag([](sph_dem_drag_options& p) { p.water_viscosity_Pa_s = 0; })},
      {"air_density_kg_m3", "-1.2", "finite and > 0", sph_dem_drag([](sph_dem_drag_options& p) { p.air_density_kg_m3 = -1.2; })},
      {"air_viscosity_Pa_s", "inf", "finite and > 0", sph_dem_drag([](sph_dem_drag_options& p) { p.air_viscosity_Pa_s = inf_; })},
      // SphDemPenalty (sph_dem_penalty.hpp)
      {"stiffness_factor", "2000", "[0.001, 1000]", sph_dem([](sph_dem_penalty_options& p) { p.stiffness_factor = 2000; })},
      {"gap_factor", "0.01", "[0.05, 2]", sph_dem([](sph_dem_penalty_options& p) { p.gap_factor = 0.01; })},
      {"damping_ratio", "-0.1", "[0, 1]", sph_dem([](sph_dem_penalty_options& p) { p.damping_ratio = -0.1; })},
      {"dt_fraction", "0.6", "[0.001, 0.5]", sph_dem([](sph_dem_penalty_options& p) { p.dt_fraction = 0.6; })},
      // SphFemPenalty (sph_fem_penalty.hpp)
      {"stiffness_factor", "0", "[0.001, 1000]", sph_fem([](sph_fem_penalty_options& p) { p.stiffness_factor = 0; })},
      {"gap_factor", "3", "[0.05, 2]", sph_fem([](sph_fem_penalty_options& p) { p.gap_factor = 3; })},
      {"damping_ratio", "1.1", "[0, 1]", sph_fem([](sph_fem_penalty_options& p) { p.damping_ratio = 1.1; })},
      {"dt_fraction", "0", "[0.001, 0.5]", sph_fem([](sph_fem_penalty_options& p) { p.dt_fraction = 0; })},
      {"smooth_angle_deg", "95", "[0, 90)", sph_fem([](sph_fem_penalty_options& p) { p.smooth_angle_deg = 95; })},
      // NozzleJetField and its parameters (prescribed_flow.hpp)
      {"z_orifice_exit_m", "nan", "finite", jet([](nozzle_jet_options& p) { p.z_orifice_exit_m = nan_; })},
      {"z_tube_start_m", "0", "> z_orifice_exit_m = 0.001", jet([](nozzle_jet_options& p) { p.z_tube_start_m = 0; })},
      {"z_exit_m", "0.005", "> z_tube_start_m = 0.005", jet([](nozzle_jet_options& p) { p.z_exit_m = 5e-3; })},
      {"orifice_radius_m", "0", "finite and > 0", jet([](nozzle_jet_options& p) { p.orifice_radius_m = 0; })},
      {"tube_radius_m", "-0.00051", "finite and > 0", jet([](nozzle_jet_options& p) { p.tube_radius_m = -0.51e-3; })},
      {"jet_speed_m_s", "0", "finite and > 0", jet([](nozzle_jet_options& p) { p.jet_speed_m_s = 0; })},
      {"spreading_half_angle_rad", "0.6", "[0, 0.5]", jet([](nozzle_jet_options& p) { p.spreading_half_angle_rad = 0.6; })},
      {"water_density_kg_m3", "-998.2", "finite and > 0", jet([](nozzle_jet_options& p) { p.water_density_kg_m3 = -998.2; })},
      {"water_viscosity_Pa_s", "0", "finite and > 0", jet([](nozzle_jet_options& p) { p.water_viscosity_Pa_s = 0; })},
      {"air_density_kg_m3", "0", "finite and > 0", jet([](nozzle_jet_options& p) { p.air_density_kg_m3 = 0; })},
      {"air_viscosity_Pa_s", "-1.8e-05", "finite and > 0", jet([](nozzle_jet_options& p) { p.air_viscosity_Pa_s = -1.8e-5; })},
      {"water_mass_flow_kg_s", "-1", "finite and >= 0", jet([](nozzle_jet_options& p) { p.water_mass_flow_kg_s = -1; })},
      {"tube_speed_profile speed", "0", "finite and > 0",
       jet([](nozzle_jet_options& p) { p.tube_speed_profile = {{5e-3, 590.0}, {80e-3, 0.0}}; })},
      {"tube_speed_profile z", "0.005", "strictly increasing",
       jet([](nozzle_jet_options& p) { p.tube_speed_profile = {{5e-3, 590.0}, {5e-3, 555.0}}; })},
      {"water_speed_m_s size", "1", "the size of x_m, 2", [&] { (void)nozzle_jet_options_for(nz, 600, x2, v1); }},
      // NozzleTracker (nozzle_tracking.hpp)
      {"z_exit_m - z_top_m", "-2", "finite and > 0", tracker([](nozzle_tracker_options& p) { p.z_exit_m = -1, p.z_top_m = 1; })},
      {"axial_bin_m", "0", "finite and > 0", tracker([](nozzle_tracker_options& p) { p.axial_bin_m = 0; })},
      {"max_radius_m", "-1", "finite and > 0", tracker([](nozzle_tracker_options& p) { p.max_radius_m = -1; })},
      {"sample_every", "0", ">= 1", tracker([](nozzle_tracker_options& p) { p.sample_every = 0; })},
      {"same_impact_s", "-3e-07", "finite and >= 0", tracker([](nozzle_tracker_options& p) { p.same_impact_s = -0.3e-6; })},
      {"same_impact_m", "nan", "finite and >= 0", tracker([](nozzle_tracker_options& p) { p.same_impact_m = nan_; })},
      {"orifice_radius_m", "-1e-04", ">= 0 (infinity: every grain above z_top_m)", tracker([](nozzle_tracker_options& p) { p.orifice_radius_m = -1e-4; })},
      {"side_inlet_radius_m", "-0.0015", "finite and >= 0", tracker([](nozzle_tracker_options& p) { p.side_inlet_radius_m = -1.5e-3; })},
      {"side_inlet_outer_centre_m", "non-finite", "finite coordinates", tracker([](nozzle_tracker_options& p) {
         p.side_inlet_radius_m = 1.5e-3, p.side_inlet_direction = vec3::UnitX(), p.side_inlet_outer_centre_m = vec3(nan_, 0, 0);
       })},
      {"side_inlet_direction length", "0", "finite and > 0", tracker([](nozzle_tracker_options& p) { p.side_inlet_radius_m = 1.5e-3; })},
      {"exit_radius_m", "0", "> 0 (infinity: no check)", tracker([](nozzle_tracker_options& p) { p.exit_radius_m = 0; })},
      // FirstWaterMarker (nozzle_tracking.hpp)
      {"water_speed_m_s", "0", "finite and > 0", marker([](first_water_options& p) { p.water_speed_m_s = 0; })},
      {"response_time_s", "-6e-06", "[0, 1]", marker([](first_water_options& p) { p.response_time_s = -6e-6; })},
      {"stage tag", "0", "[1, 255] (0 means no water yet)", [] {
         FirstWaterMarker<decltype(dry_water)> mark(dry_water, {-1e-3, 100.0, 1e-3, 6e-6});
         mark.begin_stage(0, 0, false);
       }},
      // the exit and class statistics (nozzle_tracking.hpp)
      {"exit steadiness feed_rate_kg_s", "0", "finite and > 0", [&] { (void)exit_flow_steadiness(exits, 0, 1e-5); }},
      {"exit steadiness end_time_s", "inf", "finite", [&] { (void)exit_flow_steadiness(exits, 1e-3, inf_); }},
      {"exit steadiness end_time_s", "5e-06", ">= every exit's time (one exits at 8e-06 s)", [&] { (void)exit_flow_steadiness(exits, 1e-3, 5e-6); }},
      {"class comparison density_kg_m3", "-4100", "finite and > 0", [&] { (void)compare_classes_at_equal_size(exits, -4100); }},
  };
  awj::test::check_bad_inputs(table);
}
