// awj/dem/wall_contacts.hpp: the grains' contacts with the walls (Solver::wall_forces), the wall
// impacts (wall_impact) and sliding records (wall_slide) they produce, and the walls' rigid motion.
//
// Wall contacts: up to max_wall_contacts per grain, kept in the grain store (so they follow
// reordering); a touch continues a previous one of the same wall when their normals are within
// 37 degrees (a grain sliding over the faces of a mesh keeps its history and reports no new
// impact); a touch that continues nothing is a new contact and is reported as a wall_impact.
// With solver_options::record_slides, every wall contact also sums, per step, its normal force
// F_n and its slip |v_t| dt (the contact point's tangential velocity relative to the wall) into
// a sliding record on the face it touches, closed (wall_slide, take_slides()) when the contact
// ends, passes onto another face, or by cut_slides(): the input of the Archard law.
// A moving wall turns about its moving centre and translates (wall_motion); its touches are found
// in the frame of the wall as added and turned back into the world frame.
#pragma once

#include "solver.hpp"

namespace awj::dem {

/// Closes the sliding record of every wall contact still open, at the current time (grains in
/// store order, contacts in slot order); the contacts go on with new records from now. After
/// it, take_slides() holds all the sliding so far. The sums are split, not changed: a record
/// cut here and its continuation add up to the uncut record (to round-off).
template <class Law, class Rolling, class Search>
inline void Solver<Law, Rolling, Search>::cut_slides() {
  if (!opt_.record_slides) return;
  auto slots = g_.template span<wall_contacts>();
  const auto ids = std::as_const(g_).template span<awj::field::id>();
  for (std::size_t i = 0; i < slots.size(); ++i)
    for (int k = 0; k < slots[i].count; ++k) {
      wall_slot& s = slots[i].slot[static_cast<std::size_t>(k)];
      if (!(time_ > s.slide_since_s)) continue;
      slides_.push_back(slide_record(s, ids[i], time_));
      ++total_slides_;
      s.slide_since_s = time_;
      s.slide_m = s.load_slide_N_m = s.impulse_N_s = 0;
    }
}

/// The touches of a sphere with a (possibly moved) wall, in the world frame.
template <class Law, class Rolling, class Search>
template <class WL, class Out>
inline int Solver<Law, Rolling, Search>::touches_of(const WL& wl, const vec3& c, real r, Out& out, int room) noexcept {
  if (!wl.posed) return wl.wall.touches(c, r, out, room);
  const mat3& R = wl.pose.rotation;
  const int k = wl.wall.touches(vec3(R.transpose() * (c - wl.pose.translation_m)), r, out, room);
  for (int q = 0; q < k; ++q) {
    out[q].normal = R * out[q].normal;
    out[q].point_m = R * out[q].point_m + wl.pose.translation_m;
  }
  return k;
}

/// Moves the moving walls over dt (rigid motion about their moving centres).
template <class Law, class Rolling, class Search>
inline void Solver<Law, Rolling, Search>::move_walls(real dt) {
  auto advance = [dt](auto& list) {
    for (auto& wl : list) {
      if (!wl.motion.moving()) continue;
      const vec3 w = wl.motion.angular_velocity_rad_s;
      const real angle = w.norm() * dt;
      const mat3 Q = angle > 0 ? mat3(Eigen::AngleAxis<real>(angle, w / w.norm())) : mat3::Identity();
      const vec3 c = wl.motion.centre_m;
      wl.pose.rotation = Q * wl.pose.rotation;
      wl.pose.translation_m = Q * (wl.pose.translation_m - c) + c + dt * wl.motion.velocity_m_s;
      wl.motion.centre_m = c + dt * wl.motion.velocity_m_s;
      wl.posed = true;
    }
  };
  advance(planes_);
  advance(cylinders_);
  advance(meshes_);
}

/// Wall contacts of grain i: forces into fi/ti, slots updated, new touches queued as impacts.
template <class Law, class Rolling, class Search>
inline int Solver<Law, Rolling, Search>::wall_forces(index_t i, const vec3& xi, const vec3& vi, const vec3& wi, real ri, real mi, real dt,
                                              wall_slots& slots, vec3& fi, vec3& ti, bool& too_deep) {
  std::array<wall_touch, max_wall_contacts> found;
  std::array<int, max_wall_contacts> owner{};
  std::array<vec3, max_wall_contacts> wall_v, wall_w;  // velocity of the wall at the contact point, its spin
  int nf = 0;
  auto gather = [&](const auto& list) {
    for (const auto& wl : list) {
      std::array<wall_touch, max_wall_contacts> t;
      const int k = touches_of(wl, xi, ri, t, max_wall_contacts - nf);
      for (int q = 0; q < k; ++q) {
        found[static_cast<std::size_t>(nf)] = t[static_cast<std::size_t>(q)];
        owner[static_cast<std::size_t>(nf)] = wl.index;
        wall_v[static_cast<std::size_t>(nf)] =
            wl.motion.moving() ? wl.motion.velocity_at(t[static_cast<std::size_t>(q)].point_m) : vec3(vec3::Zero());
        wall_w[static_cast<std::size_t>(nf)] = wl.motion.angular_velocity_rad_s;
        ++nf;
      }
    }
  };
  gather(planes_);
  gather(cylinders_);
  gather(meshes_);
  wall_slots next;
  next.count = nf;
  int fresh = 0, closed = 0;
  std::array<bool, max_wall_contacts> used{};
  const real t_prev = current_time_ - dt;  // the start of the interval this evaluation sums over
  const id_t gid = std::as_const(g_).template span<awj::field::id>()[static_cast<std::size_t>(i)];
  const bool record = opt_.record_slides;
  auto close = [&](const wall_slot& o) {
    if (!record || !(t_prev > o.slide_since_s)) return;  // not recorded, or summed over no step
    pending_slides_[static_cast<std::size_t>(i) * max_wall_contacts + static_cast<std::size_t>(closed++)] = slide_record(o, gid, t_prev);
  };
  for (int q = 0; q < nf; ++q) {
    const wall_touch& t = found[static_cast<std::size_t>(q)];
    wall_slot& s = next.slot[static_cast<std::size_t>(q)];
    s.wall = owner[static_cast<std::size_t>(q)];
    s.normal = t.normal;
    int match = -1;
    real best = 0.8;  // cos 37 deg
    for (int p = 0; p < slots.count; ++p) {
      const wall_slot& o = slots.slot[static_cast<std::size_t>(p)];
      if (used[static_cast<std::size_t>(p)] || o.wall != s.wall) continue;
      const real cosang = o.normal.dot(t.normal);
      if (cosang > best) { best = cosang; match = p; }
    }
    s.face = t.face;
    s.region = t.region;
    s.slide_since_s = t_prev;
    if (match >= 0) {
      used[static_cast<std::size_t>(match)] = true;
      const wall_slot& o = slots.slot[static_cast<std::size_t>(match)];
      s.history = o.history;
      if (o.face == t.face || !record) {  // the same record goes on
        s.slide_since_s = o.slide_since_s;
        s.slide_m = o.slide_m;
        s.load_slide_N_m = o.load_slide_N_m;
        s.impulse_N_s = o.impulse_N_s;
      } else {
        close(o);  // onto another face of the mesh: a new record there
      }
    } else {
      s.history = contact_history{};
      const vec3 vrel = vi - wall_v[static_cast<std::size_t>(q)];  // the grain's centre relative to the wall
      const real vn = -vrel.dot(t.normal);
      const real vt = (vrel + vn * t.normal).norm();
      pending_[static_cast<std::size_t>(i) * max_wall_contacts + static_cast<std::size_t>(fresh)] =
          wall_impact{current_time_, gid, t.face, t.region, t.point_m,
                      std::max<real>(vn, 0), vt, std::atan2(std::max<real>(vn, 0), vt), mi, 2 * ri};
      ++fresh;
    }
    if (t.overlap_m > opt_.max_overlap_fraction * ri) too_deep = true;
    contact_state c{t.overlap_m, t.normal, vi - ri * wi.cross(t.normal) - wall_v[static_cast<std::size_t>(q)],
                     wi - wall_w[static_cast<std::size_t>(q)], ri, mi, 1.4 * mi * ri * ri, dt};
    const contact_force cf = wall_law_.force(c, s.history.law);
    fi += cf.force_N;
    ti -= ri * t.normal.cross(cf.force_N);
    if constexpr (!std::is_same_v<Rolling, NoRolling>) ti += rolling_.torque(c, cf, s.history.rolling);
    // the sliding record: slip of the contact point relative to the wall over this step
    if (!record) continue;
    const real ds = (c.velocity_m_s - c.velocity_m_s.dot(t.normal) * t.normal).norm() * dt;
    s.slide_m += ds;
    s.load_slide_N_m += cf.normal_N * ds;
    s.impulse_N_s += cf.normal_N * dt;
  }
  for (int p = 0; p < slots.count; ++p)  // contacts that ended
    if (!used[static_cast<std::size_t>(p)]) close(slots.slot[static_cast<std::size_t>(p)]);
  slots = next;
  pending_count_[static_cast<std::size_t>(i)] = static_cast<unsigned char>(fresh);
  pending_slide_count_[static_cast<std::size_t>(i)] = static_cast<unsigned char>(closed);
  return fresh;
}

/// The sliding record of a slot's sums, ending at end_s.
template <class Law, class Rolling, class Search>
inline wall_slide Solver<Law, Rolling, Search>::slide_record(const wall_slot& o, id_t grain, real end_s) noexcept {
  const real load = o.slide_m > 0 ? o.load_slide_N_m / o.slide_m : (end_s > o.slide_since_s ? o.impulse_N_s / (end_s - o.slide_since_s) : 0);
  return wall_slide{o.slide_since_s, end_s, grain, o.face, o.region, o.wall, load, o.slide_m, o.impulse_N_s};
}

/// The sliding records closed in the last evaluation, per grain in store order, into slides_.
template <class Law, class Rolling, class Search>
inline void Solver<Law, Rolling, Search>::collect_slides() {
  for (std::size_t i = 0; i < pending_slide_count_.size(); ++i)
    for (int k = 0; k < pending_slide_count_[i]; ++k) {
      slides_.push_back(pending_slides_[i * max_wall_contacts + static_cast<std::size_t>(k)]);
      ++total_slides_;
    }
}

/// The impacts of the last evaluation, per grain in store order, into impacts_.
template <class Law, class Rolling, class Search>
inline void Solver<Law, Rolling, Search>::collect_impacts() {
  for (std::size_t i = 0; i < pending_count_.size(); ++i)
    for (int k = 0; k < pending_count_[i]; ++k) {
      impacts_.push_back(pending_[i * max_wall_contacts + static_cast<std::size_t>(k)]);
      ++total_impacts_;
    }
}

}  // namespace awj::dem
