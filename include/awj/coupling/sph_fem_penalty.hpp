// awj/coupling/sph_fem_penalty.hpp: SPH water against the live surface of an FEM body, two-way
// penalty contact, momentum conserving to round-off.
//
//   awj::Simulation<MySPH, awj::none, MyFEM, coupling::SphFemPenalty> sim(water, none{}, plate, {});
//
// The same contact as coupling::SphDemPenalty with the FEM surface in place of the grain: each
// fluid particle is a small sphere of contact radius s = gap_factor dx (dx / 2: the water's
// continuum edge then lies on the surface) that the surface pushes out along the contact normal
// when they overlap by d (the faces, features and smooth-angle merge of coupling/fem_surface.hpp,
// as for DEM grains):
//   F_j = max(0, k d - c v_n) n on the particle, v_n = (v_j - v_face) . n,
//   k = stiffness_factor rho0 c0^2 dx (the water's bulk modulus over one particle),
//   c = 2 zeta sqrt(k m_j) (zeta = damping_ratio, 0.1), no attraction, no friction (water carries
//   no shear stress at contact).
// The reaction -F_j goes to the face's nodes by the linear shape functions at the contact point.
// Both sides get the force of t^n as the impulse h F, h = (dt^(n-1/2) + dt^(n+1/2)) / 2: the
// particle's velocity is kicked before the SPH step (as coupling::DemFemContact kicks grains) and
// the FEM takes F through add_coupling_force() (its central-difference kick is by h); that is the
// leapfrog update of the contact force, and the momentum of water plus body is conserved to
// round-off. The law sees the particle's velocity of t^n predicted with its last contact force
// and the face's from fem::Solver::velocity_at_time_m_s.
// With f_k = 1 an impact at v overlaps by about (v / c0) dx and a standing pressure p by
// (p / (rho0 c0^2)) dx (SphDemPenalty's header); the contact's period 2 pi dx / c0 is many SPH
// acoustic steps, and stable_dt(sim) returns dt_fraction of it in case f_k is raised. The kick
// changes the particles' speeds after the global step is chosen, and the SPH refuses a step above
// its acoustic limit cfl h / max(c + |v|): stable_dt(sim) therefore evaluates the same contact
// forces and returns that limit with |v| + h |F| / m for the particles in contact (h bounded by
// the step the SPH allows in the current state), so the kicked SPH always accepts the step.
// The contact's rise and ringing: the first layer of an impact is stopped by the spring within
// about dx / c0, before the water behind it is compressed; the load then rings about the water's
// pressure with a period of about 5 dx / c0 (0.57-1.17 of it within 6 dx / c0 of the contact,
// within 18 % after 4.5 dx / c0, decaying over a few periods at damping_ratio 0.1): the
// water-hammer load is the time mean, not an instant value (docs/validation/sph-fem.md).
// A particle whose centre reaches the surface (overlap above s) raises awj::instability_error.
// The fluid loop is serial (a deterministic scatter into the nodes); particles whose contact
// sphere is outside the box of the body's surface are skipped at once.
#pragma once
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "../core/errors.hpp"
#include "../core/soa.hpp"
#include "../core/types.hpp"
#include "../core/units.hpp"
#include "../io/checkpoint.hpp"
#include "../sph/boundary.hpp"
#include "../sph/options.hpp"
#include "fem_surface.hpp"
#include "sph_dem_penalty.hpp"

namespace awj::coupling {

struct sph_fem_penalty_options {
  real stiffness_factor = 1.0;  ///< f_k in k = f_k rho0 c0^2 dx
  real gap_factor = 0.5;        ///< water particle contact radius s = gap_factor * dx
  real damping_ratio = 0.1;     ///< zeta of the normal dashpot (fraction of critical)
  real dt_fraction = 0.1;       ///< stable_dt = dt_fraction * contact period of the lightest particle
  real smooth_angle_deg = 20;   ///< as dem_fem_contact_options::smooth_angle_deg
};

class SphFemPenalty {
 public:
  explicit SphFemPenalty(sph_fem_penalty_options p = {}) : p_(p) {
    detail::validate_water_penalty(p_);
    if (!(p_.smooth_angle_deg >= 0 && p_.smooth_angle_deg < 90)) throw invalid_argument("smooth_angle_deg", p_.smooth_angle_deg, "[0, 90)");
    cos_smooth_ = p_.smooth_angle_deg > 0 ? std::cos(p_.smooth_angle_deg * units::pi / 180) : 2;
  }

  template <class SPH>
  real stiffness_N_m(const SPH& sph) const { return detail::water_penalty_stiffness_N_m(p_, sph); }
  template <class SPH>
  real contact_radius_m(const SPH& sph) const { return p_.gap_factor * sph.options().dx_m; }

  /// The contact's bound on the step: dt_fraction of the lightest particle's period on the
  /// spring, and the SPH's acoustic limit with the speeds the particles in contact will have
  /// after this step's contact kick (header): the kick raises |v| after the global step is
  /// chosen, and the SPH refuses a step above its own limit.
  template <class Sim>
  real stable_dt(Sim& sim) {
    auto& sph = sim.sph();
    auto& fem = sim.fem();
    const real dt_spring = detail::water_penalty_stable_dt(p_, sph);
    // an upper bound of the step to come, hence of the kick's h; a smaller step kicks less
    const real cmax = contact_signal_speed_m_s(sph, fem, std::min(dt_spring, sph.stable_dt()));
    if (!(cmax > 0)) return dt_spring;
    return std::min(dt_spring, sph.options().cfl * sph.options().h_m / cmax);
  }
  /// stable_dt's acoustic part: the largest c + |v| + h_up |F| / m over the fluid particles of
  /// the SPH store in contact with the body's surface (0 when none), h_up = (dt_prev + dt_up) / 2
  /// for an upper bound dt_up of the step to come. The body: an FEM solver or the part of its
  /// surface near the particles (awj::mpi::SphFemPenaltyDecomposition passes that).
  template <class SPH, class FEM>
  real contact_signal_speed_m_s(SPH& sph, FEM& fem, real dt_up) {
    if (!prepare(fem, sph)) return 0;
    const real h_up = 0.5 * (dt_prev_ + dt_up);
    const auto& P = std::as_const(sph.particles());
    const auto v = P.template span<awj::field::velocity<3>>();
    const auto m = P.template span<awj::field::mass>();
    const auto c = P.template span<sph::field::sound_speed>();
    real cmax = 0;
    each_contact(sph, fem, [&](std::size_t j, const vec3& F) { cmax = std::max(cmax, std::max<real>(c[j], 0) + v[j].norm() + h_up * F.norm() / m[j]); });
    return cmax;
  }

  template <class Sim>
  void before_step(Sim& sim, real dt) {
    evaluate(sim.sph(), sim.fem(), dt);
  }
  /// before_step's work on an SPH solver and a body (an FEM solver, or the part of its surface
  /// near the particles as awj::mpi::SphFemPenaltyDecomposition passes). owned: per particle of
  /// the SPH store, 1 for a particle whose reaction goes to the body, 0 for a ghost copy of
  /// another rank's particle (kicked alike from the same states; its reaction is its owner's and
  /// it is not counted in the sums); nullptr: every particle.
  template <class SPH, class FEM>
  void evaluate(SPH& sph, FEM& fem, real dt, const char* owned = nullptr) {
    const real h = 0.5 * (dt_prev_ + dt);
    force_water_ = force_body_ = vec3::Zero();
    contacts_ = 0;
    max_overlap_ = 0;
    energy_in_contact_ = 0;
    if (!prepare(fem, sph)) {
      loads_.clear();
      dt_prev_ = dt;
      fem.set_coupling_energy_scale_J(0);
      return;
    }
    auto& P = sph.particles();
    const auto v = P.template span<awj::field::velocity<3>>();
    const auto m = std::as_const(P).template span<awj::field::mass>();
    const auto ids = std::as_const(P).template span<awj::field::id>();
    next_.clear();
    each_contact(sph, fem, [&](std::size_t j, const vec3& F) {
      if (!owned || owned[j]) {
        // a receiver of the reactions that sums them across ranks is told whose they are
        if constexpr (requires { fem.begin_grain(ids[j]); }) fem.begin_grain(ids[j]);
        for (std::size_t q = 0; q < touches_.size(); ++q) {
          const auto& t = touches_[q];
          const auto& qd = surf_.face(t.quad);
          for (int i = 0; i < 4; ++i)
            if (t.w[static_cast<std::size_t>(i)] != 0) fem.add_coupling_force(qd.n[static_cast<std::size_t>(i)], -t.w[static_cast<std::size_t>(i)] * touch_force_[q]);
          ++contacts_;
          max_overlap_ = std::max(max_overlap_, t.overlap / contact_radius_m(sph));
        }
        energy_in_contact_ += 0.5 * m[j] * v[j].squaredNorm();
        force_water_ += F;
        force_body_ -= F;
      }
      v[j] += (h / m[j]) * F;
      next_.push_back({ids[j], F});
    });
    loads_.swap(next_);
    dt_prev_ = dt;
    std::sort(loads_.begin(), loads_.end(), [](const particle_load& a, const particle_load& b) { return a.id < b.id; });
    // the energy the water in contact can put in: the scale of the FEM's energy checks (as the
    // grains' in DemFemContact; the FEM keeps the largest scale it has seen)
    fem.set_coupling_energy_scale_J(energy_in_contact_);
  }

  /// Sums of the contact forces of the last evaluation on the water and on the body (N): equal
  /// and opposite to round-off.
  const vec3& force_on_water_N() const noexcept { return force_water_; }
  const vec3& force_on_body_N() const noexcept { return force_body_; }
  /// Particle-face contacts of the last evaluation, and the largest overlap over s.
  std::size_t contacts() const noexcept { return contacts_; }
  real max_overlap_ratio() const noexcept { return max_overlap_; }
  const sph_fem_penalty_options& options() const noexcept { return p_; }

  /// A particle in contact at the last evaluation with its contact force of then.
  struct particle_load {
    id_t id;
    vec3 force_N;
  };
  /// The contact's memory: the particles in contact at the last evaluation (by id, ascending) and
  /// the step of then. set_loads: a memory to take over (sorted by id; a decomposition gives each
  /// rank the loads of the particles it holds after they change ranks).
  const std::vector<particle_load>& loads() const noexcept { return loads_; }
  void set_loads(std::vector<particle_load> l) {
    if (!std::is_sorted(l.begin(), l.end(), [](const particle_load& a, const particle_load& b) { return a.id < b.id; }))
      throw invalid_argument("SPH-FEM penalty loads", "not sorted by id", "ascending particle ids");
    loads_ = std::move(l);
  }
  /// The kinetic energy of the particles in contact at the last evaluation (J; the owned ones).
  real energy_in_contact_J() const noexcept { return energy_in_contact_; }

  // The state: the particles in contact with their last force (by id) and the previous step.
  void save(io::checkpoint_writer& w, const std::string& p) const {
    w.text(p + ".kind", "awj::coupling::SphFemPenalty");
    w.vector(p + ".loads", loads_);
    w.value<real>(p + ".dt_prev_s", dt_prev_);
  }
  void load(const io::checkpoint_reader& r, const std::string& p) {
    if (r.text(p + ".kind") != "awj::coupling::SphFemPenalty") throw io_error(r.origin(), "section '" + p + "' is not an SPH-FEM penalty contact");
    auto l = r.template vector<particle_load>(p + ".loads");
    const auto dtp = r.template value<real>(p + ".dt_prev_s");
    if (!std::isfinite(dtp) || dtp < 0) throw io_error(r.origin(), "SPH-FEM penalty checkpoint: previous step out of range");
    if (!std::is_sorted(l.begin(), l.end(), [](const particle_load& a, const particle_load& b) { return a.id < b.id; }))
      throw io_error(r.origin(), "SPH-FEM penalty checkpoint: particles in contact not sorted");
    loads_ = std::move(l);
    dt_prev_ = dtp;
    surf_.invalidate();
  }

 private:
  static constexpr auto fluid = static_cast<std::uint8_t>(sph::kind::fluid);

  // The body's surface indexed at its current positions; false when it has none.
  template <class FEM, class SPH>
  bool prepare(FEM& fem, const SPH& sph) {
    surf_.refresh(fem, no_regions_);
    if (surf_.empty()) return false;
    surf_.build(fem, contact_radius_m(sph));
    return true;
  }
  // Calls fn(j, F) for every fluid particle j in contact, with its contact force F of t^n (the
  // header's law; touches_ holds its touches and touch_force_ their forces).
  // Changes no state but the surface index's scratch: stable_dt and before_step see the same forces.
  template <class SPH, class FEM, class Fn>
  void each_contact(SPH& sph, FEM& fem, Fn&& fn) {
    const real k = stiffness_N_m(sph), s = contact_radius_m(sph), dt_last = dt_prev_;
    const auto& P = std::as_const(sph.particles());
    const auto x = P.template span<awj::field::position<3>>();
    const auto v = P.template span<awj::field::velocity<3>>();
    const auto m = P.template span<awj::field::mass>();
    const auto ids = P.template span<awj::field::id>();
    const auto kd = sph.kinds();
    for (std::size_t j = 0; j < x.size(); ++j) {
      if (kd[j] != fluid || !surf_.near(x[j], s)) continue;
      surf_.touches(fem.positions(), x[j], s, cos_smooth_, touches_);
      if (touches_.empty()) continue;
      // v^n of the particle: its last contact force's missing half kick added (header)
      vec3 v_law = v[j];
      const auto old = std::lower_bound(loads_.begin(), loads_.end(), ids[j], [](const particle_load& l, id_t i) { return l.id < i; });
      if (old != loads_.end() && old->id == ids[j]) v_law += (0.5 * dt_last / m[j]) * old->force_N;
      const real c = 2 * p_.damping_ratio * std::sqrt(k * m[j]);
      vec3 F = vec3::Zero();
      touch_force_.clear();
      for (const auto& t : touches_) {
        if (t.overlap > s)  // the centre is past the surface: reported, never passed through
          throw instability_error(sph.steps() + 1, sph.time_s(), "water particle id " + std::to_string(ids[j]) + " on FEM element " +
                                      std::to_string(surf_.face(t.quad).element),
                                  "overlap / contact radius", t.overlap / s, "1 (the particle's centre reached the surface)");
        const auto& qd = surf_.face(t.quad);
        vec3 vface = vec3::Zero();
        for (int i = 0; i < 4; ++i)
          if (t.w[static_cast<std::size_t>(i)] != 0) vface += t.w[static_cast<std::size_t>(i)] * fem.velocity_at_time_m_s(qd.n[static_cast<std::size_t>(i)]);
        const real fn_ = std::max<real>(0, k * t.overlap - c * (v_law - vface).dot(t.normal));
        touch_force_.push_back(fn_ * t.normal);
        F += touch_force_.back();
      }
      fn(j, F);
    }
  }

  sph_fem_penalty_options p_;
  real cos_smooth_ = 2;
  FemSurfaceIndex surf_;
  std::vector<FemSurfaceIndex::touch> touches_;
  std::vector<int> no_regions_;
  std::vector<particle_load> loads_, next_;  // the last evaluation's forces (by id); the one being made
  std::vector<vec3> touch_force_;              // each_contact: the force of each of touches_
  real dt_prev_ = 0, energy_in_contact_ = 0;
  vec3 force_water_ = vec3::Zero(), force_body_ = vec3::Zero();
  std::size_t contacts_ = 0;
  real max_overlap_ = 0;
};

}  // namespace awj::coupling
