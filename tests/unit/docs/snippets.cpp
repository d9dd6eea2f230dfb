// The code snippets of docs/*.md that are not part of an example live here, so that they are
// compiled with the tests and run (on small inputs) by them; test_snippets.cpp checks that each
// doc block marked "<!-- cut from tests/unit/docs/snippets.cpp -->" appears here line for line.
// Each snippet sits between "// doc: <file> <what>" and "// end doc" (the markers are for the
// reader; the check finds the block wherever it is). The assertions below a snippet are this
// file's own: they check that the snippet did what its doc says, not fitted numbers.
#include <doctest/doctest.h>

#include <awj/awj.hpp>
#include <awj/dem.hpp>
#include <awj/fem.hpp>
#include <awj/cases/plate_stream.hpp>
#include <awj/geometry/nozzle.hpp>
#include <awj/geometry/stl.hpp>
#include <awj/models/grain_acceleration.hpp>
#include <awj/neighbour/cell_list.hpp>
#include <awj/sph.hpp>
#include <awj/wear/finnie1960.hpp>
#include <awj/wear/haugen1995.hpp>
#include <awj/wear/tube_life.hpp>
#include <awj/wear/wear_map.hpp>
#include <cmath>
#include <filesystem>
#include <vector>

#include "../approx.hpp"

using namespace awj;

TEST_CASE("docs: the DEM interface for couplings compiles and runs as docs/dem.md shows it") {
  const dem::elastic_material garnet{250e9, 0.27}, carbide{550e9, 0.31};
  const dem::HertzMindlin grain_law(garnet, garnet, 0.5, 0.3), wall_law(garnet, carbide, 0.5, 0.3);
  const dem::ElasticPlasticSpringDashpot rolling(1.0, 0.3);
  dem::solver_options options;
  options.max_impact_speed_m_s = 10;
  const vec3 x(0, 0, 1e-3), v(0, 0, -10), omega = vec3::Zero();
  const real radius_m = 90e-6, density_kg_m3 = 4100;
  const dem::PlaneWall wall(vec3::Zero(), vec3(0, 0, 1));
  std::vector<dem::wall_impact> events;
  // doc: dem.md interface for couplings
  dem::Solver<dem::HertzMindlin, dem::ElasticPlasticSpringDashpot> s(grain_law, wall_law, rolling, options);
  awj::id_t id = s.add_grain(x, v, radius_m, density_kg_m3, omega);   // returns the grain's id
  int w = s.add_wall(wall, dem::wall_motion{});                  // wall_motion{velocity_m_s, angular_velocity_rad_s, centre_m}
  std::span<vec3> pos = s.positions(), vel = s.velocities(), spin = s.angular_velocities();  // read and write
  std::span<const vec3> force = s.forces(), torque = s.torques();   // contact force and torque of the last step
  std::span<const real> radius = s.radii(), mass = s.masses();
  std::span<const awj::id_t> ids = s.ids();
  std::span<vec3> f_ext = s.external_force();                    // N per grain; the coupling fills it before each step
  const real dt = s.stable_dt();
  s.step(dt);                                                    // refuses dt above stable_dt()
  real t = s.time_s();
  std::int64_t n = s.steps();
  std::span<const dem::wall_impact> hits = s.impacts();          // wall impacts since the last take_impacts
  s.take_impacts(events);                                        // appends them to events and clears them
  s.set_wall_motion(w, dem::wall_motion{vec3(1, 0, 0), vec3::Zero(), vec3::Zero()});
  dem::wall_motion m = s.motion_of_wall(w);
  dem::wall_pose p = s.pose_of_wall(w);
  s.grains();                          // the SoA store itself; call s.grains_changed() after moving grains by hand
  s.grains_changed();
  s.permute_grains(std::vector<index_t>{0});                     // new_to_old
  std::vector<char> remove(s.grains().size(), 0);
  s.remove_grains(remove);                                       // mask: 1 removes the grain
  // end doc
  CHECK(id == ids[0]);
  CHECK(pos.size() == 1);
  CHECK(vel[0].z() < 0);
  CHECK(spin.size() == 1);
  CHECK(force.size() == 1);
  CHECK(torque.size() == 1);
  CHECK(radius[0] == radius_m);
  CHECK(mass[0] > 0);
  CHECK(f_ext.size() == 1);
  CHECK(t == dt);
  CHECK(n == 1);
  CHECK(hits.empty());
  CHECK(m.velocity_m_s.x() == 1);
  (void)p;
  CHECK(s.grains().size() == 1);
}

TEST_CASE("docs: the FEM usage of docs/fem.md compiles and runs") {
  const fem::JohnsonCook1983::parameters jc_params = cases::plate_stream_case::c45();
  const vec3 pos(0, 0, 60e-6), vel(0, 0, -100);
  const real radius_m = 50e-6, mass_kg = 4100 * 4.0 / 3.0 * units::pi * std::pow(radius_m, 3);
  // doc: fem.md usage
  using namespace awj::fem;
  auto mesh = box_mesh({-0.3e-3, -0.3e-3, -0.2e-3}, {0.6e-3, 0.6e-3, 0.2e-3}, {8, 8, 4},
                       {grading{2, grading::end::centre}, grading{2, grading::end::centre}, grading{2, grading::end::max}});
  Solver<JohnsonCook1983, eos::MieGruneisen, FlanaganBelytschkoStiffness1981, JohnsonCookDamage1985> s(
      std::move(mesh), JohnsonCook1983(jc_params), eos::MieGruneisen(7850, 4569, 1.49, 2.17),
      FlanaganBelytschkoStiffness1981(0.05), JohnsonCookDamage1985(JohnsonCookDamage1985::steel_1045()));
  s.non_reflecting_faces([](const vec3& /*centroid*/, const vec3& n) { return n.z() < 0.5; });
  s.add_sphere(rigid_sphere{pos, vel, radius_m, mass_kg});
  const real t_end = 0.1e-6;
  while (s.time_s() < t_end) s.step();
  // end doc
  CHECK(s.time_s() >= t_end);
  CHECK(s.element_count() == 8 * 8 * 4);
}

TEST_CASE("docs: the nozzle and STL snippets of docs/geometry.md compile and run") {
  // doc: geometry.md the parametric nozzle
  awj::geometry::NozzleParams p;          // defaults: Table 1 of the reference study, SI units
  p.segments = 24;                        // resolution: nodes around the axis (default 48)
  const awj::geometry::Nozzle nz = awj::geometry::make_nozzle(p);
  const awj::geometry::TriangleMesh& wall = nz.mesh;   // closed TriangleMesh, regions below
  // end doc
  CHECK(awj::geometry::check_topology(wall).closed_manifold());
  const auto dir = std::filesystem::temp_directory_path() / "awj_doc_snippets";
  std::filesystem::create_directories(dir);
  std::filesystem::current_path(dir);
  awj::geometry::write_stl_binary("my_nozzle.stl", nz.mesh);
  std::filesystem::create_directories("out");
  const std::string bytes = awj::geometry::stl_binary_string(nz.mesh);
  // doc: geometry.md STL input and output
  auto mesh = awj::geometry::read_stl("my_nozzle.stl");          // ASCII or binary, detected
  awj::geometry::write_stl_binary("out/nozzle.stl", mesh);      // written whole (temp + rename)
  awj::geometry::write_stl_ascii("out/nozzle.stl", mesh);
  auto m2 = awj::geometry::parse_stl(bytes, "name");             // from memory
  // end doc
  CHECK(mesh.num_faces() == nz.mesh.num_faces());
  CHECK(m2.num_faces() == nz.mesh.num_faces());
  CHECK(awj::geometry::read_stl("out/nozzle.stl").num_faces() == nz.mesh.num_faces());
  std::filesystem::current_path(std::filesystem::temp_directory_path());
  std::filesystem::remove_all(dir);
}

TEST_CASE("docs: the tube ODE snippet of docs/models.md compiles and runs") {
  // doc: models.md the focusing-tube ODE
  awj::models::tube_flow_inputs in;              // tube_length_m, tube_diameter_m, water_speed_m_s,
  in.water_speed_m_s = 600;                      // water_mass_flow_kg_s, grain_diameter_m,
  in.water_mass_flow_kg_s = 0.0512;              // grain_density_kg_m3, abrasive_mass_flow_kg_s,
  in.initial_grain_speed_m_s = 164;              // initial_grain_speed_m_s (> 0), water density/viscosity
  awj::models::tube_flow_result r = awj::models::accelerate_grains(in);  // the spray closure (water_as_spray)
  in.water_as_spray = false;                     // the filled bore, with a drag law of your choice:
  awj::models::tube_flow_result f = awj::models::accelerate_grains(in, awj::coupling::SchillerNaumann1933{});
  // r.x_m, r.grain_speed_m_s, r.water_speed_m_s (profile), r.exit_grain_speed_m_s, r.exit_water_speed_m_s
  // end doc
  CHECK(r.exit_grain_speed_m_s > in.initial_grain_speed_m_s);
  CHECK(r.exit_grain_speed_m_s < r.exit_water_speed_m_s);
  CHECK(r.x_m.size() == r.grain_speed_m_s.size());
}

TEST_CASE("docs: the neighbour-search snippets of docs/neighbour.md compile and run") {
  // a 6 x 6 x 6 lattice of spacing 1 mm; support 1.5 mm: 6 face and 12 edge neighbours inside
  awj::SoA<awj::field::position<3>> store(216);
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j)
      for (int k = 0; k < 6; ++k) store.span<awj::field::position<3>>()[static_cast<std::size_t>(36 * i + 6 * j + k)] = vec3(i, j, k) * 1e-3;
  const real support_m = 1.5e-3, cell_size = support_m, r = 1.1e-3;
  const std::vector<real> radii(store.size(), 0.55e-3);  // pair cut-off 1.1 mm with combine::sum
  const std::span<const vec3> x = store.span<awj::field::position<3>>();
  std::vector<real> rho(store.size(), 0.0), m(store.size(), 1e-6);
  std::vector<vec3> f(store.size(), vec3::Zero());
  std::vector<int> contacts(store.size(), 0), count(store.size(), 0);
  std::vector<index_t> near;
  const awj::sph::WendlandC2<3> W;
  const real h = support_m / W.support(1.0);
  // doc: neighbour.md interface
  awj::neighbour::CellList<3> cells(awj::neighbour::grid_options{});
  cells.build(x, cell_size);                       // O(N), parallel; keeps the span; any radius below must be <= cell_size
  index_t n = cells.size();
  cells.for_each_pair(r, [&](index_t i, index_t j, const vec3& xij, real r2) { f[i] += xij / r2; f[j] -= xij / r2; });  // i < j, once; serial
  const awj::neighbour::variable_radius vr{radii, awj::neighbour::combine::sum};           // per-particle radii
  cells.for_each_pair(vr, [&](index_t i, index_t j, const vec3&, real) { ++contacts[i], ++contacts[j]; });
  real virial = cells.reduce_pairs(r, real{0}, [](real& acc, index_t, index_t, const vec3& xij, real) { acc += xij.squaredNorm(); });
  cells.for_each_neighbour(r, [&](index_t i, index_t, const vec3&, real) { ++count[i]; });    // both directions; parallel gather
  awj::neighbour::CSR lists;                       // or CSR32: 32-bit indices
  cells.neighbour_lists(r, lists);                 // full lists, parallel; lists.of(i)
  cells.neighbour_lists(vr, lists);
  cells.for_each_neighbour_of_point(vec3(1e-3, 1e-3, 1e-3), r, [&](index_t j, const vec3&, real) { near.push_back(j); });  // q anywhere
  std::span<const index_t> new_to_old = cells.cell_order();   // for SoA::permute
  std::vector<index_t> z_order;
  cells.morton_order(z_order);                     // Z-order permutation
  bool dense = cells.dense();
  std::size_t bytes = cells.grid_bytes();
  std::array<std::int64_t, 3> grid = cells.grid_cells();
  // end doc
  CHECK(n == 216);
  CHECK(virial > 0);
  CHECK(new_to_old.size() == 216);
  CHECK(z_order.size() == 216);
  CHECK((dense || !dense));
  CHECK(bytes > 0);
  CHECK(grid[0] >= 4);
  // doc: neighbour.md typical SPH step
  awj::neighbour::CSR nbr;
  cells.build(store.span<awj::field::position<3>>(), support_m);  // cell size = support radius
  cells.neighbour_lists(support_m, nbr);                          // nbr.of(i): neighbours of i
  // or, without storing lists:
  cells.for_each_neighbour(support_m, [&](index_t i, index_t j, const vec3&, real r2) { rho[i] += m[j] * W.W(std::sqrt(r2), h); });
  // end doc
  // doc: neighbour.md reduce_pairs
  const awj::index_t pairs = cells.reduce_pairs(r, awj::index_t{0}, [](awj::index_t& c, auto, auto, const auto&, awj::real) { ++c; });
  // end doc
  // 3 axes x 5 x 6 x 6 nearest-neighbour pairs at 1 mm (r = 1.1 mm)
  CHECK(pairs == 3 * 5 * 6 * 6);
  // doc: neighbour.md half lists
  awj::neighbour::CSR32 half;
  cells.half_neighbour_lists(r, half);             // each pair once: j in i's list when j comes later in cell order
  std::vector<awj::index_t> layers;
  cells.layer_starts(layers);                      // where each layer of cells across the last axis starts in cell order
  // end doc
  CHECK(half.total() == pairs);
  CHECK(layers.back() == cells.size());
  // an inner point: 6 faces + 12 edges within 1.5 mm, not itself (the pair loops skip i == j)
  CHECK(rho[static_cast<std::size_t>(2 * 36 + 2 * 6 + 2)] > 6 * m[0] * W.W(1e-3, h));
  CHECK(count[static_cast<std::size_t>(2 * 36 + 2 * 6 + 2)] == 6);
  CHECK(contacts[static_cast<std::size_t>(2 * 36 + 2 * 6 + 2)] == 6);  // the 6 face neighbours within 1.1 mm
  CHECK(near.size() == 7);  // the point itself and its 6 face neighbours
  CHECK(f[0].norm() > 0);
  CHECK(static_cast<index_t>(nbr.of(0).size()) == 6);               // a corner: 3 faces + 3 edges
}

TEST_CASE("docs: the SPH interface for couplings compiles and runs as docs/sph.md shows it") {
  using namespace awj::sph;
  using K = WendlandC2<2>;
  using E = awj::eos::Tait;
  using D = Fourtakas2019<2>;
  using Search = awj::neighbour::CellList<2>;
  constexpr int Dim = 2;
  solver_options<2> settings;
  settings.dx_m = 1e-3;
  settings.h_m = 1.3e-3;
  settings.gravity_m_s2 = vec2(0, -9.81);
  const K kernel;
  const E eos(1000, 20);
  const D diffusion(0.1, 1000, 20, vec2(0, -9.81));
  // doc: sph.md interface for couplings
  Solver<Dim, K, E, D, Search> sph(kernel, eos, diffusion, settings);
  sph.add_fluid_box(vec2(0, 0), vec2(0.01, 0.01), true);     // or inlets, meshes; then walls
  sph.add_container(ContainerBox<2>{vec2(0, 0), vec2(0.01, 0.02), {false, false, false, true}});
  std::span<const vec<Dim>> x = sph.positions(), v = sph.velocities();
  std::span<const real> rho = sph.densities(), p = sph.pressures(), m = sph.masses();
  std::span<const awj::id_t> ids = sph.ids();
  std::span<const std::uint8_t> kinds = sph.kinds();             // sph::kind: fluid 0, wall 1, inlet 2
  std::size_t n = sph.size();
  auto& store = sph.particles();                                 // the SoA itself
  std::span<vec<Dim>> a_ext = sph.external_acceleration();       // [m/s^2], filled before each step (kept until overwritten);
                                                                 // applied as two half kicks: impulse m a dt (fluid particles)
  const real dt = sph.stable_dt();
  sph.step(dt);                                                  // or sph.step(): takes stable_dt() and returns it
  real t = sph.time_s();
  std::int64_t steps = sph.steps();
  const K& k = sph.kernel();
  real h = sph.smoothing_length_m(), support = sph.support_radius_m();
  const Search& search = sph.search();
  sph.update_search();                  // indexed on the current positions after a symplectic step
  vec<Dim> u = sph.interpolate_velocity(vec2(0.005, 0.005));     // Shepard-normalised fluid velocity at a point
  real mass_balance = sph.initial_mass_kg() + sph.injected_mass_kg() - sph.removed_mass_kg() - sph.present_mass_kg();
  std::int64_t in = sph.injected_count(), out = sph.removed_count();
  std::size_t fluid = sph.present_count();                      // sph.inlet_mass_flow_kg_s(k): the design flow of inlet k
  // end doc
  CHECK(x.size() == n);
  CHECK(v.size() == n);
  CHECK(rho[0] > 0);
  CHECK(p.size() == n);
  CHECK(m[0] > 0);
  CHECK(ids.size() == n);
  CHECK(kinds.size() == n);
  CHECK(store.size() == n);
  CHECK(a_ext.size() == n);
  CHECK(t == dt);
  CHECK(steps == 1);
  CHECK(k.support(h) == support);
  CHECK(search.size() > 0);
  CHECK(u.allFinite());
  CHECK(std::abs(mass_balance) < 1e-12);
  CHECK(in == 0);
  CHECK(out == 0);
  CHECK(fluid == 100);
}

TEST_CASE("docs: the tube-life snippet of docs/wear.md compiles and runs") {
  const awj::geometry::Nozzle nz = awj::geometry::make_nozzle({});
  using awj::geometry::Nozzle;
  wear::WearMap<wear::Haugen1995> map(nz.mesh, wear::Haugen1995());
  for (index_t f = 0; f < map.num_faces(); ++f)
    if (nz.mesh.region_of(f) == Nozzle::tube) map.add_volume(f, 1e-9 * map.area_m2(f));  // 1 nm deep everywhere
  const real grains_through_kg_s = 3e-3, feed_kg_s = 3e-3, window_s = 1e-3, bore_diameter_m = nz.params.tube_diameter_m;
  // doc: wear.md the tube life
  const real per_s = wear::real_seconds_per_simulated_second(grains_through_kg_s, feed_kg_s);
  const auto bins = map.axial_profile(38, {Nozzle::tube}, vec3(0, 0, 1), vec3::Zero(), nz.z_tube_start_m, nz.z_exit_m);
  const auto bore = wear::bore_growth(bins, window_s * per_s);           // per bin: d(diameter)/dt
  const auto life = wear::life_to_limit(bore, bore_diameter_m, 1.1 * bore_diameter_m);
  // end doc
  // 1 nm in 1 ms: the diameter grows 2e-6 m/s; 10 % of 1.02 mm takes 51 s
  CHECK(life.life_s == awj::test::rel(51.0).epsilon(1e-9));
}

TEST_CASE("docs: the wear-map snippet of docs/wear.md compiles and runs") {
  const awj::geometry::Nozzle nozzle = awj::geometry::make_nozzle({});
  using awj::geometry::Nozzle;
  const real flow_stress_Pa = 6e9;
  std::vector<dem::wall_impact> dem_impacts(1);
  dem_impacts[0].face = 0;
  dem_impacts[0].normal_speed_m_s = 100;
  dem_impacts[0].tangential_speed_m_s = 300;
  dem_impacts[0].angle_rad = std::atan2(100.0, 300.0);
  dem_impacts[0].grain_mass_kg = 1.25e-8;
  dem_impacts[0].grain_diameter_m = 180e-6;
  const index_t face = 1, f = 0;
  const wear::impact impact{1.25e-8, 300, 0.3};
  const real volume_m3 = 1e-18;
  const auto dir = std::filesystem::temp_directory_path() / "awj_doc_wear";
  std::filesystem::create_directories(dir / "out");
  std::filesystem::current_path(dir);
  // doc: wear.md the wear map
  wear::WearMap<wear::Finnie1960> map(nozzle.mesh, wear::Finnie1960(flow_stress_Pa));
  map.add_all(dem_impacts);          // any range of events with the members below
  map.add(face, impact);             // one event in the law's terms
  map.add_volume(face, volume_m3);   // a volume from elsewhere (e.g. FEM erosion)
  map.depth_m(f); map.regions(); map.axial_profile(200, {Nozzle::cone, Nozzle::tube});
  map.save_profile_csv("out/wear_profile.csv", 200); map.save_regions_csv("out/wear_regions.csv"); map.save_vtp("out/wear.vtp");
  auto worn = map.receded_mesh({Nozzle::water_inlet, Nozzle::grain_inlet, Nozzle::outlet});
  // end doc
  CHECK(map.depth_m(f) > 0);
  CHECK(map.total_impacts() == 3);  // the event, the impact and the added volume
  CHECK(worn.num_faces() == nozzle.mesh.num_faces());
  CHECK(std::filesystem::exists("out/wear.vtp"));
  std::filesystem::current_path(std::filesystem::temp_directory_path());
  std::filesystem::remove_all(dir);
}
