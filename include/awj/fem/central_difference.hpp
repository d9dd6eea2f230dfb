// awj/fem/central_difference.hpp: Solver::advance, one step of the explicit central-difference
// method (Belytschko, Liu & Moran, "Nonlinear finite elements for continua and structures"
// (2000), box 6.1):
//   v^{n+1/2} = v^{n-1/2} + (dt^{n-1/2} + dt^{n+1/2}) / 2 a^n,  x^{n+1} = x^n + dt v^{n+1/2},
//   a^{n+1} = M^-1 (f_ext - f_int)(x^{n+1}, v^{n+1/2}), M lumped (each element's mass / 8 to its nodes).
// The kick adds the coupling forces of t^n, applies the constraints and the Lysmer-Kuhlemeyer
// dashpots (implicit, trapezoidal in v), then the energy balance of t^n is checked (checks.hpp),
// the rigid walls stop the nodes that would cross them, the spheres and the nodes move, and the
// forces of t^{n+1} are evaluated (element_loop.hpp). The work of the external, contact and
// coupling forces is booked by the trapezoidal rule over the step; the kinetic energy of t^n
// is computed from the mean of the two half-step velocities.
#pragma once

#include "solver.hpp"

namespace awj::fem {

template <class Model, class Eos, class Hourglass, class Damage>
real Solver<Model, Eos, Hourglass, Damage>::advance(real dt) {
  const real h = 0.5 * (dt_prev_ + dt);
  // coupling forces of t^n: the second half of the trapezoidal work of the step that ended at
  // t^n (with v^(n-1/2)), then they join the acceleration of t^n for the kick
  for (index_t i : fc_last_nodes_) {
    fc_last_[i].setZero();
    fc_last_mark_[i] = 0;
  }
  fc_last_nodes_.clear();
  if (!fc_nodes_.empty()) {
    real w = 0;
    for (index_t i : fc_nodes_) {
      w += fc_[i].dot(v_[i]);
      a_[i] += fc_[i] / mass_[i];
    }
    w_in_ += 0.5 * dt_prev_ * w;
  }
  for (std::size_t k = 0; k < nrb_nodes_.size(); ++k) nrb_vold_[k] = v_[nrb_nodes_[k].node];
  real ke = 0, wcon = 0;
#pragma omp parallel for reduction(+ : ke, wcon) if (nn_ > 4096)
  for (index_t i = 0; i < nn_; ++i) {
    const vec3 vold = v_[i];
    v_[i] += h * a_[i];
    if (mask_[i] | pmask_[i]) {
      const vec3 vfree = v_[i];
      apply_constraints(i);
      // work of the constraint's impulse J at t^n, trapezoidal like a force: J . (v^n-1/2 +
      // v^n+1/2) / 2 (zero on fixed and symmetry components)
      wcon += mass_[i] * (v_[i] - vfree).dot(0.5 * (vold + v_[i]));
    }
    // kinetic energy at t^n from the mean of the half-step velocities, in step with the
    // internal energy of t^n (a half-step kinetic energy is off by O(omega dt))
    ke += 0.125 * mass_[i] * (vold + v_[i]).squaredNorm();
  }
  w_in_ += wcon;
  // Lysmer-Kuhlemeyer dashpots, implicit (trapezoidal in v, unconditionally stable):
  // (m + h C / 2) v_new = (m - h C / 2) v_old + h m a, a without the dashpot force
  for (std::size_t k = 0; k < nrb_nodes_.size(); ++k) {
    const auto& b = nrb_nodes_[k];
    const index_t i = b.node;
    const vec3 vold = nrb_vold_[k];
    const mat3 M = mass_[i] * mat3::Identity();
    const vec3 vnew = (M + 0.5 * h * b.C).ldlt().solve((M - 0.5 * h * b.C) * vold + h * mass_[i] * a_[i]);
    ke -= 0.125 * mass_[i] * ((vold + v_[i]).squaredNorm() - (vold + vnew).squaredNorm());
    v_[i] = vnew;
    apply_constraints(i);
    const vec3 vm = 0.5 * (vold + v_[i]);
    nrb_work_ += vm.dot(b.C * vm) * h;
  }
  ke_ = ke;
  ie_sync_ = ie_;
  hg_sync_ = hge_total_;
  check_energy_balance();
  for (auto& w : walls_) {
    real impulse = 0;
    for (index_t i = 0; i < nn_; ++i) {
      const real xn = x_[i][w.axis] + dt * v_[i][w.axis];
      if (w.side * (xn - w.coord) < 0) {
        const real vn = (w.coord - x_[i][w.axis]) / dt;
        const real J = mass_[i] * (vn - v_[i][w.axis]);
        impulse += J;
        // the wall's work, trapezoidal like a force at t^n: -J (v^n-1/2 + v^n+1/2) / 2 is
        // dissipated (v^n-1/2 from the kick just made; a node pushed against the wall from rest
        // loses nothing, a node stopped from v loses m v^2 / 2)
        const real vprev = v_[i][w.axis] - h * a_[i][w.axis];
        wall_loss_ -= 0.5 * J * (vprev + vn);
        v_[i][w.axis] = vn;
      }
    }
    w.force_N = -impulse / dt;
  }
  // first half of the trapezoidal work of the forces of t^n over t^n .. t^n + dt
  real wf = 0;
#pragma omp parallel for reduction(+ : wf) if (nn_ > 4096)
  for (index_t i = 0; i < nn_; ++i) wf += fext_used_[i].dot(v_[i]);
  for (const auto& [i, fx] : extra_) wf += fx.dot(v_[i]);
  for (index_t i : fc_nodes_) {
    wf += fc_[i].dot(v_[i]);
    fc_last_[i] = fc_[i];
    fc_last_mark_[i] = 1;
    fc_[i].setZero();
    fc_mark_[i] = 0;
  }
  fc_last_nodes_.swap(fc_nodes_);
  fc_nodes_.clear();
  w_in_ += 0.5 * dt * wf;
  for (auto& s : spheres_) {
    s.velocity_m_s += h * s.force_N / s.mass_kg;
    s.position_m += dt * s.velocity_m_s;
  }
#pragma omp parallel for if (nn_ > 4096)
  for (index_t i = 0; i < nn_; ++i) x_[i] += dt * v_[i];
  t_ += dt;
  ++steps_;
  compute_forces(dt);
  dt_prev_ = dt;
  return dt;
}

}  // namespace awj::fem
