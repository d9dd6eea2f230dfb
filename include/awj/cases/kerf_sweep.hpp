// awj/cases/kerf_sweep.hpp: the reference study's Table 2 sweeps with the kerf case.
//
// One parameter at a time around a base point (the study's: 360 MPa, 3 mm, 80 mm/min,
// 0.18 kg/min; the pressure series at 0.12 kg/min as the study states): 5 + 5 + 5 + 4 = 19 runs
// (table2_sweeps). A run's result packs into doubles and back bit for bit (pack_kerf_result,
// unpack_kerf_result), so runs made elsewhere (other MPI ranks: awj/mpi/runs.hpp) can be
// gathered. sweep_tables lays the results out as the sweep's tables, and classical_beside sets
// the classical models (models/classical_kerf.hpp) at every run's process point and tube-exit
// grain speed, Hashish's wall friction fitted once at the base point's depth.
//
//   std::vector<cases::kerf_sweep_run> runs = cases::table2_sweeps(cases::kerf_process{});
//   for (auto& run : runs) run.r = cases::run_kerf_case(run.p);
//   cases::sweep_tables(runs).runs.save("kerf_sweep.csv");
#pragma once
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "../core/errors.hpp"
#include "../core/types.hpp"
#include "../core/units.hpp"
#include "../io/csv.hpp"
#include "../models/classical_kerf.hpp"
#include "kerf_calibration.hpp"
#include "kerf_case.hpp"

namespace awj::cases {

/// One cut of a sweep: the sweep's name, its process point and (once run) its result.
struct kerf_sweep_run {
  std::string sweep;
  kerf_process p;
  kerf_case_result r;
};

/// The study's Table 2 sweeps around `base` (Table 2: pressure 200-360 MPa, standoff 2-6 mm,
/// traverse 80-240 mm/min, abrasive flow 0.045-0.18 kg/min), in the order pressure (at
/// 0.12 kg/min), standoff, traverse, abrasive; results empty.
inline std::vector<kerf_sweep_run> table2_sweeps(const kerf_process& base) {
  std::vector<kerf_sweep_run> runs;
  for (double MPa : {200.0, 240.0, 280.0, 320.0, 360.0}) {
    kerf_sweep_run r{"pressure", base, {}};
    r.p.pressure_Pa = units::MPa(MPa);
    r.p.abrasive_mass_flow_kg_s = units::kg_per_min(0.12);  // the study's pressure series
    runs.push_back(r);
  }
  for (double mm : {2.0, 3.0, 4.0, 5.0, 6.0}) {
    kerf_sweep_run r{"standoff", base, {}};
    r.p.standoff_m = units::mm(mm);
    runs.push_back(r);
  }
  for (double mm_min : {80.0, 120.0, 160.0, 200.0, 240.0}) {
    kerf_sweep_run r{"traverse", base, {}};
    r.p.traverse_speed_m_s = units::mm_per_min(mm_min);
    runs.push_back(r);
  }
  for (double kg_min : {0.045, 0.090, 0.135, 0.180}) {
    kerf_sweep_run r{"abrasive", base, {}};
    r.p.abrasive_mass_flow_kg_s = units::kg_per_min(kg_min);
    runs.push_back(r);
  }
  return runs;
}

/// A kerf case's result as doubles: the scalars, then the profile and the front. The tube's
/// speed profile is not carried (the sweep writes only its exit speeds).
inline std::vector<double> pack_kerf_result(const kerf_case_result& r) {
  const auto& k = r.kerf;
  std::vector<double> v{r.water_speed_m_s, r.water_mass_flow_kg_s, r.tube.exit_grain_speed_m_s, r.tube.exit_water_speed_m_s,
                        r.tube.loading_ratio, r.jet_radius_m, r.impact_force_N, r.kerf_water_decay_length_m, r.kerf_water_friction,
                        k.max_depth_m, k.top_width_m, static_cast<double>(k.steps), k.jet_lag_deg,
                        static_cast<double>(k.y_m.size()), static_cast<double>(k.behind_jet_m.size())};
  for (const auto* a : {&k.y_m, &k.depth_m, &k.behind_jet_m, &k.front_depth_m}) v.insert(v.end(), a->begin(), a->end());
  return v;
}

/// The result pack_kerf_result packed into the n doubles at p; refuses a count that does not
/// match the sizes the pack holds.
inline kerf_case_result unpack_kerf_result(const double* p, std::size_t n) {
  kerf_case_result r;
  if (n < 15) throw invalid_argument("packed kerf result (doubles)", static_cast<double>(n), ">= 15");
  r.water_speed_m_s = p[0], r.water_mass_flow_kg_s = p[1], r.tube.exit_grain_speed_m_s = p[2], r.tube.exit_water_speed_m_s = p[3];
  r.tube.loading_ratio = p[4], r.jet_radius_m = p[5], r.impact_force_N = p[6], r.kerf_water_decay_length_m = p[7], r.kerf_water_friction = p[8];
  auto& k = r.kerf;
  k.max_depth_m = p[9], k.top_width_m = p[10], k.steps = static_cast<std::int64_t>(p[11]), k.jet_lag_deg = p[12];
  const auto ny = static_cast<std::size_t>(p[13]), nf = static_cast<std::size_t>(p[14]);
  if (n != 15 + 2 * ny + 2 * nf)
    throw invalid_argument("packed kerf result (doubles)", static_cast<double>(n), "15 + 2 profile points + 2 front points = " +
                                                                                        std::to_string(15 + 2 * ny + 2 * nf));
  const double* q = p + 15;
  for (auto* a : {&k.y_m, &k.depth_m}) a->assign(q, q + ny), q += ny;
  for (auto* a : {&k.behind_jet_m, &k.front_depth_m}) a->assign(q, q + nf), q += nf;
  return r;
}

/// The sweep's tables: one row per run (kerf_sweep.csv), every cross-section (profiles.csv) and
/// every 20th point of each centre-line front (fronts.csv), in mm, MPa, kg/min, mm/min, degrees.
struct kerf_sweep_tables {
  io::csv_table runs{{"sweep", "pressure_MPa", "abrasive_kg_min", "traverse_mm_min", "standoff_mm", "depth_mm", "top_width_mm", "jet_lag_deg"}};
  io::csv_table profiles{{"sweep", "run", "y_mm", "depth_mm"}};
  io::csv_table fronts{{"sweep", "run", "behind_jet_mm", "depth_mm"}};
};

inline kerf_sweep_tables sweep_tables(const std::vector<kerf_sweep_run>& runs) {
  using io::csv_table;
  kerf_sweep_tables t;
  for (std::size_t i = 0; i < runs.size(); ++i) {
    const auto& [sweep, p, r] = runs[i];
    t.runs.row_text({sweep, csv_table::format(units::to_MPa(p.pressure_Pa)), csv_table::format(units::to_kg_per_min(p.abrasive_mass_flow_kg_s)),
                     csv_table::format(units::to_mm_per_min(p.traverse_speed_m_s)), csv_table::format(units::to_mm(p.standoff_m)),
                     csv_table::format(units::to_mm(r.kerf.max_depth_m)), csv_table::format(units::to_mm(r.kerf.top_width_m)),
                     csv_table::format(r.kerf.jet_lag_deg)});
    // every 20th point of the front is enough for a picture
    for (std::size_t j = 0; j < r.kerf.front_depth_m.size(); j += 20)
      t.fronts.row_text({sweep, std::to_string(i), csv_table::format(units::to_mm(r.kerf.behind_jet_m[j])),
                         csv_table::format(units::to_mm(r.kerf.front_depth_m[j]))});
    for (std::size_t j = 0; j < r.kerf.y_m.size(); ++j)
      t.profiles.row_text({sweep, std::to_string(i), csv_table::format(units::to_mm(r.kerf.y_m[j])), csv_table::format(units::to_mm(r.kerf.depth_m[j]))});
  }
  return t;
}

/// The classical models beside a sweep (classical.csv: Hashish 1989 and Zeng-Kim 1993 depths,
/// mm, per run) and Hashish's wall friction C_f, 1/s, fitted at `base`, whose tube-exit grain
/// speed is `base_grain_speed_m_s`, to the calibration depth (kerf_calibration_depth_mm).
struct kerf_sweep_classical {
  real hashish_friction_per_s = 0;
  io::csv_table table{{"sweep", "run", "hashish_depth_mm", "zeng_kim_depth_mm"}};
};

inline kerf_sweep_classical classical_beside(const std::vector<kerf_sweep_run>& runs, const kerf_process& base, real base_grain_speed_m_s) {
  using io::csv_table;
  kerf_sweep_classical c;
  c.hashish_friction_per_s =
      models::hashish1989_friction_for_depth_per_s(classical_inputs_of(base, base_grain_speed_m_s), units::mm(kerf_calibration_depth_mm));
  for (std::size_t i = 0; i < runs.size(); ++i) {
    models::classical_kerf_inputs in = classical_inputs_of(runs[i].p, runs[i].r.tube.exit_grain_speed_m_s);
    in.hashish.friction_per_s = c.hashish_friction_per_s;
    c.table.row_text({runs[i].sweep, std::to_string(i), csv_table::format(units::to_mm(models::hashish1989_depth_m(in).depth_m)),
                      csv_table::format(units::to_mm(models::zeng_kim1993_depth_m(in)))});
  }
  return c;
}

}  // namespace awj::cases
