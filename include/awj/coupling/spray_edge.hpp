// awj/coupling/spray_edge.hpp: the spray edge of a high-speed water jet in air as Lagrangian
// droplet parcels that push DEM grains by droplet impaction, two-way (the parcels lose what the
// grains gain), for the SPH-DEM window of the nozzle (examples/nozzle_mixing, --two-way-mist).
//
// A high-speed water jet in air has an inner region holding most of the water, an outer region
// of fine mist carried by the induced air stream and a coarse mist between ("Water distribution
// in very high velocity water jets in air", a technical note: jets of 2-3 mm at 85-155 m/s).
// The SPH window resolves water without air and without breakup, so its jet stays a coherent
// column whose edge turns back a grain arriving from the side (docs/validation/two-way-window.md).
// SprayEdge gives that jet its mist out of the jet's own water:
// - Split of the inflow. The one-way rung's chamber jet (NozzleJetField, jet_profile gaussian)
//   carries the jet's mass flow m_w at the jet speed U with the profile
//   alpha(r, z) = alpha_0 exp(-r^2 / b^2), b = r_j(z) / sqrt(2), r_j = r_o + (z - z_o) tan(beta),
//   alpha_0 = m_w / (rho_w U pi b^2). At the window's inflow plane z_in the share of m_w outside
//   the core radius r_c (the orifice's radius by default) is exp(-r_c^2 / b^2): that share is the
//   mist. The rest stays the SPH core, a column of solid water at U (its inlet radius chosen so
//   that rho_w U pi r^2 is the core's share; split_inflow below). The mist's mass flow is m_w
//   minus the SPH inlet's own, measured on its lattice, so that the two carry m_w exactly.
// - Parcels. The mist's mass flow is emitted at z_in as parcels of equal mass (parcels_per_s),
//   at radii drawn from the Gaussian's tail r > r_c out to the one-way field's cut-off
//   (alpha = 1e-4 alpha_0, r = 3.03 b), uniform in azimuth and in the step's travel along z,
//   moving at U along the axis and at U tan(beta) r / r_j(z_in) outward. A parcel at r / r_j(z)
//   then keeps that ratio (self-similar spreading), so ballistic parcels carry the one-way
//   field's alpha(r, z) beyond the core at every height (tested). Gravity and air drag on the
//   parcels are left out (over the window's 13 mm at 600 m/s gravity moves a parcel by 2e-9 m).
//   A parcel is removed past the window's end, beyond the domain's radius, or on the wall
//   (beyond the wall's radius at its height: the film on the cone and the tube is not followed);
//   each removal is counted in the mist's mass balance.
// - Impaction. A grain of radius R sweeps the parcels whose centres come within R of its centre
//   (tested at each step's start: parcels move about 4 um per SPH step, a grain is 180 um wide).
//   A swept parcel is deposited: the grain takes its relative momentum m_p (v_p - v_g) and the
//   parcel leaves the mist (its water is shed from the grain at the grain's velocity, the
//   assumption of coupling::DropletImpaction: droplets much smaller than the grain and too fast
//   to follow the flow around it spread on impact). Averaged over parcels this is
//   F = alpha rho_w (pi R^2) |w| w, DropletImpaction's force (Cd = 2 on the mixture density
//   alpha rho_w), tested against the ODE of a grain in a uniform mist. The impulse is added to the
//   grain's external force over the step (Delta p / dt), so the grain gains exactly what the mist
//   and the shed water lose: momentum is conserved to round-off (tested).
// - The parcels do not exchange momentum with the SPH core (both move at U in the inflow; a
//   parcel entering the core is neither stopped nor absorbed) nor with air (at the mist's edge,
//   alpha rho_w falls below the air's 1.2 kg/m^3; the entrained air's own drag on the grains is
//   coupling::EntrainedAir's, an option of the nozzle's window, and the parcels do not feel it).
// The coupling adds to the DEM's external force (place it after the SPH-DEM exchange, which
// writes it). The parcels are indexed by a serial counting sort into cells of the largest grain
// radius over their bounding box (no thread team per step: the window's SPH step is a few ns of
// simulated time, and a parallel region per step for some 1e4 parcels costs more than it saves);
// deterministic, no allocation in the step once the arrays have grown.
#pragma once
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <span>
#include <vector>

#include "../core/errors.hpp"
#include "../core/soa.hpp"
#include "../core/types.hpp"
#include "../core/units.hpp"

namespace awj::coupling {

struct spray_edge_options {
  real z_inflow_m = 0;               ///< where the parcels enter (the SPH window's inflow plane)
  real z_end_m = 0;                  ///< past this the parcels leave (the window's end); > z_inflow_m
  real z_orifice_exit_m = 0;         ///< z_o of the spreading radius r_j(z) = r_o + (z - z_o) tan(beta)
  real orifice_radius_m = 0.165e-3;  ///< r_o
  real jet_speed_m_s = 600;          ///< U
  real spreading_half_angle_rad = 0.035;  ///< beta (the one-way field's)
  real core_radius_m = 0.165e-3;     ///< r_c: the Gaussian's water inside it is the SPH core, outside it the mist
  real mist_mass_flow_kg_s = 0;      ///< the mist's mass flow (split_inflow: m_w minus the SPH inlet's); >= 0
  real parcels_per_s = 1e9;          ///< emission rate of parcels (their mass: mist_mass_flow / rate)
  real water_density_kg_m3 = 998.2;
  real domain_radius_m = 1e-3;       ///< parcels beyond it are removed
  /// the wall as a surface of revolution: (radius, z) pairs with increasing z (empty: no wall);
  /// a parcel beyond the interpolated radius at its height is on the wall (held at the end values
  /// outside the table's z range)
  std::vector<std::array<real, 2>> wall_profile{};
  std::uint64_t seed = 0x5eed5eedULL;

  void validate() const {
    require_finite("z_inflow_m", z_inflow_m);
    if (!(z_end_m > z_inflow_m)) throw invalid_argument("z_end_m", z_end_m, "> z_inflow_m = " + awj::detail::to_text(z_inflow_m));
    if (!(z_inflow_m >= z_orifice_exit_m)) throw invalid_argument("z_inflow_m", z_inflow_m, ">= z_orifice_exit_m = " + awj::detail::to_text(z_orifice_exit_m));
    require_positive("orifice_radius_m", orifice_radius_m);
    require_positive("jet_speed_m_s", jet_speed_m_s);
    require_in_range("spreading_half_angle_rad", spreading_half_angle_rad, 0.0, 0.5);
    require_positive("core_radius_m", core_radius_m);
    require_non_negative("mist_mass_flow_kg_s", mist_mass_flow_kg_s);
    require_in_range("parcels_per_s", parcels_per_s, 1e3, 1e13);
    require_positive("water_density_kg_m3", water_density_kg_m3);
    require_positive("domain_radius_m", domain_radius_m);
    for (std::size_t k = 0; k < wall_profile.size(); ++k) {
      require_positive("wall_profile radius", wall_profile[k][0]);
      if (k && !(wall_profile[k][1] > wall_profile[k - 1][1])) throw invalid_argument("wall_profile z", wall_profile[k][1], "strictly increasing");
    }
  }
  /// r_j(z) of the one-way field.
  real jet_radius_m(real z) const noexcept { return orifice_radius_m + std::max<real>(0, z - z_orifice_exit_m) * std::tan(spreading_half_angle_rad); }
  /// b(z) = r_j(z) / sqrt(2), the Gaussian's width.
  real gaussian_width_m(real z) const noexcept { return jet_radius_m(z) / std::sqrt(2.0); }
  /// Share of the jet's mass flow outside the core radius at the inflow plane: exp(-r_c^2 / b^2).
  real mist_share() const noexcept {
    const real b = gaussian_width_m(z_inflow_m);
    return std::exp(-core_radius_m * core_radius_m / (b * b));
  }
  /// Radius where the Gaussian falls to 1e-4 of its axis value (the one-way field's cut-off).
  real cutoff_radius_m(real z) const noexcept { return gaussian_width_m(z) * std::sqrt(-std::log(real(1e-4))); }
};

/// The split of a jet of mass flow m_w at the inflow: the mist's share (exp(-r_c^2 / b^2), from
/// the Gaussian) and the radius of a solid column at the jet speed carrying the rest,
/// r = sqrt((1 - share) m_w / (rho_w U pi)) (the SPH core's inlet radius).
struct inflow_split {
  real mist_share = 0;
  real core_inlet_radius_m = 0;
};
inline inflow_split split_inflow(const spray_edge_options& p, real jet_mass_flow_kg_s) {
  p.validate();
  require_positive("jet_mass_flow_kg_s", jet_mass_flow_kg_s);
  inflow_split s;
  s.mist_share = p.mist_share();
  s.core_inlet_radius_m = std::sqrt((1 - s.mist_share) * jet_mass_flow_kg_s / (p.water_density_kg_m3 * p.jet_speed_m_s * units::pi));
  return s;
}

/// The mist's mass balance (kg) and momentum bookkeeping.
struct spray_edge_balance {
  real emitted_kg = 0;          ///< emitted at the inflow (and by prefill)
  real present_kg = 0;          ///< in the mist now
  real left_end_kg = 0;         ///< past the window's end
  real left_radius_kg = 0;      ///< beyond the domain radius
  real on_wall_kg = 0;          ///< reached the wall
  real deposited_on_grains_kg = 0;  ///< swept by grains (shed at the grain's velocity)
  real error_kg() const noexcept { return emitted_kg - present_kg - left_end_kg - left_radius_kg - on_wall_kg - deposited_on_grains_kg; }
};

class SprayEdge {
 public:
  explicit SprayEdge(spray_edge_options p) : p_(std::move(p)) {
    p_.validate();
    tan_beta_ = std::tan(p_.spreading_half_angle_rad);
    parcel_mass_ = p_.mist_mass_flow_kg_s / p_.parcels_per_s;
    rng_ = p_.seed ? p_.seed : 1;
  }

  /// Emit the mist of `duration_s` as if it had entered before the start: parcels of random age in
  /// [0, duration), moved ballistically by their age (and removed where that takes them), so the
  /// window opens on the steady mist of the one-way field. No grain is swept during the prefill.
  void prefill(real duration_s) {
    require_non_negative("duration_s", duration_s);
    const std::size_t first = x_.size();
    emit(duration_s, 0);
    for (std::size_t k = first; k < x_.size(); ++k) {
      const real age = (x_[k].z() - p_.z_inflow_m) / v_[k].z();  // emit() spreads them over U duration
      x_[k] = vec3(x_[k].x() + v_[k].x() * age, x_[k].y() + v_[k].y() * age, x_[k].z());
    }
    remove_out();
    index();
  }

  /// The coupling's step: move the parcels by dt, emit the inflow's parcels of this step, remove
  /// those that left, index them, and let each grain sweep the parcels within its radius.
  template <class Sim>
  void before_step(Sim& sim, real dt) {
    auto& dem = sim.dem();
    auto& g = dem.grains();
    advance(dt);
    const auto xg = g.template span<awj::field::position<3>>();
    const auto vg = g.template span<awj::field::velocity<3>>();
    const auto rg = g.template span<awj::field::radius>();
    const auto id = g.template span<awj::field::id>();
    sweep(xg, vg, rg, id, dem.external_force(), dt, sim.time_s());
  }

  /// Moves, emits, removes and indexes (the step's first half, without grains).
  void advance(real dt) {
    for (std::size_t k = 0; k < x_.size(); ++k) x_[k] += v_[k] * dt;
    emit(dt, 0);
    remove_out();
    index();
  }
  /// The impaction of the grains (x, v, radius, id) on the indexed parcels over a step dt: adds the
  /// impulse over dt to f_ext, removes the swept parcels (after the step's queries: touches() still
  /// sees them). t_s: the time, recorded at a grain's first sweep (first_contact_s; the coupling
  /// passes the Simulation's clock, the clock of coupling::FirstWaterMarker's stage times).
  void sweep(std::span<const vec3> xg, std::span<const vec3> vg, std::span<const real> rg, std::span<const id_t> id, std::span<vec3> fext, real dt,
             real t_s) {
    require_positive("dt", dt);
    impulse_grains_ = vec3::Zero();
    swept_now_ = 0;
    if (x_.empty()) return;
    for (std::size_t i = 0; i < xg.size(); ++i) {
      if (!(rg[i] <= reach_)) continue;  // (index() covers the largest grain seen; see below)
      vec3 J = vec3::Zero();
      const real R2 = rg[i] * rg[i];
      near(xg[i], [&](std::size_t j, real r2) {
        if (dead_[j] || !(r2 < R2)) return;
        dead_[j] = 1;
        J += m_[j] * (v_[j] - vg[i]);
        momentum_shed_ += m_[j] * vg[i];
        balance_.deposited_on_grains_kg += m_[j];
        ++swept_now_;
      });
      if (J.squaredNorm() > 0) {
        fext[i] += J / dt;
        impulse_grains_ += J;
        const auto gid = static_cast<std::size_t>(id[i]);
        if (gid >= first_contact_.size()) first_contact_.resize(gid + 1024, std::numeric_limits<float>::quiet_NaN());
        if (std::isnan(first_contact_[gid])) first_contact_[gid] = static_cast<float>(t_s);
      }
    }
    swept_total_ += swept_now_;
  }
  /// A parcel (of those indexed at this step's start, swept or not) within radius_m of x: the
  /// point is in the mist. For the first-water marker and the grain classes.
  bool touches(const vec3& x, real radius_m) const {
    if (x_.empty() || !(radius_m <= reach_)) return false;
    bool hit = false;
    const real R2 = radius_m * radius_m;
    near(x, [&](std::size_t, real r2) { hit = hit || r2 < R2; });
    return hit;
  }
  /// Sets the largest grain radius the index must cover (default 0.5 mm).
  void set_max_grain_radius_m(real r) {
    require_positive("max_grain_radius_m", r);
    reach_ = r;
  }
  /// A fragment inherits its parent's first contact.
  void adopt(id_t child, id_t parent) {
    const auto c = static_cast<std::size_t>(child);
    if (c >= first_contact_.size()) first_contact_.resize(c + 1024, std::numeric_limits<float>::quiet_NaN());
    first_contact_[c] = first_contact_s(parent);
  }
  /// Time of the grain's first sweep of a parcel (NaN: never).
  real first_contact_s(id_t gid) const noexcept {
    const auto k = static_cast<std::size_t>(gid);
    return k < first_contact_.size() ? static_cast<real>(first_contact_[k]) : std::numeric_limits<real>::quiet_NaN();
  }

  /// Adds a parcel (tests; the inflow emits its own).
  void add_parcel(const vec3& x, const vec3& v, real mass_kg) {
    require_positive("mass_kg", mass_kg);
    x_.push_back(x), v_.push_back(v), m_.push_back(mass_kg), dead_.push_back(0);
    balance_.emitted_kg += mass_kg;
    balance_.present_kg += mass_kg;
  }

  std::size_t size() const noexcept { return x_.size(); }
  std::span<const vec3> positions() const noexcept { return x_; }
  std::span<const vec3> velocities() const noexcept { return v_; }
  std::span<const real> masses() const noexcept { return m_; }
  real parcel_mass_kg() const noexcept { return parcel_mass_; }
  /// Momentum of the parcels present (those swept this step still count until the next step).
  vec3 momentum_kg_m_s() const noexcept {
    vec3 P = vec3::Zero();
    for (std::size_t k = 0; k < x_.size(); ++k)
      if (!dead_[k]) P += m_[k] * v_[k];
    return P;
  }
  /// Momentum carried off by the water shed from grains (each swept parcel at its grain's velocity).
  const vec3& shed_momentum_kg_m_s() const noexcept { return momentum_shed_; }
  /// Impulse on the grains of the last sweep (N s), and the parcels swept then and in all.
  const vec3& impulse_on_grains_N_s() const noexcept { return impulse_grains_; }
  std::size_t swept_last_step() const noexcept { return swept_now_; }
  long long swept_total() const noexcept { return swept_total_; }
  spray_edge_balance balance() const noexcept {
    spray_edge_balance b = balance_;
    b.present_kg = 0;
    for (std::size_t k = 0; k < x_.size(); ++k)
      if (!dead_[k]) b.present_kg += m_[k];
    return b;
  }
  const spray_edge_options& options() const noexcept { return p_; }

 private:
  real uniform() noexcept {  // xorshift64*, (0, 1]
    rng_ ^= rng_ >> 12, rng_ ^= rng_ << 25, rng_ ^= rng_ >> 27;
    return (static_cast<real>((rng_ * 0x2545F4914F6CDD1DULL) >> 11) + 1) * 0x1.0p-53;
  }
  /// The parcels of `dt` of inflow (mass carried over between steps), spread over the step's
  /// travel U dt above the inflow plane plus `offset`.
  void emit(real dt, real offset) {
    if (!(p_.mist_mass_flow_kg_s > 0) || !(dt > 0)) return;
    carry_kg_ += p_.mist_mass_flow_kg_s * dt;
    const real U = p_.jet_speed_m_s, b = p_.gaussian_width_m(p_.z_inflow_m), rc = p_.core_radius_m;
    const real rcut = p_.cutoff_radius_m(p_.z_inflow_m), rj = p_.jet_radius_m(p_.z_inflow_m);
    // r > r_c drawn from the Gaussian's tail: P(r > s) = exp(-(s^2 - r_c^2) / b^2), cut at rcut
    // (the cut mass, exp(-(rcut^2 - r_c^2) / b^2) of the mist, is redrawn: the mist's mass flow is
    // the given one)
    const real umin = rcut > rc ? std::exp(-(rcut * rcut - rc * rc) / (b * b)) : 1.0;
    while (carry_kg_ >= parcel_mass_ && parcel_mass_ > 0) {
      carry_kg_ -= parcel_mass_;
      const real u = umin + (1 - umin) * uniform();
      const real r = std::sqrt(rc * rc - b * b * std::log(u));
      const real phi = 2 * units::pi * uniform();
      const real z = p_.z_inflow_m + offset + U * dt * uniform();
      const real vr = U * tan_beta_ * r / rj;
      x_.push_back(vec3(r * std::cos(phi), r * std::sin(phi), z));
      v_.push_back(vec3(vr * std::cos(phi), vr * std::sin(phi), U));
      m_.push_back(parcel_mass_);
      dead_.push_back(0);
      balance_.emitted_kg += parcel_mass_;
    }
  }
  real wall_radius_m(real z) const noexcept {
    const auto& w = p_.wall_profile;
    if (w.empty()) return std::numeric_limits<real>::infinity();
    if (z <= w.front()[1]) return w.front()[0];
    for (std::size_t k = 1; k < w.size(); ++k)
      if (z <= w[k][1]) return w[k - 1][0] + (z - w[k - 1][1]) / (w[k][1] - w[k - 1][1]) * (w[k][0] - w[k - 1][0]);
    return w.back()[0];
  }
  void remove_out() {
    std::size_t n = 0;
    for (std::size_t k = 0; k < x_.size(); ++k) {
      if (dead_[k]) continue;  // swept: already counted
      const real r = std::hypot(x_[k].x(), x_[k].y()), z = x_[k].z();
      if (z > p_.z_end_m) { balance_.left_end_kg += m_[k]; continue; }
      if (r > p_.domain_radius_m) { balance_.left_radius_kg += m_[k]; continue; }
      if (r > wall_radius_m(z)) { balance_.on_wall_kg += m_[k]; continue; }
      x_[n] = x_[k], v_[n] = v_[k], m_[n] = m_[k], dead_[n] = 0;
      ++n;
    }
    x_.resize(n), v_.resize(n), m_.resize(n), dead_.resize(n);
  }
  /// Counting sort of the parcels into cells of size >= reach_ over their bounding box (at most
  /// about 4 cells per parcel: the cell grows for a sparse spread-out mist).
  void index() {
    const std::size_t n = x_.size();
    if (!n) return;
    lo_ = hi_ = x_[0];
    for (const vec3& q : x_) lo_ = lo_.cwiseMin(q), hi_ = hi_.cwiseMax(q);
    cell_ = reach_;
    for (;;) {
      for (int a = 0; a < 3; ++a) dims_[a] = static_cast<long>((hi_[a] - lo_[a]) / cell_) + 1;
      if (static_cast<double>(dims_[0]) * static_cast<double>(dims_[1]) * static_cast<double>(dims_[2]) <= 4.0 * static_cast<double>(n) + 4096) break;
      cell_ *= 1.5;
    }
    const auto nc = static_cast<std::size_t>(dims_[0] * dims_[1] * dims_[2]);
    start_.assign(nc + 1, 0);
    cell_of_.resize(n);
    for (std::size_t k = 0; k < n; ++k) ++start_[(cell_of_[k] = cell_index(x_[k])) + 1];
    for (std::size_t c = 0; c < nc; ++c) start_[c + 1] += start_[c];
    order_.resize(n);
    fill_.assign(start_.begin(), start_.end() - 1);
    for (std::size_t k = 0; k < n; ++k) order_[fill_[cell_of_[k]]++] = k;
  }
  std::size_t cell_index(const vec3& q) const noexcept {
    long c[3];
    for (int a = 0; a < 3; ++a) c[a] = std::clamp(static_cast<long>((q[a] - lo_[a]) / cell_), 0L, dims_[a] - 1);
    return static_cast<std::size_t>((c[2] * dims_[1] + c[1]) * dims_[0] + c[0]);
  }
  /// f(parcel, r^2) for the parcels in the 27 cells about q (every parcel within reach_ of q).
  template <class F>
  void near(const vec3& q, F&& f) const {
    if (order_.size() != x_.size() || x_.empty()) return;  // parcels added since the last index() are not seen until the next
    long c[3];
    for (int a = 0; a < 3; ++a) {
      const real u = (q[a] - lo_[a]) / cell_;
      if (!(u > -1 && u < static_cast<real>(dims_[a]) + 1)) return;  // away from every parcel
      c[a] = static_cast<long>(std::floor(u));
    }
    for (long k = std::max(0L, c[2] - 1); k <= std::min(dims_[2] - 1, c[2] + 1); ++k)
      for (long j = std::max(0L, c[1] - 1); j <= std::min(dims_[1] - 1, c[1] + 1); ++j)
        for (long i = std::max(0L, c[0] - 1); i <= std::min(dims_[0] - 1, c[0] + 1); ++i) {
          const auto cc = static_cast<std::size_t>((k * dims_[1] + j) * dims_[0] + i);
          for (std::size_t s = start_[cc]; s < start_[cc + 1]; ++s) {
            const std::size_t p = order_[s];
            f(p, (x_[p] - q).squaredNorm());
          }
        }
  }

  spray_edge_options p_;
  real tan_beta_ = 0, parcel_mass_ = 0, carry_kg_ = 0, reach_ = 0.5e-3;
  std::uint64_t rng_ = 1;
  std::vector<vec3> x_, v_;
  std::vector<real> m_;
  std::vector<std::uint8_t> dead_;
  vec3 lo_ = vec3::Zero(), hi_ = vec3::Zero();
  real cell_ = 1;
  long dims_[3] = {1, 1, 1};
  std::vector<std::size_t> start_, fill_, cell_of_, order_;
  spray_edge_balance balance_;
  vec3 impulse_grains_ = vec3::Zero(), momentum_shed_ = vec3::Zero();
  std::size_t swept_now_ = 0;
  long long swept_total_ = 0;
  std::vector<float> first_contact_;
};

}  // namespace awj::coupling
