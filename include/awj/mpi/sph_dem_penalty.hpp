// awj/mpi/sph_dem_penalty.hpp: two-way SPH-DEM penalty contact across MPI ranks
// (coupling::SphDemPenalty between an awj::mpi::SphDecomposition and an
// awj::mpi::DemDecomposition). Needs MPI and Zoltan (the in-tree target awj_zoltan); not part of
// <awj/awj.hpp>.
//
//   awj::mpi::SphDecomposition water(comm, sph_solver);  water.distribute();
//   awj::mpi::DemDecomposition grains(comm, dem_solver); grains.distribute();
//   awj::mpi::SphDemPenaltyDecomposition c(comm, water, grains, coupling::SphDemPenalty{});
//   for (...) c.step();                              // the global stable step, as awj::Simulation's
//
// The design of mpi/sph_dem.hpp (SphDemDragDecomposition), with the penalty's reach in place of
// the kernel support. Each phase keeps its own partition. A step: every rank sends the box of its
// owned grains, each grown by its reach R_g + s (s = gap_factor dx, the water particle's contact
// radius), to all (MPI_Allgather, 7 doubles a rank); each rank sends every rank whose box holds
// some of its owned fluid particles those particles (id, position, velocity, density, pressure,
// mass; one all-to-all); the receiving rank indexes them and evaluates the penalty for its owned
// grains only (SphDemPenalty::evaluate with the DEM's owned mask, the stiffness and contact radius
// from the rank's own SPH solver, the same on every rank): every fluid particle within the reach
// of an owned grain is there, so each grain-particle pair of the one-rank run is evaluated once,
// by the grain's owner, from the same states. The grain's force is its external force; the
// particle's share F_j / m_j, accumulated per received particle on the grain's rank, goes back to
// the particle's owner (one all-to-all), which sets its external acceleration to the ranks' shares
// added in rank order (zeroed first, as the one-rank coupling does); the SPH decomposition sends
// the ghosts theirs. Then the water steps and the grains.
// Equal to the one-rank run to round-off: a grain's force sums the same pair forces in another
// order (the received particles' index), a particle's acceleration is the same terms grouped by
// rank; the SPH decomposition is itself equal to round-off (mpi/sph.hpp). Every pair force enters
// the grain (-F_j) and the particle (m_j a_j = F_j) once, so the momentum of water plus grains is
// conserved to round-off whichever ranks the pair's sides are on.
// The step bound: SphDemPenalty's (dt_fraction of the period of the lightest fluid particle on
// the spring), the lightest over all ranks, with the water's and the grains'.
// Failures in the penalty on any rank are raised on every rank as awj::mpi_error "awj: rank R: ...".
#pragma once
#include <mpi.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <exception>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "../core/errors.hpp"
#include "../coupling/sph_dem_penalty.hpp"
#include "checks.hpp"
#include "exchange.hpp"
#include "sph_dem.hpp"

namespace awj::mpi {

template <class SphD, class DemD>
class SphDemPenaltyDecomposition {
 public:
  using coupling_type = coupling::SphDemPenalty;
  using water_solver = typename SphD::solver_type;

  /// water and grains: decompositions over the same communicator, distributed; penalty: the same
  /// on every rank.
  SphDemPenaltyDecomposition(MPI_Comm comm, SphD& water, DemD& grains, coupling_type penalty)
      : comm_(comm), sph_(water), dem_(grains), c_(std::move(penalty)), x_(water.solver()) {
    MPI_Comm_rank(comm_, &rank_);
    MPI_Comm_size(comm_, &size_);
    detail::require_distributed(comm_, water.layer_builds(), "the water decomposition");
    detail::require_distributed(comm_, grains.layer_builds(), "the grain decomposition");
  }
  SphDemPenaltyDecomposition(const SphDemPenaltyDecomposition&) = delete;
  SphDemPenaltyDecomposition& operator=(const SphDemPenaltyDecomposition&) = delete;

  coupling_type& coupling() noexcept { return c_; }
  real time_s() const noexcept { return time_; }
  std::int64_t steps() const noexcept { return steps_; }

  /// The global stable step: the water's, the grains' and the penalty's (as awj::Simulation
  /// takes the minimum over the three). Collective.
  real stable_dt() {
    double b = penalty_bound(), g = 0;
    detail::check(MPI_Allreduce(&b, &g, 1, MPI_DOUBLE, MPI_MIN, comm_), "MPI_Allreduce");
    return std::min<real>(g, std::min<real>(sph_.stable_dt(), dem_.stable_dt()));
  }
  real step() { return step(stable_dt()); }
  /// One step of dt_s: the penalty of t^n, then the water and the grains. Collective.
  real step(real dt_s) {
    detail::require_common_step(comm_, dt_s);
    const real s = c_.contact_radius_m(sph_.solver());
    const auto r = std::as_const(dem_.solver().grains()).template span<awj::field::radius>();
    x_.gather(comm_, sph_, detail::owned_grain_boxes(comm_, dem_, [&](std::size_t i) { return r[i] + s; }));
    detail::evaluate_and_return(comm_, rank_, x_, c_, sph_, dem_);
    sph_.step(dt_s);
    dem_.step(dt_s);
    time_ += dt_s;
    ++steps_;
    return dt_s;
  }

  /// The sums over all ranks of the last evaluation's contact forces on the grains and on the
  /// water (N; equal and opposite to round-off), its grain-particle contacts and its largest
  /// overlap over s. Collective.
  struct totals {
    vec3 force_on_grains_N, force_on_water_N;
    long long contacts;
    real max_overlap_ratio;
  };
  totals last_evaluation() {
    double v[7] = {0, 0, 0, 0, 0, 0, static_cast<double>(c_.contacts())}, g[7], o = c_.max_overlap_ratio(), go = 0;
    for (int a = 0; a < 3; ++a) v[a] = c_.force_on_grains_N()[a], v[3 + a] = c_.force_on_water_N()[a];
    detail::check(MPI_Allreduce(v, g, 7, MPI_DOUBLE, MPI_SUM, comm_), "MPI_Allreduce");
    detail::check(MPI_Allreduce(&o, &go, 1, MPI_DOUBLE, MPI_MAX, comm_), "MPI_Allreduce");
    return {vec3(g[0], g[1], g[2]), vec3(g[3], g[4], g[5]), static_cast<long long>(g[6]), go};
  }

  /// The momentum of the owned fluid particles and of the owned grains (kg m/s), each with the
  /// sum of its |m v| (its round-off scale). Collective.
  struct momenta {
    vec3 water_kg_m_s, grains_kg_m_s;
    real water_scale_kg_m_s, grains_scale_kg_m_s;
  };
  momenta momentum_parts() {
    double v[8] = {0, 0, 0, 0, 0, 0, 0, 0}, g[8];
    auto add = [&](double* w, const vec3& q) {
      w[0] += q[0], w[1] += q[1], w[2] += q[2];
      w[3] += q.cwiseAbs().sum();
    };
    const auto& s = sph_.solver();
    const auto own = sph_.owned();
    for (std::size_t j = 0; j < s.size(); ++j)
      if (own[j] && s.kinds()[j] == static_cast<std::uint8_t>(sph::kind::fluid)) add(v, s.masses()[j] * s.velocities()[j]);
    const auto& gr = dem_.solver().grains();
    const auto gv = gr.template span<awj::field::velocity<3>>();
    const auto gm = gr.template span<awj::field::mass>();
    const auto gown = dem_.owned();
    for (std::size_t i = 0; i < gv.size(); ++i)
      if (gown[i]) add(v + 4, gm[i] * gv[i]);
    detail::check(MPI_Allreduce(v, g, 8, MPI_DOUBLE, MPI_SUM, comm_), "MPI_Allreduce");
    return {vec3(g[0], g[1], g[2]), vec3(g[4], g[5], g[6]), g[3], g[7]};
  }
  /// The total momentum of the owned water and the owned grains (kg m/s) with the sum of their
  /// |m v|. Collective.
  std::pair<vec3, real> momentum_kg_m_s() {
    const momenta m = momentum_parts();
    return {m.water_kg_m_s + m.grains_kg_m_s, m.water_scale_kg_m_s + m.grains_scale_kg_m_s};
  }
  /// Water particles this rank sent to other ranks' grains, and reactions it sent back to other
  /// ranks' particles, so far.
  long long remote_particles() const noexcept { return x_.remote_particles; }
  long long remote_reactions() const noexcept { return x_.remote_reactions; }

 private:
  // SphDemPenalty::stable_dt's bound over this rank's fluid particles (owned and ghosts)
  real penalty_bound() { return coupling::detail::water_penalty_stable_dt(c_.options(), sph_.solver()); }

  MPI_Comm comm_;
  SphD& sph_;
  DemD& dem_;
  coupling_type c_;
  int rank_ = 0, size_ = 1;
  detail::water_exchange<water_solver> x_;
  real time_ = 0;
  std::int64_t steps_ = 0;
};

}  // namespace awj::mpi
