// examples/taylor_bar: Taylor impact of a round bar on a rigid wall (quarter bar, Johnson-Cook).
// Defaults: 4340 steel, 25.4 x 7.62 mm at 208 m/s (docs/reference-data.md: measured final length
// ratio 0.885, foot diameter 11.1 mm). Any metal with published Johnson-Cook data:
//   taylor_bar --length-mm 25.4 --diameter-mm 7.62 --speed-m-s 208 --density-kg-m3 7830
//     --E-GPa 200 --nu 0.29 --jc-A-MPa 792 --jc-B-MPa 510 --jc-n 0.26 --jc-C 0.014 --jc-m 1.03
//     --melt-K 1793 --out out/taylor_bar
// writes out/taylor_bar/summary.json (final_length_ratio, foot_diameter_mm, the mesh and run).
//   taylor_bar --checkpoint-every 500 ...     checkpoints OUT/checkpoint-<step>.ckpt (newest two kept)
//   taylor_bar --restart OUT/checkpoint-...   continue a run (same options); SIGINT/SIGTERM or
//                                             --stop-after-steps N write a final checkpoint and no summary
#include <awj/awj.hpp>
#include <awj/io/cli.hpp>
#include <awj/io/json.hpp>
#include <awj/fem.hpp>
#include <awj/cases/taylor_bar.hpp>
#include <awj/io/interrupt.hpp>
#include <cstdio>
#include <exception>

int main(int argc, char** argv) try {
  using namespace awj;
  io::cli args(argc, argv, "taylor_bar: Taylor impact of a Johnson-Cook bar on a rigid wall (quarter symmetry)");
  cases::taylor_bar_case c;
  c.length_m = units::mm(args.number("--length-mm", 25.4, "bar length", 0.1, 1000.0));
  c.diameter_m = units::mm(args.number("--diameter-mm", 7.62, "bar diameter", 0.1, 500.0));
  c.speed_m_s = args.number("--speed-m-s", 208.0, "impact speed", 1.0, 2000.0);
  c.density_kg_m3 = args.number("--density-kg-m3", 7830.0, "density", 100.0, 30000.0);
  c.jc.E_Pa = units::GPa(args.number("--E-GPa", 200.0, "Young's modulus", 1.0, 1000.0));
  c.jc.poisson = args.number("--nu", 0.29, "Poisson's ratio", 0.0, 0.499);
  c.jc.A_Pa = units::MPa(args.number("--jc-A-MPa", 792.0, "Johnson-Cook A (yield)", 1.0, 1e4));
  c.jc.B_Pa = units::MPa(args.number("--jc-B-MPa", 510.0, "Johnson-Cook B (hardening)", 0.0, 1e4));
  c.jc.n = args.number("--jc-n", 0.26, "Johnson-Cook n", 0.0, 1.0);
  c.jc.C = args.number("--jc-C", 0.014, "Johnson-Cook C (rate)", 0.0, 1.0);
  c.jc.m = args.number("--jc-m", 1.03, "Johnson-Cook m (thermal)", 0.01, 10.0);
  c.jc.melt_K = args.number("--melt-K", 1793.0, "melting temperature", 300.0, 5000.0);
  c.jc.specific_heat_J_kgK = args.number("--cp-J-kgK", 477.0, "specific heat (adiabatic heating)", 1.0, 1e4);
  c.n_r = args.integer("--n-r", 6, "elements across the inner square of the quarter section", 1, 100);
  c.n_o = args.integer("--n-o", 5, "radial elements of the outer ring", 1, 100);
  c.nz = args.integer("--nz", 60, "axial elements", 2, 2000);
  const std::string out = args.text("--out", "out/taylor_bar", "output folder");
  c.progress = !args.flag("--quiet", "no progress line on stderr");
  io::restart_cli(args, c);  // --checkpoint-every, --restart, --stop-after-steps
  if (args.finish()) return 0;
  c.checkpoint_dir = out;  // also the final checkpoint of an interrupted run
  io::catch_interrupts();
  fem::JohnsonCook1983 check(c.jc);  // validates the material before the run
  (void)check;

  const auto r = cases::run_taylor_bar(c);
  if (r.stopped) {  // the summary describes a finished run: none here
    std::printf("taylor_bar: stopped at step %lld; continue with --restart %s\n", static_cast<long long>(r.steps),
                r.last_checkpoint.string().c_str());
    return 0;
  }
  io::json_object j;
  j.set("final_length_ratio", r.final_length_ratio).set("foot_diameter_mm", units::to_mm(r.foot_diameter_m));
  j.set("length_mm", units::to_mm(c.length_m)).set("diameter_mm", units::to_mm(c.diameter_m)).set("speed_m_s", c.speed_m_s);
  j.set("symmetry", "quarter bar, symmetry planes x = 0 and y = 0; rigid frictionless wall");
  j.set("elements_quarter", r.elements).set("n_r", c.n_r).set("n_o", c.n_o).set("nz", c.nz);
  j.set("smallest_axial_element_mm", units::to_mm(r.min_element_length_m));
  j.set("end_time_us", units::to_us(r.time_s)).set("steps", r.steps);
  j.set("max_plastic_strain", r.max_plastic_strain).set("max_temperature_K", r.max_temperature_K);
  j.set("hourglass_to_internal_energy", r.hourglass_to_internal);
  j.save(out + "/summary.json");
  std::printf("Taylor bar: L/L0 = %.4f, foot diameter %.3f mm (%lld quarter-bar elements, %lld steps, %.1f us) -> %s/summary.json\n",
              r.final_length_ratio, units::to_mm(r.foot_diameter_m), static_cast<long long>(r.elements),
              static_cast<long long>(r.steps), units::to_us(r.time_s), out.c_str());
  return 0;
} catch (const std::exception& e) {
  std::fprintf(stderr, "%s\n", e.what());
  return 2;
}
