// awj/mpi/sph.hpp: the SPH water solver across MPI ranks by spatial decomposition. Needs MPI and
// Zoltan (the in-tree target awj_zoltan); not part of <awj/awj.hpp>.
//
//   sph::Solver<3, WendlandC2<3>, eos::Tait> s(kernel, eos, diffusion, options);  // the same scene on every rank
//   if (rank == 0) s.add_fluid_box(lo, hi);                      // particles on any ranks, unique ids
//   awj::mpi::SphDecomposition d(comm, s);
//   d.distribute();                                              // before the first step
//   for (...) d.step();                                          // dt = the global stable_dt()
//
// What a rank holds: its solver's store is the particles it owns (those in its RCB box at the
// last layer build) followed by the ghosts, full copies of the particles of other ranks within
// W = (1 + ghost_skin) R of its box, R the kernel support. Every pair within R of an owned
// particle is among them, so an owned particle's density rate, acceleration and XSPH velocity
// are sums over the same pairs as in the one-rank run, each pair term computed by the same code
// from the same states.
//
// A step: the ghosts are full copies at its start, so every per-particle operation of the step
// (kicks, drift, equation of state, the corrector) gives them their owner's values; only their
// pair sums are short of partners. Those are sent by the owners at the solver's sync points
// (Solver::step(dt, sync), sph/options.hpp): after the density pass the density rates and
// densities, after the pressure pass the wall states (rho, p, c, v; when any rank holds a ghost
// wall particle), after the force pass the accelerations, XSPH velocities and density rates
// (point to point, fixed lists; re-indexed by id when the solver reorders its store in cell
// order). The ghosts' external accelerations (a coupling's, filled by the owner) are sent before
// each step. The time step is the minimum of every rank's stable_dt() over owned and ghost
// particles: a maximum over copies of the owners' values, so the one-rank run's for the same
// states (bit for bit at distribute(), to round-off once the states differ by round-off).
//
// Equal to the one-rank run: on one rank the store is never touched, so the steps are the
// serial solver's bit for bit. On several ranks each rank's store is in another order, so the
// pair lists and the slabs of the pair loops (sph/pair_lists.hpp) sum a particle's terms in
// another order: the states agree with the serial run's to round-off (the test bounds it).
//
// A layer build when some owned particle has moved more than ghost_skin R / 2 since the last one
// (the ghosts then still hold every partner within R): each rank's particles weighted by 1 +
// the pairs of the last pair passes that touch them; when the heaviest rank's weight over the
// mean passes `rebalance_threshold`, Zoltan's RCB cuts the boxes again (else the kept cuts
// assign the owners); particles that left a rank's box move to their new owner with all their
// fields; the store is the owned particles in id order, then the ghosts.
//
// Checkpoint: save(dir) writes one piece per rank (piece-<rank>.awjckpt: the solver's state and
// the owned particles with every field) and a manifest (manifest.txt: the piece count and each
// piece's particle count). load(dir) on any rank count: rank r reads pieces r, r + N, ... and the
// layer is built anew (RCB for the new rank count). A missing, corrupt or inconsistent piece or
// manifest is reported on every rank as awj::mpi_error naming the rank and the file; nothing is
// loaded then.
//
// Not across ranks (refused by name): inlets, an outflow box, a periodic axis. The solver's own
// mass balance (initial_mass_kg() ...) is per rank; gather() gives the global state.
#pragma once
#include <mpi.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <exception>
#include <filesystem>
#include <fstream>
#include <memory>
#include <span>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "../io/atomic_file.hpp"
#include "../io/checkpoint.hpp"
#include "../sph/solver.hpp"
#include "exchange.hpp"
#include "partition.hpp"
#include "runs.hpp"

namespace awj::mpi {

struct sph_options {
  /// The ghost layer's width beyond the kernel support, as a fraction of the support ((0, 1]):
  /// the layer is W = (1 + ghost_skin) R, built again after a particle moved ghost_skin R / 2.
  real ghost_skin = 0.25;
  /// At a layer build, the heaviest rank's weight (1 + pairs per owned particle) over the mean
  /// above which the boxes are cut again (>= 1; infinity: only the first partition).
  real rebalance_threshold = 1.1;
  /// Zoltan's RCB imbalance tolerance ([1, 2]).
  real imbalance_tolerance = 1.05;
};

template <int Dim, class K, class E, class D = sph::MolteniColagrossi2009, class Search = neighbour::CellList<Dim>>
class SphDecomposition {
 public:
  using solver_type = sph::Solver<Dim, K, E, D, Search>;
  using store_type = typename solver_type::Store;
  using rows = detail::grain_rows<store_type>;
  using point = vec<Dim>;

  SphDecomposition(MPI_Comm comm, solver_type& solver, sph_options options = {})
      : comm_(comm), s_(solver), opt_(options), rcb_(comm, options.imbalance_tolerance) {
    if (!(opt_.ghost_skin > 0 && opt_.ghost_skin <= 1)) throw invalid_argument("ghost_skin", opt_.ghost_skin, "(0, 1]");
    if (!(opt_.rebalance_threshold >= 1)) throw invalid_argument("rebalance_threshold", opt_.rebalance_threshold, "[1, inf]");
    if (s_.options().periodic_axis >= 0)
      throw invalid_argument("solver_options.periodic_axis", s_.options().periodic_axis, "-1 across ranks (no periodic axis)");
    if (s_.inlet_count() > 0) throw invalid_argument("SPH inlets", s_.inlet_count(), "0 across ranks");
    if (s_.has_outflow()) throw invalid_argument("SPH outflow box", "set", "none across ranks");
    MPI_Comm_rank(comm_, &rank_);
    MPI_Comm_size(comm_, &size_);
  }

  /// Collective: the particles every rank holds now (on any ranks, ids unique over all) spread
  /// over the ranks by RCB, the ghosts built. Wall particles (add_container, add_mesh_wall) are
  /// the scene's: every rank may build them (each registers the walls for its detector), and
  /// rank 0's are the ones distributed, so the walls come before any fluid added on rank 0 alone
  /// (the ids then agree).
  void distribute() {
    long long steps = s_.steps(), most = 0;
    detail::check(MPI_Allreduce(&steps, &most, 1, MPI_LONG_LONG, MPI_MAX, comm_), "MPI_Allreduce");
    if (most > 0) throw invalid_argument("steps before distribute()", static_cast<double>(most), "0");
    // wall particles are the scene's, built alike on the ranks that build it: rank 0's are kept
    if (rank_ != 0) {
      auto& P = s_.particles();
      const auto kd = std::as_const(P).template span<sph::field::kind>();
      std::vector<char> drop(P.size());
      bool any = false;
      for (std::size_t i = 0; i < P.size(); ++i) any |= (drop[i] = kd[i] == static_cast<std::uint8_t>(sph::kind::wall)) != 0;
      if (any) {
        P.compact(std::span<const char>(drop));
        s_.particles_exchanged();
      }
    }
    owned_.assign(s_.size(), 1);
    layer(true);
  }

  /// The largest step every rank's solver accepts (the one-rank run's). Collective.
  real stable_dt() {
    double b = s_.stable_dt(), g = 0;
    detail::check(MPI_Allreduce(&b, &g, 1, MPI_DOUBLE, MPI_MIN, comm_), "MPI_Allreduce");
    return g;
  }
  /// One step of the global stable size; returns it. Collective.
  real step() {
    const real dt = stable_dt();
    step(dt);
    return dt;
  }
  /// One step of size dt_s (<= stable_dt()). Collective. An error on some rank after the step's
  /// last sync point (an instability found by the solver's detector) is raised on that rank as
  /// it was and on the others as mpi_error naming the rank; one inside the pair passes, before a
  /// sync point, leaves the other ranks waiting there (mpirun then ends the job).
  void step(real dt_s) {
    if (size_ > 1) {
      auto ae = s_.external_acceleration();
      refresh(
          Dim, [&](std::size_t i, double* b) { for (int a = 0; a < Dim; ++a) b[a] = ae[i][a]; },
          [&](std::size_t i, const double* b) { for (int a = 0; a < Dim; ++a) ae[i][a] = b[a]; }, 7401);
    }
    std::string failure;
    std::exception_ptr error;
    try {
      s_.step(dt_s, [this](sph::sync_point p) { sync(p); });
    } catch (const std::exception& e) {
      failure = "awj: rank " + std::to_string(rank_) + ": " + e.what();
      error = std::current_exception();
    }
    try {
      detail::raise_everywhere(comm_, failure);  // collective: the first failing rank's message
    } catch (const mpi_error&) {
      if (error) std::rethrow_exception(error);  // a failing rank raises its own error
      throw;
    }
    if (s_.store_permutations() != permutations_seen_) remap();
    // a layer build when some owned particle has moved more than half the ghost skin
    const auto x = s_.positions();
    double d2 = 0, g2 = 0;
    const std::ptrdiff_t n = static_cast<std::ptrdiff_t>(x.size());
    const char* own = owned_.data();
    const point* xl = x_layer_.data();
#pragma omp parallel for schedule(static) reduction(max : d2) if (n > solver_type::parallel_threshold)
    for (std::ptrdiff_t i = 0; i < n; ++i)
      if (own[i]) d2 = std::max(d2, static_cast<double>((x[static_cast<std::size_t>(i)] - xl[i]).squaredNorm()));
    detail::check(MPI_Allreduce(&d2, &g2, 1, MPI_DOUBLE, MPI_MAX, comm_), "MPI_Allreduce");
    const real half = 0.5 * opt_.ghost_skin * s_.support_radius_m();
    if (g2 > half * half) layer(false);
  }

  solver_type& solver() noexcept { return s_; }
  /// Per particle of the solver's store: 1 when this rank owns it, 0 for a ghost.
  std::span<const char> owned() const noexcept { return owned_; }
  std::size_t owned_count() const noexcept { return static_cast<std::size_t>(std::count(owned_.begin(), owned_.end(), char(1))); }
  /// Particles this rank has handed to another rank at layer builds so far.
  long long migrations() const noexcept { return migrations_; }
  long long layer_builds() const noexcept { return layers_; }
  long long partitions() const noexcept { return partitions_; }
  /// The heaviest rank's weight over the mean at the last layer build, before its partition.
  real measured_imbalance() const noexcept { return imbalance_; }
  /// The ghost layer's width W = (1 + ghost_skin) R [m].
  real ghost_width_m() const noexcept { return (1 + opt_.ghost_skin) * s_.support_radius_m(); }

  /// One particle's state as gathered.
  struct particle_state {
    id_t id;
    point x, v;
    real rho, p, m;
    std::uint8_t kind;
  };
  /// Every owned particle's state, on root in id order (elsewhere empty). Collective.
  std::vector<particle_state> gather(int root = 0) const {
    const auto ids = s_.ids();
    const auto x = s_.positions();
    const auto v = s_.velocities();
    const auto rho = s_.densities();
    const auto p = s_.pressures();
    const auto m = s_.masses();
    const auto kd = s_.kinds();
    std::vector<particle_state> mine;
    for (std::size_t i = 0; i < ids.size(); ++i)
      if (owned_[i]) mine.push_back({ids[i], x[i], v[i], rho[i], p[i], m[i], kd[i]});
    return detail::gather_by_id(comm_, mine, root);
  }

  // ---- checkpoint ----
  /// Writes piece-<rank>.awjckpt per rank (the solver's state, the owned particles) and
  /// manifest.txt (rank 0: the piece count and each piece's particle count) into dir.
  /// Collective; a rank that fails is reported on every rank (mpi_error naming the rank and the
  /// file).
  void save(const std::filesystem::path& dir) {
    detail::save_checkpoint(comm_, dir, manifest_magic, [&](const std::filesystem::path& piece) {
      io::checkpoint_writer w;
      s_.save(w, "sph");
      store_type mine;
      detail::append_rows(mine, s_.particles(), owned_);
      w.soa("mpi.particles", mine);
      detail::write_piece(w, comm_, piece);
      return static_cast<long long>(mine.size());
    });
  }

  /// Restores a checkpoint written by save() on any rank count into solvers built with the same
  /// scene, and builds the layer for this rank count (RCB anew). Collective; nothing changes when a
  /// piece or the manifest is missing, corrupt or inconsistent (mpi_error naming the rank and the
  /// file).
  void load(const std::filesystem::path& dir) {
    std::string failure;
    const auto pieces = detail::load_manifest(comm_, dir, manifest_magic, "an SPH checkpoint manifest");
    store_type mine, state_store;
    std::unique_ptr<io::checkpoint_reader> state;
    std::filesystem::path at;
    try {
      // particles from pieces rank, rank + size, ...; the solver's state (time, step, counters:
      // the same in every piece) from the first of them
      state = detail::read_pieces(comm_, dir, pieces, "mpi.particles", "particle", mine, at, [](io::checkpoint_reader&) {});
      // the solver's section checked on a copy of the scene holding the section's store (its
      // wall particles are counted against the store's), before any rank changes its solver
      state->soa("sph.particles", state_store);
      solver_type probe(s_);
      probe.particles() = state_store;
      probe.particles_exchanged();
      probe.load(*state, "sph");
    } catch (const std::exception& e) {
      failure = detail::failure_at(rank_, at, e);
    }
    detail::raise_everywhere(comm_, failure);
    s_.particles() = std::move(state_store);
    s_.particles_exchanged();
    s_.load(*state, "sph");  // checked above: time, step, counters
    s_.particles() = std::move(mine);
    s_.particles_exchanged();
    owned_.assign(s_.size(), 1);
    layer(true);
  }

 private:
  static constexpr const char* manifest_magic = "awj SPH checkpoint manifest 1";

  static vec3 to3(const point& x) {
    if constexpr (Dim == 3) return x;
    else return vec3(x[0], x[1], 0);
  }

  /// The ghost copies' fields from their owners at a sync point of the step.
  void sync(sph::sync_point p) {
    if (size_ == 1) return;
    if (s_.store_permutations() != permutations_seen_) remap();
    auto& P = s_.particles();
    auto rho = P.template span<awj::field::density>();
    auto drho = P.template span<sph::field::density_rate>();
    if (p == sph::sync_point::densities) {
      refresh(
          2, [&](std::size_t i, double* b) { b[0] = rho[i], b[1] = drho[i]; },
          [&](std::size_t i, const double* b) { rho[i] = b[0], drho[i] = b[1]; }, 7402);
    } else if (p == sph::sync_point::pressures) {
      if (!wall_ghosts_) return;  // the fluid ghosts' pressures are their owners' already
      auto pr = P.template span<awj::field::pressure>();
      auto c = P.template span<sph::field::sound_speed>();
      auto v = P.template span<awj::field::velocity<Dim>>();
      refresh(
          3 + Dim,
          [&](std::size_t i, double* b) {
            b[0] = rho[i], b[1] = pr[i], b[2] = c[i];
            for (int a = 0; a < Dim; ++a) b[3 + a] = v[i][a];
          },
          [&](std::size_t i, const double* b) {
            rho[i] = b[0], pr[i] = b[1], c[i] = b[2];
            for (int a = 0; a < Dim; ++a) v[i][a] = b[3 + a];
          },
          7403);
    } else {
      auto acc = P.template span<sph::field::acceleration<Dim>>();
      auto xs = P.template span<sph::field::xsph<Dim>>();
      refresh(
          2 * Dim + 1,
          [&](std::size_t i, double* b) {
            for (int a = 0; a < Dim; ++a) b[a] = acc[i][a], b[Dim + a] = xs[i][a];
            b[2 * Dim] = drho[i];
          },
          [&](std::size_t i, const double* b) {
            for (int a = 0; a < Dim; ++a) acc[i][a] = b[a], xs[i][a] = b[Dim + a];
            drho[i] = b[2 * Dim];
          },
          7404);
    }
  }

  /// per doubles per particle: pack(i, out) for the owned particles other ranks hold as ghosts,
  /// unpack(i, in) for this rank's ghosts (point to point along the lists of the layer build).
  template <class Pack, class Unpack>
  void refresh(int per, Pack&& pack, Unpack&& unpack, int tag) {
    refresh_(comm_, send_idx_, recv_idx_, per, pack, unpack, tag);
  }

  /// The solver reordered its store (cell order): the per-particle arrays and the send and
  /// receive lists follow the particles by id.
  void remap() {
    const auto ids = s_.ids();
    const std::size_t n = ids.size();
    std::vector<std::pair<id_t, index_t>> before(n);
    for (std::size_t i = 0; i < n; ++i) before[i] = {ids_at_map_[i], static_cast<index_t>(i)};
    std::sort(before.begin(), before.end());
    std::vector<index_t> old_of(n), new_of(n);
    for (std::size_t i = 0; i < n; ++i) {
      const auto it = std::lower_bound(before.begin(), before.end(), std::pair<id_t, index_t>{ids[i], index_t(0)});
      old_of[i] = it->second;
      new_of[static_cast<std::size_t>(it->second)] = static_cast<index_t>(i);
    }
    std::vector<char> own(n);
    std::vector<point> xl(n);
    for (std::size_t i = 0; i < n; ++i) {
      own[i] = owned_[static_cast<std::size_t>(old_of[i])];
      xl[i] = x_layer_[static_cast<std::size_t>(old_of[i])];
    }
    owned_ = std::move(own);
    x_layer_ = std::move(xl);
    for (auto* lists : {&send_idx_, &recv_idx_})
      for (auto& l : *lists)
        for (index_t& i : l) i = new_of[static_cast<std::size_t>(i)];
    ids_at_map_.assign(ids.begin(), ids.end());
    permutations_seen_ = s_.store_permutations();
  }

  /// A layer build: owners (RCB when due or forced), migration, ghosts, send lists.
  void layer(bool force_partition) {
    ++layers_;
    store_type& P = s_.particles();
    const std::size_t n = P.size();
    const auto x = std::as_const(P).template span<awj::field::position<Dim>>();
    const auto ids = std::as_const(P).template span<awj::field::id>();
    // weights: 1 + the pairs of the last pair passes touching the particle (its share of them)
    std::vector<real> weight(n, 1.0);
    const neighbour::CSR32& pl = s_.pair_lists();
    if (pl.offsets.size() == n + 1)
      for (std::size_t i = 0; i < n; ++i)
        for (index_t k = pl.offsets[i]; k < pl.offsets[i + 1]; ++k) {
          weight[i] += 1;
          weight[static_cast<std::size_t>(pl.indices[static_cast<std::size_t>(k)])] += 1;
        }
    std::vector<vec3> pts;
    std::vector<real> w;
    std::vector<std::uint64_t> gid;
    std::vector<std::size_t> mine;
    for (std::size_t i = 0; i < n; ++i)
      if (owned_[i]) {
        mine.push_back(i);
        pts.push_back(to3(x[i]));
        w.push_back(weight[i]);
        gid.push_back(static_cast<std::uint64_t>(ids[i]));
      }
    imbalance_ = detail::measured_imbalance(comm_, w);
    if (force_partition || imbalance_ > opt_.rebalance_threshold) {
      (void)rcb_.partition(pts, w, gid);
      ++partitions_;
    }
    if (size_ == 1) {
      // one rank: the store stays as it is (the serial solver's steps bit for bit)
      owned_.assign(n, 1);
      finish_layer(std::vector<std::vector<index_t>>(1), false);
      return;
    }
    // the owner of each particle: the box holding it (the kept cuts; a point on a cut goes to one
    // side, the same for the ghost test below)
    std::vector<int> dest(pts.size());
    for (std::size_t k = 0; k < pts.size(); ++k) dest[k] = rcb_.owner_of(pts[k]);
    // migration: every owned particle to its owner (this rank included), all its fields
    std::vector<std::vector<unsigned char>> send(static_cast<std::size_t>(size_));
    for (std::size_t k = 0; k < mine.size(); ++k) {
      if (dest[k] != rank_) ++migrations_;
      append(send[static_cast<std::size_t>(dest[k])], P, mine[k]);
    }
    std::vector<int> counts, displs;
    store_type own;
    {
      const std::vector<unsigned char> got = detail::exchange_bytes(comm_, send, counts, displs);
      receive(got, counts, displs, own, nullptr);
    }
    detail::sort_by_id(own);
    const std::size_t no = own.size();
    // ghosts: every owned particle to the ranks whose box is within W of it
    const real W = ghost_width_m();
    for (auto& b : send) b.clear();
    std::vector<std::vector<index_t>> send_idx(static_cast<std::size_t>(size_));
    {
      const auto ox = std::as_const(own).template span<awj::field::position<Dim>>();
      for (std::size_t i = 0; i < no; ++i) {
        const vec3 c = to3(ox[i]);
        rcb_.ranks_in_box(c - vec3::Constant(W), c + vec3::Constant(W), box_ranks_);
        for (int q : box_ranks_) {
          if (q == rank_) continue;
          append(send[static_cast<std::size_t>(q)], own, i);
          send_idx[static_cast<std::size_t>(q)].push_back(static_cast<index_t>(i));
        }
      }
    }
    std::vector<int> source;
    {
      const std::vector<unsigned char> got = detail::exchange_bytes(comm_, send, counts, displs);
      receive(got, counts, displs, own, &source);  // the ghosts after the owned particles
    }
    recv_idx_.assign(static_cast<std::size_t>(size_), {});
    for (std::size_t k = 0; k < source.size(); ++k) recv_idx_[static_cast<std::size_t>(source[k])].push_back(static_cast<index_t>(no + k));
    owned_.assign(own.size(), 0);
    std::fill(owned_.begin(), owned_.begin() + static_cast<std::ptrdiff_t>(no), char(1));
    int wall_ghost = 0, any = 0;
    const auto kd = std::as_const(own).template span<sph::field::kind>();
    for (std::size_t i = no; i < own.size(); ++i) wall_ghost |= kd[i] == static_cast<std::uint8_t>(sph::kind::wall);
    detail::check(MPI_Allreduce(&wall_ghost, &any, 1, MPI_INT, MPI_MAX, comm_), "MPI_Allreduce");
    s_.particles() = std::move(own);
    s_.particles_exchanged();
    finish_layer(std::move(send_idx), any != 0);
  }

  void finish_layer(std::vector<std::vector<index_t>> send_idx, bool wall_ghosts) {
    send_idx_ = std::move(send_idx);
    if (recv_idx_.size() != send_idx_.size()) recv_idx_.assign(send_idx_.size(), {});
    wall_ghosts_ = wall_ghosts;
    const auto x = s_.positions();
    x_layer_.assign(x.begin(), x.end());
    const auto ids = s_.ids();
    ids_at_map_.assign(ids.begin(), ids.end());
    permutations_seen_ = s_.store_permutations();
  }

  static void append(std::vector<unsigned char>& buf, const store_type& P, std::size_t i) {
    const std::size_t at = buf.size();
    buf.resize(at + rows::bytes);
    rows::pack(P, i, buf.data() + at);
  }
  static void receive(const std::vector<unsigned char>& got, const std::vector<int>& counts, const std::vector<int>& displs, store_type& P,
                      std::vector<int>* source) {
    for (std::size_t p = 0; p < counts.size(); ++p) {
      const std::size_t at = static_cast<std::size_t>(displs[p]), nrow = static_cast<std::size_t>(counts[p]) / rows::bytes;
      for (std::size_t r = 0; r < nrow; ++r) {
        const std::size_t k = P.push_back();
        rows::unpack(P, k, got.data() + at + r * rows::bytes);
        if (source) source->push_back(static_cast<int>(p));
      }
    }
  }

  MPI_Comm comm_;
  solver_type& s_;
  sph_options opt_;
  RcbPartitioner rcb_;
  int rank_ = 0, size_ = 1;
  std::vector<char> owned_;
  std::vector<point> x_layer_;
  std::vector<id_t> ids_at_map_;
  std::int64_t permutations_seen_ = 0;
  bool wall_ghosts_ = false;
  std::vector<std::vector<index_t>> send_idx_, recv_idx_;
  detail::ghost_refresh refresh_;
  std::vector<int> box_ranks_;
  long long migrations_ = 0, layers_ = 0, partitions_ = 0;
  real imbalance_ = 1;
};

}  // namespace awj::mpi
