// bench/speed_accuracy: speed against accuracy for the cases that have landed. Each case is run at
// several resolutions (or fidelities); per run we record the wall-clock time (median of repeats for
// short runs), the work done and the error against the case's reference, in speed_accuracy.csv
// (case, model, resolution, wall_s, work, error, error_metric). scripts/plot_speed_accuracy.py
// turns it into one PNG chart per case (error against wall time, log-log).
//   speed_accuracy [--quick] [--out out/speed_accuracy]
// Cases:
//   hertz_impact : Chung & Ooi test 2 (aluminium sphere R = 0.1 m at 0.2 m/s on a rigid wall,
//                  elastic): relative error of the contact time against Hertz (732 us from the
//                  formula), per number of steps per contact, Hertz-Mindlin and linear
//                  spring-dashpot (the latter's error is its model error, not a resolution one)
//   kerf         : the height-field kerf at 200 MPa, 80 mm/min, 3 mm, 0.12 kg/min (a predicted
//                  point: the constant is calibrated at 360 MPa, 0.18 kg/min): relative depth
//                  error against the study's 15.198 mm, per grid cell size
//   tube_ode     : the focusing-tube ODE (reduced mixing model): relative error of the grain exit
//                  speed against a tight-tolerance run, per tolerance of the adaptive stepper
//   dam_break, poiseuille (speed_accuracy_cases/sph.cpp), taylor_bar_length / taylor_bar_foot
//   (fem.cpp), kerf_fem_removal and the kerf chart's FEM point (fem.cpp), nozzle_grain_exit / nozzle_water_exit / nozzle_grain_vs_finest (nozzle.cpp): see
//   those files; nozzle_window_water (nozzle.cpp) too; whole_stage_force (whole_stage.cpp).
// The stability map (speed_accuracy_cases/stability.cpp and fem.cpp) goes to stability.csv
// (method, case, parameter, value, variant, verdict, quantity, detail, steps) and
// scripts/plot_stability.py draws stability_map.png.
//   --only LIST  runs only the listed groups (comma-separated: hertz, tube, kerf, dam_break,
//                poiseuille, taylor_bar, nozzle, whole_stage, stability); the CSVs then hold
//                only those rows.
// Built with MPI (awj::mpi), `mpirun -np N speed_accuracy ...` runs the groups on the ranks (group
// g on rank g mod N, awj/mpi/runs.hpp) and rank 0 writes the CSVs with the rows in the serial
// order; every column but wall_s is the serial run's (wall_s is a measurement: run one OpenMP
// thread per rank and no more ranks than free cores, OMP_NUM_THREADS=1 mpirun -np 2 on two).
#include <algorithm>
#include <awj/awj.hpp>
#include <awj/cases/kerf_case.hpp>
#include <awj/io/cli.hpp>
#include <awj/io/plot.hpp>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "speed_accuracy_cases/cases.hpp"
#ifdef AWJ_HAVE_MPI
#include <awj/mpi/runs.hpp>
#endif

namespace {
using namespace awj;
using clk = std::chrono::steady_clock;

double median_wall_s(int repeats, const std::function<void()>& f) {
  std::vector<double> t;
  for (int r = 0; r < repeats; ++r) {
    const auto a = clk::now();
    f();
    t.push_back(std::chrono::duration<double>(clk::now() - a).count());
  }
  std::sort(t.begin(), t.end());
  return t[t.size() / 2];
}

template <class Law>
void hertz_case(io::csv_table& out, const char* model, Law law, const std::vector<int>& steps_per_contact, int repeats) {
  const double R = 0.1, v0 = 0.2, rho = 2699;
  const double m = 4.0 / 3.0 * units::pi * R * R * R * rho;
  const double Es = 70e9 / (1 - 0.3 * 0.3);
  const double tc_hertz = 2.868 * std::pow(m * m / (R * Es * Es * v0), 0.2);  // docs/reference-data.md
  for (int n : steps_per_contact) {
    double tc = 0;
    long long steps = 0;
    const double wall = median_wall_s(repeats, [&] {
      dem::solver_options o;
      o.max_impact_speed_m_s = v0;
      o.contact_time_fraction = 1.0;
      o.rayleigh_fraction = 1.0;
      dem::Solver<Law> s(law, law, dem::NoRolling{}, o);
      s.add_wall(dem::PlaneWall(vec3::Zero(), vec3(0, 0, 1)));
      s.add_grain(vec3(0, 0, R + 0.25 * v0 * tc_hertz / n), vec3(0, 0, -v0), R, rho);  // touches within the first step
      const double dt = tc_hertz / n;
      // contact starts and ends where the gap z - R crosses zero: interpolated linearly within
      // the step, so the measurement resolves less than one step
      double t_in = -1, t_out = -1, gap_prev = s.positions()[0].z() - R;
      steps = 0;
      for (int k = 0; k < 20 * n && t_out < 0; ++k) {
        s.step(dt);
        ++steps;
        const double gap = s.positions()[0].z() - R;
        const double t_cross = s.time_s() - dt + dt * gap_prev / (gap_prev - gap);
        if (gap < 0 && gap_prev >= 0) t_in = t_cross;
        if (gap >= 0 && gap_prev < 0) t_out = t_cross;
        gap_prev = gap;
      }
      tc = t_out - t_in;
    });
    out.row_text({"hertz_impact", model, std::to_string(n) + " steps/contact", io::csv_table::format(wall),
                  std::to_string(steps), io::csv_table::format(std::abs(tc - tc_hertz) / tc_hertz), "relative contact-time error"});
  }
}

}  // namespace

int main(int argc, char** argv) try {
#ifdef AWJ_HAVE_MPI
  mpi::environment env(argc, argv);
#endif
  io::cli args(argc, argv, "speed_accuracy: error against wall-clock time, per case and resolution");
  const bool quick = args.flag("--quick", "fewer resolutions and repeats (a few minutes)");
  const std::string out = args.text("--out", "out/speed_accuracy", "output folder");
  const std::string only = args.text("--only", "all", "comma-separated groups to run (default all)");
  if (args.finish()) return 0;
  auto want = [&](const std::string& g) { return only == "all" || ("," + only + ",").find("," + g + ",") != std::string::npos; };
  const auto start = std::chrono::steady_clock::now();
  const std::vector<std::string> t_header{"case", "model", "resolution", "wall_s", "work", "error", "error_metric"};
  const std::vector<std::string> st_header{"method", "case", "parameter", "value", "variant", "verdict", "quantity", "detail", "steps"};
  // One entry per group: its name and what it runs, into its own two tables (the rows of the
  // speed-accuracy chart and of the stability map).
  struct group {
    std::string name;
    std::function<void(io::csv_table& t, io::csv_table& st)> run;
  };
  std::vector<group> groups;

  // --- DEM: Hertz impact ---
  groups.push_back({"hertz", [&](io::csv_table& t, io::csv_table&) {
  const std::vector<int> spc = quick ? std::vector<int>{10, 30, 100} : std::vector<int>{10, 20, 50, 100, 300, 1000};
  const dem::elastic_material al{70e9, 0.3};
  hertz_case(t, "HertzMindlin", dem::HertzMindlin(al, dem::elastic_material::rigid(), 1.0, 0.0), spc, quick ? 1 : 3);
  // linear spring with the Hertz secant stiffness at the peak (F_max / overlap_max = 11.37 kN /
  // 49.7 um, docs/reference-data.md): its contact time differs from Hertz by its model error
  hertz_case(t, "LinearSpringDashpot (secant k)", dem::LinearSpringDashpot(11.37e3 / 49.7e-6, 0.8 * 11.37e3 / 49.7e-6, 1.0, 0.0), spc,
             quick ? 1 : 3);
  std::fprintf(stderr, "[speed_accuracy] hertz_impact done\n");
  }});

  // --- reduced mixing model: tolerance of the adaptive ODE ---
  groups.push_back({"tube", [&](io::csv_table& t, io::csv_table&) {
    models::tube_flow_inputs in;
    in.water_as_spray = false;  // the filled bore with Schiller-Naumann drag (the chart's case)
    models::tube_flow_options ref_opt;
    ref_opt.abs_tol = 1e-12;
    ref_opt.rel_tol = 1e-13;
    const double ref = models::accelerate_grains(in, coupling::SchillerNaumann1933{}, ref_opt).exit_grain_speed_m_s;
    for (double tol : {1e-2, 1e-4, 1e-6, 1e-8}) {
      models::tube_flow_options o;
      o.abs_tol = tol;
      o.rel_tol = tol;
      o.profile_points = 2;
      models::tube_flow_result r;
      const double wall = median_wall_s(quick ? 3 : 9, [&] { r = models::accelerate_grains(in, coupling::SchillerNaumann1933{}, o); });
      t.row_text({"tube_ode", "SchillerNaumann", "tol " + io::csv_table::format(tol), io::csv_table::format(wall),
                  std::to_string(r.rhs_evaluations), io::csv_table::format(std::abs(r.exit_grain_speed_m_s - ref) / ref),
                  "relative grain exit speed error"});
    }
    std::fprintf(stderr, "[speed_accuracy] tube_ode done\n");
  }});

  // --- kerf: grid cell size at a predicted point ---
  groups.push_back({"kerf", [&](io::csv_table& t, io::csv_table&) {
    cases::kerf_process p;
    p.pressure_Pa = units::MPa(200);
    p.abrasive_mass_flow_kg_s = units::kg_per_min(0.12);
    const double study_depth_m = units::mm(15.198);
    const std::vector<double> cells_um = quick ? std::vector<double>{80, 40, 20} : std::vector<double>{80, 40, 20, 10};
    for (double c : cells_um) {
      cases::kerf_case_result r;
      const double wall = median_wall_s(1, [&] { r = cases::run_kerf_case(p, units::um(c)); });
      const auto cells = static_cast<long long>(r.kerf.y_m.size());
      t.row_text({"kerf", "height field (ParabolicProfile)", io::csv_table::format(c) + " um", io::csv_table::format(wall),
                  std::to_string(cells), io::csv_table::format(std::abs(r.kerf.max_depth_m - study_depth_m) / study_depth_m),
                  "relative depth error vs study (200 MPa; 0.12 kg/min)"});
      std::fprintf(stderr, "[speed_accuracy] kerf %g um: %.2f s\n", c, wall);
    }
    sa::kerf_fem_rows(t, quick);
  }});

  groups.push_back({"poiseuille", [&](io::csv_table& t, io::csv_table&) { sa::poiseuille_case(t, quick); }});
  groups.push_back({"dam_break", [&](io::csv_table& t, io::csv_table&) { sa::dam_break_case(t, quick); }});
  groups.push_back({"taylor_bar", [&](io::csv_table& t, io::csv_table&) { sa::taylor_bar_rows(t, quick); }});
  groups.push_back({"nozzle", [&](io::csv_table& t, io::csv_table&) { sa::nozzle_mixing_case(t, quick, out + "/scratch"); }});
  groups.push_back({"whole_stage", [&](io::csv_table& t, io::csv_table&) { sa::whole_stage_rows(t, quick, out + "/scratch"); }});
  groups.push_back({"stability", [&](io::csv_table&, io::csv_table& st) {
    sa::sph_stability(st, quick);
    std::fprintf(stderr, "[speed_accuracy] SPH stability map done\n");
    sa::dem_stability(st, quick);
    std::fprintf(stderr, "[speed_accuracy] DEM stability map done\n");
    sa::fem_stability(st, quick);
    std::fprintf(stderr, "[speed_accuracy] FEM stability map done\n");
  }});
  std::vector<group> chosen;
  for (const group& g : groups)
    if (want(g.name)) chosen.push_back(g);

  // Run the chosen groups, each into its own tables, and put their rows together in the serial
  // order. With MPI the groups run on the ranks and rank 0 receives each group's rows as text.
  auto rows_of = [](const io::csv_table& table) {  // the table's rows without its header line
    const std::string s = table.str();
    return s.substr(s.find('\n') + 1);
  };
  auto run_group = [&](std::size_t i) {
    io::csv_table t(t_header), st(st_header);
    chosen[i].run(t, st);
    const std::string a = rows_of(t), b = rows_of(st);
    return std::to_string(a.size()) + "\n" + a + b;  // the first part's length, then both parts
  };
#ifdef AWJ_HAVE_MPI
  const std::vector<std::string> parts = mpi::run_spread_bytes(env.comm(), chosen.size(), run_group, false);  // one group at a time: they time themselves
  if (env.rank() != 0) return 0;  // rank 0 writes everything
#else
  std::vector<std::string> parts;
  for (std::size_t i = 0; i < chosen.size(); ++i) parts.push_back(run_group(i));
#endif
  std::string t_rows, st_rows;
  for (const std::string& p : parts) {
    const std::size_t nl = p.find('\n');
    const std::size_t la = std::stoull(p.substr(0, nl));
    t_rows += p.substr(nl + 1, la);
    st_rows += p.substr(nl + 1 + la);
  }
  const io::csv_table t_head(t_header), st_head(st_header);
  const std::size_t t_count = static_cast<std::size_t>(std::count(t_rows.begin(), t_rows.end(), '\n'));
  const std::size_t st_count = static_cast<std::size_t>(std::count(st_rows.begin(), st_rows.end(), '\n'));

  std::filesystem::create_directories(out);
  if (t_count > 0) {
    io::write_file_atomic(out + "/speed_accuracy.csv", t_head.str() + t_rows);
    std::printf("%zu runs -> %s/speed_accuracy.csv\n", t_count, out.c_str());
    io::run_plot_script("scripts/plot_speed_accuracy.py", out + "/speed_accuracy.csv " + out);
  }
  if (st_count > 0) {
    io::write_file_atomic(out + "/stability.csv", st_head.str() + st_rows);
    std::printf("%zu stability runs -> %s/stability.csv\n", st_count, out.c_str());
    io::run_plot_script("scripts/plot_stability.py", out + "/stability.csv " + out);
  }
  std::printf("speed_accuracy%s: %.1f s wall\n", quick ? " --quick" : "",
              std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  return 0;
} catch (const std::exception& e) {
  std::fprintf(stderr, "%s\n", e.what());
  return 2;
}
