// examples/grain_impact: one garnet grain (rigid sphere, 180 um, 4100 kg/m3) on a C45 block,
// at 100, 300 and 600 m/s, normal and at 30 degrees from the surface normal. Johnson-Cook C45 with
// Mie-Gruneisen EOS and Johnson-Cook damage (element erosion), stiffness hourglass control,
// Lysmer-Kuhlemeyer faces on the sides and bottom so that the small block acts as a large one
// (the case: awj/cases/grain_impact.hpp).
//   grain_impact --diameter-um 180 --block-mm 0.4 --n 32 --nz 16 --hardness-GPa 2.0 --hourglass-limit 0.1
//     --speeds 100,300,600 --angles-deg 0,30 --out out/grain_impact
// writes out/grain_impact/impacts.csv (crater depth, crater and removed volume, the energy-balance
// estimate m v^2 / (2 H), rebound), impacts.png (scripts/plot_grain_impact.py) and one
// crater_<speed>_<angle>.vtp surface per case; progress of each case on stderr.
//   grain_impact --checkpoint-every 500 ...   checkpoints OUT/checkpoint-<step>.ckpt (steps counted
//                                             over all cases; newest two kept)
//   grain_impact --restart OUT/checkpoint-... continue (same options): the case in progress, the
//                                             rows of the cases done; SIGINT/SIGTERM or
//                                             --stop-after-steps N write a final checkpoint and the rows so far
#include <awj/awj.hpp>
#include <awj/cases/grain_impact.hpp>
#include <awj/io/cli.hpp>
#include <awj/io/checkpoint_outputs.hpp>
#include <awj/io/interrupt.hpp>
#include <awj/io/number_list.hpp>
#include <awj/io/plot.hpp>
#include <awj/io/progress.hpp>
#include <algorithm>
#include <cstdio>
#include <exception>
#include <memory>
#include <string>

int main(int argc, char** argv) try {
  using namespace awj;
  io::cli args(argc, argv, "grain_impact: single garnet grain on C45 (explicit FEM, Johnson-Cook, erosion)");
  const real d = units::um(args.number("--diameter-um", 180.0, "grain diameter", 10.0, 2000.0));
  const real rho_g = args.number("--grain-density-kg-m3", 4100.0, "grain density", 100.0, 20000.0);
  const real block = units::mm(args.number("--block-mm", 0.4, "block width (depth is half of it)", 0.05, 10.0));
  const index_t n = args.integer("--n", 32, "elements across the block", 4, 400);
  const index_t nz = args.integer("--nz", 16, "elements through the depth", 2, 200);
  const real H = units::GPa(args.number("--hardness-GPa", 2.0, "target hardness for the m v^2/(2H) estimate (C45 ~200 HV)", 0.1, 50.0));
  const std::string speeds_s = args.text("--speeds", "100,300,600", "impact speeds in m/s, comma separated");
  const std::string angles_s = args.text("--angles-deg", "0,30", "angles from the surface normal in degrees, comma separated");
  const real hg_limit = args.number("--hourglass-limit", 0.1, "hourglass / internal energy that stops a case", 0.01, 10.0);
  const real penalty = args.number("--penalty-scale", 1.0, "contact penalty factor (k = factor K sqrt(A_node))", 0.01, 100.0);
  const std::string out = args.text("--out", "out/grain_impact", "output folder");
  const io::restart_options ro = io::restart_cli(args);  // --checkpoint-every, --restart, --stop-after-steps (steps over all cases)
  const long long ckpt_every = ro.checkpoint_every, stop_after = ro.stop_after_steps;
  const std::string restart = ro.restart;
  const bool plots = !args.flag("--no-plots", "do not run scripts/plot_grain_impact.py");
  if (args.finish()) return 0;
  const auto speeds = io::parse_number_list(speeds_s, "--speeds");
  const auto angles = io::parse_number_list(angles_s, "--angles-deg");

  io::csv_table table(cases::grain_impact_columns());
  for (real v : speeds) require_in_range("--speeds value", v, 1.0, 2000.0);
  for (real a_deg : angles) require_in_range("--angles-deg value", a_deg, 0.0, 80.0);
  // Checkpoint / restart (docs/reliability.md): the case in progress (its index and the FEM
  // state), the steps of the cases before it and the rows of the cases done; the crater surfaces
  // of the cases done are on disk already.
  std::size_t first_case = 0;
  long long steps_before = 0;  // steps of the cases before the current one
  std::unique_ptr<io::checkpoint_reader> resume;
  if (!restart.empty()) {
    resume = std::make_unique<io::checkpoint_reader>(restart);
    if (resume->text("example.kind") != "grain_impact") throw io_error(resume->origin(), "checkpoint is not of a grain_impact run");
    auto t = io::csv_from_text(resume->text("example.impacts"), resume->origin());
    const auto k = resume->value<std::uint64_t>("example.case");
    const auto before = resume->value<std::int64_t>("example.steps_before");
    if (k >= speeds.size() * angles.size() || before < 0) throw io_error(resume->origin(), "checkpoint case or step out of range for these --speeds and --angles-deg");
    table = std::move(t), first_case = k, steps_before = before;
  }
  io::checkpoint_rotation rotation(out);
  io::catch_interrupts();
  for (std::size_t kcase = first_case; kcase < speeds.size() * angles.size(); ++kcase) {
    {
      const real v = speeds[kcase / angles.size()], a_deg = angles[kcase % angles.size()];
      const cases::grain_impact c{.grain_diameter_m = d, .grain_density_kg_m3 = rho_g, .block_width_m = block, .n = n, .nz = nz,
                                  .hardness_Pa = H, .hourglass_energy_limit = hg_limit, .penalty_scale = penalty, .speed_m_s = v,
                                  .angle_deg = a_deg};
      cases::grain_impact_run run(c);
      auto& s = run.solver();
      const real t_max = c.end_s();
      if (resume) {  // the case in progress when the checkpoint was written
        s.load(*resume, "fem");
        resume.reset();
      }
      std::string status = "ok";
      io::progress prog(t_max);
      const std::string label = "v = " + io::csv_table::format(v) + " m/s, " + io::csv_table::format(a_deg) + " deg";
      try {
        while (s.time_s() < t_max) {
          const real dt = s.step();
          prog.update(s.time_s(), s.steps(), dt, label);
          if (run.grain_gone()) break;
          const long long global = steps_before + s.steps();
          const bool stop = io::interrupt_requested() != 0 || (stop_after > 0 && global >= stop_after);
          if (stop || (ckpt_every > 0 && global % ckpt_every == 0)) {
            io::checkpoint_writer w;
            w.text("example.kind", "grain_impact");
            w.value<std::uint64_t>("example.case", kcase);
            w.value<std::int64_t>("example.steps_before", steps_before);
            w.text("example.impacts", table.str());
            s.save(w, "fem");
            const auto file = rotation.write(w, global);
            if (stop) {  // the rows of the cases done, whole; the case in progress is in the checkpoint
              table.save(out + "/impacts.csv");
              std::printf("grain_impact: stopped at step %lld; continue with --restart %s\n", global, file.string().c_str());
              return 0;
            }
          }
        }
      } catch (const instability_error& e) {
        // reported, not hidden: the row keeps the state reached and says why the case stopped
        status = "stopped: " + e.entity() + " " + e.quantity() + " = " + io::csv_table::format(e.value()) + " > " + e.limit();
        std::fprintf(stderr, "v = %.0f m/s, %.0f deg: %s\n", v, a_deg, e.what());
      }
      const cases::grain_impact_result r = run.measure();
      const std::vector<std::string> cells = cases::grain_impact_cells(c, r, status);
      std::replace(status.begin(), status.end(), ',', ';');
      table.row_text(cells);
      std::printf("v = %4.0f m/s, %2.0f deg: crater depth %.2f um, crater volume %.0f um3 (m v^2/2H %.0f um3), removed %.0f um3, rebound %.1f m/s [%s]\n",
                  v, a_deg, units::to_um(r.crater_depth_m), r.crater_volume_m3 * 1e18, r.estimate_m3 * 1e18, r.removed_volume_m3 * 1e18,
                  r.impact.rebound_velocity_m_s.norm(), status.c_str());
      std::fflush(stdout);
      run.crater_surface().save(out + "/crater_" + std::to_string(static_cast<int>(v)) + "_" + std::to_string(static_cast<int>(a_deg)) + ".vtp");
      steps_before += s.steps();
    }
  }
  table.save(out + "/impacts.csv");
  std::printf("-> %s/impacts.csv\n", out.c_str());
  if (plots) io::run_plot_script("scripts/plot_grain_impact.py", out);  // impacts.png beside impacts.csv
  return 0;
} catch (const std::exception& e) {
  std::fprintf(stderr, "%s\n", e.what());
  return 2;
}
