// examples/classical_kerf: the classical kerf-depth models, Hashish (1989) and the Zeng-Kim (1993)
// machinability relation (models/classical_kerf.hpp), at the reference study's four points beside
// the study's depths (docs/models.md, "Classical kerf-depth models: Hashish 1989 and Zeng-Kim 1993").
//   classical_kerf --out out/classical_kerf
// The grain speed at the tube exit is the focusing-tube ODE's (models::accelerate_grains on
// cases::tube_inputs_of(cases::kerf_process), the water as a spray, coupling::DropletImpaction).
// Hashish's wall-friction coefficient C_f, for which no published value was found, is fitted at the
// base point (360 MPa, 0.18 kg/min, 80 mm/min) to the study's 19.198 mm: the other points are
// predictions. Zeng-Kim has no fitted constant. Writes out/classical_kerf/points.csv and
// summary.json, and prints the table.
#include <awj/awj.hpp>
#include <awj/cases/kerf_case.hpp>
#include <awj/io/cli.hpp>
#include <awj/io/json.hpp>
#include <awj/models.hpp>
#include <cstdio>
#include <exception>
#include <string>

int main(int argc, char** argv) try {
  using namespace awj;
  io::cli args(argc, argv, "classical_kerf: Hashish 1989 and Zeng-Kim 1993 kerf depths at the reference study's points");
  models::classical_kerf_inputs base;
  base.zeng_kim.machinability_number =
      args.number("--machinability", base.zeng_kim.machinability_number, "Zeng-Kim machinability number N_m (mild steel)", 1.0, 10000.0);
  base.zeng_kim.quality_level = args.number("--quality", base.zeng_kim.quality_level, "Zeng-Kim quality level (1 = separation cut)", 1.0, 5.0);
  base.hashish.roundness_factor = args.number("--roundness", base.hashish.roundness_factor, "Hashish roundness factor R_f", 0.01, 10.0);
  base.hashish.cutting_fraction =
      args.number("--cutting-fraction", base.hashish.cutting_fraction, "Hashish fraction of the grains spent in the cutting-wear zone", 0.0, 0.99);
  base.jet_diameter_m = units::mm(args.number("--jet-diameter-mm", 1.02, "Hashish jet diameter d_j at the workpiece", 0.1, 10.0));
  const std::string out = args.text("--out", "out/classical_kerf", "output folder");
  if (args.finish()) return 0;

  struct point {
    double pressure_MPa, abrasive_kg_min, study_mm;
  };
  // the study's depths at 80 mm/min and 3 mm standoff: the base point, the abrasive series' low end,
  // the pressure series (at 0.12 kg/min) at both ends
  const point points[] = {{360, 0.18, 19.198}, {360, 0.045, 17.896}, {200, 0.12, 15.198}, {360, 0.12, 19.198}};
  auto inputs_at = [&base](const point& pt) {
    cases::kerf_process p;
    p.pressure_Pa = units::MPa(pt.pressure_MPa);
    p.abrasive_mass_flow_kg_s = units::kg_per_min(pt.abrasive_kg_min);
    models::tube_flow_inputs t = cases::tube_inputs_of(p);
    t.water_as_spray = true;
    return cases::classical_inputs_of(p, models::accelerate_grains(t, coupling::DropletImpaction{}).exit_grain_speed_m_s, base);
  };
  // C_f fitted at the base point (the first row)
  const double friction_per_s = models::hashish1989_friction_for_depth_per_s(inputs_at(points[0]), units::mm(points[0].study_mm));

  io::csv_table table({"pressure_MPa", "abrasive_kg_min", "grain_speed_m_s", "hashish_cutting_wear_mm", "hashish_deformation_wear_mm",
                       "hashish_mm", "zeng_kim_mm", "study_mm"});
  std::printf("Hashish C_f = %.6g 1/s (fitted at the base point); Zeng-Kim N_m = %g, q = %g\n", friction_per_s,
              base.zeng_kim.machinability_number, base.zeng_kim.quality_level);
  std::printf("%8s %10s %10s %9s %9s %9s %9s %9s\n", "p MPa", "abr kg/min", "grain m/s", "h_c mm", "h_d mm", "Hashish", "Zeng-Kim",
              "study");
  io::json_object s;
  s.set("hashish_friction_per_s_fitted_at_base_point", friction_per_s).set("zeng_kim_machinability_number", base.zeng_kim.machinability_number);
  s.set("zeng_kim_quality_level", base.zeng_kim.quality_level).set("hashish_roundness_factor", base.hashish.roundness_factor);
  s.set("hashish_cutting_fraction", base.hashish.cutting_fraction).set("jet_diameter_mm", units::to_mm(base.jet_diameter_m));
  for (const point& pt : points) {
    models::classical_kerf_inputs in = inputs_at(pt);
    in.hashish.friction_per_s = friction_per_s;
    const models::hashish1989_result h = models::hashish1989_depth_m(in);
    const double zk = models::zeng_kim1993_depth_m(in);
    table.row({pt.pressure_MPa, pt.abrasive_kg_min, in.grain_speed_m_s, units::to_mm(h.cutting_wear_depth_m),
               units::to_mm(h.deformation_wear_depth_m), units::to_mm(h.depth_m), units::to_mm(zk), pt.study_mm});
    std::printf("%8.0f %10.3f %10.1f %9.3f %9.3f %9.3f %9.3f %9.3f\n", pt.pressure_MPa, pt.abrasive_kg_min, in.grain_speed_m_s,
                units::to_mm(h.cutting_wear_depth_m), units::to_mm(h.deformation_wear_depth_m), units::to_mm(h.depth_m), units::to_mm(zk),
                pt.study_mm);
  }
  table.save(out + "/points.csv");
  s.save(out + "/summary.json");
  std::printf("-> %s/points.csv, %s/summary.json\n", out.c_str(), out.c_str());
  return 0;
} catch (const std::exception& e) {
  std::fprintf(stderr, "%s\n", e.what());
  return 2;
}
