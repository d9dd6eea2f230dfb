// awj/fem/surface_contact.hpp: the exterior surface of the live elements and what touches it.
// Rigid spheres (fem::rigid_sphere, a prescribed impactor) act on the nodes of the exterior faces
// of live elements, penalty k = penalty_scale * K * sqrt(A_node) (K the reference bulk modulus,
// A_node the node's tributary area in the reference configuration); the reaction acts on the
// sphere; each impact is recorded (impact_record). The penalty bounds the step by
// sqrt(m_node / k). DEM grains reach the live surface through coupling::DemFemContact
// (surface_faces(), surface_generation(), velocity_at_time_m_s(), add_coupling_force()).
#pragma once

#include "solver.hpp"

namespace awj::fem {

template <class Model, class Eos, class Hourglass, class Damage>
index_t Solver<Model, Eos, Hourglass, Damage>::add_sphere(const rigid_sphere& s) {
  require_positive("sphere radius_m", s.radius_m);
  require_positive("sphere mass_kg", s.mass_kg);
  spheres_.push_back(s);
  sphere_contact_.push_back(-1);
  surface_dirty_ = true;
  return static_cast<index_t>(spheres_.size() - 1);
}

template <class Model, class Eos, class Hourglass, class Damage>
const std::vector<surface_face>& Solver<Model, Eos, Hourglass, Damage>::surface_faces() {
  rebuild_surface();
  return surface_;
}

template <class Model, class Eos, class Hourglass, class Damage>
vec3 Solver<Model, Eos, Hourglass, Damage>::velocity_at_time_m_s(index_t i) const {
  check_node(i);
  return fc_last_mark_[i] ? vec3(v_[i] + 0.5 * dt_prev_ * (a_[i] + fc_last_[i] / mass_[i])) : vec3(v_[i] + 0.5 * dt_prev_ * a_[i]);
}

template <class Model, class Eos, class Hourglass, class Damage>
void Solver<Model, Eos, Hourglass, Damage>::add_coupling_force(index_t i, const vec3& f_N) {
  check_node(i);
  if (!fc_mark_[i]) {
    fc_mark_[i] = 1;
    fc_nodes_.push_back(i);
  }
  fc_[i] += f_N;
}

template <class Model, class Eos, class Hourglass, class Damage>
void Solver<Model, Eos, Hourglass, Damage>::surface_triangles(std::vector<std::array<index_t, 3>>& tris, std::vector<index_t>& owner) {
  rebuild_surface();
  tris.clear();
  owner.clear();
  for (const auto& f : surface_) {
    tris.push_back({f.n[0], f.n[1], f.n[2]});
    tris.push_back({f.n[0], f.n[2], f.n[3]});
    owner.push_back(f.element);
    owner.push_back(f.element);
  }
}

/// The exterior faces of the live elements (faces that belong to one live element only) and the
/// contact nodes with their penalty stiffness, when an element eroded since the last build.
template <class Model, class Eos, class Hourglass, class Damage>
void Solver<Model, Eos, Hourglass, Damage>::rebuild_surface() {
  if (!surface_dirty_) return;
  surface_dirty_ = false;
  ++surface_generation_;
  struct key {
    std::array<index_t, 4> sorted;
    index_t element;
    int local;
  };
  std::vector<key> keys;
  keys.reserve(static_cast<std::size_t>(6 * ne_));
  for (index_t e = 0; e < ne_; ++e) {
    if (!alive_[e]) continue;
    for (int f = 0; f < 6; ++f) {
      key k{{}, e, f};
      for (int j = 0; j < 4; ++j) k.sorted[j] = conn(e)[hex_faces[f][j]];
      std::sort(k.sorted.begin(), k.sorted.end());
      keys.push_back(k);
    }
  }
  std::sort(keys.begin(), keys.end(), [](const key& a, const key& b) { return a.sorted < b.sorted; });
  surface_.clear();
  for (std::size_t i = 0; i < keys.size();) {
    std::size_t j = i + 1;
    while (j < keys.size() && keys[j].sorted == keys[i].sorted) ++j;
    if (j == i + 1) {
      face f{{}, keys[i].element};
      for (int k = 0; k < 4; ++k) f.n[k] = conn(keys[i].element)[hex_faces[keys[i].local][k]];
      surface_.push_back(f);
    }
    i = j;
  }
  // contact nodes with tributary areas (reference configuration) and penalty stiffness
  std::vector<real> area(static_cast<std::size_t>(nn_), 0.0);
  for (const auto& f : surface_) {
    const real A = 0.5 * (X0_[f.n[2]] - X0_[f.n[0]]).cross(X0_[f.n[3]] - X0_[f.n[1]]).norm();
    for (int k = 0; k < 4; ++k) area[f.n[k]] += 0.25 * A;
  }
  contact_nodes_.clear();
  const real K = eos_.reference_density_kg_m3() * std::pow(eos_.sound_speed_m_s(eos_.reference_density_kg_m3(), 0.0), 2);
  contact_dt_limit_ = std::numeric_limits<real>::infinity();
  for (index_t i = 0; i < nn_; ++i)
    if (area[i] > 0 && live_count_[i] > 0) {
      const real k = opt_.penalty_scale * K * std::sqrt(area[i]);
      contact_nodes_.push_back({i, k});
      contact_dt_limit_ = std::min(contact_dt_limit_, std::sqrt(mass_[i] / k));
    }
}

/// The rigid spheres' penalty forces on the contact nodes (extra_), the reactions on the spheres
/// and their impact records.
template <class Model, class Eos, class Hourglass, class Damage>
void Solver<Model, Eos, Hourglass, Damage>::contact_and_boundaries(real dt) {
  extra_.clear();
  (void)dt;
  if (spheres_.empty()) return;
  rebuild_surface();
  for (std::size_t si = 0; si < spheres_.size(); ++si) {
    auto& s = spheres_[si];
    s.force_N.setZero();
    const real R2 = s.radius_m * s.radius_m;
    real depth = 0;
    for (const auto& cn : contact_nodes_) {
      const vec3 d = x_[cn.node] - s.position_m;
      const real r2 = d.squaredNorm();
      if (r2 >= R2 || r2 <= 0) continue;
      const real r = std::sqrt(r2);
      const vec3 f = cn.k * (s.radius_m - r) * (d / r);
      extra_.push_back({cn.node, f});
      s.force_N -= f;
      depth = std::max(depth, -(x_[cn.node] - X0_[cn.node]).dot(opt_.surface_normal));
    }
    const bool touching = s.force_N.squaredNorm() > 0;
    index_t& rec = sphere_contact_[si];
    if (touching && rec < 0) {
      impact_record r;
      r.sphere = static_cast<index_t>(si);
      r.start_s = t_;
      r.impact_velocity_m_s = s.velocity_m_s;
      r.eroded_volume_m3 = -eroded_.volume_m3;  // completed at the end of the contact
      r.active = true;
      rec = static_cast<index_t>(impacts_.size());
      impacts_.push_back(r);
    }
    if (rec >= 0) {
      auto& r = impacts_[rec];
      if (touching) {
        r.max_force_N = std::max(r.max_force_N, s.force_N.norm());
        r.max_crater_depth_m = std::max(r.max_crater_depth_m, depth);
        r.end_s = t_;
      } else {
        r.rebound_velocity_m_s = s.velocity_m_s;
        r.eroded_volume_m3 += eroded_.volume_m3;
        r.active = false;
        rec = -1;
      }
    }
  }
}

}  // namespace awj::fem
