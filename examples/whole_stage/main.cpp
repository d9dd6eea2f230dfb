// examples/whole_stage: the whole stage of the reference study: the grains that left the nozzle
// (a recorded exits.csv of examples/nozzle_mixing) replayed from the tube exit, at the standoff
// above the study's C45 workpiece, onto the deforming, eroding block (Johnson-Cook +
// Mie-Gruneisen + Johnson-Cook damage and erosion, Lysmer sides and bottom), through
// coupling::DemFemContact; with --fidelity grains-and-water also the SPH water jet, through
// coupling::SphFemPenalty.
//
//   whole_stage [--exits FILE] [--standoff-mm 3] [--abrasive-kg-min 0.18] [--traverse-mm-min 80]
//               [--end-us 150] [--out DIR] [--quick] ...   (--help)
//
// Outputs in --out: summary.json, force.csv + force.png (the normal force of the grains and the
// water on the block over time), grains_*.vtu + grains.pvd, block_*.vtu + block.pvd, with the
// water water_*.vtu + water.pvd. The default recording,
// examples/whole_stage/exits.csv, is that of a one-way nozzle_mixing run with
// --contact-law hertz (docs/coupling.md, The whole stage).
#include <awj/awj.hpp>
#include <awj/cases/whole_stage.hpp>
#include <awj/io/cli.hpp>
#include <algorithm>
#include <cstdio>
#include <exception>
#include <string>


int main(int argc, char** argv) try {
  using namespace awj;
  io::cli args(argc, argv,
               "whole_stage: the nozzle's recorded exit grains, alone or with the water jet, on the study's deforming, eroding C45 workpiece (DEM-FEM, SPH-FEM)");
  cases::whole_stage_case c;
  c.fidelity = args.text("--fidelity", "replayed",
                         "model rung: the recorded grains alone (replayed), or with the water jet (grains-and-water: SPH water at the real sound speed "
                         "on the block through coupling::SphFemPenalty)",
                         {"replayed", "grains-and-water"});
  c.water_kg_min = args.number("--water-kg-min", c.water_kg_min, "grains-and-water: the water's mass flow leaving the tube (the default nozzle run's)", 0.01, 100.0);
  c.water_speed_m_s = args.number("--water-speed-m-s", c.water_speed_m_s, "grains-and-water: the water's speed leaving the tube (the default nozzle run's)", 1.0, 1200.0);
  c.water_dx_um = args.number("--water-dx-um", 0.0, "grains-and-water: SPH particle spacing; 0: the jet's radius / 5 (--quick: / 3)", 0.0, 1000.0);
  c.water_outflow_mm = args.number("--water-outflow-mm", c.water_outflow_mm, "grains-and-water: radius from the jet's axis where the water spreading on the block is removed", 0.01, 50.0);
  c.exits = args.text("--exits", c.exits, "recorded exits CSV (nozzle_mixing's exits.csv: diameter, exit position and velocity per grain)");
  c.standoff_mm = args.number("--standoff-mm", 3.0, "distance from the tube exit to the block's top face (the study's 3 mm; it must also exceed the largest recorded grain)", 0.0, 100.0);
  c.abrasive_kg_min = args.number("--abrasive-kg-min", 0.18, "abrasive mass flow replayed through the tube exit", 1e-4, 100.0);
  c.traverse_mm_min = args.number("--traverse-mm-min", 80.0, "traverse speed (the tube exit moves along +x over the fixed block)", 0.0, 1e6);
  c.width_mm = args.number("--width-mm", 10.0, "block width and length", 0.5, 100.0);
  c.thickness_mm = args.number("--thickness-mm", 2.0, "block thickness", 0.0, 50.0);
  c.core_mm = args.number("--core-mm", 1.25, "width of the uniform fine zone under the jet (the default recording's grains land within 0.45 mm of the axis at 3 mm)", 0.01, 100.0);
  c.core_element_um = args.number("--core-element-um", 62.5, "element size in the fine zone and of the top layer", 5.0, 2000.0);
  c.n_outer = args.integer("--n-outer", 6, "graded elements on each side of the fine zone", 0, 200);
  c.nz = args.integer("--nz", 8, "element layers through the thickness, graded from --core-element-um at the top", 1, 400);
  c.end_us = args.number("--end-us", 0.0, "simulated time; 0: 150 us replayed (about 35 grains at 0.18 kg/min), 50 us grains-and-water (--quick: 20 us)", 0.0, 1e5);
  c.force_bin_us = args.number("--force-bin-us", 1.0, "time bin of force.csv and of the force's min and max", 0.001, 1e4);
  c.hourglass_limit = args.number("--hourglass-limit", 10.0, "hourglass / internal energy that stops the run (a grain's first contact on elements smaller than it puts 0.3-0.45 into hourglass modes for a few steps: docs/validation/plate-stream.md)", 0.01, 1e3);
  c.seed = static_cast<std::uint64_t>(args.integer("--seed", 1, "seed of the order of the passes through the recording after the first", 0, 1LL << 62));
  c.frames = args.integer("--frames", 10, "VTK frames of the grains and the block over the run (0: none)", 0, 10000);
  c.quick = args.flag("--quick", "small, fast run (CI smoke test): a 3 x 3 x 1 mm block of 100 um elements, 20 us");
  c.quiet = args.flag("--quiet", "no progress line on stderr");
  c.plots = !args.flag("--no-plots", "no force.png");
  c.out = args.text("--out", "out/whole_stage", "output folder");
  io::restart_cli(args, c);  // --checkpoint-every, --restart, --stop-after-steps
  if (args.finish()) return 0;
  const auto summary = cases::run_whole_stage(cases::resolved(c));  // the defaults and --quick applied
  std::printf("%s\n", summary.c_str());
  return 0;
} catch (const std::exception& e) {
  std::fprintf(stderr, "%s\n", e.what());
  return 2;
}
