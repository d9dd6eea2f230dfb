// examples/kerf_sweep: the Table 2 sweeps of the reference study with the reduced kerf model
// (the runs, their tables and the classical models beside them: awj/cases/kerf_sweep.hpp).
// One parameter at a time around the base point (360 MPa, 3 mm, 80 mm/min, 0.18 kg/min; the
// pressure series at 0.12 kg/min as the study states): 5 + 5 + 5 + 4 = 19 cuts, of which the base
// point appears in three sweeps (18 distinct runs + the pressure series' 360 MPa at 0.12 kg/min).
//   kerf_sweep --out out/kerf_sweep [--cell-um 10] [--cone | --exits FILE [--kernel-um B]] [--no-plot] [--calibrate]
// writes kerf_sweep.csv (sweep,pressure_MPa,abrasive_kg_min,traverse_mm_min,standoff_mm,depth_mm,
// top_width_mm,jet_lag_deg), profiles.csv (every cross-section), fronts.csv (every centre-line
// cutting front in the jet's frame), summary.json, and one PNG per sweep through
// scripts/plot_kerf.py when python3 with matplotlib is there. --calibrate recomputes the one
// calibrated constant (the erosion flow stress, cases/kerf_calibration.hpp) at the base point and
// prints it. --exits takes the jet from a nozzle run's recorded exits (exits.csv of
// nozzle_mixing; models::NozzleJet) instead of the divergent bore (models::DivergentBoreJet, the
// default), with the same constant; --cone takes the Yanaida cone with the parabolic profile.
// classical.csv holds, for every run, the depths of the classical models at the same process
// point and grain speed (models/classical_kerf.hpp: Hashish 1989 with its wall friction fitted at
// the base point, Zeng-Kim 1993 with no constant fitted), which the charts draw beside ours.
// Built with MPI (awj::mpi), `mpirun -np N kerf_sweep ...` spreads the runs over the ranks
// (awj/mpi/runs.hpp: run i on rank i mod N, OpenMP within a rank); rank 0 writes every output,
// identical to the serial run's (the tables byte for byte; summary.json's wall time and rank count
// differ).
#include <awj/awj.hpp>
#include <awj/cases/kerf_case.hpp>
#include <awj/cases/kerf_sweep.hpp>
#include <awj/io/cli.hpp>
#include <awj/io/json.hpp>
#include <awj/io/plot.hpp>
#include <awj/models.hpp>
#ifdef AWJ_HAVE_MPI
#include <awj/mpi/runs.hpp>
#endif
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>
#include <vector>

int main(int argc, char** argv) try {
  using namespace awj;
#ifdef AWJ_HAVE_MPI
  mpi::environment env(argc, argv);
  const bool root = env.rank() == 0;
#else
  const bool root = true;
#endif
  io::cli args(argc, argv, "kerf_sweep: Table 2 sweeps (pressure, standoff, traverse, abrasive flow) with the reduced kerf model");
  const std::string out = args.text("--out", "out/kerf_sweep", "output folder");
  const double cell_um = args.number("--cell-um", 10.0, "height-field node spacing", 1.0, 100.0);
  const bool no_plot = args.flag("--no-plot", "do not call scripts/plot_kerf.py");
  const bool calibrate = args.flag("--calibrate", "recompute the erosion flow stress at the base point and print it (about a minute)");
  const std::string script = args.text("--plot-script", "scripts/plot_kerf.py", "path of the plotting script");
  const std::string exits_file = args.text("--exits", "", "recorded grain exits of a nozzle run (exits.csv); empty: the Yanaida cone");
  const double kernel_um = args.number("--kernel-um", 0.0, "kernel width of the nozzle jet's flux estimate (0: Silverman's rule)", 0.0, 1000.0);
  const bool cone = args.flag("--cone", "the Yanaida cone with the parabolic profile instead of the divergent bore (same constant)");
  if (args.finish()) return 0;

  if (calibrate) {
    if (!root) return 0;  // a serial bisection: rank 0 alone
    const double p = cases::calibrate_erosion_flow_stress_Pa(cases::kerf_process{}, units::mm(cases::kerf_calibration_depth_mm), 1e-5,
                                                              units::um(cell_um));
    std::printf("calibrated erosion flow stress = %.6g Pa (store it in include/awj/cases/kerf_calibration.hpp)\n", p);
    return 0;
  }

  cases::kerf_process base;
  if (cone) base.jet = cases::kerf_jet::yanaida_cone;
  std::vector<cases::kerf_sweep_run> runs = cases::table2_sweeps(base);

  dem::recorded_exits exits;
  if (!exits_file.empty()) exits = dem::load_recorded_exits(exits_file);
  auto run_one = [&](const cases::kerf_process& p) {
    if (exits_file.empty()) return cases::run_kerf_case(p, units::um(cell_um));
    return cases::run_kerf_case_with(p, models::NozzleJet(exits, p.standoff_m, p.grain_density_kg_m3, units::um(kernel_um)), units::um(cell_um));
  };
  const auto t0 = std::chrono::steady_clock::now();
  const auto n = static_cast<std::ptrdiff_t>(runs.size());
  // Runs are independent: one per thread (each run is deterministic, so the results do not
  // depend on the thread count, nor on the rank count).
  // progress on stderr (rank 0): its runs done, rate, ETA (the "time" of io::progress is the count)
  io::progress prog(static_cast<double>(n), root, 0.0);
  long long done = 0;
  auto one = [&](std::size_t i) {
    cases::kerf_case_result r = run_one(runs[i].p);
#pragma omp critical(awj_kerf_sweep_progress)
    {
      ++done;
      prog.update(static_cast<double>(done), done, 0, "kerf runs done (this rank) of " + std::to_string(n));
    }
    return r;
  };
#ifdef AWJ_HAVE_MPI
  const std::vector<cases::kerf_case_result> results = mpi::run_spread<cases::kerf_case_result>(env.comm(), runs.size(), one, cases::pack_kerf_result,
                                                                                                  cases::unpack_kerf_result);
  if (!root) return 0;  // rank 0 writes everything
  for (std::size_t i = 0; i < runs.size(); ++i) runs[i].r = results[i];
  const int ranks = env.size();
#else
#pragma omp parallel for schedule(dynamic, 1)
  for (std::ptrdiff_t i = 0; i < n; ++i) runs[static_cast<std::size_t>(i)].r = one(static_cast<std::size_t>(i));
  const int ranks = 1;
#endif
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  const cases::kerf_sweep_tables tables = cases::sweep_tables(runs);
  for (const auto& [sweep, p, r] : runs)
    std::printf("%-9s p %5.0f MPa  h %3.0f mm  u %5.0f mm/min  ma %.3f kg/min : grain %.0f m/s, R %.3f mm -> depth %7.3f mm, top width %.3f mm, jet lag %.1f deg\n",
                sweep.c_str(), units::to_MPa(p.pressure_Pa), units::to_mm(p.standoff_m), units::to_mm_per_min(p.traverse_speed_m_s),
                units::to_kg_per_min(p.abrasive_mass_flow_kg_s), r.tube.exit_grain_speed_m_s, units::to_mm(r.jet_radius_m),
                units::to_mm(r.kerf.max_depth_m), units::to_mm(r.kerf.top_width_m), r.kerf.jet_lag_deg);
  // The classical models at every run's process point and tube-exit grain speed; Hashish's C_f
  // fitted once, at the base point (the first run of the standoff series is 2 mm: take the base
  // process itself).
  const cases::kerf_case_result base_run = run_one(base);
  const cases::kerf_sweep_classical classical = cases::classical_beside(runs, base, base_run.tube.exit_grain_speed_m_s);
  classical.table.save(out + "/classical.csv");
  tables.runs.save(out + "/kerf_sweep.csv");
  tables.profiles.save(out + "/profiles.csv");
  tables.fronts.save(out + "/fronts.csv");
  io::json_object s;
  s.set("runs", static_cast<long long>(runs.size())).set("wall_seconds", seconds).set("cell_um", cell_um).set("ranks", static_cast<long long>(ranks));
  s.set("jet", !exits_file.empty() ? std::string("nozzle exits") : cone ? std::string("Yanaida cone, parabolic profile") : std::string("divergent bore"));
  if (!exits_file.empty()) s.set("exits_file", exits_file).set("exits", static_cast<long long>(exits.grains.size()));
  s.set("erosion_flow_stress_Pa", base.erosion.flow_stress_Pa()).set("calibration_depth_mm", cases::kerf_calibration_depth_mm);
  s.set("hashish_friction_per_s_fitted_at_base_point", classical.hashish_friction_per_s);
  s.save(out + "/summary.json");
  std::printf("%zu runs in %.1f s -> %s/kerf_sweep.csv, profiles.csv, fronts.csv, classical.csv, summary.json\n", runs.size(), seconds, out.c_str());

  if (no_plot) {
    std::printf("charts: python3 %s %s\n", script.c_str(), out.c_str());
  } else {
    io::run_plot_script(script, out);
  }
  return 0;
} catch (const std::exception& e) {
  std::fprintf(stderr, "%s\n", e.what());
  return 2;
}
