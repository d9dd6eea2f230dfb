// awj/fem/erosion.hpp: Solver::erode_failed, element erosion. Damage comes from the DamageModel;
// an element at D >= 1 (or above the optional erosion plastic strain) is marked failed by the
// element loop (element_loop.hpp) and deleted here; its volume, mass, kinetic and internal
// energy are booked in eroded(). Nodes keep their lumped mass (total mass and momentum stay
// exact); a node left with no live element flies free and is excluded from contact.
#pragma once

#include "solver.hpp"

namespace awj::fem {

/// Deletes the failed elements; returns the internal and hourglass energy they took out of the
/// live sums.
template <class Model, class Eos, class Hourglass, class Damage>
std::pair<real, real> Solver<Model, Eos, Hourglass, Damage>::erode_failed() {
  real ie_gone = 0, hg_gone = 0;
  for (index_t e = 0; e < ne_; ++e) {
    if (!failed_[e] || !alive_[e]) continue;
    alive_[e] = 0;
    failed_[e] = 0;
    ++eroded_.elements;
    eroded_.volume_m3 += V0_[e];
    eroded_.mass_kg += me_[e];
    eroded_.internal_energy_J += Eint_[e];
    eroded_hg_ += hge_[e];
    ie_gone += Eint_[e];
    hg_gone += hge_[e];
    for (index_t id : conn(e)) {
      eroded_.kinetic_energy_J += 0.5 * (me_[e] / 8.0) * v_[id].squaredNorm();
      --live_count_[id];
    }
    s_[e].setZero();
    p_[e] = q_[e] = 0;
    surface_dirty_ = true;
  }
  return {ie_gone, hg_gone};
}

}  // namespace awj::fem
