// examples/kerf: one cut with the reduced kerf model (jet speed -> grain acceleration ODE ->
// the jet at the workpiece, the divergent bore by default (--cone: the Yanaida cone) -> the
// kerf's water sheet with grain-grain interference (--no-interference: none) -> the steady
// cutting front, repeated impacts per grain at the front's real angle).
//   kerf --pressure-MPa 360 --standoff-mm 3 --traverse-mm-min 80 --abrasive-kg-min 0.18 --out out/kerf
// --single-impact runs the one-impact-per-grain model for comparison (the calibrated flow stress
// belongs to the repeated-impact model; --flow-stress-GPa sets another).
// writes out/kerf/profile.csv (y_mm, depth_mm), out/kerf/front.csv (behind_jet_mm, depth_mm: the
// centre-line front in the jet's frame), out/kerf/tube.csv (x_mm, grain and water speed) and
// out/kerf/summary.json, and prints the depth of cut, the top width and the jet lag.
#include <awj/awj.hpp>
#include <awj/cases/kerf_case.hpp>
#include <awj/io/cli.hpp>
#include <awj/io/json.hpp>
#include <awj/models.hpp>
#include <cstdio>
#include <exception>

int main(int argc, char** argv) try {
  using namespace awj;
  io::cli args(argc, argv, "kerf: depth and top width of one cut with the reduced kerf model");
  cases::kerf_process p;
  p.pressure_Pa = units::MPa(args.number("--pressure-MPa", 360.0, "water pressure", 10.0, 700.0));
  p.standoff_m = units::mm(args.number("--standoff-mm", 3.0, "standoff distance", 0.0, 50.0));
  p.traverse_speed_m_s = units::mm_per_min(args.number("--traverse-mm-min", 80.0, "traverse speed", 1.0, 10000.0));
  p.abrasive_mass_flow_kg_s = units::kg_per_min(args.number("--abrasive-kg-min", 0.18, "abrasive mass flow", 1e-4, 5.0));
  p.velocity_coefficient = args.number("--Cv", p.velocity_coefficient, "orifice velocity coefficient", 0.5, 1.0);
  p.discharge_coefficient = args.number("--Cd", p.discharge_coefficient, "orifice discharge coefficient", 0.3, 1.0);
  p.spreading_coefficient = args.number("--spreading", p.spreading_coefficient, "Yanaida spreading coefficient C", 0.0, 0.5);
  p.repeated_impacts = !args.flag("--single-impact", "one impact per grain instead of repeated impacts");
  const double flow_GPa = args.number("--flow-stress-GPa", p.erosion.flow_stress_Pa() / 1e9,
                                      "erosion flow stress of the workpiece, Finnie's p = Bitter's eps (calibrated at the base point)", 0.1, 100.0);
  p.erosion = wear::FinnieBitter(flow_GPa * 1e9, flow_GPa * 1e9, 0);
  p.tube_water_as_spray = !args.flag("--filled-bore", "the tube water fills the bore (Schiller-Naumann) instead of the conserving spray");
  p.grain_interference = !args.flag("--no-interference", "no grain-grain interference in the kerf's water sheet");
  if (args.flag("--cone", "the Yanaida cone with the parabolic profile instead of the divergent bore jet")) p.jet = cases::kerf_jet::yanaida_cone;
  p.kerf_wall_roughness_Ra_m = units::um(args.number("--wall-Ra-um", 5.0, "Ra of the kerf wall for the water sheet's friction", 0.0, 100.0));
  const double cell_um = args.number("--cell-um", 10.0, "height-field node spacing", 1.0, 100.0);
  const std::string out = args.text("--out", "out/kerf", "output folder");
  if (args.finish()) return 0;

  const cases::kerf_case_result r = cases::run_kerf_case(p, units::um(cell_um));
  io::csv_table prof({"y_mm", "depth_mm"});
  for (std::size_t j = 0; j < r.kerf.y_m.size(); ++j) prof.row({units::to_mm(r.kerf.y_m[j]), units::to_mm(r.kerf.depth_m[j])});
  prof.save(out + "/profile.csv");
  io::csv_table front({"behind_jet_mm", "depth_mm"});
  for (std::size_t j = 0; j < r.kerf.front_depth_m.size(); ++j)
    front.row({units::to_mm(r.kerf.behind_jet_m[j]), units::to_mm(r.kerf.front_depth_m[j])});
  front.save(out + "/front.csv");
  io::csv_table tube({"x_mm", "grain_speed_m_s", "water_speed_m_s"});
  for (std::size_t i = 0; i < r.tube.x_m.size(); ++i)
    tube.row({units::to_mm(r.tube.x_m[i]), r.tube.grain_speed_m_s[i], r.tube.water_speed_m_s[i]});
  tube.save(out + "/tube.csv");
  io::json_object s;
  s.set("pressure_MPa", units::to_MPa(p.pressure_Pa)).set("standoff_mm", units::to_mm(p.standoff_m));
  s.set("traverse_mm_min", units::to_mm_per_min(p.traverse_speed_m_s)).set("abrasive_kg_min", units::to_kg_per_min(p.abrasive_mass_flow_kg_s));
  s.set("water_speed_m_s", r.water_speed_m_s).set("water_mass_flow_kg_min", units::to_kg_per_min(r.water_mass_flow_kg_s));
  s.set("loading_ratio", r.tube.loading_ratio).set("exit_grain_speed_m_s", r.tube.exit_grain_speed_m_s);
  s.set("exit_water_speed_m_s", r.tube.exit_water_speed_m_s).set("jet_radius_mm", units::to_mm(r.jet_radius_m));
  s.set("impact_force_N", r.impact_force_N).set("erosion_flow_stress_Pa", p.erosion.flow_stress_Pa()).set("repeated_impacts", p.repeated_impacts);
  s.set("depth_mm", units::to_mm(r.kerf.max_depth_m)).set("top_width_mm", units::to_mm(r.kerf.top_width_m));
  s.set("jet_lag_deg", r.kerf.jet_lag_deg).set("kerf_water_decay_length_mm", units::to_mm(r.kerf_water_decay_length_m));
  s.save(out + "/summary.json");
  std::printf("water %.1f m/s, %.3f kg/min; grains leave the tube at %.1f m/s (water %.1f m/s); jet radius %.3f mm\n"
              "depth of cut %.3f mm, top width %.3f mm, jet lag %.1f deg -> %s/\n",
              r.water_speed_m_s, units::to_kg_per_min(r.water_mass_flow_kg_s), r.tube.exit_grain_speed_m_s, r.tube.exit_water_speed_m_s,
              units::to_mm(r.jet_radius_m), units::to_mm(r.kerf.max_depth_m), units::to_mm(r.kerf.top_width_m), r.kerf.jet_lag_deg, out.c_str());
  return 0;
} catch (const std::exception& e) {
  std::fprintf(stderr, "%s\n", e.what());
  return 2;
}
