// awj/cases/dam_break.hpp: the Martin & Moyce (1952) collapse of a water column (J. C. Martin and
// W. J. Moyce, "An experimental study of the collapse of liquid columns on a rigid horizontal
// plane", Phil. Trans. R. Soc. A 244, 312-324), a = 57.15 mm wide and 2a high, into a dry
// channel 5a long and 2.5a high, open at the top; in 3D a slice of the channel 8 particle spacings
// deep, periodic across its width.
//
// SPH with Wendland C2 (h = 1.5 dx), Tait water, Fourtakas delta-SPH (0.1) and artificial viscosity
// alpha 0.02, Adami walls. The sound speed is 20 sqrt(2 g a) (Mach about 0.1: the
// weakly-compressible practice for a Froude-scaled flow; docs/sph.md). Time and front scale as
// T = t sqrt(2 g / a) and Z = front / a.
//
//   cases::dam_break_run<2> run(20);                   // 20 particles across a
//   while (run.solver().time_s() * run.time_scale_per_s() < 3.5) run.solver().step();
//   real Z = run.front_m() / cases::dam_break_run<2>::a_m;
#pragma once
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstddef>

#include "../core/errors.hpp"
#include "../core/types.hpp"
#include "../eos/tait.hpp"
#include "../sph/solver.hpp"

namespace awj::cases {

template <int Dim>
class dam_break_run {
 public:
  using solver_type = sph::Solver<Dim, sph::WendlandC2<Dim>, eos::Tait, sph::Fourtakas2019<Dim>>;
  static constexpr real a_m = 0.05715;  ///< column width
  static constexpr real g_m_s2 = 9.81;
  static constexpr real rho0_kg_m3 = 1000;

  /// The scene with `per_a` particles across the column's width a (8 to 200).
  explicit dam_break_run(int per_a)
      : opt_(options(per_a)), sim_({}, eos::Tait(rho0_kg_m3, c0_m_s()), sph::Fourtakas2019<Dim>(0.1, rho0_kg_m3, c0_m_s(), gravity()), opt_) {
    const real tank_length = 5 * a_m, tank_height = 2.5 * a_m, depth = depth_m(per_a);
    vec<Dim> lo = vec<Dim>::Zero(), col = vec<Dim>::Zero(), tank = vec<Dim>::Zero();
    col[0] = a_m;
    col[Dim - 1] = 2 * a_m;
    tank[0] = tank_length;
    tank[Dim - 1] = tank_height;
    if constexpr (Dim == 3) col[1] = depth, tank[1] = depth;
    sim_.add_fluid_box(lo, col, true);
    sph::ContainerBox<Dim> box{lo, tank, {}};
    box.open[2 * (Dim - 1) + 1] = true;                         // open top
    if constexpr (Dim == 3) box.open[2] = box.open[3] = true;  // periodic across
    sim_.add_container(box);
  }

  solver_type& solver() { return sim_; }
  const solver_type& solver() const { return sim_; }
  const sph::solver_options<Dim>& options() const { return opt_; }
  /// The sound speed, 20 sqrt(2 g a), m/s.
  static real c0_m_s() { return 20 * std::sqrt(2 * g_m_s2 * a_m); }
  /// sqrt(2 g / a), 1/s: T = t times this.
  static real time_scale_per_s() { return std::sqrt(2 * g_m_s2 / a_m); }
  /// The surge front: the largest x of a fluid particle plus half a spacing, m.
  real front_m() const {
    real xf = 0;
    const auto x = sim_.positions();
    const auto kd = sim_.kinds();
    for (std::size_t i = 0; i < sim_.size(); ++i)
      if (kd[i] == static_cast<std::uint8_t>(sph::kind::fluid)) xf = std::max(xf, x[i][0] + 0.5 * opt_.dx_m);
    return xf;
  }

 private:
  static real depth_m(int per_a) { return 8.0 * a_m / per_a; }  // 3D: periodic slice 8 dx deep
  static vec<Dim> gravity() {
    vec<Dim> gv = vec<Dim>::Zero();
    gv[Dim - 1] = -g_m_s2;
    return gv;
  }
  static sph::solver_options<Dim> options(int per_a) {
    if (per_a < 8 || per_a > 200) throw invalid_argument("dam break particles per a", per_a, "[8, 200]");
    sph::solver_options<Dim> s;
    s.dx_m = a_m / per_a;
    s.h_m = 1.5 * s.dx_m;
    s.gravity_m_s2 = gravity();
    s.alpha = 0.02;
    if constexpr (Dim == 3) {
      s.periodic_axis = 1;
      s.periodic_lo_m = 0;
      s.periodic_hi_m = depth_m(per_a);
    }
    return s;
  }
  sph::solver_options<Dim> opt_;
  solver_type sim_;
};

}  // namespace awj::cases
