// bench/speed_accuracy_cases/sph.cpp: the SPH cases of bench/speed_accuracy.
//   dam_break  : Martin & Moyce (1952), column a x 2a (a = 57.15 mm) in a 5a channel, the scene of
//                examples/dam_break.cpp (cases::dam_break_run) and of the test "sph: 2D dam break front follows Martin &
//                Moyce (1952)" (Tait at c0 = 20 sqrt(2 g a), Wendland C2, Fourtakas delta = 0.1,
//                alpha = 0.02). Error: RMS over the measured points the 5a channel reaches
//                (T = 0.832, 1.997, 3.345) of Z - Z_measured, Z = front / a. 2D at several dx
//                and 3D (periodic slice 8 dx deep) at the coarsest ones.
//   poiseuille : Morris, Fox & Zhu (1997) start-up flow, d = 1 mm, nu = 1e-6, f = 2e-4, t = 0.25 s;
//                relative L2 velocity error against the analytic series (the set-up of the test
//                "sph: Poiseuille flow (Morris 1997) ...").
#include <awj/cases/dam_break.hpp>
#include <awj/sph.hpp>
#include <cmath>

#include "cases.hpp"

namespace sa {
namespace {
using namespace awj;
using namespace awj::sph;

struct dam_result {
  double rms_dZ = 0;
  long long particle_steps = 0;
  std::size_t particles = 0;
};

template <int Dim>
dam_result dam_break(int per_a) {
  cases::dam_break_run<Dim> scene(per_a);  // the scene of examples/dam_break
  auto& sim = scene.solver();
  const real t_scale = scene.time_scale_per_s();
  auto Z = [&] { return scene.front_m() / scene.a_m; };
  // docs/reference-data.md (Martin & Moyce 1952 via PySPH's db_exp_data.py); the later points lie
  // beyond the 5a channel
  const double T_meas[] = {0.832, 1.997, 3.345}, Z_meas[] = {1.217, 2.292, 4.134};
  dam_result r;
  double s2 = 0;
  for (int k = 0; k < 3; ++k) {
    // land on the measured time: the last step is shortened
    while (sim.time_s() * t_scale < T_meas[k] * (1 - 1e-12)) {
      const real dt = std::min(sim.stable_dt(), T_meas[k] / t_scale - sim.time_s());
      sim.step(dt);
      r.particle_steps += static_cast<long long>(sim.size());
    }
    s2 += (Z() - Z_meas[k]) * (Z() - Z_meas[k]);
  }
  r.rms_dZ = std::sqrt(s2 / 3);
  r.particles = sim.size();
  return r;
}

// Poiseuille start-up flow (Morris, Fox & Zhu 1997): the analytic series of docs/reference-data.md
real poiseuille_exact(real y, real t, real d, real f, real nu) {
  real u = f / (2 * nu) * y * (d - y);
  for (int n = 0; n < 200; ++n) {
    const real k = 2 * n + 1;
    u -= 4 * f * d * d / (nu * units::pi * units::pi * units::pi * k * k * k) * std::sin(units::pi * y * k / d) *
         std::exp(-k * k * units::pi * units::pi * nu * t / (d * d));
  }
  return u;
}

struct pois_result {
  double l2 = 0;
  long long particle_steps = 0;
};

pois_result poiseuille(int n, real t_end) {
  const real d = 1e-3, nu = 1e-6, f = 2e-4;
  solver_options<2> s;
  s.dx_m = d / n;
  s.h_m = 1.5 * s.dx_m;
  s.gravity_m_s2 = vec2(f, 0);
  s.alpha = 0;
  s.kinematic_viscosity_m2_s = nu;
  s.periodic_axis = 0;
  s.periodic_lo_m = 0;
  s.periodic_hi_m = 8 * s.dx_m;
  // c0 = 1 cm/s (Mach 2.5e-3, Morris' small sound speed for Stokes flow): the viscous limit sets the step
  Solver<2, WendlandC2<2>, eos::Tait, MolteniColagrossi2009> sim({}, eos::Tait(1000, 0.01), MolteniColagrossi2009(0.1), s);
  sim.add_fluid_box(vec2(0, 0), vec2(s.periodic_hi_m, d));
  sim.add_container(ContainerBox<2>{vec2(0, 0), vec2(s.periodic_hi_m, d), {true, true, false, false}});
  pois_result r;
  while (sim.time_s() < t_end) {
    sim.step(std::min(sim.stable_dt(), t_end - sim.time_s()));
    r.particle_steps += static_cast<long long>(sim.size());
  }
  const auto x = sim.positions();
  const auto v = sim.velocities();
  const auto kd = sim.kinds();
  real e2 = 0, u2 = 0;
  for (std::size_t i = 0; i < sim.size(); ++i) {
    if (kd[i] != static_cast<std::uint8_t>(kind::fluid)) continue;
    const real ue = poiseuille_exact(x[i][1], sim.time_s(), d, f, nu);
    e2 += (v[i][0] - ue) * (v[i][0] - ue);
    u2 += ue * ue;
  }
  r.l2 = std::sqrt(e2 / u2);
  return r;
}
}  // namespace

void dam_break_case(io::csv_table& t, bool quick) {
  const char* metric = "RMS of Z - Z_measured at T = 0.83 2.0 3.35 (Z = front / a)";
  const std::vector<int> res2 = quick ? std::vector<int>{6, 8, 10} : std::vector<int>{6, 8, 12, 16};
  for (int n : res2) {
    dam_result r;
    const double wall = median_wall_s(1, [&] { r = dam_break<2>(n); });
    t.row_text({"dam_break", "SPH 2D (WCSPH Wendland C2 Fourtakas)", "a/" + std::to_string(n), fmt(wall), std::to_string(r.particle_steps),
                fmt(r.rms_dZ), metric});
    note(("dam_break 2D a/" + std::to_string(n)).c_str(), wall);
  }
  const std::vector<int> res3 = quick ? std::vector<int>{6} : std::vector<int>{6, 8};
  for (int n : res3) {
    dam_result r;
    const double wall = median_wall_s(1, [&] { r = dam_break<3>(n); });
    t.row_text({"dam_break", "SPH 3D slice (periodic 8 dx)", "a/" + std::to_string(n), fmt(wall), std::to_string(r.particle_steps),
                fmt(r.rms_dZ), metric});
    note(("dam_break 3D a/" + std::to_string(n)).c_str(), wall);
  }
}

void poiseuille_case(io::csv_table& t, bool quick) {
  const std::vector<int> res = quick ? std::vector<int>{10, 20, 40} : std::vector<int>{10, 20, 40, 60};
  for (int n : res) {
    pois_result r;
    const double wall = median_wall_s(n <= 20 ? 3 : 1, [&] { r = poiseuille(n, 0.25); });
    t.row_text({"poiseuille", "SPH 2D (Morris viscosity Wendland C2)", "d/" + std::to_string(n), fmt(wall), std::to_string(r.particle_steps),
                fmt(r.l2), "relative L2 velocity error vs the series at t = 0.25 s"});
    note(("poiseuille d/" + std::to_string(n)).c_str(), wall);
  }
}

}  // namespace sa
