// awj/cases/taylor_bar.hpp: the Taylor impact test (Taylor 1948; G. I. Taylor, "The use of flat-
// ended projectiles for determining dynamic yield stress I", Proc. R. Soc. A 194, 289-299): a
// round bar hits a rigid, frictionless wall end-on; the final length and the diameter of the
// mushroomed foot measure the dynamic flow stress. Run here as a quarter of the bar (symmetry
// planes x = 0 and y = 0, which the axisymmetric problem has exactly) with Johnson-Cook
// plasticity, adiabatic heating and a linear bulk response from E and Poisson.
#pragma once
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <memory>

#include "../core/units.hpp"
#include "../io/checkpoint.hpp"
#include "../io/interrupt.hpp"
#include "../io/progress.hpp"
#include "../fem/material.hpp"
#include "../fem/mesh.hpp"
#include "../fem/solver.hpp"

namespace awj::cases {

struct taylor_bar_case {
  real length_m = 25.4e-3, diameter_m = 7.62e-3, speed_m_s = 208.0, density_kg_m3 = 7830.0;
  fem::JohnsonCook1983::parameters jc{};  // defaults: 4340 of docs/reference-data.md
  // mesh of the quarter bar: n_r x n_r inner square, n_o radial outer layers, nz axial layers
  // graded toward the impact end by axial_grading (largest / smallest element length)
  index_t n_r = 6, n_o = 5, nz = 60;
  real axial_grading = 2.0;
  real max_time_s = 150e-6;        ///< stop here at the latest
  real rest_kinetic_fraction = 2e-3; ///< or once the kinetic energy fell below this fraction of the initial
  bool progress = false;           ///< a progress line on stderr (simulated time, rate, ETA to max_time_s)
  // checkpoint / restart (docs/reliability.md): the solver state goes to
  // <checkpoint_dir>/checkpoint-<step>.ckpt (whole, newest two kept); the loop keeps no other state
  std::filesystem::path checkpoint_dir{};///< folder of the checkpoints (empty: none, and no stop)
  std::int64_t checkpoint_every = 0;     ///< steps between checkpoints (0: only the final one of a stop)
  std::filesystem::path restart{};       ///< continue from this checkpoint (built from the same case)
  std::int64_t stop_after_steps = 0;     ///< stop after this step with a final checkpoint (0: run to the end)
};

struct taylor_bar_result {
  real final_length_ratio = 0, foot_diameter_m = 0, time_s = 0;
  index_t elements = 0, steps = 0;
  real min_element_length_m = 0;  ///< smallest axial element length (at the impact end)
  real max_plastic_strain = 0, max_temperature_K = 0;
  real hourglass_to_internal = 0;
  /// true: the run stopped early (SIGINT/SIGTERM after io::catch_interrupts(), or
  /// stop_after_steps) after writing last_checkpoint; the other fields describe the state reached
  bool stopped = false;
  std::filesystem::path last_checkpoint;
};

inline taylor_bar_result run_taylor_bar(const taylor_bar_case& c) {
  require_positive("length_m", c.length_m);
  require_positive("diameter_m", c.diameter_m);
  require_positive("speed_m_s", c.speed_m_s);
  require_positive("density_kg_m3", c.density_kg_m3);
  if (c.checkpoint_every < 0) throw invalid_argument("checkpoint_every", c.checkpoint_every, ">= 0 steps");
  if (c.stop_after_steps < 0) throw invalid_argument("stop_after_steps", c.stop_after_steps, ">= 0 steps");
  if ((c.checkpoint_every > 0 || c.stop_after_steps > 0) && c.checkpoint_dir.empty())
    throw invalid_argument("checkpoint_dir", "(empty)", "a folder, needed by checkpoint_every and stop_after_steps");
  const real R = 0.5 * c.diameter_m;
  auto mesh = fem::quarter_cylinder_mesh(R, c.length_m, c.n_r, c.n_o, c.nz, 0.0, fem::grading{c.axial_grading, fem::grading::end::min});
  const auto zs = fem::graded_coordinates(c.length_m, c.nz, fem::grading{c.axial_grading, fem::grading::end::min});
  fem::JohnsonCook1983 jc(c.jc);
  fem::Solver<fem::JohnsonCook1983, eos::LinearBulk> s(std::move(mesh), jc, eos::LinearBulk::from_E_nu(c.density_kg_m3, c.jc.E_Pa, c.jc.poisson));
  s.symmetry_plane(0, 0.0, 1e-9 * R);
  s.symmetry_plane(1, 0.0, 1e-9 * R);
  s.rigid_wall(2, 0.0, +1);
  s.set_velocity(vec3(0, 0, -c.speed_m_s));
  real ke0 = 0;
  for (index_t i = 0; i < s.node_count(); ++i) ke0 += 0.5 * s.nodal_masses()[i] * c.speed_m_s * c.speed_m_s;
  if (!c.restart.empty()) {
    const io::checkpoint_reader cr(c.restart);
    if (cr.text("taylor_bar.kind") != "awj::fem::taylor_bar") throw io_error(cr.origin(), "checkpoint is not of a Taylor bar run");
    s.load(cr, "fem");  // refuses another mesh; everything the loop reads is solver state
  }
  taylor_bar_result r;
  std::unique_ptr<io::checkpoint_rotation> rotation;
  if (!c.checkpoint_dir.empty()) rotation = std::make_unique<io::checkpoint_rotation>(c.checkpoint_dir);
  auto checkpoint = [&] {
    io::checkpoint_writer w;
    w.text("taylor_bar.kind", "awj::fem::taylor_bar");
    s.save(w, "fem");
    r.last_checkpoint = rotation->write(w, s.steps());
  };
  io::progress prog(c.max_time_s, c.progress);
  while (s.time_s() < c.max_time_s) {
    const real dt = s.step();
    if (c.progress) prog.update(s.time_s(), s.steps(), dt, "kinetic energy " + std::to_string(s.kinetic_energy_J() / ke0) + " of the initial");
    if (s.time_s() > 10e-6 && s.kinetic_energy_J() < c.rest_kinetic_fraction * ke0) break;
    if (!rotation) continue;
    const bool stop = io::interrupt_requested() != 0 || (c.stop_after_steps > 0 && s.steps() >= c.stop_after_steps);
    if (stop || (c.checkpoint_every > 0 && s.steps() % c.checkpoint_every == 0)) checkpoint();
    if (stop) {
      r.stopped = true;
      break;
    }
  }
  real zmax = 0, rfoot = 0;
  for (index_t i = 0; i < s.node_count(); ++i) {
    const vec3& x = s.positions()[i];
    zmax = std::max(zmax, x.z());
    if (s.reference_positions()[i].z() < 1e-9 * c.length_m) rfoot = std::max(rfoot, std::hypot(x.x(), x.y()));
  }
  r.final_length_ratio = zmax / c.length_m;
  r.foot_diameter_m = 2 * rfoot;
  r.time_s = s.time_s();
  r.elements = s.element_count();
  r.steps = s.steps();
  r.min_element_length_m = zs[1] - zs[0];
  for (index_t e = 0; e < s.element_count(); ++e) {
    r.max_plastic_strain = std::max(r.max_plastic_strain, s.plastic_strain(e));
    r.max_temperature_K = std::max(r.max_temperature_K, s.temperature_K(e));
  }
  r.hourglass_to_internal = s.internal_energy_J() > 0 ? s.hourglass_energy_J() / s.internal_energy_J() : 0;
  return r;
}

}  // namespace awj::cases
