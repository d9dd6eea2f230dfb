// awj/mpi/dem.hpp: the DEM solver across MPI ranks by spatial decomposition. Needs MPI and Zoltan
// (the in-tree target awj_zoltan); not part of <awj/awj.hpp>.
//
//   dem::Solver<dem::HertzMindlin> s(law, wall_law, {}, options);   // the same scene on every rank
//   if (rank == 0) fill(s);                                        // grains on any ranks, unique ids
//   awj::mpi::DemDecomposition d(comm, s);
//   d.distribute();                                                // before the first step
//   for (...) d.step(dt);                                          // dt <= d.stable_dt()
//   d.save(dir);  ...  d.load(dir);                                // one piece per rank + a manifest
//
// What a rank holds: its solver's store is the grains it owns (those in its RCB box at the last
// layer build) and the ghosts, copies of the grains of other ranks within W = 2 R_max + skin of
// its box (periodic images included), all in id order. Every grain-grain pair among them is in
// the rank's half lists; the pairs of an owned grain are all there, so its force is the serial
// run's: a grain sums its contacts over its partners in store order (dem/lists.hpp), which is id
// order on every rank, and each pair's force is evaluated by the same code from the same
// states and the same history. So the owned grains' states are the one-rank run's bit for bit.
//
// A step: begin_step (first half kick, drift: the ghosts are drifted with partial forces, and
// overwritten next), the ghosts' positions, velocities and spins from their owners (point to
// point, fixed lists), end_step (lists checked at those positions, forces, second half kick). A
// layer build when a grain has moved more than half the skin since the last one (the ghost layer
// then still holds every grain within 2 R_max of an owned grain, the most a contact can span):
// each rank's grains weighted by 1 + their touching contacts; when the heaviest rank's weight
// over the mean passes `rebalance_threshold`, Zoltan's RCB cuts the boxes again (else the kept
// cuts assign the owners); grains that left a rank's box move to their new owner with all their
// fields (forces, torques, wall contact slots), the histories of the pairs they own (the lower id
// of the pair) with them; then the ghosts, with the histories of the pairs they own. Once
// distributed, the solver is stepped through d.step() only. Wall impacts and sliding records:
// d.take_impacts() / d.take_slides() give those of the grains the rank owned when they happened
// (a ghost's are its owner's).
//
// Checkpoint: save(dir) writes one piece per rank (piece-<rank>.awjckpt: the solver's state, the
// owned grains, the histories of the pairs they own, their undelivered impacts and sliding
// records) and a manifest (manifest.txt: the piece
// count and each piece's grain count). load(dir) on any rank count: rank r reads pieces r, r + N,
// ... and the layer is built anew (RCB for the new rank count). A missing, corrupt or inconsistent
// piece or manifest is reported on every rank as awj::mpi_error naming the rank and the file;
// nothing is loaded then.
#pragma once
#include <mpi.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <memory>
#include <array>
#include <sstream>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "../dem/solver.hpp"
#include "../io/atomic_file.hpp"
#include "../io/checkpoint.hpp"
#include "exchange.hpp"
#include "partition.hpp"
#include "runs.hpp"

namespace awj::mpi {

struct dem_options {
  /// At a layer build, the heaviest rank's weight (1 + touching contacts per owned grain) over
  /// the mean above which the boxes are cut again (>= 1; infinity: only the first partition).
  real rebalance_threshold = 1.1;
  /// Zoltan's RCB imbalance tolerance ([1, 2]).
  real imbalance_tolerance = 1.05;
};

template <class Law, class Rolling = dem::NoRolling, class Search = dem::PeriodicGrid>
class DemDecomposition {
 public:
  using solver_type = dem::Solver<Law, Rolling, Search>;
  using store_type = typename solver_type::store_type;
  using pair_history = typename solver_type::pair_history;
  using rows = detail::grain_rows<store_type>;

  /// The solver must have skin_m > 0 (the layer's rebuild rule needs the same skin everywhere).
  DemDecomposition(MPI_Comm comm, solver_type& solver, dem_options options = {})
      : comm_(comm), s_(solver), opt_(options), rcb_(comm, options.imbalance_tolerance) {
    if (!(opt_.rebalance_threshold >= 1)) throw invalid_argument("rebalance_threshold", opt_.rebalance_threshold, "[1, inf]");
    if (!(s_.options().skin_m > 0)) throw invalid_argument("solver_options::skin_m", s_.options().skin_m, "> 0 across ranks");
    MPI_Comm_rank(comm_, &rank_);
    MPI_Comm_size(comm_, &size_);
  }

  /// Collective: the grains every rank holds now (on any ranks, ids unique over all) spread over
  /// the ranks by RCB, the ghosts built.
  void distribute() {
    long long steps = s_.steps(), most = 0;
    detail::check(MPI_Allreduce(&steps, &most, 1, MPI_LONG_LONG, MPI_MAX, comm_), "MPI_Allreduce");
    if (most > 0)
      throw invalid_argument("steps before distribute()", static_cast<double>(most), "0 (a solver that has stepped goes across ranks by save() and load())");
    owned_.assign(s_.size(), 1);
    std::vector<pair_history> recs;
    s_.contact_histories(recs);
    layer(true, &recs);
  }

  /// The largest step every rank's solver accepts. Collective.
  real stable_dt() {
    double b = s_.stable_dt(), g = 0;
    detail::check(MPI_Allreduce(&b, &g, 1, MPI_DOUBLE, MPI_MIN, comm_), "MPI_Allreduce");
    return g;
  }

  /// One velocity-Verlet step of every grain (collective; dt_s <= stable_dt()).
  void step(real dt_s) {
    s_.begin_step(dt_s);
    exchange_ghost_states();
    s_.end_step(dt_s);
    // the layer is built again when some grain has moved more than half the skin since the last
    // build (a ghost layer 2 R_max + skin wide then still holds every possible partner)
    const auto x = std::as_const(s_.grains()).template span<typename solver_type::position>();
    double d2 = 0, g2 = 0;
    const std::ptrdiff_t n = static_cast<std::ptrdiff_t>(x.size());
    const char* own = owned_.data();
    const vec3* xl = x_layer_.data();
    const dem::minimum_image img = img_;
#pragma omp parallel for schedule(static) reduction(max : d2) if (n >= dem::parallel_min_grains)
    for (std::ptrdiff_t i = 0; i < n; ++i)
      if (own[i]) {
        vec3 d = x[static_cast<std::size_t>(i)] - xl[i];
        img.apply(d);
        d2 = std::max(d2, d.squaredNorm());
      }
    detail::check(MPI_Allreduce(&d2, &g2, 1, MPI_DOUBLE, MPI_MAX, comm_), "MPI_Allreduce");
    const real skin = s_.options().skin_m;
    if (4 * g2 > skin * skin) {
      collect_records();  // the owners' records, before grains change ranks
      std::vector<pair_history> recs;
      s_.contact_histories(recs);
      layer(false, &recs);
    }
  }

  solver_type& solver() noexcept { return s_; }
  /// Per grain of the solver's store: 1 when this rank owns it, 0 for a ghost.
  std::span<const char> owned() const noexcept { return owned_; }
  std::size_t owned_count() const noexcept { return static_cast<std::size_t>(std::count(owned_.begin(), owned_.end(), char(1))); }
  /// Grains this rank has handed to another rank at layer builds so far.
  long long migrations() const noexcept { return migrations_; }
  /// Layer builds and re-partitions (RCB cuts made) so far.
  long long layer_builds() const noexcept { return layers_; }
  long long partitions() const noexcept { return partitions_; }
  /// The heaviest rank's weight over the mean at the last layer build, before its partition.
  real measured_imbalance() const noexcept { return imbalance_; }
  const RcbPartitioner& partitioner() const noexcept { return rcb_; }

  /// Appends the wall impacts of the owned grains since the last call to out (a ghost's impacts
  /// are its owner's; those of a grain that changed ranks since are kept by the rank that owned
  /// it when they happened).
  void take_impacts(std::vector<dem::wall_impact>& out) {
    collect_records();
    out.insert(out.end(), impacts_.begin(), impacts_.end());
    impacts_.clear();
  }
  /// Appends the closed sliding records (wall_slide) of the owned grains since the last call to
  /// out, the same way. Solver::cut_slides() closes the open ones first.
  void take_slides(std::vector<dem::wall_slide>& out) {
    collect_records();
    out.insert(out.end(), slides_.begin(), slides_.end());
    slides_.clear();
  }

  /// One grain's state as gathered.
  struct grain_state {
    id_t id;
    vec3 x, v, w;
  };
  /// Every owned grain's state, on root in id order (elsewhere empty). Collective.
  std::vector<grain_state> gather(int root = 0) const {
    const auto& g = s_.grains();
    const auto ids = g.template span<awj::field::id>();
    const auto x = g.template span<typename solver_type::position>();
    const auto v = g.template span<typename solver_type::velocity>();
    const auto w = g.template span<dem::grain_field::angular_velocity>();
    std::vector<grain_state> mine;
    for (std::size_t i = 0; i < ids.size(); ++i)
      if (owned_[i]) mine.push_back({ids[i], x[i], v[i], w[i]});
    return detail::gather_by_id(comm_, mine, root);
  }

  // ---- checkpoint ----
  /// Writes piece-<rank>.awjckpt per rank and manifest.txt (rank 0) into dir. Collective; a rank
  /// that fails is reported on every rank (mpi_error naming the rank and the file).
  void save(const std::filesystem::path& dir) {
    detail::save_checkpoint(comm_, dir, manifest_magic, [&](const std::filesystem::path& piece) {
      collect_records();  // undelivered impacts and sliding records go in the pieces, by owner
      io::checkpoint_writer w;
      s_.save(w, "dem");
      w.vector("mpi.impacts", impacts_);
      w.vector("mpi.slides", slides_);
      store_type mine;
      detail::append_rows(mine, s_.grains(), owned_);
      w.soa("mpi.grains", mine);
      std::vector<pair_history> recs;
      s_.contact_histories(recs);
      std::erase_if(recs, [&](const pair_history& r) { return !owns(r.lo); });
      w.bytes("mpi.histories", recs.data(), recs.size() * sizeof(pair_history));
      detail::write_piece(w, comm_, piece);
      return static_cast<long long>(mine.size());
    });
  }

  /// Restores a checkpoint written by save() on any rank count into solvers built with the same
  /// scene, and builds the layer for this rank count. Collective; nothing changes when a piece or
  /// the manifest is missing, corrupt or inconsistent (mpi_error naming the rank and the file).
  void load(const std::filesystem::path& dir) {
    std::string failure;
    const auto pieces = detail::load_manifest(comm_, dir, manifest_magic, "a DEM checkpoint manifest");
    store_type mine;
    std::vector<pair_history> recs;
    std::unique_ptr<io::checkpoint_reader> state;
    std::filesystem::path at;
    std::vector<dem::wall_impact> impacts;
    std::vector<dem::wall_slide> slides;
    try {
      // grains, histories and records from pieces rank, rank + size, ...; the solver's state
      // (time, walls, counters: the same in every piece) from the first of them
      state = detail::read_pieces(comm_, dir, pieces, "mpi.grains", "grain", mine, at, [&](io::checkpoint_reader& r) {
        const auto& hb = r.bytes("mpi.histories");
        if (hb.size() % sizeof(pair_history)) throw io_error(at.string(), "contact history section of the wrong size");
        const std::size_t nr = hb.size() / sizeof(pair_history), r0 = recs.size();
        recs.resize(r0 + nr);
        if (nr) std::memcpy(static_cast<void*>(recs.data() + r0), hb.data(), hb.size());
        const auto imp = r.template vector<dem::wall_impact>("mpi.impacts");
        const auto sl = r.template vector<dem::wall_slide>("mpi.slides");
        impacts.insert(impacts.end(), imp.begin(), imp.end());
        slides.insert(slides.end(), sl.begin(), sl.end());
      });
      // the solver's section checked on a copy of the scene (a scene with other walls is refused
      // here, before any rank changes its solver)
      solver_type probe(s_);
      probe.load(*state, "dem");
    } catch (const std::exception& e) {
      failure = detail::failure_at(rank_, at, e);
    }
    detail::raise_everywhere(comm_, failure);
    s_.load(*state, "dem");  // checked above
    // the solver's own undelivered records were collected into the pieces' by save(): none
    scratch_impacts_.clear();
    s_.take_impacts(scratch_impacts_);
    scratch_slides_.clear();
    s_.take_slides(scratch_slides_);
    impacts_ = std::move(impacts);
    slides_ = std::move(slides);
    s_.grains() = std::move(mine);
    s_.grains_exchanged();
    owned_.assign(s_.size(), 1);
    layer(true, &recs);
  }

 private:
  static constexpr const char* manifest_magic = "awj DEM checkpoint manifest 1";

  bool owns(id_t id) const {
    const auto ids = s_.ids();
    const auto it = std::lower_bound(ids.begin(), ids.end(), id);
    return it != ids.end() && *it == id && owned_[static_cast<std::size_t>(it - ids.begin())];
  }

  /// The solver's impacts and sliding records of the grains this rank owns, into impacts_ and
  /// slides_ (ownership is fixed between layer builds: called at each build and at each take).
  void collect_records() {
    scratch_impacts_.clear();
    s_.take_impacts(scratch_impacts_);
    for (const dem::wall_impact& e : scratch_impacts_)
      if (owns(e.grain_id)) impacts_.push_back(e);
    scratch_slides_.clear();
    s_.take_slides(scratch_slides_);
    for (const dem::wall_slide& e : scratch_slides_)
      if (owns(e.grain_id)) slides_.push_back(e);
  }

  /// The ranks other than this one within W of x (periodic images included), into out.
  void ghost_ranks(const vec3& x, real W, std::vector<int>& out) {
    out.clear();
    const dem::periodic_box& box = s_.options().box;
    std::array<std::array<real, 3>, 3> shift{};
    std::array<int, 3> ns{1, 1, 1};
    for (int a = 0; a < 3; ++a) {
      shift[a][0] = 0;
      if (!box.periodic[a]) continue;
      const real L = box.hi_m[a] - box.lo_m[a];
      if (x[a] - W < box.lo_m[a]) shift[a][ns[a]++] = L;
      if (x[a] + W >= box.hi_m[a]) shift[a][ns[a]++] = -L;
    }
    for (int i = 0; i < ns[0]; ++i)
      for (int j = 0; j < ns[1]; ++j)
        for (int k = 0; k < ns[2]; ++k) {
          const vec3 c = x + vec3(shift[0][i], shift[1][j], shift[2][k]);
          rcb_.ranks_in_box(c - vec3::Constant(W), c + vec3::Constant(W), box_ranks_);
          out.insert(out.end(), box_ranks_.begin(), box_ranks_.end());
        }
    std::sort(out.begin(), out.end());
    out.erase(std::unique(out.begin(), out.end()), out.end());
    std::erase(out, rank_);
  }

  /// Appends grain i of g and the records of the pairs it owns (recs sorted by lo) to buf.
  static void append(std::vector<unsigned char>& buf, const store_type& g, std::size_t i, const std::vector<pair_history>& recs,
                     std::size_t& nrec_out) {
    const std::size_t at = buf.size();
    buf.resize(at + rows::bytes);
    rows::pack(g, i, buf.data() + at);
    const id_t id = g.template span<awj::field::id>()[i];
    auto lo = std::lower_bound(recs.begin(), recs.end(), id, [](const pair_history& r, id_t v) { return r.lo < v; });
    std::uint64_t nr = 0;
    for (auto it = lo; it != recs.end() && it->lo == id; ++it) ++nr;
    const std::size_t h = buf.size();
    buf.resize(h + sizeof(nr) + nr * sizeof(pair_history));
    std::memcpy(buf.data() + h, &nr, sizeof(nr));
    if (nr) std::memcpy(buf.data() + h + sizeof(nr), static_cast<const void*>(&*lo), nr * sizeof(pair_history));
    nrec_out += nr;
  }
  /// Reads the grains (and their records) of one exchange into g and recs; source[k] per grain.
  static void receive(const std::vector<unsigned char>& got, const std::vector<int>& counts, const std::vector<int>& displs,
                      store_type& g, std::vector<pair_history>& recs, std::vector<int>& source) {
    for (std::size_t p = 0; p < counts.size(); ++p) {
      std::size_t at = static_cast<std::size_t>(displs[p]);
      const std::size_t end = at + static_cast<std::size_t>(counts[p]);
      while (at < end) {
        const std::size_t k = g.push_back();
        rows::unpack(g, k, got.data() + at);
        at += rows::bytes;
        std::uint64_t nr = 0;
        std::memcpy(&nr, got.data() + at, sizeof(nr));
        at += sizeof(nr);
        const std::size_t r0 = recs.size();
        recs.resize(r0 + nr);
        if (nr) std::memcpy(static_cast<void*>(recs.data() + r0), got.data() + at, nr * sizeof(pair_history));
        at += nr * sizeof(pair_history);
        source.push_back(static_cast<int>(p));
      }
    }
  }

  /// A layer build: owners (RCB when due or forced), migration, ghosts, histories, send lists.
  void layer(bool force_partition, std::vector<pair_history>* given) {
    ++layers_;
    store_type& g = s_.grains();
    const std::size_t n = g.size();
    const auto x = std::as_const(g).template span<typename solver_type::position>();
    const auto ids = std::as_const(g).template span<awj::field::id>();
    img_ = dem::minimum_image(s_.options().box);
    // weights: 1 + touching contacts (the pairs a grain's rank evaluates for it)
    std::vector<real> weight(n, 1.0);
    s_.for_each_contact([&](index_t i, index_t j, real, const vec3&) {
      weight[static_cast<std::size_t>(i)] += 1;
      weight[static_cast<std::size_t>(j)] += 1;
    });
    std::vector<vec3> pts;
    std::vector<real> w;
    std::vector<std::uint64_t> gid;
    std::vector<std::size_t> mine;
    for (std::size_t i = 0; i < n; ++i)
      if (owned_[i]) {
        mine.push_back(i);
        pts.push_back(x[i]);
        w.push_back(weight[i]);
        gid.push_back(static_cast<std::uint64_t>(ids[i]));
      }
    // the measured imbalance of the boxes as they are
    imbalance_ = detail::measured_imbalance(comm_, w);
    std::vector<int> dest;
    if (force_partition || imbalance_ > opt_.rebalance_threshold) {
      dest = rcb_.partition(pts, w, gid);
      ++partitions_;
    } else {
      dest.resize(pts.size());
      for (std::size_t k = 0; k < pts.size(); ++k) dest[k] = rcb_.owner_of(pts[k]);
    }
    // the histories this rank holds rightly: the pairs whose lower id it owns
    std::vector<pair_history> recs = std::move(*given);
    std::erase_if(recs, [&](const pair_history& r) {
      const auto it = std::lower_bound(ids.begin(), ids.end(), r.lo);
      if (it != ids.end() && *it == r.lo) return !owned_[static_cast<std::size_t>(it - ids.begin())];
      // a store not yet in id order (before the first build): search it all
      for (std::size_t i = 0; i < n; ++i)
        if (ids[i] == r.lo) return !owned_[i];
      return true;
    });
    std::sort(recs.begin(), recs.end(), [](const pair_history& a, const pair_history& b) { return a.lo < b.lo || (a.lo == b.lo && a.hi < b.hi); });
    // migration: every owned grain to its owner (this rank included), with its pairs' histories
    std::vector<std::vector<unsigned char>> send(static_cast<std::size_t>(size_));
    std::size_t nrec = 0;
    for (std::size_t k = 0; k < mine.size(); ++k) {
      if (dest[k] != rank_) ++migrations_;
      append(send[static_cast<std::size_t>(dest[k])], g, mine[k], recs, nrec);
    }
    std::vector<int> counts, displs;
    store_type own;
    std::vector<pair_history> own_recs;
    std::vector<int> source;
    {
      const std::vector<unsigned char> got = detail::exchange_bytes(comm_, send, counts, displs);
      receive(got, counts, displs, own, own_recs, source);
    }
    detail::sort_by_id(own);
    std::sort(own_recs.begin(), own_recs.end(),
              [](const pair_history& a, const pair_history& b) { return a.lo < b.lo || (a.lo == b.lo && a.hi < b.hi); });
    // ghosts: every owned grain to the ranks whose box is within W of it
    real rmax = 0;
    for (real r : own.template span<awj::field::radius>()) rmax = std::max(rmax, r);
    double rg = 0;
    detail::check(MPI_Allreduce(&rmax, &rg, 1, MPI_DOUBLE, MPI_MAX, comm_), "MPI_Allreduce");
    const real W = 2 * rg + s_.options().skin_m;
    for (auto& b : send) b.clear();
    std::vector<std::vector<id_t>> send_ids(static_cast<std::size_t>(size_));
    const auto ox = std::as_const(own).template span<typename solver_type::position>();
    const auto oid = std::as_const(own).template span<awj::field::id>();
    std::vector<int> to;
    for (std::size_t i = 0; i < own.size(); ++i) {
      ghost_ranks(ox[i], W, to);
      for (int q : to) {
        append(send[static_cast<std::size_t>(q)], own, i, own_recs, nrec);
        send_ids[static_cast<std::size_t>(q)].push_back(oid[i]);
      }
    }
    store_type ghosts;
    std::vector<int> ghost_owner;
    {
      const std::vector<unsigned char> got = detail::exchange_bytes(comm_, send, counts, displs);
      receive(got, counts, displs, ghosts, own_recs, ghost_owner);
    }
    // the rank's store: owned and ghosts, in id order
    const std::size_t no = own.size(), ng = ghosts.size();
    detail::append_rows(own, ghosts);
    std::vector<int> owner(no + ng, rank_);
    for (std::size_t k = 0; k < ng; ++k) owner[no + k] = ghost_owner[k];
    const std::vector<index_t> order = detail::id_order(own);
    own.permute(std::span<const index_t>(order));
    owned_.assign(no + ng, 0);
    std::vector<int> owner_sorted(no + ng);
    for (std::size_t i = 0; i < order.size(); ++i) {
      owner_sorted[i] = owner[static_cast<std::size_t>(order[i])];
      owned_[i] = owner_sorted[i] == rank_ ? 1 : 0;
    }
    // the per-step lists: to each rank the owned grains it holds as ghosts, from each rank the
    // ghosts it owns, both in id order
    const auto fid = std::as_const(own).template span<awj::field::id>();
    send_idx_.assign(static_cast<std::size_t>(size_), {});
    recv_idx_.assign(static_cast<std::size_t>(size_), {});
    for (int q = 0; q < size_; ++q)
      for (id_t id : send_ids[static_cast<std::size_t>(q)])
        send_idx_[static_cast<std::size_t>(q)].push_back(static_cast<index_t>(std::lower_bound(fid.begin(), fid.end(), id) - fid.begin()));
    for (std::size_t i = 0; i < owner_sorted.size(); ++i)
      if (!owned_[i]) recv_idx_[static_cast<std::size_t>(owner_sorted[i])].push_back(static_cast<index_t>(i));
    s_.grains() = std::move(own);
    s_.grains_exchanged();
    s_.set_contact_histories(own_recs);
    const auto nx = std::as_const(s_.grains()).template span<typename solver_type::position>();
    x_layer_.assign(nx.begin(), nx.end());
  }

  /// The ghosts' positions, velocities and spins from their owners (9 doubles per grain).
  void exchange_ghost_states() {
    if (size_ == 1) return;
    auto& g = s_.grains();
    const auto x = g.template span<typename solver_type::position>();
    const auto v = g.template span<typename solver_type::velocity>();
    const auto w = g.template span<dem::grain_field::angular_velocity>();
    refresh_(
        comm_, send_idx_, recv_idx_, 9,
        [&](std::size_t i, double* b) {
          for (int a = 0; a < 3; ++a) b[a] = x[i][a], b[3 + a] = v[i][a], b[6 + a] = w[i][a];
        },
        [&](std::size_t i, const double* b) {
          x[i] = vec3(b[0], b[1], b[2]);
          v[i] = vec3(b[3], b[4], b[5]);
          w[i] = vec3(b[6], b[7], b[8]);
        },
        7301);
  }

  MPI_Comm comm_;
  solver_type& s_;
  dem_options opt_;
  RcbPartitioner rcb_;
  int rank_ = 0, size_ = 1;
  dem::minimum_image img_{};
  std::vector<char> owned_;
  std::vector<vec3> x_layer_;
  std::vector<std::vector<index_t>> send_idx_, recv_idx_;
  detail::ghost_refresh refresh_;
  std::vector<int> box_ranks_;
  std::vector<dem::wall_impact> scratch_impacts_;
  std::vector<dem::wall_slide> scratch_slides_;
  std::vector<dem::wall_impact> impacts_;
  std::vector<dem::wall_slide> slides_;
  long long migrations_ = 0, layers_ = 0, partitions_ = 0;
  real imbalance_ = 1;
};

}  // namespace awj::mpi
