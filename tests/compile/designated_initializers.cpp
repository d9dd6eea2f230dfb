// The public option structs are aggregates (no user constructors; default member initializers),
// so each can be written with C++20 designated initializers, naming the members it sets in
// declaration order and leaving the others at their defaults. This file must compile
// (tests/CMakeLists.txt: "compile: the public option structs take designated initializers").
#include <awj/awj.hpp>
#include <awj/cases/dam_break.hpp>
#include <awj/cases/grain_impact.hpp>
#include <awj/cases/kerf_case.hpp>
#include <awj/cases/kerf_sweep.hpp>
#include <awj/cases/plate_stream.hpp>
#include <awj/cases/taylor_bar.hpp>
#include <awj/cases/whole_stage.hpp>
#include <awj/coupling/grain_breakage.hpp>
#include <awj/geometry/stl.hpp>
#include <type_traits>

using namespace awj;

template <class T>
constexpr bool designatable = std::is_aggregate_v<T>;

// solvers
static_assert(designatable<dem::solver_options>);
static_assert(designatable<sph::solver_options<2>> && designatable<sph::solver_options<3>>);
static_assert(designatable<fem::solver_options>);
// DEM sources and breakage
static_assert(designatable<dem::injector_options> && designatable<dem::size_distribution>);
static_assert(designatable<dem::breakage_options> && designatable<dem::recorded_source_options>);
// couplings
static_assert(designatable<coupling::dem_fem_contact_options> && designatable<coupling::sph_fem_penalty_options>);
static_assert(designatable<coupling::sph_dem_penalty_options> && designatable<coupling::sph_dem_drag_options>);
static_assert(designatable<coupling::nozzle_jet_options> && designatable<coupling::prescribed_drag_options>);
static_assert(designatable<coupling::grain_breakage_options> && designatable<coupling::spray_edge_options>);
static_assert(designatable<coupling::nozzle_tracker_options> && designatable<coupling::first_water_options>);
// reduced models
static_assert(designatable<models::tube_flow_inputs> && designatable<models::tube_flow_options>);
static_assert(designatable<models::classical_kerf_inputs> && designatable<models::kerf_water_inputs>);
// the reference study's cases
static_assert(designatable<cases::kerf_process> && designatable<cases::grain_impact>);
static_assert(designatable<cases::plate_stream_case> && designatable<cases::taylor_bar_case> && designatable<cases::whole_stage_case>);
// neighbour search, geometry
static_assert(designatable<neighbour::grid_options> && designatable<geometry::stl_read_options>);

// Each written with designated initializers in declaration order (a compile error otherwise).
[[maybe_unused]] void write_them() {
  const dem::solver_options dem_opt{.gravity_m_s2 = vec3(0, 0, -9.81), .max_impact_speed_m_s = 600, .use_simd = false};
  const sph::solver_options<3> sph_opt{.dx_m = 1e-4, .h_m = 1.5e-4, .gravity_m_s2 = vec3(0, 0, -9.81)};
  const fem::solver_options fem_opt{.safety = 0.8, .hourglass_energy_limit = 0.3, .penalty_scale = 2};
  const dem::size_distribution sizes{.min_diameter_m = 150e-6, .max_diameter_m = 210e-6};
  const dem::injector_options inj{.centre_m = vec3::Zero(), .direction = vec3(0, 0, 1), .inlet_radius_m = 1e-3, .mass_flow_kg_s = 3e-3,
                                  .sizes = sizes, .density_kg_m3 = 4100, .speed_m_s = 10, .seed = 7};
  const dem::breakage_options brk{.seed = 3, .min_diameter_m = 50e-6};
  const dem::recorded_source_options rec{.exit_point_m = vec3::Zero(), .axis = vec3(0, 0, 1)};
  const coupling::dem_fem_contact_options dfc{.dt_fraction = 0.1};
  const coupling::sph_fem_penalty_options sfp{.stiffness_factor = 2, .gap_factor = 0.5};
  const coupling::sph_dem_penalty_options sdp{.stiffness_factor = 2, .damping_ratio = 0.2};
  const coupling::sph_dem_drag_options sdd{.water_viscosity_Pa_s = 1e-3};
  const coupling::nozzle_jet_options nj{.z_orifice_exit_m = 1e-3, .z_exit_m = 0.1};
  const coupling::prescribed_drag_options pd{.surface_drag = true};
  const coupling::grain_breakage_options gb{.apply = false};
  const coupling::spray_edge_options se{.z_inflow_m = 0, .z_end_m = 1e-3};
  const coupling::nozzle_tracker_options nt{.z_exit_m = 0.1, .z_top_m = 0};
  const coupling::first_water_options fw{.z_source_m = 0, .water_speed_m_s = 600};
  const models::tube_flow_inputs tfi{.tube_length_m = 0.0762, .water_speed_m_s = 600};
  const models::tube_flow_options tfo{.abs_tol = 1e-9, .profile_points = 77};
  const cases::kerf_process kp{.pressure_Pa = 280e6, .standoff_m = 2e-3};
  const cases::grain_impact gi{.n = 12, .nz = 6, .speed_m_s = 300, .angle_deg = 30};
  const cases::plate_stream_case ps{.width_m = 1.2e-3, .thickness_m = 0.4e-3};
  const cases::taylor_bar_case tb{.length_m = 25.4e-3, .speed_m_s = 208};
  const cases::whole_stage_case ws{.fidelity = "replayed", .water_kg_min = 2.151};
  const neighbour::grid_options go{.memory_budget_bytes = std::size_t{1} << 30};
  (void)dem_opt, (void)sph_opt, (void)fem_opt, (void)inj, (void)brk, (void)rec, (void)dfc, (void)sfp, (void)sdp, (void)sdd, (void)nj, (void)pd;
  (void)gb, (void)se, (void)nt, (void)fw, (void)tfi, (void)tfo, (void)kp, (void)gi, (void)ps, (void)tb, (void)ws, (void)go;
}

int main() { return 0; }
