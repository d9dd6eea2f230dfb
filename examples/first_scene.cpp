// examples/first_scene: the smallest complete awj scene (docs/getting-started.md walks through it).
// Garnet grains injected into a 300 m/s water stream hit a tilted tungsten-carbide plate; we record how
// fast they arrive and how much of the plate Finnie's law says they remove.
//   first_scene [--speed-m-s 300] [--abrasive-kg-min 0.18] [--out out/first_scene]
#include <awj/awj.hpp>
#include <awj/io/cli.hpp>
#include <cstdio>
#include <exception>

int main(int argc, char** argv) try {
  using namespace awj;
  io::cli args(argc, argv, "first_scene: garnet grains in a water stream hitting a plate");
  const double speed = args.number("--speed-m-s", 300, "water speed", 1, 1000);
  const double feed = args.number("--abrasive-kg-min", 0.18, "abrasive mass flow", 0.001, 2);
  const std::string out = args.text("--out", "out/first_scene", "output folder");
  if (args.finish()) return 0;

  // 1. The grains: Hertz-Mindlin garnet; a plate 2 mm below the inlet (+z is downstream), tilted
  //    so that the stream meets it at 30 degrees (Finnie removes nothing at 90 degrees).
  using Law = dem::HertzMindlin;
  const dem::elastic_material garnet{250e9, 0.27}, carbide{550e9, 0.31};
  const dem::solver_options opt{.max_impact_speed_m_s = speed};  // designated: the rest at their defaults
  dem::Solver<Law> grains(Law(garnet, garnet, 0.5, 0.3), Law(garnet, carbide, 0.5, 0.3), dem::NoRolling{}, opt);
  grains.add_wall(dem::PlaneWall(vec3(0, 0, 2e-3), vec3(-0.8660254037844386, 0, -0.5)));  // point, normal toward the grains

  // 2. A source of grains (mesh 80) and the water that drags them (one-way, prescribed stream).
  const dem::injector_options in{.centre_m = vec3::Zero(), .direction = vec3(0, 0, 1), .inlet_radius_m = 0.5e-3,
                                 .mass_flow_kg_s = units::kg_per_min(feed), .sizes = dem::size_distribution::uniform(150e-6, 212e-6),
                                 .density_kg_m3 = 4100, .speed_m_s = 10.0};
  coupling::UniformFlow water{vec3(0, 0, speed)};

  // 3. Compose: no SPH, DEM, no FEM, plus the couplings, in the order they act each step.
  Simulation sim(none{}, std::move(grains), none{}, coupling::GrainSource<dem::Injector>(dem::Injector(in)),
                 coupling::PrescribedFlowDrag<coupling::UniformFlow, coupling::SchillerNaumann1933>(water, {}));

  // 4. Run 100 us; after every step take the wall impacts and apply Finnie's law (plate p = 6 GPa).
  const wear::Finnie1960 finnie(units::GPa(6));
  io::csv_table impacts({"t_s", "speed_m_s", "angle_deg", "volume_m3"});
  std::vector<dem::wall_impact> events;
  while (sim.time_s() < 100e-6) {
    sim.step();
    events.clear();
    sim.dem().take_impacts(events);
    for (const auto& e : events) {
      const auto i = wear::to_impact(e);
      impacts.row({e.time_s, i.speed_m_s, units::to_deg(i.angle_rad), finnie.volume_m3(i)});
    }
  }
  impacts.save(out + "/impacts.csv");
  std::printf("%zu impacts in %.0f us -> %s/impacts.csv\n", impacts.rows(), units::to_us(sim.time_s()), out.c_str());
  return 0;
} catch (const std::exception& e) {
  std::fprintf(stderr, "%s\n", e.what());
  return 2;
}
