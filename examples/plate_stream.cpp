// examples/plate_stream: the study's workpiece (C45 plate 10 x 10 x 2 mm, Johnson-Cook + Mie-
// Gruneisen, non-reflecting sides and bottom) under a stream of mesh-80 garnet grains at the
// abrasive mass flow of the study, through the jet footprint (cases/plate_stream.hpp); optionally
// the water jet's pressure as well (--water-speed-m-s). Reports the resultant force on the plate
// and the peak von Mises stress, for comparison with the study's ~50 N and 170 MPa.
//   plate_stream --grain-speed-m-s 600 --mass-flow-kg-min 0.18 --end-us 40 --out out/plate_stream
//   plate_stream --water-speed-m-s 600 --out out/plate_stream_water
// writes DIR/force.csv (time, resultant and grain force, peak element von Mises, grains in
// contact; one row per step) and DIR/summary.json.
#include <awj/awj.hpp>
#include <awj/io/cli.hpp>
#include <awj/io/json.hpp>
#include <awj/fem.hpp>
#include <awj/cases/plate_stream.hpp>
#include <cstdio>
#include <exception>
#include <string>

int main(int argc, char** argv) try {
  using namespace awj;
  io::cli args(argc, argv, "plate_stream: the study's C45 plate under a stream of garnet grains (explicit FEM)");
  cases::plate_stream_case c;
  c.width_m = units::mm(args.number("--width-mm", 10.0, "plate width and length", 0.2, 100.0));
  c.thickness_m = units::mm(args.number("--thickness-mm", 2.0, "plate thickness", 0.05, 50.0));
  c.footprint_diameter_m = units::mm(args.number("--footprint-mm", 1.02, "jet footprint diameter (grains arrive inside it)", 0.01, 50.0));
  c.core_width_m = units::mm(args.number("--core-mm", 1.12, "width of the uniform fine zone (>= footprint)", 0.01, 100.0));
  c.core_element_m = units::um(args.number("--core-element-um", 40.0, "element size in the fine zone and top layer", 1.0, 1000.0));
  c.n_outer = args.integer("--n-outer", 6, "graded elements each side of the fine zone", 0, 200);
  c.nz = args.integer("--nz", 10, "layers through the thickness", 1, 400);
  c.grain_diameter_m = units::um(args.number("--grain-diameter-um", 180.0, "grain diameter (mesh 80)", 10.0, 2000.0));
  c.grain_density_kg_m3 = args.number("--grain-density-kg-m3", 4100.0, "grain density", 100.0, 20000.0);
  c.grain_speed_m_s = args.number("--grain-speed-m-s", 600.0, "grain speed, normal to the plate", 1.0, 2000.0);
  c.mass_flow_kg_s = args.number("--mass-flow-kg-min", 0.18, "abrasive mass flow", 1e-4, 100.0) / 60.0;
  c.end_time_s = units::us(args.number("--end-us", 40.0, "simulated time", 0.01, 1e4));
  c.water_speed_m_s = args.number("--water-speed-m-s", 0.0, "water jet speed for the pressure load (0: grains only)", 0.0, 2000.0);
  c.water_diameter_m = units::mm(args.number("--water-diameter-mm", 0.33, "water jet diameter at the plate", 0.01, 20.0));
  c.hourglass_limit = args.number("--hourglass-limit", 0.3, "hourglass / peak internal energy that stops the run", 0.01, 10.0);
  c.seed = static_cast<std::uint64_t>(args.integer("--seed", 1, "seed of the grain positions", 0, 1000000000));
  const std::string out = args.text("--out", "out/plate_stream", "output folder");
  if (args.finish()) return 0;

  const auto r = cases::run_plate_stream(c);
  io::csv_table t({"time_us", "force_N", "grain_force_N", "max_von_mises_MPa", "grains_in_contact"});
  for (const auto& h : r.history)
    t.row({units::to_us(h.time_s), h.force_z_N, h.grain_force_z_N, h.max_von_mises_Pa * 1e-6, static_cast<double>(h.grains_in_contact)});
  t.save(out + "/force.csv");
  io::json_object j;
  j.set("elements", r.elements).set("steps", r.steps).set("end_time_us", units::to_us(r.end_time_s));
  j.set("smallest_element_um", units::to_um(r.smallest_element_m));
  j.set("grain_speed_m_s", c.grain_speed_m_s).set("mass_flow_kg_min", c.mass_flow_kg_s * 60.0);
  j.set("grain_mass_kg", r.grain_mass_kg).set("release_interval_us", units::to_us(r.release_interval_s));
  j.set("grains_released", r.grains_released).set("grains_completed", r.grains_completed).set("impacts", r.grains_hit);
  j.set("mean_grain_force_N", r.mean_grain_force_N).set("momentum_flux_mdot_v_N", r.momentum_flux_N);
  j.set("e_eff", r.e_eff).set("predicted_mdot_1_plus_e_v_N", r.predicted_mean_grain_force_N);
  j.set("water_force_N", r.water_force_N);
  j.set("mean_force_N", r.mean_force_N).set("min_force_N", r.min_force_N).set("peak_force_N", r.peak_force_N);
  j.set("peak_von_mises_MPa", r.peak_von_mises_Pa * 1e-6);
  j.set("peak_von_mises_study_cells_MPa", r.peak_von_mises_study_cells_Pa * 1e-6).set("study_cell_um", units::to_um(c.study_cell_m));
  j.set("max_plastic_strain", r.max_plastic_strain).set("hourglass_to_internal_energy", r.hourglass_to_internal);
  j.set("peak_hourglass_to_internal_energy", r.peak_hourglass_to_internal).set("hourglass_limit", c.hourglass_limit);
  j.set("eroded_volume_um3", r.eroded_volume_m3 * 1e18).set("crater_volume_um3", r.crater_volume_m3 * 1e18);
  j.set("crater_depth_um", units::to_um(r.crater_depth_m));
  j.set("study_peak_von_mises_MPa", 170.0).set("study_force_N", "about 50 (15-86)");
  j.set("status", r.status);
  j.save(out + "/summary.json");
  std::printf("plate_stream: %lld elements, %lld steps, %.1f us, %lld grains (%lld done, e_eff %.3f)\n"
              "  grain force: mean %.3f N, mdot (1 + e) v = %.3f N, mdot v = %.3f N; water %.2f N\n"
              "  resultant: mean %.2f N, min %.2f N, peak %.2f N\n"
              "  peak von Mises: %.0f MPa (elements), %.0f MPa (%.0f um cells as in the study); study: 170 MPa, ~50 N\n"
              "  hourglass / internal energy: %.3f at the end, peak %.3f\n"
              "  [%s] -> %s/summary.json\n",
              static_cast<long long>(r.elements), static_cast<long long>(r.steps), units::to_us(r.end_time_s),
              static_cast<long long>(r.grains_released), static_cast<long long>(r.grains_completed), r.e_eff, r.mean_grain_force_N,
              r.predicted_mean_grain_force_N, r.momentum_flux_N, r.water_force_N, r.mean_force_N, r.min_force_N, r.peak_force_N,
              r.peak_von_mises_Pa * 1e-6, r.peak_von_mises_study_cells_Pa * 1e-6, units::to_um(c.study_cell_m), r.hourglass_to_internal,
              r.peak_hourglass_to_internal, r.status.c_str(),
              out.c_str());
  return r.status == "ok" ? 0 : 1;
} catch (const std::exception& e) {
  std::fprintf(stderr, "%s\n", e.what());
  return 2;
}
