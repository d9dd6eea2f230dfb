// awj/mpi/sph_dem.hpp: two-way SPH-DEM drag across MPI ranks (coupling::SphDemDrag between an
// awj::mpi::SphDecomposition and an awj::mpi::DemDecomposition). Needs MPI and Zoltan (the
// in-tree target awj_zoltan); not part of <awj/awj.hpp>.
//
//   awj::mpi::SphDecomposition water(comm, sph_solver);  water.distribute();
//   awj::mpi::DemDecomposition grains(comm, dem_solver); grains.distribute();
//   awj::mpi::SphDemDragDecomposition c(comm, water, grains, coupling::SphDemDrag<Law>{});
//   for (...) c.step();                              // the global stable step, as awj::Simulation's
//
// Each phase keeps its own partition. A step: every rank sends the box of its owned grains grown
// by the kernel support to all (MPI_Allgather, 7 doubles a rank); each rank sends every rank whose
// box holds some of its owned water particles those particles (id, position, velocity, density,
// pressure, mass; one all-to-all); the receiving rank indexes them (neighbour::CellList, cells of
// the support) and evaluates the drag for its owned grains only (SphDemDrag::evaluate with the
// DEM's owned mask): every water particle within the support of an owned grain is there, so each
// grain's drag is a sum over the one-rank run's partners, evaluated once, by the grain's owner. The
// grain's force is its external force; the water's reaction, accumulated per received particle
// on the grain's rank, goes back to the particle's owner (one all-to-all), which adds the ranks'
// shares in rank order to the particle's external acceleration (zeroed first, as the one-rank
// coupling does); the SPH decomposition sends the ghosts theirs. Then the water steps and the
// grains.
// Equal to the one-rank run to round-off: a grain's sums run over the same partners in another
// order (the index of the received particles), and a particle's reaction is the same terms
// grouped by rank; the SPH decomposition is itself equal to round-off (mpi/sph.hpp).
// Failures in the drag on any rank are raised on every rank as awj::mpi_error "awj: rank R: ...".
#pragma once
#include <mpi.h>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <exception>
#include <limits>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "../coupling/sph_dem_drag.hpp"
#include "../neighbour/cell_list.hpp"
#include "../sph/boundary.hpp"
#include "exchange.hpp"

namespace awj::mpi {

namespace detail {
/// The water particles near a rank's grains, as the SPH-DEM couplings (coupling::SphDemDrag,
/// coupling::SphDemPenalty) read an SPH solver: the received particles' states, indexed by a cell
/// list of the support; the kernel and the constants (eos(), options()) are the rank's solver's.
template <class Solver>
class remote_water {
 public:
  struct particle {
    id_t id;
    double x[3], v[3], rho, p, m;
  };
  explicit remote_water(const Solver& s) : s_(&s) {}

  void assign(const std::vector<particle>& in) {
    const std::size_t n = in.size();
    x_.resize(n), v_.resize(n), rho_.resize(n), p_.resize(n), m_.resize(n), acc_.resize(n);
    kind_.assign(n, static_cast<std::uint8_t>(sph::kind::fluid));
    for (std::size_t j = 0; j < n; ++j) {
      x_[j] = vec3(in[j].x[0], in[j].x[1], in[j].x[2]);
      v_[j] = vec3(in[j].v[0], in[j].v[1], in[j].v[2]);
      rho_[j] = in[j].rho, p_[j] = in[j].p, m_[j] = in[j].m;
    }
    if (n) search_.build(std::span<const vec3>(x_), s_->support_radius_m());
  }
  std::size_t size() const noexcept { return x_.size(); }

  // ---- what the couplings read of an SPH solver
  void update_search() noexcept {}
  std::span<const vec3> positions() const noexcept { return x_; }
  std::span<const vec3> velocities() const noexcept { return v_; }
  std::span<const real> densities() const noexcept { return rho_; }
  std::span<const real> pressures() const noexcept { return p_; }
  std::span<const real> masses() const noexcept { return m_; }
  std::span<const std::uint8_t> kinds() const noexcept { return kind_; }
  std::span<vec3> external_acceleration() noexcept { return acc_; }
  std::span<const vec3> external_acceleration() const noexcept { return acc_; }
  decltype(auto) kernel() const noexcept { return s_->kernel(); }
  decltype(auto) eos() const noexcept { return s_->eos(); }
  decltype(auto) options() const noexcept { return s_->options(); }
  real smoothing_length_m() const noexcept { return s_->smoothing_length_m(); }
  real support_radius_m() const noexcept { return s_->support_radius_m(); }
  /// The index of the received particles; an empty index answers no query.
  struct empty_or_cells {
    const remote_water* w;
    template <class F>
    void for_each_neighbour_of_point(const vec3& q, real r, F&& f) const {
      if (w->x_.empty()) return;
      w->search_.for_each_neighbour_of_point(q, r, std::forward<F>(f));
    }
  };
  empty_or_cells search() const noexcept { return {this}; }

 private:
  const Solver* s_;
  std::vector<vec3> x_, v_, acc_;
  std::vector<real> rho_, p_, m_;
  std::vector<std::uint8_t> kind_;
  neighbour::CellList<3> search_;
};

/// Every rank's box of its owned grains, each grain grown by grow(i) [m] (MPI_Allgather, 7
/// doubles a rank: lo, hi, 1 when the rank owns a grain). Collective.
template <class DemD, class Grow>
std::vector<double> owned_grain_boxes(MPI_Comm comm, DemD& dem, Grow&& grow) {
  int size = 1;
  MPI_Comm_size(comm, &size);
  double box[7] = {0, 0, 0, 0, 0, 0, 0};
  const auto x = std::as_const(dem.solver().grains()).template span<awj::field::position<3>>();
  const auto own = dem.owned();
  vec3 lo = vec3::Constant(std::numeric_limits<real>::infinity()), hi = -lo;
  for (std::size_t i = 0; i < x.size(); ++i)
    if (own[i]) {
      const vec3 g = vec3::Constant(grow(i));
      lo = lo.cwiseMin(x[i] - g), hi = hi.cwiseMax(x[i] + g);
    }
  for (int a = 0; a < 3; ++a) box[a] = lo[a], box[3 + a] = hi[a];
  box[6] = lo[0] <= hi[0] ? 1 : 0;
  std::vector<double> boxes(static_cast<std::size_t>(7 * size));
  check(MPI_Allgather(box, 7, MPI_DOUBLE, boxes.data(), 7, MPI_DOUBLE, comm), "MPI_Allgather");
  return boxes;
}

/// The SPH-DEM couplings' exchange of water: gather() sends each owned fluid particle to every
/// rank whose grain box holds it and indexes what arrives (near); after the coupling filled
/// near's external accelerations, return_reactions() sends each touched particle's share back to
/// its owner, which sets its external acceleration to the ranks' shares added in rank order
/// (zeroed first, as the one-rank couplings do). Collective, both.
template <class Solver>
class water_exchange {
 public:
  using particle = typename remote_water<Solver>::particle;
  explicit water_exchange(const Solver& s) : near(s) {}

  template <class SphD>
  void gather(MPI_Comm comm, SphD& sph, const std::vector<double>& boxes) {
    int rank = 0, size = 1;
    MPI_Comm_rank(comm, &rank);
    MPI_Comm_size(comm, &size);
    const auto& s = sph.solver();
    std::vector<std::vector<unsigned char>> send(static_cast<std::size_t>(size));
    const auto xs = s.positions();
    const auto vs = s.velocities();
    const auto rho = s.densities();
    const auto p = s.pressures();
    const auto m = s.masses();
    const auto kd = s.kinds();
    const auto ids = s.ids();
    const auto own = sph.owned();
    constexpr auto fluid = static_cast<std::uint8_t>(sph::kind::fluid);
    for (std::size_t j = 0; j < xs.size(); ++j) {
      if (!own[j] || kd[j] != fluid) continue;
      for (int q = 0; q < size; ++q) {
        const double* b = &boxes[static_cast<std::size_t>(7 * q)];
        if (b[6] == 0) continue;
        bool in = true;
        for (int a = 0; a < 3; ++a) in = in && xs[j][a] >= b[a] && xs[j][a] <= b[3 + a];
        if (!in) continue;
        const particle r{ids[j], {xs[j][0], xs[j][1], xs[j][2]}, {vs[j][0], vs[j][1], vs[j][2]}, rho[j], p[j], m[j]};
        append(send[static_cast<std::size_t>(q)], r);
        if (q != rank) ++remote_particles;
      }
    }
    const std::vector<unsigned char> got = exchange_bytes(comm, send, counts_, displs_);
    in_.resize(got.size() / sizeof(particle));
    if (!in_.empty()) std::memcpy(static_cast<void*>(in_.data()), got.data(), got.size());
  }
  /// Indexes the received particles (may throw: call inside the coupling's guarded section).
  void index() { near.assign(in_); }

  template <class SphD>
  void return_reactions(MPI_Comm comm, SphD& sph) {
    int rank = 0, size = 1;
    MPI_Comm_rank(comm, &rank);
    MPI_Comm_size(comm, &size);
    struct share {
      id_t id;
      double a[3];
    };
    std::vector<std::vector<unsigned char>> send(static_cast<std::size_t>(size));
    const auto acc = std::as_const(near).external_acceleration();
    for (int src = 0; src < size; ++src) {
      const std::size_t k0 = static_cast<std::size_t>(displs_[static_cast<std::size_t>(src)]) / sizeof(particle);
      const std::size_t k1 = k0 + static_cast<std::size_t>(counts_[static_cast<std::size_t>(src)]) / sizeof(particle);
      for (std::size_t k = k0; k < k1; ++k)
        if (acc[k] != vec3::Zero()) {
          append(send[static_cast<std::size_t>(src)], share{in_[k].id, {acc[k][0], acc[k][1], acc[k][2]}});
          if (src != rank) ++remote_reactions;
        }
    }
    std::vector<int> counts, displs;
    const std::vector<unsigned char> back = exchange_bytes(comm, send, counts, displs);
    auto& s = sph.solver();
    const auto ids = s.ids();
    const auto own = sph.owned();
    auto a = s.external_acceleration();
    for (auto& v : a) v.setZero();
    // the ranks' shares in rank order (the exchange's order) onto the owned particles
    order_.clear();
    for (std::size_t j = 0; j < ids.size(); ++j)
      if (own[j]) order_.emplace_back(ids[j], j);
    std::sort(order_.begin(), order_.end());
    for (std::size_t at = 0; at + sizeof(share) <= back.size(); at += sizeof(share)) {
      share sh;
      std::memcpy(static_cast<void*>(&sh), back.data() + at, sizeof(share));
      const auto it = std::lower_bound(order_.begin(), order_.end(), std::pair<id_t, std::size_t>(sh.id, 0));
      a[it->second] += vec3(sh.a[0], sh.a[1], sh.a[2]);
    }
  }

  remote_water<Solver> near;
  long long remote_particles = 0;  ///< particles sent to other ranks' grains so far
  long long remote_reactions = 0;  ///< reactions sent back to other ranks so far

 private:
  template <class T>
  static void append(std::vector<unsigned char>& b, const T& v) {
    const std::size_t at = b.size();
    b.resize(at + sizeof(T));
    std::memcpy(b.data() + at, static_cast<const void*>(&v), sizeof(T));
  }
  std::vector<particle> in_;
  std::vector<int> counts_, displs_;
  std::vector<std::pair<id_t, std::size_t>> order_;
};

/// "awj: rank R: <what>" of an exception on this rank.
inline std::string rank_failure(int rank, const std::exception& e) {
  std::string w = e.what();
  if (w.rfind("awj: ", 0) == 0) w.erase(0, 5);
  return "awj: rank " + std::to_string(rank) + ": " + w;
}

/// The water-grain exchange of one step after water_exchange::gather: the gathered water indexed,
/// the coupling evaluated on it against the owned grains (a failure on any rank raised on every
/// rank), the water's reactions returned to the particles' owners. Collective.
template <class Exchange, class Coupling, class SphD, class DemD>
void evaluate_and_return(MPI_Comm comm, int rank, Exchange& x, Coupling& c, SphD& sph, DemD& dem) {
  std::string failure;
  try {
    x.index();
    c.evaluate(x.near, dem.solver(), dem.owned().data());
  } catch (const std::exception& e) {
    failure = rank_failure(rank, e);
  }
  raise_everywhere(comm, failure);
  x.return_reactions(comm, sph);
}
}  // namespace detail

template <class Drag, class SphD, class DemD>
class SphDemDragDecomposition {
 public:
  using coupling_type = coupling::SphDemDrag<Drag>;
  using water_solver = typename SphD::solver_type;

  SphDemDragDecomposition(MPI_Comm comm, SphD& water, DemD& grains, coupling_type drag)
      : comm_(comm), sph_(water), dem_(grains), c_(std::move(drag)), x_(water.solver()) {
    MPI_Comm_rank(comm_, &rank_);
    MPI_Comm_size(comm_, &size_);
  }
  SphDemDragDecomposition(const SphDemDragDecomposition&) = delete;
  SphDemDragDecomposition& operator=(const SphDemDragDecomposition&) = delete;

  coupling_type& coupling() noexcept { return c_; }
  real time_s() const noexcept { return time_; }
  std::int64_t steps() const noexcept { return steps_; }

  /// The global stable step: the water's and the grains' (the drag sets none, as in awj::Simulation).
  real stable_dt() { return std::min<real>(sph_.stable_dt(), dem_.stable_dt()); }
  real step() { return step(stable_dt()); }
  /// One step of dt_s: the drag of t^n, then the water and the grains. Collective.
  real step(real dt_s) {
    const real support = sph_.solver().support_radius_m();
    x_.gather(comm_, sph_, detail::owned_grain_boxes(comm_, dem_, [&](std::size_t) { return support; }));
    detail::evaluate_and_return(comm_, rank_, x_, c_, sph_, dem_);
    sph_.step(dt_s);
    dem_.step(dt_s);
    time_ += dt_s;
    ++steps_;
    return dt_s;
  }

  /// The total momentum of the owned water and the owned grains (kg m/s) with the sum of their
  /// |m v| (its round-off scale). Collective.
  std::pair<vec3, real> momentum_kg_m_s() {
    double v[4] = {0, 0, 0, 0}, g[4];
    auto add = [&](const vec3& q) {
      v[0] += q[0], v[1] += q[1], v[2] += q[2];
      v[3] += q.cwiseAbs().sum();
    };
    const auto& s = sph_.solver();
    const auto own = sph_.owned();
    for (std::size_t j = 0; j < s.size(); ++j)
      if (own[j] && s.kinds()[j] == static_cast<std::uint8_t>(sph::kind::fluid)) add(s.masses()[j] * s.velocities()[j]);
    const auto& gr = dem_.solver().grains();
    const auto gv = gr.template span<awj::field::velocity<3>>();
    const auto gm = gr.template span<awj::field::mass>();
    const auto gown = dem_.owned();
    for (std::size_t i = 0; i < gv.size(); ++i)
      if (gown[i]) add(gm[i] * gv[i]);
    detail::check(MPI_Allreduce(v, g, 4, MPI_DOUBLE, MPI_SUM, comm_), "MPI_Allreduce");
    return {vec3(g[0], g[1], g[2]), g[3]};
  }
  /// Water particles this rank sent to other ranks' grains so far.
  long long remote_particles() const noexcept { return x_.remote_particles; }

 private:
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
