// awj/mpi/exchange.hpp: what the decompositions (mpi/dem.hpp, mpi/sph.hpp, mpi/fem.hpp) share: a
// particle's row of a SoA store as bytes and the rows copied between stores, a failure on one
// rank raised on every rank, the checkpoint's pieces and manifest (save_checkpoint,
// load_manifest, open_piece), one all-to-all exchange of byte buffers (migration and ghosts at a
// layer build), the point-to-point refresh of the ghosts along the layer's lists, the owned
// states gathered in id order and the ranks' measured imbalance. Needs MPI; not part of
// <awj/awj.hpp>.
#pragma once
#include <mpi.h>

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <exception>
#include <filesystem>
#include <fstream>
#include <limits>
#include <memory>
#include <span>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "../core/soa.hpp"
#include "../core/types.hpp"
#include "../io/atomic_file.hpp"
#include "../io/checkpoint.hpp"
#include "runs.hpp"

namespace awj::mpi {

namespace detail {
/// One particle's (grain's) fields as bytes, over every field of a SoA store (each field is stored byte for
/// byte: io::bitwise_v).
template <class Store>
struct grain_rows;
template <class... Tags>
struct grain_rows<SoA<Tags...>> {
  static_assert((io::bitwise_v<typename Tags::type> && ...), "awj: every particle field must be stored byte for byte");
  static constexpr std::size_t bytes = (sizeof(typename Tags::type) + ...);
  static void pack(const SoA<Tags...>& s, std::size_t i, unsigned char* out) {
    std::size_t at = 0;
    ((std::memcpy(out + at, static_cast<const void*>(&s.template span<Tags>()[i]), sizeof(typename Tags::type)),
      at += sizeof(typename Tags::type)),
     ...);
  }
  static void unpack(SoA<Tags...>& s, std::size_t i, const unsigned char* in) {
    std::size_t at = 0;
    ((std::memcpy(static_cast<void*>(&s.template span<Tags>()[i]), in + at, sizeof(typename Tags::type)), at += sizeof(typename Tags::type)),
     ...);
  }
};

/// Every rank learns the first failing rank's message and throws it as mpi_error (failure empty:
/// this rank did not fail). Collective.
inline void raise_everywhere(MPI_Comm comm, const std::string& failure) {
  int rank = 0, size = 1;
  MPI_Comm_rank(comm, &rank);
  MPI_Comm_size(comm, &size);
  int failed = failure.empty() ? 0 : 1, any = 0;
  check(MPI_Allreduce(&failed, &any, 1, MPI_INT, MPI_MAX, comm), "MPI_Allreduce");
  if (!any) return;
  int who = failed ? rank : size, first = size;
  check(MPI_Allreduce(&who, &first, 1, MPI_INT, MPI_MIN, comm), "MPI_Allreduce");
  int len = rank == first ? static_cast<int>(failure.size()) : 0;
  check(MPI_Bcast(&len, 1, MPI_INT, first, comm), "MPI_Bcast");
  std::string msg(static_cast<std::size_t>(len), ' ');
  if (rank == first) msg = failure;
  check(MPI_Bcast(msg.data(), len, MPI_CHAR, first, comm), "MPI_Bcast");
  throw mpi_error(msg);
}

/// The file of rank r's checkpoint piece (DEM, SPH and FEM decompositions alike).
inline std::string checkpoint_piece_name(int r) { return "piece-" + std::to_string(r) + ".awjckpt"; }

/// A checkpoint's manifest, written whole: `magic`, the piece count, then each piece's file and
/// row count.
inline void write_checkpoint_manifest(const std::filesystem::path& file, const char* magic, const std::vector<long long>& counts) {
  std::ostringstream m;
  m << magic << "\npieces " << counts.size() << "\n";
  for (std::size_t r = 0; r < counts.size(); ++r) m << checkpoint_piece_name(static_cast<int>(r)) << " " << counts[r] << "\n";
  io::write_file_atomic(file, m.str());
}

/// Reads a manifest back: each piece's file and row count. A file that is missing, is not a
/// manifest with this `magic` (`what` names it in the error: "a DEM checkpoint manifest") or lacks
/// a piece throws io_error naming the file.
inline std::vector<std::pair<std::string, long long>> read_checkpoint_manifest(const std::filesystem::path& file, const char* magic,
                                                                               const std::string& what) {
  std::ifstream f(file);
  if (!f) throw io_error(file.string(), "cannot open the checkpoint manifest");
  std::string line, word;
  long long n = -1;
  std::getline(f, line);
  if (line != magic || !(f >> word >> n) || word != "pieces" || n < 1 || n > (1 << 24)) throw io_error(file.string(), "not " + what);
  std::vector<std::pair<std::string, long long>> pieces;
  for (long long k = 0; k < n; ++k) {
    std::string name;
    long long c = -1;
    if (!(f >> name >> c) || name != checkpoint_piece_name(static_cast<int>(k)) || c < 0)
      throw io_error(file.string(), "piece " + std::to_string(k) + " missing from the manifest");
    pieces.emplace_back(name, c);
  }
  return pieces;
}

/// A rank's failure message for an exception about `file`: "awj: rank R: <file>: <what>" (the file
/// named once, the exception's own "awj: " prefix dropped).
inline std::string failure_at(int rank, const std::filesystem::path& file, const std::exception& e) {
  std::string what = e.what();
  const std::string f = file.string();
  if (what.rfind("awj: ", 0) == 0) what.erase(0, 5);
  return "awj: rank " + std::to_string(rank) + ": " + (what.find(f) != std::string::npos ? what : f + ": " + what);
}

/// The end of a checkpoint's save, collective: every rank's failure writing its piece (empty: none)
/// raised on every rank, then rank 0 writes the manifest of the ranks' row counts, its failure
/// raised on every rank too.
inline void finish_checkpoint(MPI_Comm comm, const std::filesystem::path& dir, const char* magic, long long count, std::string failure) {
  int rank = 0, size = 1;
  MPI_Comm_rank(comm, &rank);
  MPI_Comm_size(comm, &size);
  raise_everywhere(comm, failure);
  std::vector<long long> counts(static_cast<std::size_t>(size));
  check(MPI_Gather(&count, 1, MPI_LONG_LONG, counts.data(), 1, MPI_LONG_LONG, 0, comm), "MPI_Gather");
  if (rank == 0) {
    try {
      write_checkpoint_manifest(dir / "manifest.txt", magic, counts);
    } catch (const std::exception& e) {
      failure = failure_at(rank, dir / "manifest.txt", e);
    }
  }
  raise_everywhere(comm, failure);
}

/// send[q] to rank q, for every q; returns what arrived, from rank p at [displs[p], displs[p] + counts[p]).
inline std::vector<unsigned char> exchange_bytes(MPI_Comm comm, const std::vector<std::vector<unsigned char>>& send, std::vector<int>& counts,
                                                 std::vector<int>& displs) {
  const std::size_t size = send.size();
  std::vector<int> scounts(size), sdispls(size);
  std::vector<unsigned char> flat;
  for (std::size_t q = 0; q < size; ++q) {
    if (send[q].size() > static_cast<std::size_t>(std::numeric_limits<int>::max()) - flat.size())
      throw mpi_error("awj: a particle exchange exceeds 2^31 bytes");
    sdispls[q] = static_cast<int>(flat.size());
    scounts[q] = static_cast<int>(send[q].size());
    flat.insert(flat.end(), send[q].begin(), send[q].end());
  }
  counts.assign(size, 0);
  displs.assign(size, 0);
  check(MPI_Alltoall(scounts.data(), 1, MPI_INT, counts.data(), 1, MPI_INT, comm), "MPI_Alltoall");
  long long total = 0;
  for (std::size_t p = 0; p < size; ++p) {
    displs[p] = static_cast<int>(total);
    total += counts[p];
    if (total > std::numeric_limits<int>::max()) throw mpi_error("awj: a particle exchange exceeds 2^31 bytes");
  }
  std::vector<unsigned char> got(static_cast<std::size_t>(total));
  check(MPI_Alltoallv(flat.data(), scounts.data(), sdispls.data(), MPI_BYTE, got.data(), counts.data(), displs.data(), MPI_BYTE, comm),
        "MPI_Alltoallv");
  return got;
}

/// The save of a decomposition's checkpoint, collective: rank 0 makes `dir` (a failure raised on
/// every rank), then `write(piece)` writes this rank's piece and returns its row count, then the
/// pieces' failures are raised on every rank and rank 0 writes the manifest (finish_checkpoint).
template <class Write>
void save_checkpoint(MPI_Comm comm, const std::filesystem::path& dir, const char* magic, Write&& write) {
  int rank = 0;
  MPI_Comm_rank(comm, &rank);
  std::string failure;
  const std::filesystem::path piece = dir / checkpoint_piece_name(rank);
  try {
    if (rank == 0) std::filesystem::create_directories(dir);
  } catch (const std::exception& e) {
    failure = failure_at(rank, dir, e);
  }
  raise_everywhere(comm, failure);
  long long count = 0;
  try {
    count = write(piece);
  } catch (const std::exception& e) {
    failure = failure_at(rank, piece, e);
  }
  finish_checkpoint(comm, dir, magic, count, failure);
}

/// The end of a piece: the rank and the rank count (load_piece checks them), then the file.
inline void write_piece(io::checkpoint_writer& w, MPI_Comm comm, const std::filesystem::path& piece) {
  int rank = 0, size = 1;
  MPI_Comm_rank(comm, &rank);
  MPI_Comm_size(comm, &size);
  w.value<std::int32_t>("mpi.rank", rank);
  w.value<std::int32_t>("mpi.ranks", size);
  w.save(piece);
}

/// The manifest of the checkpoint in `dir` on every rank (`what` names it in the error); a
/// failure on any rank is raised on every rank. Collective.
inline std::vector<std::pair<std::string, long long>> load_manifest(MPI_Comm comm, const std::filesystem::path& dir, const char* magic,
                                                                    const std::string& what) {
  int rank = 0;
  MPI_Comm_rank(comm, &rank);
  std::string failure;
  const std::filesystem::path mpath = dir / "manifest.txt";
  std::vector<std::pair<std::string, long long>> pieces;
  try {
    pieces = read_checkpoint_manifest(mpath, magic, what);
  } catch (const std::exception& e) {
    failure = failure_at(rank, mpath, e);
  }
  raise_everywhere(comm, failure);
  return pieces;
}

/// Piece k of a manifest's pieces in `dir`, opened (at: its path, for the caller's errors); a
/// piece whose rank or rank count differ from the manifest's throws io_error naming it.
inline std::unique_ptr<io::checkpoint_reader> open_piece(const std::filesystem::path& dir, const std::vector<std::pair<std::string, long long>>& pieces,
                                                         int k, std::filesystem::path& at) {
  at = dir / pieces[static_cast<std::size_t>(k)].first;
  auto r = std::make_unique<io::checkpoint_reader>(at);
  if (r->template value<std::int32_t>("mpi.ranks") != static_cast<std::int32_t>(pieces.size()) || r->template value<std::int32_t>("mpi.rank") != k)
    throw io_error(at.string(), "piece of another checkpoint (its rank or rank count differ from the manifest)");
  return r;
}

/// Reads this rank's pieces of a checkpoint (rank, rank + size, ...): each piece's rows of
/// `section` appended to `mine` (their count checked against the manifest's; `rows` names them in
/// the error) and extra(reader) for its other sections. Returns the reader of the first of them,
/// or of piece rank mod n when the rank has none: the solver's state, the same in every piece.
/// `at`: the file being read (for the caller's errors), that reader's at the end.
template <class Store, class Extra>
std::unique_ptr<io::checkpoint_reader> read_pieces(MPI_Comm comm, const std::filesystem::path& dir,
                                                   const std::vector<std::pair<std::string, long long>>& pieces, const std::string& section,
                                                   const std::string& rows, Store& mine, std::filesystem::path& at, Extra&& extra);

/// Appends the rows of `from` whose flag in `keep` is set (all of them when keep is empty) to `to`,
/// field by field, byte for byte.
template <class Store>
void append_rows(Store& to, const Store& from, std::span<const char> keep = {}) {
  std::vector<unsigned char> row(grain_rows<Store>::bytes);
  for (std::size_t i = 0; i < from.size(); ++i)
    if (keep.empty() || keep[i]) {
      const std::size_t k = to.push_back();
      grain_rows<Store>::pack(from, i, row.data());
      grain_rows<Store>::unpack(to, k, row.data());
    }
}

template <class Store, class Extra>
std::unique_ptr<io::checkpoint_reader> read_pieces(MPI_Comm comm, const std::filesystem::path& dir,
                                                   const std::vector<std::pair<std::string, long long>>& pieces, const std::string& section,
                                                   const std::string& rows, Store& mine, std::filesystem::path& at, Extra&& extra) {
  int rank = 0, size = 1;
  MPI_Comm_rank(comm, &rank);
  MPI_Comm_size(comm, &size);
  const int n = static_cast<int>(pieces.size());
  std::unique_ptr<io::checkpoint_reader> state;
  std::filesystem::path state_at;
  for (int k = rank; k < n; k += size) {
    auto r = open_piece(dir, pieces, k, at);
    Store g;
    r->soa(section, g);
    if (static_cast<long long>(g.size()) != pieces[static_cast<std::size_t>(k)].second)
      throw io_error(at.string(), rows + " count differs from the manifest");
    extra(*r);
    append_rows(mine, g);
    if (!state) state = std::move(r), state_at = at;
  }
  if (!state) state = open_piece(dir, pieces, rank % n, at), state_at = at;
  at = state_at;
  return state;
}

/// Every rank's `mine` on `root`, in id order (elsewhere empty); State is trivially copyable with
/// an `id`. Collective.
template <class State>
std::vector<State> gather_by_id(MPI_Comm comm, const std::vector<State>& mine, int root) {
  int rank = 0, size = 1;
  MPI_Comm_rank(comm, &rank);
  MPI_Comm_size(comm, &size);
  const int nb = static_cast<int>(mine.size() * sizeof(State));
  std::vector<int> counts(static_cast<std::size_t>(size)), displs(static_cast<std::size_t>(size));
  check(MPI_Gather(&nb, 1, MPI_INT, counts.data(), 1, MPI_INT, root, comm), "MPI_Gather");
  int total = 0;
  if (rank == root)
    for (int r = 0; r < size; ++r) displs[static_cast<std::size_t>(r)] = total, total += counts[static_cast<std::size_t>(r)];
  std::vector<State> all(static_cast<std::size_t>(total) / sizeof(State));
  check(MPI_Gatherv(mine.data(), nb, MPI_BYTE, all.data(), counts.data(), displs.data(), MPI_BYTE, root, comm), "MPI_Gatherv");
  std::sort(all.begin(), all.end(), [](const State& a, const State& b) { return a.id < b.id; });
  return all;
}

/// The heaviest rank's weight over the mean (1 when there is no weight); `w` this rank's weights.
/// Collective.
inline real measured_imbalance(MPI_Comm comm, const std::vector<real>& w) {
  int size = 1;
  MPI_Comm_size(comm, &size);
  double local = 0, sum = 0, mx = 0;
  for (real v : w) local += v;
  check(MPI_Allreduce(&local, &sum, 1, MPI_DOUBLE, MPI_SUM, comm), "MPI_Allreduce");
  check(MPI_Allreduce(&local, &mx, 1, MPI_DOUBLE, MPI_MAX, comm), "MPI_Allreduce");
  return sum > 0 ? mx / (sum / size) : 1.0;
}

/// Point-to-point refresh of the ghost copies along a layer build's lists: to rank q the rows
/// send_idx[q] (pack(i, out): `per` doubles of local row i), from rank p into the rows
/// recv_idx[p] (unpack(i, in)). The buffers are kept between calls (no allocation once sized).
class ghost_refresh {
 public:
  template <class Pack, class Unpack>
  void operator()(MPI_Comm comm, const std::vector<std::vector<index_t>>& send_idx, const std::vector<std::vector<index_t>>& recv_idx, int per,
                  Pack&& pack, Unpack&& unpack, int tag) {
    const std::size_t size = send_idx.size(), w = static_cast<std::size_t>(per);
    sbuf_.resize(size);
    rbuf_.resize(size);
    reqs_.clear();
    for (std::size_t p = 0; p < size; ++p) {
      const auto& ri = recv_idx[p];
      if (ri.empty()) continue;
      auto& b = rbuf_[p];
      b.resize(w * ri.size());
      reqs_.emplace_back();
      check(MPI_Irecv(b.data(), static_cast<int>(b.size()), MPI_DOUBLE, static_cast<int>(p), tag, comm, &reqs_.back()), "MPI_Irecv");
    }
    for (std::size_t q = 0; q < size; ++q) {
      const auto& si = send_idx[q];
      if (si.empty()) continue;
      auto& b = sbuf_[q];
      b.resize(w * si.size());
      for (std::size_t k = 0; k < si.size(); ++k) pack(static_cast<std::size_t>(si[k]), b.data() + w * k);
      reqs_.emplace_back();
      check(MPI_Isend(b.data(), static_cast<int>(b.size()), MPI_DOUBLE, static_cast<int>(q), tag, comm, &reqs_.back()), "MPI_Isend");
    }
    check(MPI_Waitall(static_cast<int>(reqs_.size()), reqs_.data(), MPI_STATUSES_IGNORE), "MPI_Waitall");
    for (std::size_t p = 0; p < size; ++p) {
      const auto& ri = recv_idx[p];
      const auto& b = rbuf_[p];
      for (std::size_t k = 0; k < ri.size(); ++k) unpack(static_cast<std::size_t>(ri[k]), b.data() + w * k);
    }
  }

 private:
  std::vector<std::vector<double>> sbuf_, rbuf_;
  std::vector<MPI_Request> reqs_;
};

/// The row order that sorts `g` by id.
template <class Store>
std::vector<index_t> id_order(const Store& g) {
  const auto ids = g.template span<awj::field::id>();
  std::vector<index_t> order(ids.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = static_cast<index_t>(i);
  std::sort(order.begin(), order.end(), [&](index_t a, index_t b) { return ids[static_cast<std::size_t>(a)] < ids[static_cast<std::size_t>(b)]; });
  return order;
}
/// Sorts the rows of `g` by id.
template <class Store>
void sort_by_id(Store& g) {
  const std::vector<index_t> order = id_order(g);
  g.permute(std::span<const index_t>(order));
}
}  // namespace detail

}  // namespace awj::mpi
