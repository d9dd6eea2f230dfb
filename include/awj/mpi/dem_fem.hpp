// awj/mpi/dem_fem.hpp: DEM grains against the surface of an FEM body across MPI ranks
// (coupling::DemFemContact between an awj::mpi::DemDecomposition and an awj::mpi::FemDecomposition).
// Needs MPI and Zoltan (the in-tree target awj_zoltan); not part of <awj/awj.hpp>.
//
//   awj::mpi::DemDecomposition<Law> grains(comm, dem_solver);   grains.distribute();
//   awj::mpi::FemDecomposition<Model, Eos, HG> body(comm, mesh, model, eos, hg, dmg, fem_opt);
//   awj::mpi::DemFemContactDecomposition c(comm, grains, body, coupling::DemFemContact<Law>(law));
//   for (...) c.step();                          // the global stable step, as awj::Simulation's
//
// Each phase keeps its own partition (the grains' RCB boxes, the elements' RCB parts). A step:
// every rank sends the box of its owned grains grown by their largest radius to all
// (MPI_Allgather, 7 doubles a rank); each rank sends every rank whose box meets a live exterior
// face of an element it owns that face, with its nodes' positions, velocities at t^n
// (Solver::velocity_at_time_m_s), masses and the ranks holding each node (one all-to-all). On the
// receiving rank these faces are the body's surface as the contact sees it (detail::remote_surface:
// global node and element ids, faces in the serial surface's order); the contact is evaluated
// there for the owned grains only (DemFemContact::evaluate_step with the DEM's owned mask), so each
// grain-face pair is evaluated once, by the grain's owner, from the same states as the one-rank run:
// the grain's force, impulse and impact record are the serial run's bit for bit. The reactions on
// the face's nodes (-w_j F, tagged with the grain's id and their order within the grain) go to every
// rank holding the node (FemDecomposition::node_holders: every copy of a shared node is stepped
// alike), which adds them with add_coupling_force sorted by (node, grain id, order): the order the
// one-rank run adds them in (grains in id order), so each node's coupling force is the serial sum
// bit for bit, and the FEM stays the serial run's bit for bit too.
// The contact's memory (histories by grain id and feature, the grains in contact) follows the
// grains: after every DEM layer build (the only time grains change ranks) each rank keeps the
// entries of the grains it owns from the union of all ranks' (MPI_Allgatherv; the entries are one
// per contact, few beside the grains). Impacts stay with the rank that evaluated them (the grain's
// owner then): take_impacts() gives the rank's, gather_impacts(root) all of them in the serial
// order (time, then grain id).
// Failures: an exception on a rank during the contact (an overlap above max_overlap_fraction, a bad
// face) is raised on every rank as awj::mpi_error "awj: rank R: ..." before any phase steps.
#pragma once
#include <mpi.h>

#include <algorithm>
#include <array>
#include <cstdint>
#include <cstring>
#include <limits>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "../coupling/dem_fem_contact.hpp"
#include "../fem/solver.hpp"
#include "dem.hpp"
#include "exchange.hpp"
#include "fem.hpp"

namespace awj::mpi {

namespace detail {

/// Appends the bytes of a trivially copyable value.
template <class T>
void put(std::vector<unsigned char>& b, const T& v) {
  const std::size_t at = b.size();
  b.resize(at + sizeof(T));
  std::memcpy(b.data() + at, static_cast<const void*>(&v), sizeof(T));
}
template <class T>
T take(const unsigned char*& p) {
  T v;
  std::memcpy(static_cast<void*>(&v), p, sizeof(T));
  p += sizeof(T);
  return v;
}

/// Every rank's `mine` (trivially copyable records), concatenated in rank order, on every rank.
template <class T>
std::vector<T> allgather_records(MPI_Comm comm, const std::vector<T>& mine) {
  static_assert(io::bitwise_v<T>, "awj: records sent across ranks must be stored byte for byte");
  int size = 1;
  MPI_Comm_size(comm, &size);
  const int nb = static_cast<int>(mine.size() * sizeof(T));
  std::vector<int> counts(static_cast<std::size_t>(size)), displs(static_cast<std::size_t>(size));
  check(MPI_Allgather(&nb, 1, MPI_INT, counts.data(), 1, MPI_INT, comm), "MPI_Allgather");
  long long total = 0;
  for (int r = 0; r < size; ++r) {
    displs[static_cast<std::size_t>(r)] = static_cast<int>(total);
    total += counts[static_cast<std::size_t>(r)];
  }
  if (total > std::numeric_limits<int>::max()) throw mpi_error("awj: a record exchange exceeds 2^31 bytes");
  std::vector<T> all(static_cast<std::size_t>(total) / sizeof(T));
  check(MPI_Allgatherv(mine.data(), nb, MPI_BYTE, all.data(), counts.data(), displs.data(), MPI_BYTE, comm), "MPI_Allgatherv");
  return all;
}

/// The part of an FEM body's live surface a rank's grains (or water particles) can reach, as
/// coupling::DemFemContact and coupling::SphFemPenalty read a body (FemSurfaceIndex's interface):
/// faces with global node and element ids, the nodes' positions, velocities at t^n and masses by
/// global node id; the reactions the contact puts on the nodes are recorded with the grain (the
/// particle) and their order within it, to be summed on the ranks holding the nodes. Per rank O(global nodes) of storage (positions, velocities, masses),
/// as the decomposition's set-up, which is given the whole mesh.
class remote_surface {
 public:
  struct reaction {
    index_t node;       ///< global node id
    id_t grain;         ///< the grain (or water particle) whose contact it is
    std::int64_t order; ///< its place among that source's reactions
    double f[3];
  };

  void reset(index_t nodes, index_t elements) {
    if (x_.size() != static_cast<std::size_t>(nodes)) {
      x_.assign(static_cast<std::size_t>(nodes), vec3::Zero());
      v_.assign(static_cast<std::size_t>(nodes), vec3::Zero());
      m_.assign(static_cast<std::size_t>(nodes), 0.0);
    }
    elements_ = elements;
    faces_.clear();
    conn_.clear();
    holder_nodes_.clear();
    holder_start_.assign(1, 0);
    holders_.clear();
    reactions_.clear();
    ++generation_;
  }
  /// One face: its element (global), local face (fem::hex_faces), nodes (global) in face order.
  void add_face(index_t element, int local, const std::array<index_t, 4>& n) {
    faces_.push_back({n, element});
    locals_.resize(faces_.size());
    locals_.back() = local;
  }
  void set_node(index_t g, const vec3& x, const vec3& v, real m) {
    x_[static_cast<std::size_t>(g)] = x;
    v_[static_cast<std::size_t>(g)] = v;
    m_[static_cast<std::size_t>(g)] = m;
  }
  /// The ranks holding node g (first call for g wins; every sender gives the same list).
  void set_holders(index_t g, const int* r, std::size_t n) {
    holder_nodes_.push_back(g);
    holders_.insert(holders_.end(), r, r + n);
    holder_start_.push_back(holders_.size());
  }
  /// Faces in the serial solver's surface order (by their sorted node ids), element
  /// connectivities made up of their faces, node holders indexed.
  void finish() {
    std::vector<std::size_t> order(faces_.size());
    std::vector<std::array<index_t, 4>> key(faces_.size());
    for (std::size_t f = 0; f < faces_.size(); ++f) {
      order[f] = f;
      key[f] = faces_[f].n;
      std::sort(key[f].begin(), key[f].end());
    }
    std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return key[a] < key[b]; });
    order.erase(std::unique(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return key[a] == key[b]; }), order.end());
    std::vector<fem::surface_face> faces;
    faces.reserve(order.size());
    conn_.clear();
    for (std::size_t f : order) {
      faces.push_back(faces_[f]);
      std::array<index_t, 8> c;
      c.fill(-1);
      for (int j = 0; j < 4; ++j) c[static_cast<std::size_t>(fem::hex_faces[locals_[f]][j])] = faces_[f].n[static_cast<std::size_t>(j)];
      conn_.emplace_back(faces_[f].element, c);
    }
    faces_ = std::move(faces);
    // an element with several faces here: one connectivity holding all of them
    std::stable_sort(conn_.begin(), conn_.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    std::size_t k = 0;
    for (std::size_t i = 0; i < conn_.size(); ++i) {
      if (k > 0 && conn_[k - 1].first == conn_[i].first) {
        for (int j = 0; j < 8; ++j)
          if (conn_[i].second[static_cast<std::size_t>(j)] >= 0) conn_[k - 1].second[static_cast<std::size_t>(j)] = conn_[i].second[static_cast<std::size_t>(j)];
      } else {
        conn_[k++] = conn_[i];
      }
    }
    conn_.resize(k);
    hold_order_.resize(holder_nodes_.size());
    for (std::size_t i = 0; i < hold_order_.size(); ++i) hold_order_[i] = i;
    std::stable_sort(hold_order_.begin(), hold_order_.end(), [&](std::size_t a, std::size_t b) { return holder_nodes_[a] < holder_nodes_[b]; });
  }
  /// The ranks holding node g (empty when unknown here).
  std::pair<const int*, std::size_t> holders(index_t g) const {
    const auto it = std::lower_bound(hold_order_.begin(), hold_order_.end(), g, [&](std::size_t a, index_t v) { return holder_nodes_[a] < v; });
    if (it == hold_order_.end() || holder_nodes_[*it] != g) return {nullptr, 0};
    return {holders_.data() + holder_start_[*it], holder_start_[*it + 1] - holder_start_[*it]};
  }
  const std::vector<reaction>& reactions() const noexcept { return reactions_; }
  std::size_t face_count() const noexcept { return faces_.size(); }

  // ---- what coupling::DemFemContact and FemSurfaceIndex read of a body
  const std::vector<fem::surface_face>& surface_faces() const noexcept { return faces_; }
  std::uint64_t surface_generation() const noexcept { return generation_; }
  index_t element_count() const noexcept { return elements_; }
  const std::vector<real>& nodal_masses() const noexcept { return m_; }
  std::array<index_t, 8> conn(index_t e) const {
    const auto it = std::lower_bound(conn_.begin(), conn_.end(), e, [](const auto& c, index_t v) { return c.first < v; });
    return it->second;
  }
  const std::vector<vec3>& positions() const noexcept { return x_; }
  vec3 velocity_at_time_m_s(index_t i) const { return v_[static_cast<std::size_t>(i)]; }
  /// The reactions that follow are those of grain (or water particle) id.
  void begin_grain(id_t id) noexcept {
    grain_ = id;
    order_ = 0;
  }
  void add_coupling_force(index_t i, const vec3& f) { reactions_.push_back({i, grain_, order_++, {f[0], f[1], f[2]}}); }
  void set_coupling_energy_scale_J(real) noexcept {}

 private:
  std::vector<vec3> x_, v_;
  std::vector<real> m_;
  index_t elements_ = 0;
  std::vector<fem::surface_face> faces_;
  std::vector<int> locals_;
  std::vector<std::pair<index_t, std::array<index_t, 8>>> conn_;
  std::vector<index_t> holder_nodes_;
  std::vector<std::size_t> holder_start_{0}, hold_order_;
  std::vector<int> holders_;
  std::vector<reaction> reactions_;
  std::uint64_t generation_ = 0;
  id_t grain_ = 0;
  std::int64_t order_ = 0;
};

/// Each live exterior face of an element the rank owns, with its nodes' positions, velocities at
/// t^n, masses and holders, to every rank whose box it meets (boxes: 7 doubles a rank, lo, hi and
/// 1 when the box holds anything), packed into send (one buffer a rank).
template <class FemD>
void pack_surface_faces(FemD& fem, const std::vector<double>& boxes, std::vector<std::vector<unsigned char>>& send) {
  auto& s = fem.solver();
  const auto& x = s.positions();
  const int size = static_cast<int>(boxes.size() / 7);
  for (const auto& f : s.surface_faces()) {
    if (!fem.owns_element(f.element)) continue;
    vec3 lo = x[f.n[0]], hi = lo;
    for (int j = 1; j < 4; ++j) lo = lo.cwiseMin(x[f.n[j]]), hi = hi.cwiseMax(x[f.n[j]]);
    int local = -1;
    const auto& c = s.conn(f.element);
    for (int k = 0; k < 6 && local < 0; ++k) {
      bool same = true;
      for (int j = 0; j < 4; ++j) same = same && c[static_cast<std::size_t>(fem::hex_faces[k][j])] == f.n[static_cast<std::size_t>(j)];
      if (same) local = k;
    }
    for (int q = 0; q < size; ++q) {
      const double* b = &boxes[static_cast<std::size_t>(7 * q)];
      if (b[6] == 0) continue;
      bool meets = true;
      for (int a = 0; a < 3; ++a) meets = meets && hi[a] >= b[a] && lo[a] <= b[3 + a];
      if (!meets) continue;
      auto& out = send[static_cast<std::size_t>(q)];
      put(out, fem.global_element(f.element));
      put(out, static_cast<std::int32_t>(local));
      for (int j = 0; j < 4; ++j) {
        const index_t i = f.n[static_cast<std::size_t>(j)];
        put(out, fem.global_node(i));
        put(out, x[i]);
        put(out, s.velocity_at_time_m_s(i));
        put(out, s.nodal_masses()[i]);
        const auto h = fem.node_holders(i);
        put(out, static_cast<std::int32_t>(h.size()));
        for (int r : h) put(out, static_cast<std::int32_t>(r));
      }
    }
  }
}
/// The faces pack_surface_faces sent this rank (got, with the exchange's counts and displacements
/// in bytes) as surf, reset first; returns how many came from other ranks.
template <class FemD>
long long unpack_surface_faces(FemD& fem, remote_surface& surf, const std::vector<unsigned char>& got, const std::vector<int>& counts,
                               const std::vector<int>& displs, int rank) {
  surf.reset(fem.global_node_count(), fem.global_element_count());
  long long remote = 0;
  std::vector<int> h;
  for (std::size_t p = 0; p < counts.size(); ++p) {
    const unsigned char* at = got.data() + displs[p];
    const unsigned char* end = at + counts[p];
    while (at < end) {
      const auto e = take<index_t>(at);
      const auto local = take<std::int32_t>(at);
      std::array<index_t, 4> n;
      for (int j = 0; j < 4; ++j) {
        n[static_cast<std::size_t>(j)] = take<index_t>(at);
        const auto xx = take<vec3>(at);
        const auto vv = take<vec3>(at);
        const auto mm = take<real>(at);
        const auto nh = take<std::int32_t>(at);
        h.resize(static_cast<std::size_t>(nh));
        for (auto& r : h) r = take<std::int32_t>(at);
        surf.set_node(n[static_cast<std::size_t>(j)], xx, vv, mm);
        surf.set_holders(n[static_cast<std::size_t>(j)], h.data(), h.size());
      }
      if (local < 0) throw mpi_error("awj: FEM surface face of element " + std::to_string(e) + " not found on its element");
      surf.add_face(e, local, n);
      if (static_cast<int>(p) != rank) ++remote;
    }
  }
  surf.finish();
  return remote;
}
/// surf's reactions to every rank holding their node, added there with add_coupling_force in
/// the order (node, source id, order within the source): the order of a one-rank run that adds
/// them source by source in id order. Returns how many went to other ranks. Collective.
template <class FemD>
long long route_reactions(MPI_Comm comm, FemD& fem, const remote_surface& surf) {
  using reaction = remote_surface::reaction;
  int rank = 0, size = 1;
  MPI_Comm_rank(comm, &rank);
  MPI_Comm_size(comm, &size);
  long long remote = 0;
  std::vector<std::vector<unsigned char>> send(static_cast<std::size_t>(size));
  for (const auto& rc : surf.reactions()) {
    const auto [r, n] = surf.holders(rc.node);
    for (std::size_t k = 0; k < n; ++k) {
      put(send[static_cast<std::size_t>(r[k])], rc);
      if (r[k] != rank) ++remote;
    }
  }
  std::vector<int> counts, displs;
  const std::vector<unsigned char> back = exchange_bytes(comm, send, counts, displs);
  std::vector<reaction> in(back.size() / sizeof(reaction));
  if (!in.empty()) std::memcpy(static_cast<void*>(in.data()), back.data(), back.size());
  std::sort(in.begin(), in.end(), [](const reaction& a, const reaction& b) { return std::tie(a.node, a.grain, a.order) < std::tie(b.node, b.grain, b.order); });
  auto& s = fem.solver();
  for (const reaction& rc : in) s.add_coupling_force(fem.local_node(rc.node), vec3(rc.f[0], rc.f[1], rc.f[2]));
  return remote;
}

}  // namespace detail

template <class Law, class DemD, class FemD>
class DemFemContactDecomposition {
 public:
  using contact_type = coupling::DemFemContact<Law>;
  using contact_entry = typename contact_type::contact_entry;
  using grain_load = typename contact_type::grain_load;

  /// grains and body: decompositions over the same communicator, set up alike on every rank (the
  /// grains distributed); contact: the same on every rank.
  DemFemContactDecomposition(MPI_Comm comm, DemD& grains, FemD& body, contact_type contact)
      : comm_(comm), dem_(grains), fem_(body), c_(std::move(contact)) {
    MPI_Comm_rank(comm_, &rank_);
    MPI_Comm_size(comm_, &size_);
  }
  DemFemContactDecomposition(const DemFemContactDecomposition&) = delete;
  DemFemContactDecomposition& operator=(const DemFemContactDecomposition&) = delete;

  contact_type& contact() noexcept { return c_; }
  DemD& grains() noexcept { return dem_; }
  FemD& body() noexcept { return fem_; }
  real time_s() const noexcept { return time_; }
  std::int64_t steps() const noexcept { return steps_; }

  /// The global stable step: the minimum of the grains', the body's and the contact's bounds
  /// (as awj::Simulation::stable_dt over the same three). Collective.
  real stable_dt() {
    real dt = std::numeric_limits<real>::infinity();
    dt = std::min<real>(dt, dem_.stable_dt());
    dt = std::min<real>(dt, fem_.stable_dt_s());
    return std::min<real>(dt, contact_bound());
  }

  /// One step of the global stable step; returns it. Collective.
  real step() { return step(stable_dt()); }
  /// One step of dt_s (the same on every rank): the contact of t^n, then the grains and the body.
  /// Collective.
  real step(real dt_s) {
    if (!(std::isfinite(dt_s) && dt_s > 0)) throw instability_error(steps_, time_, "DEM-FEM contact across ranks", "step", dt_s, "finite and > 0");
    if (dem_.layer_builds() != layers_seen_) follow_grains();
    std::string failure;
    // the box of the owned grains, grown by their largest radius (empty: lo > hi)
    double box[7] = {0, 0, 0, 0, 0, 0, 0};
    {
      const auto& g = dem_.solver().grains();
      const auto x = g.template span<awj::field::position<3>>();
      const auto r = g.template span<awj::field::radius>();
      const auto own = dem_.owned();
      vec3 lo = vec3::Constant(std::numeric_limits<real>::infinity()), hi = -lo;
      for (std::size_t i = 0; i < x.size(); ++i)
        if (own[i]) {
          lo = lo.cwiseMin(x[i] - vec3::Constant(r[i]));
          hi = hi.cwiseMax(x[i] + vec3::Constant(r[i]));
        }
      for (int a = 0; a < 3; ++a) box[a] = lo[a], box[3 + a] = hi[a];
      box[6] = lo[0] <= hi[0] ? 1 : 0;
    }
    std::vector<double> boxes(static_cast<std::size_t>(7 * size_));
    detail::check(MPI_Allgather(box, 7, MPI_DOUBLE, boxes.data(), 7, MPI_DOUBLE, comm_), "MPI_Allgather");
    // the owned live faces to the ranks whose box they meet
    std::vector<std::vector<unsigned char>> send(static_cast<std::size_t>(size_));
    try {
      detail::pack_surface_faces(fem_, boxes, send);
    } catch (const std::exception& e) {
      failure = failure_of(e);
    }
    std::vector<int> counts, displs;
    const std::vector<unsigned char> got = detail::exchange_bytes(comm_, send, counts, displs);
    if (failure.empty()) {
      try {
        remote_faces_ += detail::unpack_surface_faces(fem_, surf_, got, counts, displs, rank_);
        c_.evaluate_step(dem_.solver(), surf_, dt_s, time_, steps_, dem_.owned().data());
      } catch (const std::exception& e) {
        failure = failure_of(e);
      }
    }
    detail::raise_everywhere(comm_, failure);
    // the reactions to every rank holding their node, summed there in the serial order
    remote_reactions_ += detail::route_reactions(comm_, fem_, surf_);
    dem_.step(dt_s);
    fem_.step(dt_s);
    time_ += dt_s;
    ++steps_;
    return dt_s;
  }

  /// The impacts evaluated on this rank since the last call (its grains' at the time), appended.
  void take_impacts(std::vector<dem::wall_impact>& out) { c_.take_impacts(out); }
  /// Every rank's impacts since the last take, on root in the serial order (time, then grain
  /// id); elsewhere empty. Collective.
  std::vector<dem::wall_impact> gather_impacts(int root = 0) {
    std::vector<dem::wall_impact> mine;
    c_.take_impacts(mine);
    const int nb = static_cast<int>(mine.size() * sizeof(dem::wall_impact));
    std::vector<int> counts(static_cast<std::size_t>(size_)), displs(static_cast<std::size_t>(size_));
    detail::check(MPI_Gather(&nb, 1, MPI_INT, counts.data(), 1, MPI_INT, root, comm_), "MPI_Gather");
    int total = 0;
    if (rank_ == root)
      for (int r = 0; r < size_; ++r) displs[static_cast<std::size_t>(r)] = total, total += counts[static_cast<std::size_t>(r)];
    std::vector<dem::wall_impact> all(static_cast<std::size_t>(total) / sizeof(dem::wall_impact));
    detail::check(MPI_Gatherv(mine.data(), nb, MPI_BYTE, all.data(), counts.data(), displs.data(), MPI_BYTE, root, comm_), "MPI_Gatherv");
    std::sort(all.begin(), all.end(), [](const dem::wall_impact& a, const dem::wall_impact& b) {
      return a.time_s != b.time_s ? a.time_s < b.time_s : a.grain_id < b.grain_id;
    });
    return all;
  }
  /// Contacts counted at the last evaluation over all ranks. Collective.
  long long contacts() {
    long long n = static_cast<long long>(c_.contacts()), g = 0;
    detail::check(MPI_Allreduce(&n, &g, 1, MPI_LONG_LONG, MPI_SUM, comm_), "MPI_Allreduce");
    return g;
  }
  /// The total linear momentum of the owned grains and the owned nodes (kg m/s), with the sum of
  /// their |m v| (the scale of its round-off). Collective.
  std::pair<vec3, real> momentum_kg_m_s() {
    double v[4] = {0, 0, 0, 0}, g[4];
    const auto& gr = dem_.solver().grains();
    const auto gv = gr.template span<awj::field::velocity<3>>();
    const auto gm = gr.template span<awj::field::mass>();
    const auto own = dem_.owned();
    for (std::size_t i = 0; i < gv.size(); ++i)
      if (own[i]) add(v, gm[i] * gv[i]);
    const auto& s = fem_.solver();
    for (index_t i = 0; i < s.node_count(); ++i)
      if (fem_.owns_node(i)) add(v, s.nodal_masses()[i] * s.velocities()[i]);
    detail::check(MPI_Allreduce(v, g, 4, MPI_DOUBLE, MPI_SUM, comm_), "MPI_Allreduce");
    return {vec3(g[0], g[1], g[2]), g[3]};
  }
  /// Faces this rank received from other ranks and reactions it sent to other ranks, so far.
  long long remote_faces() const noexcept { return remote_faces_; }
  long long remote_reactions() const noexcept { return remote_reactions_; }

 private:
  static void add(double* v, const vec3& p) {
    v[0] += p[0], v[1] += p[1], v[2] += p[2];
    v[3] += p.cwiseAbs().sum();
  }
  std::string failure_of(const std::exception& e) const {
    std::string w = e.what();
    if (w.rfind("awj: ", 0) == 0) w.erase(0, 5);
    return "awj: rank " + std::to_string(rank_) + ": " + w;
  }

  /// The contact's bound as DemFemContact::stable_dt gives it for the whole scene: the smallest
  /// grain (the lowest id among the smallest) against the lightest node of the live surface.
  real contact_bound() {
    const auto& g = dem_.solver().grains();
    const auto r = g.template span<awj::field::radius>();
    const auto m = g.template span<awj::field::mass>();
    const auto ids = g.template span<awj::field::id>();
    const auto own = dem_.owned();
    struct smallest {
      double r, id, m;
    } mine{std::numeric_limits<double>::infinity(), 0, 0};
    for (std::size_t i = 0; i < r.size(); ++i)
      if (own[i] && (r[i] < mine.r || (r[i] == mine.r && static_cast<double>(ids[i]) < mine.id))) mine = {r[i], static_cast<double>(ids[i]), m[i]};
    const std::vector<smallest> all = detail::allgather_records(comm_, std::vector<smallest>{mine});
    smallest k = all.front();
    for (const smallest& s : all)
      if (s.r < k.r || (s.r == k.r && s.id < k.id)) k = s;
    auto& s = fem_.solver();
    double mn = std::numeric_limits<double>::infinity(), gmn = mn;
    for (const auto& f : s.surface_faces())
      if (fem_.owns_element(f.element))
        for (index_t i : f.n) mn = std::min(mn, s.nodal_masses()[i]);
    detail::check(MPI_Allreduce(&mn, &gmn, 1, MPI_DOUBLE, MPI_MIN, comm_), "MPI_Allreduce");
    if (!(k.r < std::numeric_limits<double>::infinity()) || !(gmn < std::numeric_limits<double>::infinity()))
      return std::numeric_limits<real>::infinity();
    const real mred = k.m * gmn / (k.m + gmn);
    return c_.options().dt_fraction * c_.law().contact_time_s(k.r, mred, dem_.solver().options().max_impact_speed_m_s);
  }

  /// After a DEM layer build: each rank keeps the contact memory of the grains it owns after it.
  void follow_grains() {
    layers_seen_ = dem_.layer_builds();
    if (size_ == 1) return;
    std::vector<contact_entry> e = detail::allgather_records(comm_, c_.contact_entries());
    std::vector<grain_load> t = detail::allgather_records(comm_, c_.touching());
    const auto ids = dem_.solver().ids();
    const auto own = dem_.owned();
    auto mine = [&](id_t id) {
      const auto it = std::lower_bound(ids.begin(), ids.end(), id);
      return it != ids.end() && *it == id && own[static_cast<std::size_t>(it - ids.begin())];
    };
    std::erase_if(e, [&](const contact_entry& c) { return !mine(c.grain); });
    std::erase_if(t, [&](const grain_load& l) { return !mine(l.grain); });
    c_.set_contact_memory(std::move(e), std::move(t));
  }

  MPI_Comm comm_;
  DemD& dem_;
  FemD& fem_;
  contact_type c_;
  int rank_ = 0, size_ = 1;
  detail::remote_surface surf_;
  real time_ = 0;
  std::int64_t steps_ = 0;
  long long layers_seen_ = 0, remote_faces_ = 0, remote_reactions_ = 0;
};

}  // namespace awj::mpi
