// awj/cases/nozzle_two_way_parts.hpp: the parts of the nozzle-mixing case's two-way rung
// (nozzle_two_way.hpp): the water model, the water test the tracker and the marker share, the
// first-water groups of the exit statistics, the one-way tube beyond the window, the watch above
// the inflow, the nozzle's DEM and the step bound of the smallest feed grain.
#pragma once
#include "../coupling/entrained_air.hpp"
#include "../coupling/sph_dem_drag.hpp"
#include "../coupling/sph_dem_penalty.hpp"
#include "../coupling/spray_edge.hpp"
#include "../sph.hpp"
#include "nozzle_mixing_outputs.hpp"

#include <optional>

namespace awj::cases::nozzle_mixing_detail {
using Water = sph::Solver<3, sph::WendlandC2<3>, eos::Tait, sph::MolteniColagrossi2009>;

/// Where the water is: the prescribed jet (phases A, C) or the SPH water (phase B, when set).
struct water_source {
  const coupling::NozzleJetField* field = nullptr;
  const Water* water = nullptr;
  const coupling::SprayEdge* mist = nullptr;  ///< the window's mist (phase B, --two-way-mist on)
};
/// "In the water": the Shepard sum sum_j V_j W_j of the SPH water at x is at least 1/2 (the point
/// is at least half inside the water), or a water particle is in contact reach of a grain centred
/// at x (within contact_reach_m: the largest grain radius plus the penalty's dx/2; a resolved grain
/// pushes the water out of its own volume, so the Shepard sum at its centre stays small however
/// deep in the jet it is), or the prescribed field's water holds the grain's centre (its surface
/// with --surface-drag on: the same rule as the one-way rung's), or in the window a mist parcel is
/// within the grain's radius of x (coupling::SprayEdge::touches: the parcels the grain sweeps).
struct in_water_test {
  const water_source* src;
  real contact_reach_m = 0;
  bool surface = false;  ///< prescribed field: the grain's surface touches the water (--surface-drag on), else its centre is in it
  bool operator()(const vec3& x, real radius_m) const {
    if (!src->water) return surface ? src->field->distance_to_water_m(x) < radius_m : src->field->sample(x).water;
    const Water& w = *src->water;
    const auto m = w.masses();
    const auto rho = w.densities();
    const auto kd = w.kinds();
    const auto& K = w.kernel();
    const real h = w.smoothing_length_m(), reach2 = contact_reach_m * contact_reach_m;
    real sw = 0;
    bool touch = false;
    w.search().for_each_neighbour_of_point(x, w.support_radius_m(), [&](index_t j, const vec3&, real r2) {
      if (kd[j] != static_cast<std::uint8_t>(sph::kind::fluid)) return;
      sw += m[j] / rho[j] * K.W(std::sqrt(r2), h);
      touch = touch || r2 < reach2;
    });
    return touch || sw >= 0.5 || (src->mist && src->mist->touches(x, radius_m));
  }
};
/// The stages of the run, as tags of coupling::FirstWaterMarker: the water a grain met first.
/// The two-way statistics are those of the grains whose whole history before the focusing tube
/// is two-way: their first water was the SPH water of the window, once that water had come
/// through the SPH inlet itself (the marker's established-water rule: a grain first wet at axial
/// position z, a time t into the window, counts when t >= (z - z_in) / v_jet; the water it met
/// left the inflow after the window began, so it is not the one-way prefill and it has met every
/// grain upstream of z), and they entered the tube before the window closed (the tube is one-way
/// for every grain: the window ends 3 mm into it). The grains that met the prescribed jet first
/// (in the spin-up or the tail), the prefill, or the SPH water but were still in the chamber when
/// the window closed (their chamber history ends in the one-way tail) are reported separately:
/// no number mixes the rungs.
enum stage_tag : std::uint8_t { stage_spinup = 1, stage_window = 2, stage_tail = 3 };
/// The groups of grains by first water, in the order of the summary.
enum class first_water { never = 0, one_way_spinup = 1, sph_prefill = 2, sph = 3, sph_then_one_way = 4, one_way_tail = 5 };
inline constexpr int first_water_groups = 6;
inline first_water group_of(const coupling::first_water_record& r) {
  switch (r.stage) {
    case stage_spinup: return first_water::one_way_spinup;
    case stage_window:
      if (r.before_established) return first_water::sph_prefill;
      return r.crossing_stage == stage_window ? first_water::sph : first_water::sph_then_one_way;
    case stage_tail: return first_water::one_way_tail;
    default: return first_water::never;
  }
}
using Marker = coupling::FirstWaterMarker<in_water_test>;
/// The tube beyond the window's end during the window: the same prescribed tube water as in the
/// tail (the one-way rung's), added to the SPH exchange's force (which is zero there, no SPH water
/// reaches past the window). Without it a grain that enters the tube during the window coasts
/// through a dry tube until the window closes, and its exit speed depends on the window's length
/// (measured: two grains left at 514 and 526 m/s after a 250 us window, at 374 and 359 m/s after a
/// 350 us one).
struct tube_beyond_window {
  const coupling::NozzleJetField* field = nullptr;
  real z_from_m = 0;  ///< the window's end
  coupling::SchillerNaumann1933 drag{};
  template <class Sim>
  void before_step(Sim& sim, real /*dt*/) {
    auto& dem = sim.dem();
    const auto& g = dem.grains();
    const auto x = g.template span<field::position<3>>();
    const auto v = g.template span<field::velocity<3>>();
    const auto rad = g.template span<field::radius>();
    const auto f = dem.external_force();
    for (std::size_t i = 0; i < x.size(); ++i) {
      if (!(x[i].z() > z_from_m)) continue;
      const coupling::flow_sample s = field->sample(x[i]);
      if (!s.water) continue;
      // the tail's law: DropletImpaction in a spray, the drag law in a continuum (the tube has no
      // edge, so the surface drag would give the same)
      f[i] += coupling::sample_drag_N(drag, s, 2 * rad[i], s.velocity_m_s - v[i]);
    }
  }
};
/// The entrained air of the window (--two-way-air, coupling::EntrainedAir): its Schiller-Naumann
/// drag added to the grains' external force after the SPH exchange has set it (one-way: the air's
/// momentum is not followed), and the impulse it gave them. Only on grains up to the window's end
/// (beyond it, in the rest of the tube, the grains feel the one-way rung's tube water, as in the
/// tail, which has no air). Disabled (no field): adds nothing.
struct window_air {
  using Drag = coupling::PrescribedFlowDrag<coupling::EntrainedAir, coupling::SchillerNaumann1933>;
  std::optional<Drag> drag;
  real z_to_m = 0;                  ///< the window's end
  vec3 impulse_N_s = vec3::Zero();  ///< sum of F dt over grains and steps
  real impulse_inward_N_s = 0;      ///< its part toward the axis (radial, > 0 inward)
  real max_acceleration_m_s2 = 0;   ///< the largest |F| / m of a grain
  std::vector<vec3> dv_by_id;       ///< per grain id: sum of F dt / m, the velocity the air gave it
  template <class Sim>
  void before_step(Sim& sim, real dt) {
    if (!drag) return;
    auto& dem = sim.dem();
    const auto& g = dem.grains();
    const auto x = g.template span<field::position<3>>();
    const auto v = g.template span<field::velocity<3>>();
    const auto rad = g.template span<field::radius>();
    const auto m = g.template span<field::mass>();
    const auto id = g.template span<field::id>();
    const auto f = dem.external_force();
    for (std::size_t i = 0; i < x.size(); ++i) {
      if (!(x[i].z() <= z_to_m)) continue;
      const vec3 F = drag->force_on_N(x[i], v[i], rad[i]);
      f[i] += F;
      const auto k = static_cast<std::size_t>(id[i]);
      if (k >= dv_by_id.size()) dv_by_id.resize(k + 1024, vec3::Zero());
      dv_by_id[k] += F * (dt / m[i]);
      impulse_N_s += F * dt;
      const real r = std::hypot(x[i].x(), x[i].y());
      if (r > 0) impulse_inward_N_s -= (F.x() * x[i].x() + F.y() * x[i].y()) / r * dt;
      max_acceleration_m_s2 = std::max(max_acceleration_m_s2, F.norm() / m[i]);
    }
  }
};
/// Window bookkeeping of a lowered SPH inflow: the grains that come within contact reach of the
/// jet's column above the inflow plane, where the window has no water (each grain once).
struct above_inflow_watch {
  real z_in_m = 0, reach_m = 0;  ///< inflow plane; jet radius + contact reach
  std::vector<char> seen;        // by grain id
  long long count = 0;
  template <class Sim>
  void after_step(Sim& sim, real /*dt*/) {
    const auto& g = sim.dem().grains();
    const auto x = g.template span<field::position<3>>();
    const auto id = g.template span<field::id>();
    for (std::size_t i = 0; i < x.size(); ++i) {
      if (!(x[i].z() < z_in_m && std::hypot(x[i].x(), x[i].y()) < reach_m)) continue;
      if (static_cast<std::size_t>(id[i]) >= seen.size()) seen.resize(static_cast<std::size_t>(id[i]) + 1024, 0);
      if (!seen[static_cast<std::size_t>(id[i])]) seen[static_cast<std::size_t>(id[i])] = 1, ++count;
    }
  }
};

/// The DEM of the nozzle (the same as the one-way rung's): garnet spheres, carbide walls, the
/// grain-grain and grain-wall laws of --contact-law (with_contact_laws).
template <class Law>
dem::Solver<Law> nozzle_dem(const geometry::TriangleMesh& walls, double jet_speed_m_s, const Law& gg, const Law& gw) {
  dem::solver_options opt;
  opt.gravity_m_s2 = vec3(0, 0, units::g_m_s2);
  opt.max_impact_speed_m_s = 1.05 * jet_speed_m_s;
  dem::Solver<Law> dem(gg, gw, dem::NoRolling{}, opt);
  dem.add_wall(dem::MeshWall(walls));
  return dem;
}
/// The step bound of the smallest grain the injector can add.
template <class Law>
double smallest_grain_dt(const dem::injector_options& io, double jet_speed_m_s, const Law& gg, const Law& gw) {
  dem::solver_options opt;
  opt.max_impact_speed_m_s = 1.05 * jet_speed_m_s;
  const double r = 0.5 * io.sizes.min_diameter_m, m = 4.0 / 3.0 * units::pi * r * r * r * io.density_kg_m3;
  const double tc = std::min(gg.contact_time_s(0.5 * r, 0.5 * m, opt.max_impact_speed_m_s), gw.contact_time_s(r, m, opt.max_impact_speed_m_s));
  return std::min(opt.contact_time_fraction * tc, opt.rayleigh_fraction * gg.rayleigh_time_s(r, io.density_kg_m3));
}

struct two_way_options {
  double dx_um = 55, window_mm = 3, spinup_us = 700, two_way_us = 1200, tail_us = 800;
  std::string coupling = "penalty";
  std::string walls = "cone-tube";
  double wall_radius_mm = 1.0;  ///< radius of the SPH domain (walls on the cone inside it, outflow beyond); 0: the chamber's  ///< SPH walls: "cone-tube", "tube" (walls on the window's tube only), "none"
  int substeps = 32;  ///< the DEM's sub-steps per SPH step at most (awj::subcycled)
  double inflow_mm = 5.0;  ///< axial position of the SPH inflow plane (from the orifice entrance); at most the roof's: the roof
  double skin = 0.3;  ///< Verlet skin of the SPH lists, fraction of the support (sph::solver_options::neighbour_skin)
  bool mist = true;   ///< the jet's spray edge as droplet parcels (coupling::SprayEdge) around a thinner SPH core
  double mist_parcels_per_us = 1000;
  std::string air = "off";  ///< the entrained air's drag on the grains in the window: "off", "confined", "free" (window_air)
};

}  // namespace awj::cases::nozzle_mixing_detail
