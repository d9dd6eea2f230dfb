// bench/speed_accuracy_cases/whole_stage.cpp: the whole stage's rungs on the --quick block
// (3 x 3 x 1 mm of 100 um elements, 20 us), run through awj/cases/whole_stage.hpp (the
// case examples/whole_stage runs: one code path).
//   whole_stage_force: the steady force of grains and water on the block against the momentum
//   flux they bring through the tube exit (water 2.151 kg/min at 557 m/s, grains 0.18 kg/min at
//   523 m/s). A jet turned along the plate pushes with its momentum flux; the replayed rung
//   leaves the water out and so misses most of it; the grains-and-water rung at three SPH
//   spacings (R / 3, R / 4, R / 5 of the jet's radius) approaches it as the sheet leaving the
//   block is resolved (docs/validation/whole-stage.md). Work: global steps x water particles
//   present at the end (steps for the replayed rung).
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>

#include <awj/cases/whole_stage.hpp>
#include "cases.hpp"

namespace sa {
void whole_stage_rows(awj::io::csv_table& t, bool quick, const std::string& scratch) {
  struct run {
    std::string fidelity, res;
    double per_radius;
  };
  std::vector<run> runs{{"replayed", "grains only", 0}, {"grains-and-water", "dx = R/3", 3}, {"grains-and-water", "dx = R/4", 4}};
  if (!quick) runs.push_back({"grains-and-water", "dx = R/5", 5});
  for (const auto& r : runs) {
    awj::cases::whole_stage_case c;
    c.fidelity = r.fidelity;
    c.quick = true;
    c.end_us = 20;
    c.width_mm = 3, c.thickness_mm = 1, c.core_element_um = 100, c.n_outer = 2, c.nz = 4;
    c.frames = 0, c.quiet = true, c.plots = false;
    c.out = scratch + "/whole_stage_" + std::to_string(static_cast<int>(r.per_radius));
    if (r.per_radius > 0) c.water_dx_um = 1e6 * awj::cases::whole_stage_detail::water_dx_m(c, r.per_radius);
    const double wall = median_wall_s(1, [&] { awj::cases::run_whole_stage(c); });
    const auto j = awj::io::read_json(c.out + "/summary.json");
    const double force = summary_number(j, "force_N", true), qa = summary_number(j, "abrasive_momentum_flux_N", false);
    // the replayed rung writes no water flux: the water it leaves out is the same inflow
    const double qw_run = summary_number(j, "water_momentum_flux_N", false);
    const double qw = std::isfinite(qw_run) ? qw_run : awj::units::kg_per_min(c.water_kg_min) * c.water_speed_m_s;
    const double steps = summary_number(j, "steps", false), particles = summary_number(j, "particles_present", false);
    const double work = std::isfinite(particles) ? steps * particles : steps;
    t.row_text({"whole_stage_force", r.fidelity, r.res, fmt(wall), fmt(work), fmt(std::abs(force / (qa + qw) - 1)),
                "relative difference of the steady force on the block from the momentum flux of grains and water through the tube exit"});
    note(("whole_stage " + r.fidelity + " " + r.res).c_str(), wall);
  }
}

}  // namespace sa
