// awj/mpi/fem.hpp: the FEM solver across MPI ranks by element decomposition. Needs MPI and Zoltan
// (the in-tree target awj_zoltan); not part of <awj/awj.hpp>.
//
//   awj::mpi::FemDecomposition<fem::JohnsonCook1983> d(comm, mesh, jc, eos);  // the whole mesh on every rank
//   d.solver().symmetry_plane(0, 0.0); d.solver().rigid_wall(2, 0.0, +1);    // set-up on the rank's solver
//   d.solver().set_velocity(vec3(0, 0, -200));
//   for (...) d.step();                                                      // the global stable step
//   auto x = d.gather_positions(0);                                          // by global node id, on rank 0
//
// Partition: Zoltan's RCB (partition.hpp) of the element centroids, weighted by each element's
// cost (fem_options::element_weights; one each by default: every element does the same work in
// the element loop). What a rank holds: its solver's mesh is the elements it owns and the ghost
// elements (the elements of other ranks that share a node with an owned element), each with its
// nodes, elements and nodes both in ascending global id. An owned element's nodes therefore have
// all their elements on the rank; the serial solver sums each node's element forces in ascending
// element index (element_loop.hpp), which is ascending global id here too, so those nodes' forces,
// accelerations and lumped masses are the one-rank run's bit for bit, and a ghost element, computed
// from the same nodal states and its own same history, is its owner's copy bit for bit. The nodes
// touched only by ghost elements (the halo) get an incomplete gather; their accelerations (and, at
// set-up, their masses) are replaced by those of their owner (the rank owning the lowest-id element
// touching them) through the solver's force hook (solver.hpp), point to point over fixed lists.
// The transit limit is the minimum over the ranks (MPI_Allreduce, exact). Rigid walls, constraints
// and prescribed velocities act on every copy of a node alike, as they depend on the node's state
// only. So a shared node is stepped identically on every rank that holds it, and the whole state
// is the serial run's bit for bit, with no change to the order of any sum.
// Erosion: a failed element is found by its owner and by every ghost copy in the same step (the
// same state gives the same test), so every rank sharing its nodes deletes it at once; the live
// surface of the owned elements (owned_surface_faces()) is the serial surface's share, since every
// face neighbour of an owned element is held on its rank.
// Not across ranks: rigid spheres and Lysmer-Kuhlemeyer faces (refused by step()); they act on
// the rank's surface, which includes the ghost layer's outer faces. A coupling force is the
// caller's to give to every rank holding its node (node_holders(): every copy of a shared node is
// stepped alike), in the same order on each; mpi/dem_fem.hpp does so. The per-rank solver's energy sums and its
// energy-balance check count what the rank holds (shared nodes and ghost elements on every holder),
// so the check is off in the decomposition's solver (energy_balance_limit 1e300) and energies()
// gives the global kinetic, internal, hourglass and eroded energies over the owners; the
// hourglass checks run per rank on the elements it holds.
// An exception on one rank (an instability, a bad element) is raised on every rank as
// awj::mpi_error with the first failing rank's message ("awj: rank R: ...", its "element N" and
// "node N" as global ids); no rank is left waiting.
// Checkpoint: save(dir) writes one piece per rank (piece-<rank>.awjckpt: the rank's solver state,
// the global ids of its nodes and elements and which it owns) and a manifest (manifest.txt: the
// piece count and each piece's owned element count). load(dir) on any rank count: every rank
// reads every piece and takes each of its nodes' and elements' rows from the piece that owned it
// (the time, step and walls from piece 0, the hourglass checks' peaks the pieces' largest, their
// window empty). A missing, corrupt or inconsistent piece or manifest is reported on every rank as
// awj::mpi_error naming the rank and the file; nothing is loaded then.
#pragma once
#include <mpi.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <memory>
#include <span>
#include <numeric>
#include <string>
#include <utility>
#include <vector>

#include "../fem/solver.hpp"
#include "../io/atomic_file.hpp"
#include "../io/checkpoint.hpp"
#include "exchange.hpp"
#include "partition.hpp"
#include "runs.hpp"

namespace awj::mpi {

struct fem_options {
  /// The cost of each element (> 0, finite; one per element of the global mesh), the RCB weight;
  /// empty: one each.
  std::vector<real> element_weights;
  /// Zoltan's RCB imbalance tolerance ([1, 2]).
  real imbalance_tolerance = 1.05;
};

/// Global kinetic, internal, hourglass and eroded energies (J), each summed over its owners.
struct fem_energies {
  real kinetic_J = 0;            ///< sum over the nodes of m |v|^2 / 2, v at the last half step
  real internal_J = 0;           ///< live elements
  real hourglass_J = 0;          ///< live elements
  real eroded_internal_J = 0;    ///< internal energy the eroded elements carried
  real eroded_kinetic_J = 0;     ///< kinetic energy of their mass share (m_e / 8 per node) at erosion
  real eroded_mass_kg = 0;
  index_t eroded_elements = 0;
};

namespace detail {
/// Thrown inside the force hook when another rank failed before it (its message follows).
struct fem_peer_failed {};
}  // namespace detail

template <class Model, class Eos = eos::LinearBulk, class Hourglass = fem::FlanaganBelytschkoViscous1981, class Damage = fem::NoDamage>
class FemDecomposition {
 public:
  using solver_type = fem::Solver<Model, Eos, Hourglass, Damage>;

  /// Partitions `mesh` (the whole mesh, the same on every rank) and builds the rank's solver.
  /// Collective over comm.
  FemDecomposition(MPI_Comm comm, const fem::hex_mesh& mesh, Model model, Eos eos, Hourglass hg = Hourglass(), Damage dmg = Damage(),
                   fem::solver_options opt = {}, fem_options dopt = {})
      : comm_(comm) {
    MPI_Comm_rank(comm_, &rank_);
    MPI_Comm_size(comm_, &size_);
    const index_t E = mesh.element_count(), N = mesh.node_count();
    global_nodes_ = N;
    global_elements_ = E;
    if (E < 1) throw invalid_argument("mesh elements", E, ">= 1");
    if (E < size_) throw invalid_argument("mesh element count", E, ">= the rank count " + std::to_string(size_));
    if (!dopt.element_weights.empty() && dopt.element_weights.size() != static_cast<std::size_t>(E))
      throw invalid_argument("element_weights.size()", std::to_string(dopt.element_weights.size()),
                             "0 or the element count " + std::to_string(E));
    for (std::size_t e = 0; e < dopt.element_weights.size(); ++e)
      if (!(std::isfinite(dopt.element_weights[e]) && dopt.element_weights[e] > 0))
        throw invalid_argument("element_weights[" + std::to_string(e) + "]", awj::detail::to_text(dopt.element_weights[e]), "finite and > 0");
    // RCB of the centroids: rank 0 hands Zoltan every element, the parts are broadcast
    std::vector<int> part(static_cast<std::size_t>(E), 0);
    {
      RcbPartitioner rcb(comm_, dopt.imbalance_tolerance);
      std::vector<vec3> pts;
      std::vector<real> w;
      std::vector<std::uint64_t> ids;
      if (rank_ == 0) {
        pts.reserve(static_cast<std::size_t>(E));
        for (index_t e = 0; e < E; ++e) {
          vec3 c = vec3::Zero();
          for (index_t id : mesh.elements[static_cast<std::size_t>(e)]) c += mesh.nodes[static_cast<std::size_t>(id)];
          pts.push_back(0.125 * c);
          w.push_back(dopt.element_weights.empty() ? 1.0 : dopt.element_weights[static_cast<std::size_t>(e)]);
          ids.push_back(static_cast<std::uint64_t>(e));
        }
      }
      std::vector<int> p = rcb.partition(pts, w, ids);
      if (rank_ == 0) part = std::move(p);
      detail::check(MPI_Bcast(part.data(), static_cast<int>(E), MPI_INT, 0, comm_), "MPI_Bcast");
    }
    // per node: the ranks owning an element touching it, and its owner, the rank of its
    // lowest-id element
    std::vector<std::vector<int>> node_ranks(static_cast<std::size_t>(N));
    std::vector<int> node_owner(static_cast<std::size_t>(N), -1);
    for (index_t e = 0; e < E; ++e)
      for (index_t id : mesh.elements[static_cast<std::size_t>(e)]) {
        auto& r = node_ranks[static_cast<std::size_t>(id)];
        const int q = part[static_cast<std::size_t>(e)];
        if (std::find(r.begin(), r.end(), q) == r.end()) r.push_back(q);
        if (node_owner[static_cast<std::size_t>(id)] < 0) node_owner[static_cast<std::size_t>(id)] = q;
      }
    for (auto& r : node_ranks) std::sort(r.begin(), r.end());
    // the ranks holding each element: its owner and every rank owning an element at one of its nodes
    auto holders = [&](index_t e) {
      std::vector<int> h;
      for (index_t id : mesh.elements[static_cast<std::size_t>(e)])
        for (int q : node_ranks[static_cast<std::size_t>(id)])
          if (std::find(h.begin(), h.end(), q) == h.end()) h.push_back(q);
      return h;
    };
    // halo[q]: the nodes rank q holds without owning an element at them, ascending
    std::vector<std::vector<index_t>> halo(static_cast<std::size_t>(size_));
    std::vector<index_t> local_elements;
    for (index_t e = 0; e < E; ++e) {
      const auto h = holders(e);
      for (int q : h)
        for (index_t id : mesh.elements[static_cast<std::size_t>(e)]) {
          const auto& r = node_ranks[static_cast<std::size_t>(id)];
          if (!std::binary_search(r.begin(), r.end(), q)) halo[static_cast<std::size_t>(q)].push_back(id);
        }
      if (std::find(h.begin(), h.end(), rank_) != h.end()) local_elements.push_back(e);
    }
    for (auto& hq : halo) {
      std::sort(hq.begin(), hq.end());
      hq.erase(std::unique(hq.begin(), hq.end()), hq.end());
    }
    // the rank's mesh: its elements in global order, their nodes in global order
    std::vector<index_t> g2l(static_cast<std::size_t>(N), -1);
    for (index_t e : local_elements)
      for (index_t id : mesh.elements[static_cast<std::size_t>(e)]) g2l[static_cast<std::size_t>(id)] = 0;
    for (index_t i = 0; i < N; ++i)
      if (g2l[static_cast<std::size_t>(i)] == 0) {
        g2l[static_cast<std::size_t>(i)] = static_cast<index_t>(nodes_.size());
        nodes_.push_back(i);
      }
    std::vector<vec3> xl;
    xl.reserve(nodes_.size());
    for (index_t i : nodes_) xl.push_back(mesh.nodes[static_cast<std::size_t>(i)]);
    std::vector<std::array<index_t, 8>> el;
    el.reserve(local_elements.size());
    for (index_t e : local_elements) {
      std::array<index_t, 8> c = mesh.elements[static_cast<std::size_t>(e)];
      for (auto& id : c) id = g2l[static_cast<std::size_t>(id)];
      el.push_back(c);
      elements_.push_back(e);
      owned_element_.push_back(part[static_cast<std::size_t>(e)] == rank_ ? 1 : 0);
    }
    for (index_t i : nodes_) owned_node_.push_back(node_owner[static_cast<std::size_t>(i)] == rank_ ? 1 : 0);
    // per local node: every rank holding it (owning an element at it, or in its halo), ascending
    holder_start_.assign(1, 0);
    for (index_t i : nodes_) {
      std::vector<int> h = node_ranks[static_cast<std::size_t>(i)];
      for (int q = 0; q < size_; ++q)
        if (std::binary_search(halo[static_cast<std::size_t>(q)].begin(), halo[static_cast<std::size_t>(q)].end(), i)) h.push_back(q);
      std::sort(h.begin(), h.end());
      h.erase(std::unique(h.begin(), h.end()), h.end());
      holders_.insert(holders_.end(), h.begin(), h.end());
      holder_start_.push_back(holders_.size());
    }
    // the exchange lists: to q the halo nodes of q this rank owns; from p the own halo nodes p owns
    for (int q = 0; q < size_; ++q) {
      if (q == rank_) continue;
      std::vector<index_t> send, recv;
      for (index_t id : halo[static_cast<std::size_t>(q)])
        if (node_owner[static_cast<std::size_t>(id)] == rank_) send.push_back(g2l[static_cast<std::size_t>(id)]);
      for (index_t id : halo[static_cast<std::size_t>(rank_)])
        if (node_owner[static_cast<std::size_t>(id)] == q) recv.push_back(g2l[static_cast<std::size_t>(id)]);
      if (!send.empty()) send_.push_back({q, std::move(send), {}});
      if (!recv.empty()) recv_.push_back({q, std::move(recv), {}});
    }
    for (auto& l : send_) l.buf.resize(3 * l.nodes.size());
    for (auto& l : recv_) l.buf.resize(3 * l.nodes.size());
    ghost_elements_ = static_cast<index_t>(std::count(owned_element_.begin(), owned_element_.end(), 0));
    halo_nodes_ = static_cast<index_t>(halo[static_cast<std::size_t>(rank_)].size());
    // the per-rank sums count shared nodes and ghost elements on every holder: no balance per rank
    opt.energy_balance_limit = 1e300;
    solver_ = std::make_unique<solver_type>(fem::hex_mesh(std::move(xl), std::move(el)), model, eos, hg, dmg, opt);
    // the halo nodes' masses from their owners (whose gather holds all their elements)
    exchange([&](index_t i, double* out) { out[0] = solver_->nodal_masses()[static_cast<std::size_t>(i)]; },
             [&](index_t i, const double* in) { solver_->set_nodal_mass(i, in[0]); });
    solver_->set_force_hook(&FemDecomposition::hook, this);
  }
  FemDecomposition(const FemDecomposition&) = delete;  // the solver's hook points at this object
  FemDecomposition& operator=(const FemDecomposition&) = delete;

  /// The rank's solver: set up the scene through it (every rank alike: constraints, walls,
  /// prescribed and initial velocities by position or by local index), read its results. Step it
  /// only through step() / run_until().
  solver_type& solver() { return *solver_; }
  const solver_type& solver() const { return *solver_; }
  index_t global_node(index_t local) const { return nodes_.at(static_cast<std::size_t>(local)); }
  index_t global_element(index_t local) const { return elements_.at(static_cast<std::size_t>(local)); }
  /// The rank owns local element e (else a ghost copy of another rank's).
  bool owns_element(index_t e) const { return owned_element_.at(static_cast<std::size_t>(e)) != 0; }
  /// The rank owns local node i (it owns the node's lowest-id element).
  bool owns_node(index_t i) const { return owned_node_.at(static_cast<std::size_t>(i)) != 0; }
  /// The ranks holding local node i (this one included), ascending: every copy of a shared node
  /// is stepped alike, so a force on the node (a coupling's) is added on each of them.
  std::span<const int> node_holders(index_t i) const {
    const std::size_t k = static_cast<std::size_t>(i);
    return std::span<const int>(holders_.data() + holder_start_.at(k), holder_start_.at(k + 1) - holder_start_[k]);
  }
  /// The local index of global node g on this rank, -1 when the rank does not hold it.
  index_t local_node(index_t g) const {
    const auto it = std::lower_bound(nodes_.begin(), nodes_.end(), g);
    return it != nodes_.end() && *it == g ? static_cast<index_t>(it - nodes_.begin()) : -1;
  }
  index_t global_node_count() const { return static_cast<index_t>(global_nodes_); }
  index_t global_element_count() const { return static_cast<index_t>(global_elements_); }
  index_t owned_element_count() const { return solver_->element_count() - ghost_elements_; }
  index_t ghost_element_count() const { return ghost_elements_; }
  index_t halo_node_count() const { return halo_nodes_; }
  int rank() const { return rank_; }
  int size() const { return size_; }

  /// One step of the global stable step (safety x the minimum transit limit over the ranks).
  /// Collective.
  real step() {
    return guarded([&] { return solver_->step(); });
  }
  /// One step of dt_s (the same on every rank). Collective.
  real step(real dt_s) {
    return guarded([&] { return solver_->step(dt_s); });
  }
  /// Steps until t_end_s, the last step shortened to land on it (as Solver::run_until). Collective.
  void run_until(real t_end_s) {
    real dt = stable_dt_s();
    while (solver_->time_s() < t_end_s * (1 - 1e-12)) {
      step(std::min(dt, t_end_s - solver_->time_s()));
      dt = solver_->stable_dt_s();
    }
  }
  /// The global stable step. Collective (before the first step: evaluates the first forces).
  real stable_dt_s() {
    return guarded([&] { return solver_->stable_dt_s(); });
  }

  /// The global energies, summed over the owners (collective).
  fem_energies energies() const {
    const auto& s = *solver_;
    double v[6] = {0, 0, 0, eroded_ie_, eroded_ke_, eroded_m_};
    for (index_t i = 0; i < s.node_count(); ++i)
      if (owned_node_[static_cast<std::size_t>(i)]) v[0] += 0.5 * s.nodal_masses()[i] * s.velocities()[i].squaredNorm();
    for (index_t e = 0; e < s.element_count(); ++e)
      if (owned_element_[static_cast<std::size_t>(e)] && s.alive(e)) {
        v[1] += s.internal_energy_J(e);
        v[2] += s.hourglass_energy_J(e);
      }
    double g[6];
    detail::check(MPI_Allreduce(v, g, 6, MPI_DOUBLE, MPI_SUM, comm_), "MPI_Allreduce");
    long long n = eroded_n_, gn = 0;
    detail::check(MPI_Allreduce(&n, &gn, 1, MPI_LONG_LONG, MPI_SUM, comm_), "MPI_Allreduce");
    return {g[0], g[1], g[2], g[3], g[4], g[5], static_cast<index_t>(gn)};
  }

  /// The owned elements' exterior faces (live surface), as global node ids with the global
  /// element; the union over the ranks is the serial solver's surface.
  std::vector<fem::surface_face> owned_surface_faces() {
    std::vector<fem::surface_face> r;
    for (const auto& f : solver_->surface_faces()) {
      if (!owned_element_[static_cast<std::size_t>(f.element)]) continue;
      fem::surface_face g{};
      for (int k = 0; k < 4; ++k) g.n[k] = nodes_[static_cast<std::size_t>(f.n[k])];
      g.element = elements_[static_cast<std::size_t>(f.element)];
      r.push_back(g);
    }
    return r;
  }

  /// Per-node values by global node id on rank `root` (others: empty); f(local) -> vec3. Collective.
  template <class F>
  std::vector<vec3> gather_nodes(int root, F f) const {
    std::vector<double> mine;
    std::vector<long long> ids;
    for (index_t i = 0; i < solver_->node_count(); ++i)
      if (owned_node_[static_cast<std::size_t>(i)]) {
        const vec3 v = f(i);
        mine.insert(mine.end(), {v[0], v[1], v[2]});
        ids.push_back(nodes_[static_cast<std::size_t>(i)]);
      }
    return gather3(root, ids, mine);
  }
  std::vector<vec3> gather_positions(int root) const {
    return gather_nodes(root, [&](index_t i) { return solver_->positions()[i]; });
  }
  std::vector<vec3> gather_velocities(int root) const {
    return gather_nodes(root, [&](index_t i) { return solver_->velocities()[i]; });
  }
  /// Per-element values by global element id on `root`; f(local) -> vec3. Collective.
  template <class F>
  std::vector<vec3> gather_elements(int root, F f) const {
    std::vector<double> mine;
    std::vector<long long> ids;
    for (index_t e = 0; e < solver_->element_count(); ++e)
      if (owned_element_[static_cast<std::size_t>(e)]) {
        const vec3 v = f(e);
        mine.insert(mine.end(), {v[0], v[1], v[2]});
        ids.push_back(elements_[static_cast<std::size_t>(e)]);
      }
    return gather3(root, ids, mine);
  }

 /// Writes one piece per rank (piece-<rank>.awjckpt: the rank's solver state with the global ids
  /// of its nodes and elements and which it owns) and a manifest (manifest.txt: the piece count
  /// and each piece's owned element count) into dir. Collective; a failure on any rank is raised
  /// on every rank as mpi_error naming the rank and the file.
  void save(const std::filesystem::path& dir) {
    detail::save_checkpoint(comm_, dir, manifest_magic, [&](const std::filesystem::path& piece) {
      io::checkpoint_writer w;
      solver_->save(w, "fem");
      w.vector("mpi.nodes", nodes_);
      w.vector("mpi.elements", elements_);
      w.vector("mpi.owned_nodes", owned_node_);
      w.vector("mpi.owned_elements", owned_element_);
      w.value<std::array<real, 3>>("mpi.eroded", std::array<real, 3>{eroded_ie_, eroded_ke_, eroded_m_});
      w.value<long long>("mpi.eroded_elements", eroded_n_);
      detail::write_piece(w, comm_, piece);
      return static_cast<long long>(owned_element_count());
    });
  }

  /// Restores a checkpoint written by save() on any rank count into a decomposition of the same
  /// mesh and scene (this one's partition): every rank reads every piece and takes each node's and
  /// element's rows from the piece that owned it. Collective; nothing changes when a piece or the
  /// manifest is missing, corrupt or inconsistent (mpi_error naming the rank and the file).
  void load(const std::filesystem::path& dir) {
    std::string failure;
    const std::filesystem::path mpath = dir / "manifest.txt";
    const auto pieces = detail::load_manifest(comm_, dir, manifest_magic, "an FEM checkpoint manifest");
    std::filesystem::path at = mpath;
    io::checkpoint_writer w;
    std::array<real, 3> eroded{0, 0, 0};
    long long eroded_n = 0;
    try {
      const int n = static_cast<int>(pieces.size());
      std::vector<std::unique_ptr<io::checkpoint_reader>> r;
      std::vector<std::vector<index_t>> gn(static_cast<std::size_t>(n)), ge(static_cast<std::size_t>(n));
      // the owner piece and row of every global node and element of this rank
      const index_t NL = solver_->node_count(), EL = solver_->element_count();
      std::vector<std::pair<int, index_t>> node_src(static_cast<std::size_t>(NL), {-1, 0}), elem_src(static_cast<std::size_t>(EL), {-1, 0});
      auto local_of = [](const std::vector<index_t>& ids, index_t g) -> index_t {
        const auto it = std::lower_bound(ids.begin(), ids.end(), g);
        return it != ids.end() && *it == g ? static_cast<index_t>(it - ids.begin()) : -1;
      };
      long long global_nodes = 0, global_elements = 0;
      for (int k = 0; k < n; ++k) {
        r.push_back(detail::open_piece(dir, pieces, k, at));
        const auto& rk = *r.back();
        gn[k] = rk.template vector<index_t>("mpi.nodes");
        ge[k] = rk.template vector<index_t>("mpi.elements");
        const auto on = rk.template vector<unsigned char>("mpi.owned_nodes");
        const auto oe = rk.template vector<unsigned char>("mpi.owned_elements");
        if (on.size() != gn[k].size() || oe.size() != ge[k].size() || rk.template value<index_t>("fem.nodes") != static_cast<index_t>(gn[k].size()) ||
            rk.template value<index_t>("fem.elements") != static_cast<index_t>(ge[k].size()))
          throw io_error(at.string(), "node or element lists of the wrong length");
        long long owned = 0;
        for (std::size_t j = 0; j < ge[k].size(); ++j)
          if (oe[j]) {
            ++owned, ++global_elements;
            const index_t l = local_of(elements_, ge[k][j]);
            if (l >= 0) {
              if (elem_src[static_cast<std::size_t>(l)].first >= 0) throw io_error(at.string(), "element " + std::to_string(ge[k][j]) + " owned twice");
              elem_src[static_cast<std::size_t>(l)] = {k, static_cast<index_t>(j)};
            }
          }
        for (std::size_t j = 0; j < gn[k].size(); ++j)
          if (on[j]) {
            ++global_nodes;
            const index_t l = local_of(nodes_, gn[k][j]);
            if (l >= 0) {
              if (node_src[static_cast<std::size_t>(l)].first >= 0) throw io_error(at.string(), "node " + std::to_string(gn[k][j]) + " owned twice");
              node_src[static_cast<std::size_t>(l)] = {k, static_cast<index_t>(j)};
            }
          }
        if (owned != pieces[static_cast<std::size_t>(k)].second) throw io_error(at.string(), "owned element count differs from the manifest");
        const auto er = rk.template value<std::array<real, 3>>("mpi.eroded");
        for (int c = 0; c < 3; ++c) eroded[c] += er[c];
        eroded_n += rk.template value<long long>("mpi.eroded_elements");
      }
      at = mpath;
      if (global_elements != global_elements_ || global_nodes != global_nodes_)
        throw io_error(mpath.string(), "the pieces own " + std::to_string(global_elements) + " elements and " + std::to_string(global_nodes) +
                                           " nodes, the mesh has " + std::to_string(global_elements_) + " and " + std::to_string(global_nodes_));
      for (const auto& src : {&node_src, &elem_src})
        for (const auto& [k, j] : *src)
          if (k < 0) throw io_error(mpath.string(), "a node or element of rank " + std::to_string(rank_) + " is owned by no piece");
      for (int k = 0; k < n; ++k)
        for (const char* f : {"extra_", "spheres_", "nrb_vold_"})
          if (!r[static_cast<std::size_t>(k)]->bytes(std::string("fem.") + f).empty())
            throw io_error((dir / pieces[static_cast<std::size_t>(k)].first).string(),
                           std::string("section fem.") + f + " is not empty (spheres, contact and non-reflecting faces do not run across ranks)");
      // rows of a section by node or element, from their owners' pieces
      auto remap = [&](const std::string& name, const std::vector<std::pair<int, index_t>>& src, const std::vector<std::vector<index_t>>& count,
                       std::size_t per) {
        std::vector<unsigned char> out;
        std::size_t row = 0;
        for (int k = 0; k < n; ++k) {
          const auto& b = r[static_cast<std::size_t>(k)]->bytes("fem." + name);
          const std::size_t rows = per * count[static_cast<std::size_t>(k)].size();
          if (rows == 0 || b.size() % rows) throw io_error((dir / pieces[static_cast<std::size_t>(k)].first).string(), "section fem." + name + " of the wrong size");
          if (k == 0) row = per * (b.size() / rows);
          else if (per * (b.size() / rows) != row) throw io_error((dir / pieces[static_cast<std::size_t>(k)].first).string(), "section fem." + name + " of another row size");
        }
        out.resize(row * src.size());
        for (std::size_t l = 0; l < src.size(); ++l) {
          const auto& b = r[static_cast<std::size_t>(src[l].first)]->bytes("fem." + name);
          std::memcpy(out.data() + l * row, b.data() + static_cast<std::size_t>(src[l].second) * row, row);
        }
        w.bytes("fem." + name, out.data(), out.size());
      };
      for (const char* f : {"x_", "v_", "a_", "ext_", "pv_", "mass_", "mask_", "pmask_", "fext_used_"}) remap(f, node_src, gn, 1);
      for (const char* f : {"V_", "me_", "rho_", "e_", "Eint_", "p_", "q_", "dmg_v_", "hge_", "s_", "alive_", "failed_", "st_", "fe_"})
        remap(f, elem_src, ge, 1);
      if constexpr (solver_type::HS > 0) remap("hist_", elem_src, ge, 1);
      const auto& r0 = *r[0];
      for (const char* f : {"kind", "walls", "nrb_nodes", "walls_", "nrb_vold_", "extra_", "spheres_", "sphere_contact_",
                            "impacts_", "eroded", "counters", "energy_balance"}) {
        const auto& b = r0.bytes(std::string("fem.") + f);
        w.bytes(std::string("fem.") + f, b.data(), b.size());
      }
      if constexpr (solver_type::HS == 0) {
        const auto& b = r0.bytes("fem.hist_");
        w.bytes("fem.hist_", b.data(), b.size());
      }
      w.value<index_t>("fem.nodes", NL);
      w.value<index_t>("fem.elements", EL);
      // the surface and its contact nodes are the rank's: rebuilt (flags below) from the restored flags
      w.vector("fem.surface_", std::vector<fem::surface_face>{});
      w.bytes("fem.contact_nodes_", nullptr, 0);
      // the rank's count of live elements at each node, from the restored flags
      const auto& alive_b = w_bytes_of(w, "fem.alive_");
      std::vector<int> live(static_cast<std::size_t>(NL), 0);
      for (index_t e = 0; e < EL; ++e)
        if (alive_b[static_cast<std::size_t>(e)])
          for (index_t id : solver_->conn(e)) ++live[static_cast<std::size_t>(id)];
      w.vector("fem.live_count_", live);
      w.value<std::uint8_t>("fem.flags", static_cast<std::uint8_t>(1 | (r0.template value<std::uint8_t>("fem.flags") & 2)));
      // time and step are every piece's; the hourglass checks' peaks the largest of the pieces'
      auto sc = r0.template value<std::array<real, 12>>("fem.scalars");
      for (int k = 1; k < n; ++k) {
        const auto o = r[static_cast<std::size_t>(k)]->template value<std::array<real, 12>>("fem.scalars");
        sc[10] = std::max(sc[10], o[10]);
        sc[11] = std::max(sc[11], o[11]);
      }
      w.value<std::array<real, 12>>("fem.scalars", sc);
      // the state checked on the rank's solver before any rank changes its own
      probe_ = std::make_unique<io::checkpoint_reader>(w.serialise(), "the restart of rank " + std::to_string(rank_));
      at = dir;
      solver_type copy(*solver_);
      copy.load(*probe_, "fem");
    } catch (const std::exception& e) {
      failure = detail::failure_at(rank_, at, e);
    }
    detail::raise_everywhere(comm_, failure);
    solver_->load(*probe_, "fem");  // checked above
    probe_.reset();
    solver_->set_force_hook(&FemDecomposition::hook, this);
    seen_dead_.assign(static_cast<std::size_t>(solver_->element_count()), 0);
    for (index_t e = 0; e < solver_->element_count(); ++e) seen_dead_[static_cast<std::size_t>(e)] = solver_->alive(e) ? 0 : 1;
    // the global eroded totals on rank 0 (the pieces' sums)
    eroded_ie_ = rank_ == 0 ? eroded[0] : 0;
    eroded_ke_ = rank_ == 0 ? eroded[1] : 0;
    eroded_m_ = rank_ == 0 ? eroded[2] : 0;
    eroded_n_ = rank_ == 0 ? eroded_n : 0;
  }

 private:
  struct link {
    int rank;
    std::vector<index_t> nodes;  ///< local indices, in ascending global id
    std::vector<double> buf;
  };

  static constexpr const char* manifest_magic = "awj FEM checkpoint manifest 1";
  /// The solver's message with its local "element N" and "node N" as global ids.
  std::string global_ids(const std::string& m) const {
    std::string out;
    std::size_t i = 0;
    while (i < m.size()) {
      bool done = false;
      for (const std::string w : {"element ", "node "}) {
        if (m.compare(i, w.size(), w) != 0) continue;
        std::size_t j = i + w.size(), k = j;
        while (k < m.size() && m[k] >= '0' && m[k] <= '9') ++k;
        if (k == j || k - j > 12) continue;
        const long long local = std::stoll(m.substr(j, k - j));
        const auto& ids = w[0] == 'e' ? elements_ : nodes_;
        if (local >= static_cast<long long>(ids.size())) continue;
        out += w + std::to_string(ids[static_cast<std::size_t>(local)]);
        i = k;
        done = true;
        break;
      }
      if (!done) out += m[i++];
    }
    return out;
  }
  /// A section just written into w, read back (through a serialised copy of it).
  static std::vector<unsigned char> w_bytes_of(const io::checkpoint_writer& w, const std::string& name) {
    const io::checkpoint_reader r(w.serialise(), "a restart in memory");
    return r.bytes(name);
  }

  /// pack(local, out[3]) for the nodes sent, unpack(local, in[3]) for those received.
  template <class Pack, class Unpack>
  void exchange(Pack pack, Unpack unpack) {
    std::vector<MPI_Request> req;
    req.reserve(send_.size() + recv_.size());
    for (auto& l : recv_) {
      req.emplace_back();
      detail::check(MPI_Irecv(l.buf.data(), static_cast<int>(l.buf.size()), MPI_DOUBLE, l.rank, 27, comm_, &req.back()), "MPI_Irecv");
    }
    for (auto& l : send_) {
      for (std::size_t k = 0; k < l.nodes.size(); ++k) pack(l.nodes[k], &l.buf[3 * k]);
      req.emplace_back();
      detail::check(MPI_Isend(l.buf.data(), static_cast<int>(l.buf.size()), MPI_DOUBLE, l.rank, 27, comm_, &req.back()), "MPI_Isend");
    }
    detail::check(MPI_Waitall(static_cast<int>(req.size()), req.data(), MPI_STATUSES_IGNORE), "MPI_Waitall");
    for (auto& l : recv_)
      for (std::size_t k = 0; k < l.nodes.size(); ++k) unpack(l.nodes[k], &l.buf[3 * k]);
  }

  /// The collective of every evaluation of the forces and of the end of every stepping call: the
  /// global minimum of `value` and of the failure flag (failed: this rank threw). Each rank makes
  /// the same sequence of these (one per evaluation, one at the end), so a rank that throws joins
  /// the others' next one, wherever they are, and every rank learns of the failure there.
  std::pair<real, bool> agree(real value, bool failed) {
    double in[2] = {value, failed ? -1.0 : 0.0}, out[2];
    detail::check(MPI_Allreduce(in, out, 2, MPI_DOUBLE, MPI_MIN, comm_), "MPI_Allreduce");
    return {out[0], out[1] < 0};
  }
  static real hook(void* ctx, real local_dt) {
    auto* self = static_cast<FemDecomposition*>(ctx);
    const auto [dt, failed] = self->agree(local_dt, false);
    if (failed) throw detail::fem_peer_failed{};
    auto& s = *self->solver_;
    self->exchange(
        [&](index_t i, double* out) {
          const vec3& a = s.accelerations()[static_cast<std::size_t>(i)];
          out[0] = a[0], out[1] = a[1], out[2] = a[2];
        },
        [&](index_t i, const double* in) { s.set_acceleration(i, vec3(in[0], in[1], in[2])); });
    return dt;
  }

  /// Runs f on this rank; an exception on any rank is raised on all of them as mpi_error.
  template <class F>
  real guarded(F f) {
    const index_t eroded_before = solver_->eroded().elements;
    std::string failure;
    bool any = false;
    real r = 0;
    try {
      if (!solver_->spheres().empty())
        throw invalid_argument("rigid spheres", static_cast<index_t>(solver_->spheres().size()), "none (sphere contact does not run across ranks)");
      if (solver_->non_reflecting_node_count() > 0)
        throw invalid_argument("non-reflecting nodes", solver_->non_reflecting_node_count(), "none (Lysmer-Kuhlemeyer faces do not run across ranks)");
      r = f();
      any = agree(std::numeric_limits<real>::infinity(), false).second;
    } catch (const detail::fem_peer_failed&) {
      any = true;
    } catch (const std::exception& e) {
      failure = e.what();
      if (failure.empty()) failure = "an exception without a message";
      if (failure.rfind("awj: ", 0) == 0) failure.erase(0, 5);
      failure = "awj: rank " + std::to_string(rank_) + ": " + global_ids(failure);
      any = true;
      agree(std::numeric_limits<real>::infinity(), true);
    }
    if (any) detail::raise_everywhere(comm_, failure);
    if (solver_->eroded().elements != eroded_before) book_erosion();
    return r;
  }

  /// Books the owned elements eroded since the last call (their energies and mass share).
  void book_erosion() {
    const auto& s = *solver_;
    if (seen_dead_.empty()) seen_dead_.assign(static_cast<std::size_t>(s.element_count()), 0);
    for (index_t e = 0; e < s.element_count(); ++e) {
      if (s.alive(e) || seen_dead_[static_cast<std::size_t>(e)]) continue;
      seen_dead_[static_cast<std::size_t>(e)] = 1;
      if (!owned_element_[static_cast<std::size_t>(e)]) continue;
      ++eroded_n_;
      eroded_ie_ += s.internal_energy_J(e);
      eroded_m_ += s.element_mass_kg(e);
      for (index_t id : s.conn(e)) eroded_ke_ += 0.5 * (s.element_mass_kg(e) / 8.0) * s.velocities()[id].squaredNorm();
    }
  }

  std::vector<vec3> gather3(int root, const std::vector<long long>& ids, const std::vector<double>& vals) const {
    int n = static_cast<int>(ids.size());
    std::vector<int> counts(static_cast<std::size_t>(size_)), displs(static_cast<std::size_t>(size_));
    detail::check(MPI_Gather(&n, 1, MPI_INT, counts.data(), 1, MPI_INT, root, comm_), "MPI_Gather");
    long long total = 0;
    for (int p = 0; p < size_; ++p) {
      displs[static_cast<std::size_t>(p)] = static_cast<int>(total);
      total += counts[static_cast<std::size_t>(p)];
    }
    std::vector<long long> all_ids(rank_ == root ? static_cast<std::size_t>(total) : 0);
    detail::check(MPI_Gatherv(ids.data(), n, MPI_LONG_LONG, all_ids.data(), counts.data(), displs.data(), MPI_LONG_LONG, root, comm_),
                  "MPI_Gatherv");
    std::vector<int> c3(counts), d3(displs);
    for (auto& c : c3) c *= 3;
    for (auto& d : d3) d *= 3;
    std::vector<double> all(rank_ == root ? static_cast<std::size_t>(3 * total) : 0);
    detail::check(MPI_Gatherv(vals.data(), 3 * n, MPI_DOUBLE, all.data(), c3.data(), d3.data(), MPI_DOUBLE, root, comm_), "MPI_Gatherv");
    std::vector<vec3> r;
    if (rank_ != root) return r;
    long long mx = 0;
    for (long long id : all_ids) mx = std::max(mx, id + 1);
    r.assign(static_cast<std::size_t>(mx), vec3::Constant(std::numeric_limits<real>::quiet_NaN()));
    for (std::size_t k = 0; k < all_ids.size(); ++k) r[static_cast<std::size_t>(all_ids[k])] = vec3(all[3 * k], all[3 * k + 1], all[3 * k + 2]);
    return r;
  }

  MPI_Comm comm_;
  int rank_ = 0, size_ = 1;
  std::vector<index_t> nodes_, elements_;  // local -> global
  std::vector<unsigned char> owned_element_, owned_node_;
  std::vector<int> holders_;
  std::vector<std::size_t> holder_start_;
  std::vector<link> send_, recv_;
  index_t ghost_elements_ = 0, halo_nodes_ = 0;
  std::unique_ptr<solver_type> solver_;
  std::unique_ptr<io::checkpoint_reader> probe_;
  long long global_nodes_ = 0, global_elements_ = 0;
  std::vector<unsigned char> seen_dead_;
  real eroded_ie_ = 0, eroded_ke_ = 0, eroded_m_ = 0;
  long long eroded_n_ = 0;
};

}  // namespace awj::mpi
