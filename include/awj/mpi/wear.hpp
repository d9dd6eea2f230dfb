// awj/mpi/wear.hpp: a wear map across MPI ranks: each face of the wall mesh owned by one rank, the
// impacts of every rank (a DemDecomposition's or a DemFemContactDecomposition's take_impacts)
// summed on the owner of their face in the one-rank run's order. Needs MPI and Zoltan (the in-tree
// target awj_zoltan); not part of <awj/awj.hpp>.
//
//   awj::mpi::WearMapDecomposition<wear::Finnie1960> wear(comm, nozzle_mesh, wear::Finnie1960(p_Pa));
//   std::vector<dem::wall_impact> mine;  grains.take_impacts(mine);
//   wear.add_all(mine);                      // collective: to the faces' owners, summed there
//   wear::WearMap<wear::Finnie1960> all = wear.gather(0);   // rank 0: every face, for save_vtp ...
//
// Ownership: Zoltan's RCB of the face centroids (one weight per face), made once at construction
// (the mesh is the same on every rank, like the rest of the scene); owner_of_face(f). A face's
// volume and impact count live on its owner's wear::WearMap (local()); the other ranks' copies of
// the face stay at zero. add_all: every rank validates its events (a face outside the mesh is
// refused before anything is sent; events with face -1, an analytic wall's, are counted as
// skipped where they were given), sends each to the owner of its face (one all-to-all), and each
// owner adds what it received, stably sorted by (time, grain id, face), with WearMap::add_all.
// The one-rank run adds a step's impacts per grain in id order (dem::Solver::collect_impacts) and
// the steps in time order, so each face's events are summed in the same order on its owner: its
// volume is the one-rank map's bit for bit, whatever the rank count, as long as the batches are
// the same steps' impacts (a face's sum order is the batches' order). A failure on any rank is
// raised on every rank as awj::mpi_error "awj: rank R: ...", and no map changes.
#pragma once
#include <mpi.h>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <string>
#include <type_traits>
#include <vector>

#include "../geometry/triangle_mesh.hpp"
#include "../io/checkpoint.hpp"
#include "../wear/wear_map.hpp"
#include "exchange.hpp"
#include "partition.hpp"

namespace awj::mpi {

/// An impact record the decomposed wear map routes: a wall impact event with the time and grain
/// that order it, stored byte for byte.
template <class E>
concept RoutedImpact = wear::WallImpactEvent<E> && io::bitwise_v<E> && requires(const E& e) {
  { e.time_s } -> std::convertible_to<real>;
  { e.grain_id } -> std::convertible_to<id_t>;
};

template <class Law>
class WearMapDecomposition {
 public:
  /// Collective: every rank gives the same mesh and law.
  WearMapDecomposition(MPI_Comm comm, geometry::TriangleMesh mesh, Law law, real imbalance_tolerance = 1.05)
      : comm_(comm), map_(std::move(mesh), std::move(law)) {
    MPI_Comm_rank(comm_, &rank_);
    MPI_Comm_size(comm_, &size_);
    const index_t F = map_.num_faces();
    owner_.assign(static_cast<std::size_t>(F), 0);
    RcbPartitioner rcb(comm_, imbalance_tolerance);
    std::vector<vec3> pts;
    std::vector<real> w;
    std::vector<std::uint64_t> ids;
    if (rank_ == 0)
      for (index_t f = 0; f < F; ++f) {
        pts.push_back(map_.mesh().centroid(f));
        w.push_back(1.0);
        ids.push_back(static_cast<std::uint64_t>(f));
      }
    std::vector<int> p = rcb.partition(pts, w, ids);
    if (rank_ == 0) owner_ = std::move(p);
    detail::check(MPI_Bcast(owner_.data(), static_cast<int>(F), MPI_INT, 0, comm_), "MPI_Bcast");
  }

  /// The rank owning face f.
  int owner_of_face(index_t f) const { return owner_.at(static_cast<std::size_t>(f)); }
  /// This rank's map: the volumes and impact counts of the faces it owns (zero elsewhere).
  const wear::WearMap<Law>& local() const noexcept { return map_; }
  /// Events this rank sent to another rank's faces so far.
  long long sent_elsewhere() const noexcept { return sent_; }

  /// Collective: every rank's events to the owners of their faces, added there in the one-rank
  /// order. Returns the volume this rank added (its owned faces' share of the batch).
  template <RoutedImpact E>
  real add_all(const std::vector<E>& events) {
    std::string failure;
    std::vector<std::vector<unsigned char>> send(static_cast<std::size_t>(size_));
    long long skipped = 0;
    try {
      for (const E& e : events) {
        const auto f = static_cast<index_t>(e.face);
        if (f == -1) {
          ++skipped;
          continue;
        }
        if (f < 0 || f >= map_.num_faces())
          throw invalid_argument("wear event face", f, "[0, " + std::to_string(map_.num_faces()) + ")");
        auto& b = send[static_cast<std::size_t>(owner_[static_cast<std::size_t>(f)])];
        const std::size_t at = b.size();
        b.resize(at + sizeof(E));
        std::memcpy(b.data() + at, static_cast<const void*>(&e), sizeof(E));
      }
    } catch (const std::exception& ex) {
      failure = message(ex);
    }
    detail::raise_everywhere(comm_, failure);
    for (int q = 0; q < size_; ++q)
      if (q != rank_) sent_ += static_cast<long long>(send[static_cast<std::size_t>(q)].size() / sizeof(E));
    std::vector<int> counts, displs;
    const std::vector<unsigned char> got = detail::exchange_bytes(comm_, send, counts, displs);
    std::vector<E> mine(got.size() / sizeof(E));
    if (!mine.empty()) std::memcpy(static_cast<void*>(mine.data()), got.data(), got.size());
    std::stable_sort(mine.begin(), mine.end(), [](const E& a, const E& b) {
      if (a.time_s != b.time_s) return a.time_s < b.time_s;
      if (a.grain_id != b.grain_id) return a.grain_id < b.grain_id;
      return static_cast<index_t>(a.face) < static_cast<index_t>(b.face);
    });
    real v = 0;
    try {
      v = map_.add_all(mine);  // validates every event before it changes the map
    } catch (const std::exception& ex) {
      failure = message(ex);
    }
    detail::raise_everywhere(comm_, failure);
    skipped_ += skipped;
    return v;
  }

  /// Collective: on root a wear map of the whole mesh, each face's volume and impact count its
  /// owner's (copied, not summed), the skipped events summed over the ranks; elsewhere a map with
  /// no wear.
  wear::WearMap<Law> gather(int root = 0) const {
    const index_t F = map_.num_faces();
    std::vector<double> vol(static_cast<std::size_t>(F), 0.0), gvol(rank_ == root ? static_cast<std::size_t>(F) : 0);
    std::vector<long long> cnt(static_cast<std::size_t>(F), 0), gcnt(rank_ == root ? static_cast<std::size_t>(F) : 0);
    for (index_t f = 0; f < F; ++f)
      if (owner_[static_cast<std::size_t>(f)] == rank_) vol[static_cast<std::size_t>(f)] = map_.volume_m3(f), cnt[static_cast<std::size_t>(f)] = map_.impacts(f);
    // one owner per face, every other rank adds 0: the sums are the owner's values exactly
    detail::check(MPI_Reduce(vol.data(), gvol.data(), static_cast<int>(F), MPI_DOUBLE, MPI_SUM, root, comm_), "MPI_Reduce");
    detail::check(MPI_Reduce(cnt.data(), gcnt.data(), static_cast<int>(F), MPI_LONG_LONG, MPI_SUM, root, comm_), "MPI_Reduce");
    long long sk = skipped_ + map_.skipped_events(), gsk = 0;
    detail::check(MPI_Reduce(&sk, &gsk, 1, MPI_LONG_LONG, MPI_SUM, root, comm_), "MPI_Reduce");
    wear::WearMap<Law> out(map_.mesh(), map_.law());
    if (rank_ != root) return out;
    io::checkpoint_writer w;
    w.value<std::int64_t>("wear.faces", static_cast<std::int64_t>(F));
    w.vector("wear.volume_m3", gvol);
    w.vector("wear.impacts", gcnt);
    w.value<long long>("wear.skipped", gsk);
    out.load(io::checkpoint_reader(w.serialise(), "the gathered wear map"), "wear");
    return out;
  }

  /// The total removed volume (m^3) and impact count over the ranks. Collective.
  real total_volume_m3() const {
    double v = 0, g = 0;
    for (index_t f = 0; f < map_.num_faces(); ++f)
      if (owner_[static_cast<std::size_t>(f)] == rank_) v += map_.volume_m3(f);
    detail::check(MPI_Allreduce(&v, &g, 1, MPI_DOUBLE, MPI_SUM, comm_), "MPI_Allreduce");
    return g;
  }
  long long total_impacts() const {
    long long n = map_.total_impacts(), g = 0;
    detail::check(MPI_Allreduce(&n, &g, 1, MPI_LONG_LONG, MPI_SUM, comm_), "MPI_Allreduce");
    return g;
  }

 private:
  std::string message(const std::exception& e) const {
    std::string w = e.what();
    if (w.rfind("awj: ", 0) == 0) w.erase(0, 5);
    return "awj: rank " + std::to_string(rank_) + ": " + w;
  }

  MPI_Comm comm_;
  int rank_ = 0, size_ = 1;
  wear::WearMap<Law> map_;
  std::vector<int> owner_;
  long long skipped_ = 0, sent_ = 0;
};

}  // namespace awj::mpi
