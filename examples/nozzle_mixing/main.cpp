// examples/nozzle_mixing: water and garnet in the AWJ cutting head of Du et al. (Table 1 nozzle):
// how fast do the grains leave, and where does the nozzle wear?
//
//   nozzle_mixing [--fidelity reduced|one-way|two-way] [--pressure-MPa P | --jet-speed-m-s 600]
//                 [--abrasive-kg-min 0.18] [--end-us T] [--out DIR] [--quick] ...   (--help)
//
// The case is the library's cases::run_nozzle_mixing (awj/cases/nozzle_mixing.hpp); this file is
// its command line. Three rungs of the fidelity ladder answer the same question and write the
// same summary.json:
//   reduced : jet speed from the pressure + the grain-acceleration ODE along the tube (seconds)
//   one-way : DEM grains injected through the side inlet into a prescribed water jet (drag,
//             walls of the nozzle mesh, Finnie wear of every wall impact)
//   two-way : SPH water + DEM grains coupled both ways in a window (chamber to 3 mm into the
//             tube, 1200 us) between a one-way spin-up and a one-way tail
// The DEM rungs' grains break on their wall impacts (--breakage, dem::BreakageModel with assumed
// garnet constants); summary.json gives the feed's and the exits' sizes and the broken share.
// Outputs in --out: summary.json, axial_profile.csv, trajectories.csv, grains_*.vtu + grains.pvd,
// wall_wear.vtp (wear depth per face), wear_regions.csv, bore_growth.csv (the tube's bore growth
// per hour along its axis under the carbide erosion law, and its life: tube_life_h), exits.csv
// (every exit, fragments with their own diameters), breakage_events.csv, axial_profile.png.
#include <awj/cases/nozzle_mixing.hpp>
#include <awj/io/cli.hpp>
#include <cstdio>
#include <exception>

int main(int argc, char** argv) try {
  using namespace awj;
  io::cli args(argc, argv,
               "nozzle_mixing: water and garnet in the Table 1 AWJ nozzle (Du et al.): exit speeds and nozzle wear");
  cases::nozzle_mixing_case c;
  c.fidelity = args.text("--fidelity", "one-way", "model rung", {"reduced", "one-way", "two-way"});
  c.pressure_MPa = args.number("--pressure-MPa", 0.0, "pump pressure; 0: use --jet-speed-m-s", 0.0, 700.0);
  c.jet_speed_m_s = args.number("--jet-speed-m-s", 600.0, "water speed at the orifice (the study's 600 m/s)", 10.0, 1200.0);
  c.Cv = args.number("--Cv", 1.0, "velocity coefficient of the orifice (with --pressure-MPa)", 0.5, 1.0);
  c.abrasive_kg_min = args.number("--abrasive-kg-min", 0.18, "abrasive mass flow", 0.0, 2.0);
  c.water_kg_min = args.number("--water-kg-min", 0.0, "water mass flow; 0: from the orifice (Cd 0.7)", 0.0, 20.0);
  c.feed_speed_m_s = args.number("--feed-speed-m-s", 10.0, "grain speed entering through the side inlet", 0.1, 100.0);
  c.end_us = args.number("--end-us", 0.0, "simulated time; 0: the fidelity's default", 0.0, 1e5);
  c.stats_from_fraction = args.number("--stats-from-fraction", 0.5,
                                      "one-way: the exit statistics count the exits from this fraction of the simulated time on (0.5: the second half, once the nozzle has filled; 0: every exit)",
                                      0.0, 0.9);
  c.segments = static_cast<int>(args.integer("--segments", 48, "nozzle mesh nodes around the axis", 12, 256));
  c.flow_stress_GPa = args.number("--wall-flow-stress-GPa", 6.0, "Finnie flow stress p of the tungsten-carbide wall", 0.1, 100.0);
  c.tube_grade = args.text("--tube-grade", "DC-05",
                           "DEM rungs: the solid tungsten-carbide grade of the tube's erosion law (Haugen et al. 1995, DNV-RP-O501 Table 3-1) that puts the wear on the clock: bore growth and tube life",
                           {"DC-05", "CS-10", "CR-37"});
  c.bore_limit_mm = args.number("--bore-limit-mm", 0.0, "DEM rungs: the bore diameter that ends the tube's life (tube_life_h); 0: 10 % over the 1.02 mm bore", 0.0, 100.0);
  c.bore_limit_at = args.text("--bore-limit-at", "exit",
                              "DEM rungs: where the bore limit ends the tube's life: at the exit (the exit bore sets the jet's width; the measure of tube wear tests) or anywhere along the tube",
                              {"exit", "anywhere"});
  c.bore_bin_mm = args.number("--bore-bin-mm", 2.0, "DEM rungs: axial bins of the bore growth along the tube (bore_growth.csv)", 0.1, 76.2);
  c.jet_spreading_deg = args.number("--jet-spreading-deg", 2.0, "DEM rungs: half-angle of the prescribed free jet (2: a water jet in air; 0: a coherent core, like the SPH jet)", 0.0, 20.0);
  c.tube_water = args.text("--tube-water", "spray", "DEM rungs: the prescribed water in the focusing tube fills the bore, only the jet's radius (still air around it), or the bore as a spray at the jet's mass flow",
                           {"filled", "jet", "spray"});
  c.surface_drag = args.text("--surface-drag", "on",
                             "DEM rungs: on: the drag spread over each grain's surface, so the water's variation across a grain pushes it sideways (a top-hat jet's edge turns grains back); off: the drag law on the grain's centre",
                             {"on", "off"}) == "on";
  c.jet_profile = args.text("--jet-profile", "gaussian",
                            "DEM rungs: the chamber's jet is a Gaussian spray of the spreading angle carrying the jet's mass flow, or solid water out to its spreading radius (top-hat)",
                            {"gaussian", "top-hat"});
  c.contact_law = args.text("--contact-law", "thornton",
                            "DEM rungs: the grains' contacts with each other and the wall: Thornton's elastic-perfectly plastic contact (limiting pressure: garnet's hardness; restitution falling with impact speed, docs/dem.md), or Hertz-Mindlin with restitution 0.5",
                            {"thornton", "hertz"});
  c.garnet_limit_pressure_GPa = args.number("--garnet-limit-pressure-GPa", 15.0,
                                            "--contact-law thornton: garnet's limiting contact pressure p_y (15: its indentation hardness; the contact takes the smaller of it and the carbide's 16.7)",
                                            0.1, 100.0);
  c.breakage = args.text("--breakage", "on",
                         "DEM rungs: the grains break on their wall impacts (Vogel & Peukert's probability with the --breakage-* constants, Hill & Ng fragments; docs/dem.md, \"Grain breakage\"), or never",
                         {"on", "off"}) == "on";
  c.breakage_f_mat_kg_J_m = args.number("--breakage-f-mat-kg-J-m", 1.0,
                                        "--breakage on: Vogel & Peukert's f_Mat, kg/(J m) (1: the library's ASSUMED garnet value, not a measurement)", 1e-6, 1e6);
  c.breakage_x_w_min_J_m_kg = args.number("--breakage-x-w-min-J-m-kg", 0.5,
                                          "--breakage on: x W_m,min, J m/kg: a grain of diameter x breaks only above W_m,min = this / x per unit mass (0.5: ASSUMED for garnet, a 180 um grain's threshold normal speed 74.5 m/s)",
                                          0.0, 1e4);
  c.breakage_fragments = static_cast<int>(args.integer("--breakage-fragments", 4, "--breakage on: Hill & Ng fragments per breakage", 2, 1000));
  c.breakage_fragment_shape = args.number("--breakage-fragment-shape", 1.0,
                                          "--breakage on: Hill & Ng's Dirichlet shape q of the fragments' volume fractions (1: every split equally likely; > 1 more equal fragments)",
                                          1e-3, 1e3);
  c.breakage_fragment_pattern = args.text("--breakage-fragment-pattern", "",
                                          "--breakage on: fixed fragment volume fractions f1,f2,... each in (0, 1], summing to 1, instead of Hill & Ng's (empty: Hill & Ng)");
  c.breakage_min_diameter_um = args.number("--breakage-min-diameter-um", 20.0,
                                           "--breakage on: fragments smaller than this are not simulated: their mass goes to the fines (broken_share.fines_mass_fraction)", 1.0, 150.0);
  c.breakage_energy = args.text("--breakage-energy", "normal",
                                "--breakage on: a wall impact's energy from its normal speed (Vogel & Peukert's normal impacts) or its whole speed", {"normal", "total"});
  c.seed = static_cast<std::uint64_t>(args.integer("--seed", 1, "random seed of the injector and of the grains' strengths and fragments", 0, 1LL << 62));
  c.frames = static_cast<int>(args.integer("--frames", 20, "VTK frames over the run (0: none)", 0, 10000));
  c.inject_at = args.text("--inject-at", "auto",
                          "where grains enter: the side inlet's outer opening, or 1 mm before the chamber (auto: outer for one-way, junction for two-way and --quick)",
                          {"auto", "outer", "junction"});
  c.dx_um = args.number("--dx-um", 55.0, "two-way: SPH particle spacing (6 across the 0.33 mm jet at 55)", 20.0, 200.0);
  c.window_mm = args.number("--window-mm", 3.0, "two-way: how far the SPH window reaches into the focusing tube", 0.5, 76.0);
  // 700 us: from about 700 us on, grains reach the jet at a steady rate (10-14 per 100 us in the
  // one-way spin-up, docs/validation/two-way-window.md), so the window opens on a steady grain stream
  c.spinup_us = args.number("--spinup-us", 700.0, "two-way: one-way spin-up before the SPH window (the grain stream reaches the jet)", 0.0, 1e5);
  // 1200 us: a window whose grains wetted by the SPH jet's core or mist and carried into the tube
  // inside it give the two-way exit statistics (two_way.sph_first_exits: 153 injected grains and
  // 327 of their fragments), inside the 15-minute budget on two cores (781 s;
  // docs/validation/two-way-window.md)
  c.two_way_us = args.number("--two-way-us", 1200.0, "two-way: duration of the SPH-DEM window", 1.0, 1e5);
  c.tail_us = args.number("--tail-us", 800.0, "two-way: one-way tail after the window (grains run down the tube)", 0.0, 1e5);
  c.two_way_coupling = args.text("--two-way-coupling", "penalty", "two-way: SPH-DEM exchange (drag: grains below the spacing; penalty: resolved grains)",
                                 {"drag", "penalty"});
  c.two_way_walls = args.text("--two-way-walls", "cone-tube", "two-way: SPH wall particles on the cone and the window's tube, the tube only, or none",
                              {"cone-tube", "tube", "none"});
  c.wall_radius_mm = args.number("--two-way-radius-mm", 1.0, "two-way: radius of the SPH domain (cone walls inside it, water beyond it removed); 0: the chamber's", 0.0, 50.0);
  c.sph_skin = args.number("--two-way-skin", 0.3, "two-way: Verlet skin of the SPH neighbour lists, as a fraction of the kernel support (0: rebuilt every step)", 0.0, 1.0);
  c.inflow_mm = args.number("--two-way-inflow-mm", 5.0, "two-way: where the SPH water enters, mm from the orifice entrance (at most the chamber roof at 1 mm: the roof)", 0.0, 14.0);
  c.two_way_mist = args.text("--two-way-mist", "on",
                              "two-way: the window's jet as an SPH core and a mist of droplet parcels carrying the one-way Gaussian spray's water outside the orifice radius, which push grains by droplet impaction both ways (coupling::SprayEdge); off: the whole jet SPH water",
                              {"on", "off"}) == "on";
  c.two_way_air = args.text("--two-way-air", "off",
                            "two-way: the air the jet entrains (coupling::EntrainedAir, Ricou & Spalding 1961) drags the window's grains: confined (the air through the nozzle, the tube's capacity), free (the free-jet law with no tube: an upper bound, whose pushed grains can stop the run on the DEM overlap limit), or off",
                            {"off", "confined", "free"});
  c.mist_parcels_per_us = args.number("--mist-parcels-per-us", 1000.0, "two-way, --two-way-mist on: droplet parcels emitted per us (their mass: the mist's mass flow over the rate)", 1.0, 1e6);
  // 32: the window's step is then the SPH's own (6.3 ns at 55 um) and not 4 steps of the smallest
  // breakage fragment's DEM bound (3.1 ns): half the window steps (docs/coupling.md)
  c.two_way_dem_substeps = static_cast<int>(args.integer("--two-way-dem-substeps", 32,
                                                          "two-way: the DEM's sub-steps per window step at most (the window's step is the smallest of the SPH's, the couplings' and this many DEM steps)", 1, 1000));
  c.quick = args.flag("--quick", "small, fast run (CI smoke test): coarse mesh, grains injected at 30 m/s (at the junction unless --inject-at says otherwise), 400 us, breakage fragments below 100 um to the fines");
  c.quiet = args.flag("--quiet", "no progress line on stderr");
  c.out = args.text("--out", "out/nozzle_mixing", "output folder");
  io::restart_cli(args, c);  // --checkpoint-every, --restart, --stop-after-steps
  if (args.finish()) return 0;
  std::printf("%s\n", cases::run_nozzle_mixing(c).c_str());
  return 0;
} catch (const std::exception& e) {
  std::fprintf(stderr, "%s\n", e.what());
  return 2;
}
