// bench/speed_accuracy_cases/fem.cpp: the FEM case of bench/speed_accuracy and the FEM rows of the
// stability map.
//   taylor_bar : 4340 steel at 208 m/s (cases::run_taylor_bar, the set-up of the test "fem: Taylor
//                bar 4340 ..."), quarter-bar meshes from 2 x 2 x 15 to the default 6 + 5 x 60;
//                relative errors of the final length ratio (measured 0.885) and of the foot
//                diameter (11.1 mm), charted as two cases (taylor_bar_length, taylor_bar_foot).
//   stability  : (1) an elastic steel bar (10 x 1 x 1 mm, 1 mm hexahedra) vibrating freely,
//                stepped at f x the element transit limit, f = 0.3-1.5, one element across or 2 x 2;
//                detail = energy drift.
//                (2) a rigid 20 m/s garnet sphere on an elastic steel block of 50 um hexahedra
//                (the test "fem: a rigid sphere bouncing ..."), sphere radius 0.1-0.8 mm, with
//                hourglass control off (viscous kappa 0), viscous (kappa 0.1) and stiffness
//                (kappa 0.05), at the default hourglass check (10 % of the peak internal energy).
//   kerf_fem   : the resolved FEM point of the kerf chart. A small C45 block (cases/plate_stream.hpp:
//                Johnson-Cook, Mie-Gruneisen, JC damage erodes elements at D = 1, non-reflecting
//                sides and bottom) under a stream of mesh-80 grains at the kerf case's impact speed,
//                normal to the surface, landing within a 0.12 mm patch (the bottom of the kerf under
//                the jet axis, where the height-field model's first impacts are normal). Measured:
//                eroded volume per grain. At normal incidence the kerf law (RepeatedImpacts<
//                FinnieBitter>) removes Bitter's m v^2 / (2 eps) per grain (Finnie's term is zero),
//                so the FEM gives eps_FEM = m v^2 / (2 Q_FEM); the height-field kerf is then cut
//                with eps_FEM in place of eps = p (the cutting term and the kerf water unchanged) and its depth is
//                compared with the study's (row "kerf"); row "kerf_fem_removal" is the FEM removal
//                per grain against the law's. Not a resolved kerf: a kerf pass is ~1e5 grains on the
//                centreline over a 15 mm deep, sloping front (docs/speed-accuracy.md gives the cost).
#include <awj/fem.hpp>
#include <awj/cases/plate_stream.hpp>
#include <awj/cases/taylor_bar.hpp>
#include <awj/cases/kerf_case.hpp>
#include <cmath>

#include "cases.hpp"

namespace sa {
namespace {
using namespace awj;
using namespace awj::fem;
using namespace awj::cases;


constexpr real E = 210e9, nu = 0.30, rho0 = 7850;

verdict bar_step(real f, index_t across) {
  return judge([&](verdict& v) {
    auto mesh = box_mesh(vec3::Zero(), vec3(10e-3, 1e-3, 1e-3), {10, across, across});
    Solver<LinearElastic, eos::LinearBulk, FlanaganBelytschkoViscous1981> s(std::move(mesh), LinearElastic(E, nu), eos::LinearBulk::from_E_nu(rho0, E, nu),
                                                                  FlanaganBelytschkoViscous1981(0.1));
    // first free-free axial mode: v_x = v0 cos(pi x / L)
    for (index_t i = 0; i < s.node_count(); ++i)
      s.set_velocity({i}, vec3(1.0 * std::cos(units::pi * s.positions()[i].x() / 10e-3), 0, 0));
    s.step(f * s.transit_limit_s());  // the energies are booked from the first step on
    ++v.steps;
    const real e0 = s.kinetic_energy_J() + s.internal_energy_J() + s.hourglass_energy_J();
    for (int k = 1; k < 2000; ++k, ++v.steps) s.step(f * s.transit_limit_s());
    const real e1 = s.kinetic_energy_J() + s.internal_energy_J() + s.hourglass_energy_J();
    v.detail = "energy (kinetic + internal + hourglass) drift " + fmt(e1 / e0 - 1) + " after 2000 steps";
  });
}

template <class H>
verdict sphere_on_block(real radius_m, H hg) {
  return judge([&](verdict& v) {
    auto mesh = box_mesh(vec3(-0.3e-3, -0.3e-3, -0.3e-3), vec3(0.6e-3, 0.6e-3, 0.3e-3), {12, 12, 6});
    Solver<LinearElastic, eos::LinearBulk, H> s(std::move(mesh), LinearElastic(E, nu), eos::LinearBulk::from_E_nu(rho0, E, nu), hg);
    rigid_sphere g;
    g.radius_m = radius_m;
    g.mass_kg = 4100 * 4.0 / 3.0 * units::pi * std::pow(g.radius_m, 3);
    g.position_m = vec3(0, 0, g.radius_m + 1e-6);
    g.velocity_m_s = vec3(0, 0, -20.0);
    s.add_sphere(g);
    for (int k = 0; k < 6000; ++k, ++v.steps) {
      s.step();
      if (!s.impacts().empty() && !s.impacts()[0].active) break;
    }
    v.detail = "rebound " + fmt(s.spheres()[0].velocity_m_s.z()) + " m/s; hourglass / internal energy " +
               fmt(s.internal_energy_J() > 0 ? s.hourglass_energy_J() / s.internal_energy_J() : 0.0);
  });
}
}  // namespace

void taylor_bar_rows(io::csv_table& t, bool quick) {
  struct mesh {
    index_t n_r, n_o, nz;
  };
  const std::vector<mesh> meshes = quick ? std::vector<mesh>{{2, 2, 15}, {3, 2, 24}, {4, 3, 40}}
                                         : std::vector<mesh>{{2, 2, 15}, {3, 2, 24}, {4, 3, 40}, {6, 5, 60}, {8, 6, 80}};
  for (const auto& m : meshes) {
    cases::taylor_bar_case c;
    c.n_r = m.n_r;
    c.n_o = m.n_o;
    c.nz = m.nz;
    taylor_bar_result r;
    const double wall = median_wall_s(1, [&] { r = run_taylor_bar(c); });
    const std::string res = std::to_string(r.elements) + " hex (" + std::to_string(m.n_r) + "+" + std::to_string(m.n_o) + " x " + std::to_string(m.nz) + ")";
    const auto work = std::to_string(static_cast<long long>(r.elements) * static_cast<long long>(r.steps));
    t.row_text({"taylor_bar_length", "FEM hex8 Johnson-Cook (quarter bar)", res, fmt(wall), work, fmt(std::abs(r.final_length_ratio / 0.885 - 1)),
                "relative error of L/L0 vs 0.885 (Johnson & Cook 1983)"});
    t.row_text({"taylor_bar_foot", "FEM hex8 Johnson-Cook (quarter bar)", res, fmt(wall), work, fmt(std::abs(r.foot_diameter_m / 11.1e-3 - 1)),
                "relative error of the foot diameter vs 11.1 mm"});
    note(("taylor_bar " + res).c_str(), wall);
  }
}

void fem_stability(io::csv_table& s, bool quick) {
  const std::vector<double> fs = quick ? std::vector<double>{0.5, 0.7, 0.9, 1.0, 1.01} : std::vector<double>{0.3, 0.5, 0.7, 0.8, 0.85, 0.9, 0.95, 1.0, 1.01, 1.5};
  for (index_t across : {1, 2})
    for (double f : fs) {
      const auto v = bar_step(f, across);
      s.row_text({"FEM", "elastic bar 10 x 1 x 1 mm free vibration (viscous hourglass 0.1)", "dt / element transit limit", fmt(f),
                  across == 1 ? "1 element across (1 mm hex)" : "2 x 2 elements across (0.5 mm)", v.verdict, v.quantity, v.detail,
                  std::to_string(v.steps)});
    }
  const std::vector<double> radii = quick ? std::vector<double>{0.1e-3, 0.4e-3} : std::vector<double>{0.1e-3, 0.2e-3, 0.4e-3, 0.8e-3};
  for (double R : radii) {
    auto row = [&](const char* variant, const verdict& v) {
      s.row_text({"FEM", "rigid sphere at 20 m/s on a block of 50 um hex", "sphere radius / element size", fmt(R / 50e-6), variant, v.verdict,
                  v.quantity, v.detail, std::to_string(v.steps)});
    };
    row("hourglass off (viscous kappa 0)", sphere_on_block(R, FlanaganBelytschkoViscous1981(0.0)));
    row("viscous hourglass kappa 0.1", sphere_on_block(R, FlanaganBelytschkoViscous1981(0.1)));
    row("stiffness hourglass kappa 0.05", sphere_on_block(R, FlanaganBelytschkoStiffness1981(0.05)));
  }
}

void kerf_fem_rows(io::csv_table& t, bool quick) {
  // the kerf chart's predicted point: 200 MPa, 0.12 kg/min, 80 mm/min, 3 mm (study: 15.198 mm)
  cases::kerf_process p;
  p.pressure_Pa = units::MPa(200);
  p.abrasive_mass_flow_kg_s = units::kg_per_min(0.12);
  const double study_depth_m = units::mm(15.198), kerf_cell_m = units::um(40);
  const cases::kerf_case_result base = cases::run_kerf_case(p, kerf_cell_m);
  const double v = base.tube.exit_grain_speed_m_s;
  struct res {
    double core_um;
    index_t nz, grains;
  };
  const std::vector<res> meshes = quick ? std::vector<res>{{20, 8, 4}} : std::vector<res>{{20, 8, 8}, {10, 12, 4}};
  for (const auto& m : meshes) {
    plate_stream_case c;
    c.width_m = 0.6e-3;
    c.thickness_m = 0.3e-3;
    c.footprint_diameter_m = 0.12e-3;
    c.core_width_m = 0.36e-3;  // footprint + a grain diameter: every contact in the uniform core
    c.core_element_m = m.core_um * 1e-6;
    c.n_outer = 4;
    c.nz = m.nz;
    c.grain_speed_m_s = v;
    const double R = 0.5 * c.grain_diameter_m, mg = c.grain_density_kg_m3 * 4.0 / 3.0 * units::pi * R * R * R;
    c.mass_flow_kg_s = mg / 1e-6;  // one grain per us: each contact (< 1 us) is over before the next grain
    c.end_time_s = static_cast<double>(m.grains) * 1e-6;
    c.hourglass_limit = 0.3;  // as the single-grain runs at 600 m/s (docs/validation/grain-impact.md); reported below
    plate_stream_result r;
    const double wall_fem = median_wall_s(1, [&] { r = run_plate_stream(c); });
    const double q_fem = r.grains_hit > 0 ? r.eroded_volume_m3 / static_cast<double>(r.grains_hit) : NAN;
    wear::impact normal;
    normal.mass_kg = mg;
    normal.speed_m_s = v;
    normal.angle_rad = units::pi / 2;
    const double q_law = p.erosion.volume_m3(normal);  // = mg v^2 / (2 eps)
    const std::string res_text = fmt(m.core_um) + " um core " + std::to_string(r.grains_hit) + " grains";  // no comma: a CSV field
    const std::string work = std::to_string(static_cast<long long>(r.elements) * static_cast<long long>(r.steps));
    t.row_text({"kerf_fem_removal", "FEM C45 block under a grain stream (eroded volume / grain)", res_text, fmt(wall_fem), work,
                fmt(std::abs(q_fem / q_law - 1)),
                "relative difference of the removal per grain vs the kerf law at normal incidence (" + fmt(v) + " m/s; FEM " + fmt(q_fem * 1e18) +
                    " um3; law " + fmt(q_law * 1e18) + " um3; " + r.status + ")"});
    std::fprintf(stderr, "[speed_accuracy] kerf_fem %s: %.1f s, %lld elements, %lld steps, removal %.4g um3/grain (law %.4g), status %s, peak hourglass %.3f\n",
                 res_text.c_str(), wall_fem, static_cast<long long>(r.elements), static_cast<long long>(r.steps), q_fem * 1e18, q_law * 1e18,
                 r.status.c_str(), r.peak_hourglass_to_internal);
    if (!(q_fem > 0)) continue;  // nothing eroded: no eps to put into the kerf model
    cases::kerf_process pf = p;
    pf.erosion = wear::FinnieBitter(p.erosion.flow_stress_Pa(), mg * v * v / (2 * q_fem));
    cases::kerf_case_result k;
    const double wall_kerf = median_wall_s(1, [&] { k = cases::run_kerf_case(pf, kerf_cell_m); });
    t.row_text({"kerf", "height field with eps from the FEM removal", res_text, fmt(wall_fem + wall_kerf), work,
                fmt(std::abs(k.kerf.max_depth_m - study_depth_m) / study_depth_m),
                "relative depth error vs study (200 MPa; 0.12 kg/min)"});
    std::fprintf(stderr, "[speed_accuracy] kerf with eps_FEM = %.4g Pa (eps = p = %.4g): depth %.3f mm (eps = p: %.3f mm; study 15.198)\n",
                 mg * v * v / (2 * q_fem), p.erosion.flow_stress_Pa(), k.kerf.max_depth_m * 1e3, base.kerf.max_depth_m * 1e3);
  }
}

}  // namespace sa
