// awj/coupling/first_water.hpp: FirstWaterMarker<InWater>, a Simulation coupling that records for
// every grain which water it met first, when and where, and its first crossing of a plane.
#pragma once
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <span>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "../core/errors.hpp"
#include "../core/types.hpp"
#include "../io/checkpoint.hpp"
#include "nozzle_tracker.hpp"

namespace awj::coupling {


/// FirstWaterMarker: after each step, records for every grain which water it met first, when and
/// where, and its first crossing of a plane (the focusing-tube entrance) with its speed there.
/// A run that changes its water model between stages (the nozzle's two-way rung: prescribed jet,
/// then SPH water, then prescribed tube) sets a stage tag with begin_stage(); a contact is
/// recorded with the tag of the stage in which it happened, so statistics can be split by the
/// water a grain met first and no number mixes the models.
///
/// Established water: water entering at z_source_m moving at water_speed_m_s reaches z a time
/// (z - z_source) / speed after it left the source. A first contact at time t into a stage begun
/// with check_established, at a position z with t * speed < z - z_source, met water that was
/// already in the domain when the stage began (an initial fill, not the stage's own inflow): it is
/// flagged before_established.
///
/// Response to the first water (response_time_s > 0): the grain's axial and radial velocity
/// (about the z axis) response_time_s after its first contact, next to its speed at the contact:
/// what that water did to it (a grain carried by a 600 m/s stream gains hundreds of m/s in a few
/// us, one bounced off a jet's surface a few m/s and moves away from the axis; docs/coupling.md).
struct first_water_record {
  std::uint8_t stage = 0;           ///< 0: no water met yet; else the stage tag at the first contact
  bool before_established = false;  ///< the first contact met the stage's initial fill (above)
  std::uint8_t crossing_stage = 0;  ///< stage tag at the first crossing of the plane; 0: not yet
  float t_s = 0;                    ///< stage time of the first contact
  float z_m = 0;                    ///< axial position of the first contact
  float r_m = 0;                    ///< its distance from the axis
  float crossing_speed_m_s = 0;     ///< |v| at the first crossing of the plane
  bool responded = false;           ///< the response below has been recorded
  float first_speed_m_s = 0;        ///< |v| at the first contact
  float response_axial_m_s = 0;     ///< v_z response_time_s after the first contact
  float response_radial_m_s = 0;    ///< v . (x, y) / r then (> 0: away from the axis)
};
struct first_water_options {
  real z_source_m = 0;         ///< where the water enters (orifice exit)
  real water_speed_m_s = 0;    ///< its speed (for the established-water rule; > 0)
  real z_plane_m = 0;          ///< plane z = const whose first crossing (towards +z) is recorded
  real response_time_s = 0;    ///< when to record the response to the first water (0: never)
};

template <class InWater>
class FirstWaterMarker {
 public:
  FirstWaterMarker(InWater in_water, first_water_options p) : in_water_(std::move(in_water)), p_(p) {
    require_positive("water_speed_m_s", p_.water_speed_m_s);
    require_in_range("response_time_s", p_.response_time_s, 0.0, 1.0);
  }
  /// Contacts from now on carry `tag` (1-255); t_start_s: the simulation time at which the stage
  /// begins; check_established: apply the established-water rule in this stage.
  void begin_stage(std::uint8_t tag, real t_start_s, bool check_established) {
    if (tag == 0) throw invalid_argument("stage tag", 0, "[1, 255] (0 means no water yet)");
    tag_ = tag, t0_ = t_start_s, check_ = check_established;
  }
  template <class Sim>
  void after_step(Sim& sim, real /*dt*/) {
    auto& g = sim.dem().grains();
    const auto x = g.template span<awj::field::position<3>>();
    const auto v = g.template span<awj::field::velocity<3>>();
    const auto id = g.template span<awj::field::id>();
    const auto rad = g.template span<awj::field::radius>();
    const real t = sim.time_s() - t0_;
    for (std::size_t i = 0; i < x.size(); ++i) {
      auto& r = rec(id[i]);
      if (r.stage == 0 && detail::grain_in_water(in_water_, x[i], rad[i])) {
        r.stage = tag_;
        r.before_established = check_ && t * p_.water_speed_m_s < x[i].z() - p_.z_source_m;
        r.t_s = static_cast<float>(t);
        r.z_m = static_cast<float>(x[i].z());
        r.r_m = static_cast<float>(std::hypot(x[i].x(), x[i].y()));
        r.first_speed_m_s = static_cast<float>(v[i].norm());
      }
      // t and t_s are both times into the current stage: a first contact too close to the end of
      // its stage gets no response (the next stage's clock starts again)
      if (r.stage != 0 && !r.responded && p_.response_time_s > 0 && r.stage == tag_ && t - r.t_s >= p_.response_time_s) {
        const real rr = std::hypot(x[i].x(), x[i].y());
        r.responded = true;
        r.response_axial_m_s = static_cast<float>(v[i].z());
        r.response_radial_m_s = static_cast<float>(rr > 0 ? (v[i].x() * x[i].x() + v[i].y() * x[i].y()) / rr : 0.0);
      }
      if (r.crossing_stage == 0 && x[i].z() > p_.z_plane_m) {
        r.crossing_stage = tag_;
        r.crossing_speed_m_s = static_cast<float>(v[i].norm());
      }
    }
  }
  /// The record of grain `id` (all zero for an id never seen).
  first_water_record record(id_t id) const noexcept { return id < rec_.size() ? rec_[static_cast<std::size_t>(id)] : first_water_record{}; }
  std::size_t ids() const noexcept { return rec_.size(); }
  /// Grains whose first water was met in stage `tag` (with before_established as given).
  std::size_t count(std::uint8_t tag, bool before_established) const {
    return static_cast<std::size_t>(std::count_if(rec_.begin(), rec_.end(), [&](const first_water_record& r) {
      return r.stage == tag && r.before_established == before_established;
    }));
  }
  const InWater& in_water() const noexcept { return in_water_; }
  /// Grain `child` is a fragment of grain `parent` (coupling::GrainBreakage's heirs callback):
  /// it takes the parent's record (the water it met first, its tube entry): its history before
  /// the breakage is the parent's.
  void adopt(id_t child, id_t parent) { rec(child) = record(parent); }

 private:
  first_water_record& rec(id_t id) {
    if (id >= rec_.size()) rec_.resize(static_cast<std::size_t>(id) + 1024);
    return rec_[static_cast<std::size_t>(id)];
  }
  InWater in_water_;
  first_water_options p_;
  std::vector<first_water_record> rec_;
  std::uint8_t tag_ = 1;
  real t0_ = 0;
  bool check_ = false;
};

}  // namespace awj::coupling
