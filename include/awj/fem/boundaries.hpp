// awj/fem/boundaries.hpp: the boundary conditions of the FEM solver: fixed and symmetry
// constraints (velocity components held at zero), prescribed velocities, rigid planar walls
// (frictionless, kinematic) and Lysmer & Kuhlemeyer (1969) viscous non-reflecting faces
//   t = -rho c_p (v.n) n - rho c_s (v - (v.n) n).
// This file sets them up and applies the constraints to a node; the step (central_difference.hpp)
// applies them: the constraints after the kick, the dashpots implicitly (trapezoidal in v), the
// walls before the drift, each with its work booked for the energy balance.
#pragma once

#include "solver.hpp"

namespace awj::fem {

template <class Model, class Eos, class Hourglass, class Damage>
void Solver<Model, Eos, Hourglass, Damage>::fix(const std::vector<index_t>& nodes, unsigned mask) {
  for (index_t i : nodes) mask_[check_node(i)] |= static_cast<unsigned char>(mask & dof_all);
}

template <class Model, class Eos, class Hourglass, class Damage>
void Solver<Model, Eos, Hourglass, Damage>::symmetry_plane(int axis, real coordinate_m, real tolerance_m) {
  if (axis < 0 || axis > 2) throw invalid_argument("symmetry axis", axis, "0, 1 or 2");
  fix(nodes_where([&](const vec3& p) { return std::abs(p[axis] - coordinate_m) <= tolerance_m; }), 1u << axis);
}

template <class Model, class Eos, class Hourglass, class Damage>
void Solver<Model, Eos, Hourglass, Damage>::prescribe_velocity(const std::vector<index_t>& nodes, unsigned mask, const vec3& v_m_s) {
  for (index_t i : nodes) {
    pmask_[check_node(i)] = static_cast<unsigned char>(mask & dof_all);
    pv_[i] = v_m_s;
  }
}

template <class Model, class Eos, class Hourglass, class Damage>
void Solver<Model, Eos, Hourglass, Damage>::rigid_wall(int axis, real coordinate_m, int side) {
  if (axis < 0 || axis > 2) throw invalid_argument("wall axis", axis, "0, 1 or 2");
  if (side != 1 && side != -1) throw invalid_argument("wall side", side, "+1 or -1");
  walls_.push_back({axis, coordinate_m, side, 0.0});
}

template <class Model, class Eos, class Hourglass, class Damage>
template <class Pred>
index_t Solver<Model, Eos, Hourglass, Damage>::non_reflecting_faces(Pred pred) {
  rebuild_surface();
  index_t count = 0;
  for (const auto& f : surface_) {
    const vec3 c = 0.25 * (X0_[f.n[0]] + X0_[f.n[1]] + X0_[f.n[2]] + X0_[f.n[3]]);
    const vec3 an = 0.5 * (X0_[f.n[2]] - X0_[f.n[0]]).cross(X0_[f.n[3]] - X0_[f.n[1]]);
    const real A = an.norm();
    if (!(A > 0) || !pred(c, vec3(an / A))) continue;
    // dashpot matrix of the face's share at each node: rho A/4 (c_p n n^T + c_s (I - n n^T))
    const vec3 n = an / A;
    const real rho0 = eos_.reference_density_kg_m3();
    const mat3 C = rho0 * 0.25 * A * (c_p0_ * n * n.transpose() + c_s0_ * (mat3::Identity() - n * n.transpose()));
    for (int k = 0; k < 4; ++k) {
      bool found = false;
      for (auto& b : nrb_nodes_)
        if (b.node == f.n[k]) { b.C += C; found = true; }
      if (!found) nrb_nodes_.push_back({f.n[k], C});
    }
    ++count;
  }
  nrb_vold_.assign(nrb_nodes_.size(), vec3::Zero());
  return count;
}

/// The constraints of node i on its velocity: prescribed components first, then the held ones.
template <class Model, class Eos, class Hourglass, class Damage>
void Solver<Model, Eos, Hourglass, Damage>::apply_constraints(index_t i) {
  const unsigned m = mask_[i], pm = pmask_[i];
  for (int k = 0; k < 3; ++k) {
    if (pm & (1u << k)) v_[i][k] = pv_[i][k];
    if (m & (1u << k)) v_[i][k] = 0.0;
  }
}

}  // namespace awj::fem
