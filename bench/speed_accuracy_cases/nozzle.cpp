// bench/speed_accuracy_cases/nozzle.cpp: the nozzle-mixing rungs of bench/speed_accuracy, run
// through the library's cases::run_nozzle_mixing, the example's own case (one code path).
//   reduced : the focusing-tube ODE (jet at 600 m/s, Schiller-Naumann), microseconds
//   one-way : DEM garnet in the prescribed jet through the Table 1 nozzle mesh, grains fed at the
//             side inlet's junction at 30 m/s (the example's --quick settings), at several mesh
//             resolutions (nodes around the axis) and simulated times (how many grains leave)
//   two-way : the example's --fidelity two-way (awj/cases/nozzle_two_way.hpp): one-way spin-up 400 us, then an
//             SPH-DEM window (SPH water from the orifice exit to 3 mm into the tube, cone and tube
//             walls, penalty coupling: the example's defaults) of 50 us, then a one-way tail of 300 us, grains fed at 10 m/s (the example's
//             two-way defaults); at SPH spacings of 80 um (4 particles across the 0.33 mm jet) and
//             55 um (6 across, the example's default; full run only)
// Errors: grain exit speed against the study's part-a grains (542 m/s, docs/reference-study.md) and against
// the finest one-way run; water exit speed against the study's 580 m/s. The one-way rung's water
// is the ODE's (a prescribed field), so its water error equals the reduced model's by design; the
// two-way rung's exit water is the ODE's too (downstream of the window), so its own water error is
// charted separately (nozzle_window_water): the SPH jet's speed at the window's end against the
// 600 m/s it enters with (a free jet in air keeps its speed: the error is the SPH's).
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include <awj/cases/nozzle_mixing.hpp>
#include "cases.hpp"

namespace sa {
namespace {

struct nozzle_run {
  double grain_m_s = NAN, water_m_s = NAN, steps = 0, window_water_m_s = NAN, window_steps = NAN, window_particles = NAN;
};

// two-way window: SPH spacing, durations and feed speed (the example's two-way defaults; the
// window fields are ignored by the other rungs)
struct window {
  double dx_um = 55, spinup_us = 400, two_way_us = 50, tail_us = 300, feed_speed_m_s = 30;
  int dem_substeps = 4;  // the DEM's sub-steps per window step at most: the driver's rows are measured with 4
};

nozzle_run run(const std::string& fidelity, int segments, double end_us, const std::string& dir, const window& w = {}) {
  awj::cases::nozzle_mixing_case c;
  c.fidelity = fidelity;
  c.segments = segments;
  c.inject_at = "junction";
  c.feed_speed_m_s = w.feed_speed_m_s;
  c.end_us = end_us;
  c.stats_from_fraction = 0;  // every exit: these short runs (grains fed at the junction) chart the rungs' cost
  c.dx_um = w.dx_um;
  c.spinup_us = w.spinup_us;
  c.two_way_us = w.two_way_us;
  c.two_way_dem_substeps = w.dem_substeps;
  c.tail_us = w.tail_us;
  c.frames = 0;
  c.quiet = true;
  c.plots = false;
  c.out = dir;
  awj::cases::run_nozzle_mixing(c);
  const auto j = awj::io::read_json(dir + "/summary.json");
  nozzle_run r;
  r.grain_m_s = summary_number(j, "abrasive_exit_speed_m_s", true);
  r.water_m_s = summary_number(j, "water_exit_speed_m_s", false);
  r.steps = summary_number(j, "steps", false);
  if (fidelity == "two-way") {
    r.window_water_m_s = summary_number(j, "window_exit_water_speed_m_s", false);
    r.window_steps = summary_number(j, "two_way_steps", false);
    r.window_particles = summary_number(j, "sph_fluid_particles_max", false) + summary_number(j, "sph_wall_particles", false);
  }
  return r;
}
}  // namespace

void nozzle_mixing_case(awj::io::csv_table& t, bool quick, const std::string& scratch) {
  const double study_grain = 542, study_water = 580;  // docs/reference-study.md: part-a grains, water at the exit
  struct row {
    std::string model, res;
    double wall;
    nozzle_run r;
  };
  std::vector<row> rows;
  {
    nozzle_run r;
    const double wall = median_wall_s(5, [&] { r = run("reduced", 24, 0, scratch + "/nozzle_reduced"); });
    r.steps = NAN;
    rows.push_back({"reduced (tube ODE)", "ODE dopri5", wall, r});
  }
  struct res {
    int segments;
    double end_us;
  };
  const std::vector<res> one_way = quick ? std::vector<res>{{12, 400}, {24, 400}} : std::vector<res>{{12, 400}, {24, 400}, {48, 400}, {48, 1000}};
  for (const auto& o : one_way) {
    nozzle_run r;
    const std::string name = std::to_string(o.segments) + " segments " + std::to_string(static_cast<int>(o.end_us)) + " us";
    const double wall = median_wall_s(1, [&] { r = run("one-way", o.segments, o.end_us, scratch + "/nozzle_one_way"); });
    rows.push_back({"one-way DEM in the prescribed jet", name, wall, r});
    note(("nozzle one-way " + name).c_str(), wall);
  }
  const std::size_t finest_one_way = rows.size() - 1;
  // two-way: 80 um (4 particles across the jet) and, in the full run, the example's 55 um
  const std::vector<double> two_way_dx = quick ? std::vector<double>{80} : std::vector<double>{80, 55};
  for (double dx : two_way_dx) {
    nozzle_run r;
    window w;
    w.dx_um = dx;
    // the example's two-way feed (10 m/s at the junction): at 30 m/s the first grains reach the jet
    // during the window and at 80 um the SPH density detector stops it 46 us in (measured; the
    // failure docs/validation/two-way-window.md describes at 55 um); the exit speed does not depend on the feed
    // (docs/validation/nozzle-mixing.md: the tube erases the entry speed)
    w.feed_speed_m_s = 10;
    const std::string name = "dx " + fmt(dx) + " um window 50 us";  // no comma: a CSV field
    try {
      const double wall = median_wall_s(1, [&] { r = run("two-way", 24, 0, scratch + "/nozzle_two_way", w); });
      rows.push_back({"two-way SPH-DEM window (penalty)", name, wall, r});
      note(("nozzle two-way " + name).c_str(), wall);
    } catch (const awj::instability_error& e) {  // charted as missing, said on stderr
      std::fprintf(stderr, "[speed_accuracy] nozzle two-way %s: stopped by the detector: %s\n", name.c_str(), e.what());
    }
  }
  const nozzle_run& finest = rows[finest_one_way].r;
  for (const auto& x : rows) {
    const std::string work = std::isfinite(x.r.steps) ? std::to_string(static_cast<long long>(x.r.steps)) : std::string("");
    t.row_text({"nozzle_grain_exit", x.model, x.res, fmt(x.wall), work, fmt(std::abs(x.r.grain_m_s / study_grain - 1)),
                "relative grain exit speed error vs the study's 542 m/s (part a)"});
    t.row_text({"nozzle_water_exit", x.model, x.res, fmt(x.wall), work, fmt(std::abs(x.r.water_m_s / study_water - 1)),
                "relative water exit speed error vs the study's 580 m/s"});
    if (&x != &rows[finest_one_way] && std::isfinite(x.r.grain_m_s))
      t.row_text({"nozzle_grain_vs_finest", x.model, x.res, fmt(x.wall), work, fmt(std::abs(x.r.grain_m_s / finest.grain_m_s - 1)),
                  "relative grain exit speed difference vs the finest one-way run (" + rows[finest_one_way].res + ")"});
    // work of the window: SPH particle-steps (fluid at its largest plus wall particles, per step)
    if (std::isfinite(x.r.window_water_m_s))
      t.row_text({"nozzle_window_water", x.model, x.res, fmt(x.wall), fmt(x.r.window_steps * x.r.window_particles),
                  fmt(std::abs(x.r.window_water_m_s / 600 - 1)), "relative SPH water speed error at the window's end vs the 600 m/s it enters with"});
  }
}

}  // namespace sa
