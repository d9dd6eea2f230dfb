// awj/mpi/sph_fem_penalty.hpp: SPH water against the live surface of an FEM body across MPI ranks
// (coupling::SphFemPenalty between an awj::mpi::SphDecomposition and an
// awj::mpi::FemDecomposition). Needs MPI and Zoltan (the in-tree target awj_zoltan); not part of
// <awj/awj.hpp>.
//
//   awj::mpi::SphDecomposition water(comm, sph_solver);  water.distribute();
//   awj::mpi::FemDecomposition<Model, Eos, HG> body(comm, mesh, model, eos, hg, dmg, fem_opt);
//   awj::mpi::SphFemPenaltyDecomposition c(comm, water, body, coupling::SphFemPenalty{});
//   for (...) c.step();                          // the global stable step, as awj::Simulation's
//
// Each phase keeps its own partition. A step: every rank sends the box of the fluid particles it
// holds (owned and ghosts), grown by the contact radius s, to all (MPI_Allgather, 7 doubles a
// rank); each rank sends every rank whose box meets a live exterior face of an element it owns
// that face with its nodes' states and holders (one all-to-all; the machinery of mpi/dem_fem.hpp:
// detail::pack_surface_faces, detail::remote_surface, faces in the serial surface's order). Each
// rank then evaluates the contact (SphFemPenalty::evaluate) for every fluid particle it holds:
// every face within s of one of them is there, so a particle's touches and force are the serial
// run's for the same states. The particle's velocity is kicked by the contact (as the one-rank
// coupling does) on every rank holding it, owner and ghost copies alike, from the same states: the
// ghosts stay their owners' copies, as mpi/sph.hpp needs. Only the owner's evaluation puts the
// reactions on the face's nodes: they go to every rank holding the node
// (FemDecomposition::node_holders) and are added there sorted by (node, particle id, order within
// the particle) (detail::route_reactions), so every copy of a node gets the same coupling force,
// summed in an order independent of the decomposition. The FEM's coupling energy scale is the
// owners' kinetic energy in contact summed over the ranks. Then the water steps and the body.
// The contact's memory (each particle's last force, for the law's velocity of t^n) is kept per
// rank for the particles it holds; after every SPH layer build (the only time particles change
// ranks or become ghosts) each rank takes the entries of the particles it holds from their
// owners' (MPI_Allgatherv; one entry per particle in contact), so every copy of a particle is
// kicked from its owner's memory and state alike.
// The step bound (stable_dt): the water's, the body's and the contact's, the last as
// SphFemPenalty::stable_dt gives it for the whole scene: dt_fraction of the lightest fluid
// particle's period on the spring (the minimum over the ranks) and the SPH's acoustic limit with
// the speeds of the particles in contact after the kick (the maximum over the ranks), from a face
// exchange of its own (collective, as step()).
// Equal to the one-rank run to round-off: a particle's contact force is the serial's from the
// same states, a node's coupling force sums the same terms in particle-id order where the
// one-rank run takes its particles' store order, and the SPH decomposition is itself equal to
// round-off (mpi/sph.hpp). Every contact force enters the particle (its owner's h F) and the
// nodes (-h w F over the holders of each, each holder stepping its copy alike) once, so the
// momentum of water plus body is conserved to round-off whichever ranks hold the particle, the
// face and the nodes.
// Failures: an exception on a rank during the contact (a particle's centre reaching the surface,
// a bad face) is raised on every rank as awj::mpi_error "awj: rank R: ..." before any phase steps.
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
#include "../coupling/sph_fem_penalty.hpp"
#include "dem_fem.hpp"
#include "checks.hpp"
#include "exchange.hpp"
#include "sph_dem.hpp"

namespace awj::mpi {

template <class SphD, class FemD>
class SphFemPenaltyDecomposition {
 public:
  using coupling_type = coupling::SphFemPenalty;
  using particle_load = coupling_type::particle_load;

  /// water and body: decompositions over the same communicator, set up alike on every rank (the
  /// water distributed); penalty: the same on every rank.
  SphFemPenaltyDecomposition(MPI_Comm comm, SphD& water, FemD& body, coupling_type penalty)
      : comm_(comm), sph_(water), fem_(body), c_(std::move(penalty)), layers_seen_(water.layer_builds()) {
    MPI_Comm_rank(comm_, &rank_);
    MPI_Comm_size(comm_, &size_);
    detail::require_distributed(comm_, water.layer_builds(), "the water decomposition");
    const auto ids = sph_.solver().ids();
    for (std::size_t j = 0; j < ids.size(); ++j)
      if (sph_.owned()[j]) owned_before_.push_back(ids[j]);
    std::sort(owned_before_.begin(), owned_before_.end());
  }
  SphFemPenaltyDecomposition(const SphFemPenaltyDecomposition&) = delete;
  SphFemPenaltyDecomposition& operator=(const SphFemPenaltyDecomposition&) = delete;

  coupling_type& coupling() noexcept { return c_; }
  SphD& water() noexcept { return sph_; }
  FemD& body() noexcept { return fem_; }
  real time_s() const noexcept { return time_; }
  std::int64_t steps() const noexcept { return steps_; }

  /// The global stable step: the minimum of the water's, the body's and the contact's bounds (as
  /// awj::Simulation::stable_dt over the same three). Collective.
  real stable_dt() {
    if (sph_.layer_builds() != layers_seen_) follow_particles();
    double spring = coupling::detail::water_penalty_stable_dt(c_.options(), sph_.solver()), gspring = 0;
    detail::check(MPI_Allreduce(&spring, &gspring, 1, MPI_DOUBLE, MPI_MIN, comm_), "MPI_Allreduce");
    const real dt_sph = sph_.stable_dt(), dt_fem = fem_.stable_dt_s();
    std::string failure = exchange_faces();
    double cmax = 0, gcmax = 0;
    if (failure.empty()) {
      try {
        cmax = c_.contact_signal_speed_m_s(sph_.solver(), surf_, std::min<real>(gspring, dt_sph));
      } catch (const std::exception& e) {
        failure = detail::rank_failure(rank_, e);
      }
    }
    detail::raise_everywhere(comm_, failure);
    detail::check(MPI_Allreduce(&cmax, &gcmax, 1, MPI_DOUBLE, MPI_MAX, comm_), "MPI_Allreduce");
    const auto& o = sph_.solver().options();
    const real contact = gcmax > 0 ? std::min<real>(gspring, o.cfl * o.h_m / gcmax) : gspring;
    return std::min({dt_sph, dt_fem, contact});
  }
  /// One step of the global stable step; returns it. Collective.
  real step() { return step(stable_dt()); }
  /// One step of dt_s (the same on every rank): the contact of t^n, then the water and the body.
  /// Collective.
  real step(real dt_s) {
    detail::require_common_step(comm_, dt_s);
    if (sph_.layer_builds() != layers_seen_) follow_particles();
    std::string failure = exchange_faces();
    if (failure.empty()) {
      try {
        c_.evaluate(sph_.solver(), surf_, dt_s, sph_.owned().data());
      } catch (const std::exception& e) {
        failure = detail::rank_failure(rank_, e);
      }
    }
    detail::raise_everywhere(comm_, failure);
    remote_reactions_ += detail::route_reactions(comm_, fem_, surf_);
    double e = c_.energy_in_contact_J(), ge = 0;
    detail::check(MPI_Allreduce(&e, &ge, 1, MPI_DOUBLE, MPI_SUM, comm_), "MPI_Allreduce");
    fem_.solver().set_coupling_energy_scale_J(ge);
    sph_.step(dt_s);
    fem_.step(dt_s);
    time_ += dt_s;
    ++steps_;
    return dt_s;
  }

  /// The sums over all ranks of the last evaluation's contact forces on the water and on the body
  /// (N; equal and opposite to round-off), its particle-face contacts and its largest overlap
  /// over s (owned particles). Collective.
  struct totals {
    vec3 force_on_water_N, force_on_body_N;
    long long contacts;
    real max_overlap_ratio;
  };
  totals last_evaluation() {
    double v[7], g[7], o = c_.max_overlap_ratio(), go = 0;
    for (int a = 0; a < 3; ++a) v[a] = c_.force_on_water_N()[a], v[3 + a] = c_.force_on_body_N()[a];
    v[6] = static_cast<double>(c_.contacts());
    detail::check(MPI_Allreduce(v, g, 7, MPI_DOUBLE, MPI_SUM, comm_), "MPI_Allreduce");
    detail::check(MPI_Allreduce(&o, &go, 1, MPI_DOUBLE, MPI_MAX, comm_), "MPI_Allreduce");
    return {vec3(g[0], g[1], g[2]), vec3(g[3], g[4], g[5]), static_cast<long long>(g[6]), go};
  }
  /// The momentum of the owned fluid particles and of the owned nodes (kg m/s), each with the
  /// sum of its |m v| (its round-off scale). Collective.
  struct momenta {
    vec3 water_kg_m_s, body_kg_m_s;
    real water_scale_kg_m_s, body_scale_kg_m_s;
  };
  momenta momentum_parts() {
    double v[8] = {0, 0, 0, 0, 0, 0, 0, 0}, g[8];
    auto add = [](double* w, const vec3& q) {
      w[0] += q[0], w[1] += q[1], w[2] += q[2];
      w[3] += q.cwiseAbs().sum();
    };
    const auto& s = sph_.solver();
    const auto own = sph_.owned();
    for (std::size_t j = 0; j < s.size(); ++j)
      if (own[j] && s.kinds()[j] == static_cast<std::uint8_t>(sph::kind::fluid)) add(v, s.masses()[j] * s.velocities()[j]);
    const auto& b = fem_.solver();
    for (index_t i = 0; i < b.node_count(); ++i)
      if (fem_.owns_node(i)) add(v + 4, b.nodal_masses()[i] * b.velocities()[i]);
    detail::check(MPI_Allreduce(v, g, 8, MPI_DOUBLE, MPI_SUM, comm_), "MPI_Allreduce");
    return {vec3(g[0], g[1], g[2]), vec3(g[4], g[5], g[6]), g[3], g[7]};
  }
  /// Faces this rank received from other ranks and reactions it sent to other ranks, so far.
  long long remote_faces() const noexcept { return remote_faces_; }
  long long remote_reactions() const noexcept { return remote_reactions_; }

 private:
  /// The boxes of the fluid particles each rank holds grown by s, the faces they meet to them,
  /// indexed as surf_. Collective; returns this rank's failure ("" when none).
  std::string exchange_faces() {
    std::string failure;
    const auto& s = sph_.solver();
    const real gap = c_.contact_radius_m(s);
    double box[7] = {0, 0, 0, 0, 0, 0, 0};
    {
      const auto x = s.positions();
      const auto kd = s.kinds();
      vec3 lo = vec3::Constant(std::numeric_limits<real>::infinity()), hi = -lo;
      for (std::size_t j = 0; j < x.size(); ++j)
        if (kd[j] == static_cast<std::uint8_t>(sph::kind::fluid)) lo = lo.cwiseMin(x[j]), hi = hi.cwiseMax(x[j]);
      for (int a = 0; a < 3; ++a) box[a] = lo[a] - gap, box[3 + a] = hi[a] + gap;
      box[6] = lo[0] <= hi[0] ? 1 : 0;
    }
    std::vector<double> boxes(static_cast<std::size_t>(7 * size_));
    detail::check(MPI_Allgather(box, 7, MPI_DOUBLE, boxes.data(), 7, MPI_DOUBLE, comm_), "MPI_Allgather");
    std::vector<std::vector<unsigned char>> send(static_cast<std::size_t>(size_));
    try {
      detail::pack_surface_faces(fem_, boxes, send);
    } catch (const std::exception& e) {
      failure = detail::rank_failure(rank_, e);
    }
    std::vector<int> counts, displs;
    const std::vector<unsigned char> got = detail::exchange_bytes(comm_, send, counts, displs);
    if (failure.empty()) {
      try {
        remote_faces_ += detail::unpack_surface_faces(fem_, surf_, got, counts, displs, rank_);
      } catch (const std::exception& e) {
        failure = detail::rank_failure(rank_, e);
      }
    }
    return failure;
  }

  /// After an SPH layer build: each rank keeps the contact memory of the particles it holds, each
  /// particle's entry its owner's (the owners' entries are one per particle).
  void follow_particles() {
    layers_seen_ = sph_.layer_builds();
    if (size_ == 1) return;
    const auto ids = sph_.solver().ids();
    const auto own = sph_.owned();
    std::vector<id_t> owned_ids, held(ids.begin(), ids.end());
    for (std::size_t j = 0; j < ids.size(); ++j)
      if (own[j]) owned_ids.push_back(ids[j]);
    std::sort(owned_ids.begin(), owned_ids.end());
    std::sort(held.begin(), held.end());
    // the loads are of the evaluations before the layer build, whose owners owned_before_ names
    // (the owners change only at layer builds)
    std::vector<particle_load> mine;
    for (const particle_load& l : c_.loads())
      if (std::binary_search(owned_before_.begin(), owned_before_.end(), l.id)) mine.push_back(l);
    std::vector<particle_load> all = detail::allgather_records(comm_, mine);
    std::sort(all.begin(), all.end(), [](const particle_load& a, const particle_load& b) { return a.id < b.id; });
    std::erase_if(all, [&](const particle_load& l) { return !std::binary_search(held.begin(), held.end(), l.id); });
    c_.set_loads(std::move(all));
    owned_before_ = std::move(owned_ids);
  }

  MPI_Comm comm_;
  SphD& sph_;
  FemD& fem_;
  coupling_type c_;
  int rank_ = 0, size_ = 1;
  detail::remote_surface surf_;
  std::vector<id_t> owned_before_;  // the ids this rank owned since the last layer build, ascending
  real time_ = 0;
  std::int64_t steps_ = 0;
  long long layers_seen_ = 0, remote_faces_ = 0, remote_reactions_ = 0;
};

}  // namespace awj::mpi
