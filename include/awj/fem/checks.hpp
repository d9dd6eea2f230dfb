// awj/fem/checks.hpp: the instability checks of the FEM solver, each an awj::instability_error
// naming the element (or node) and the limit.
//
// Where they are measured: a non-positive Jacobian, a non-finite acceleration and a transit limit
// that is not finite and positive in the element loop (element_loop.hpp), a user step above the
// transit limit in step(dt_s) (solver.hpp); the energy checks here.
// Hourglass: hourglass energy above hourglass_energy_limit of the peak internal energy, hourglass
//   kinetic energy above hourglass_kinetic_limit of it. The hourglass energy is the work of the
//   control's forces, so it is zero with the control off (kappa 0); the hourglass kinetic energy,
//   sum_e m_e / 16 sum_a |q_a|^2 / |gamma_a|^2 (on a parallelepiped the exact share of the
//   element's nodal kinetic energy in its four hourglass modes, between 0 and 1, 1/2 for
//   uncorrelated nodal velocities, 0 for any linear field), is measured with or without control:
//   its mean over the last hourglass_kinetic_window steps above hourglass_kinetic_limit of the
//   peak internal energy stops the run (quantity "hourglass kinetic energy / peak internal
//   energy"). The mean, not the value of the step, because the first steps of any contact load
//   one node, whose motion is half hourglass (1/2 above) for a few steps; free hourglass modes
//   keep their energy, which nothing resists (docs/stability.md gives the measured margins).
// Energy balance: every step
//   B = KE + IE + HG + (IE + HG of eroded elements) + (boundary dashpots, rigid walls) - W, W the
//   work of the external forces, sphere contact and prescribed velocities (trapezoidal in the
//   forces, so a free mass under a constant force balances exactly); energy created, B - B(0),
//   above energy_balance_limit x the largest energy put in or held so far (max of B(0) + W and of
//   the held energies plus the spheres' kinetic energy), stops the run
//   (quantity "energy balance"). A blow-up creates energy exponentially; a stable explicit run
//   only drifts (docs/stability.md).
// The energy checks start once the body holds or has been given more than the energy of a uniform
// volumetric strain of solver_options::energy_check_strain (below it the energies are round-off).
#pragma once

#include "solver.hpp"

namespace awj::fem {

/// The energy-balance check (header comment), at t^n with the energies of t^n.
template <class Model, class Eos, class Hourglass, class Damage>
void Solver<Model, Eos, Hourglass, Damage>::check_energy_balance() {
  const real held = ke_ + ie_sync_ + hg_sync_ + eroded_.internal_energy_J + eroded_hg_ + nrb_work_ + wall_loss_;
  const real b = held - w_in_;
  if (!eb_started_) {
    eb_started_ = true;
    eb_b0_ = b;
  }
  eb_err_ = b - eb_b0_;
  eb_w_ = w_in_;
  // scale: the largest energy put in or held so far (the spheres' kinetic energy counts: it is
  // what contact can put in), never the round-off of a body still at rest
  real sphere_ke = 0;
  for (const auto& sp : spheres_) sphere_ke += 0.5 * sp.mass_kg * sp.velocity_m_s.squaredNorm();
  eb_scale_ = std::max({eb_scale_, eb_b0_ + w_in_, held + sphere_ke + coupling_scale_J_});
  if (!std::isfinite(b) || (eb_scale_ > energy_floor_J_ && eb_err_ > opt_.energy_balance_limit * eb_scale_)) {
    index_t fast = 0;
    for (index_t i = 1; i < nn_; ++i)
      if (v_[i].squaredNorm() > v_[fast].squaredNorm()) fast = i;
    throw instability_error(steps_, t_, "mesh (fastest node " + std::to_string(fast) + ")", "energy balance",
                            eb_scale_ > 0 ? eb_err_ / eb_scale_ : eb_err_,
                            awj::detail::to_text(opt_.energy_balance_limit) + " of the largest energy put in or held, " +
                                awj::detail::to_text(eb_scale_) + " J");
  }
}

/// The hourglass checks (header comment), at t^n+1 with the energies of the element loop just
/// made: the peak energies, then the hourglass energy and the mean hourglass kinetic energy against
/// the peak internal energy.
template <class Model, class Eos, class Hourglass, class Damage>
void Solver<Model, Eos, Hourglass, Damage>::check_hourglass(real dt) {
  real sphere_ke = 0;
  for (const auto& sp : spheres_) sphere_ke += 0.5 * sp.mass_kg * sp.velocity_m_s.squaredNorm();
  peak_energy_ = std::max(peak_energy_, ke_ + ie_ + sphere_ke + coupling_scale_J_);
  // against the peak internal energy so far: in a vibration the internal energy passes through
  // zero twice a period while the hourglass energy stored or spent does not
  peak_ie_ = std::max(peak_ie_, ie_);
  const bool energetic = peak_energy_ > energy_floor_J_;
  if (energetic && peak_ie_ > opt_.hourglass_check_floor * peak_energy_ && hge_total_ > opt_.hourglass_energy_limit * peak_ie_) {
    index_t worst = 0;
    for (index_t e = 0; e < ne_; ++e)
      if (hge_[e] > hge_[worst]) worst = e;
    throw instability_error(steps_, t_, "element " + std::to_string(worst) + " (largest share)",
                            "hourglass energy / peak internal energy", hge_total_ / peak_ie_,
                            awj::detail::to_text(opt_.hourglass_energy_limit));
  }
  // the hourglass kinetic energy (header comment): mean over the last window of steps since the
  // check started (earlier steps count as zero), against the same peak internal energy
  if (dt > 0 && energetic && peak_ie_ > opt_.hourglass_check_floor * peak_energy_) {
    hgk_sum_ += hgk_ - hgk_win_[hgk_pos_];
    hgk_win_[hgk_pos_] = hgk_;
    hgk_pos_ = (hgk_pos_ + 1) % hourglass_kinetic_window;
    const real mean = std::max<real>(0.0, hgk_sum_) / hourglass_kinetic_window;
    if (mean > opt_.hourglass_kinetic_limit * peak_ie_) {
      index_t worst = 0;
      for (index_t e = 0; e < ne_; ++e)
        if (alive_[e] && hgk_e_[e] > hgk_e_[worst]) worst = e;
      throw instability_error(steps_, t_, "element " + std::to_string(worst) + " (largest share)",
                              "hourglass kinetic energy / peak internal energy", mean / peak_ie_,
                              awj::detail::to_text(opt_.hourglass_kinetic_limit) + " (mean over the last " +
                                  std::to_string(hourglass_kinetic_window) + " steps)");
    }
  }
}

}  // namespace awj::fem
