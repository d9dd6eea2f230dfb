// mpi: the DEM solver across ranks (awj::mpi::DemDecomposition) on 1, 2 and 3 ranks, against the
// one-rank solver as the independent reference (dem::Solver stepped alone on rank 0):
// - a bed of 832 grains (radii 0.45-0.5 mm, random velocities up to 0.5 m/s per component about
//   a stream of 0.8 m/s along x, gravity, periodic along x and y, a floor with friction)
//   colliding, sliding and settling for 400 steps: every grain's position, velocity and spin are
//   the serial run's bit for bit, and so are its wall impacts, each reported once by its owner. Bit for bit is the claim, not a tolerance: each grain sums
//   its pairs in id order on every rank (dem/lists.hpp), so no round-off differs;
// - grains changed ranks (migrations counted after the first distribution) and the layer was
//   built again (on 2 and 3 ranks);
// - a gas of 512 grains in a fully periodic box (no gravity, no walls) for 300 steps: the total
//   momentum, summed over the ranks, stays at its initial value to round-off (bound below);
// - a checkpoint written by size - 1 ranks (1 when size is 1) at step 200, restarted on all the
//   ranks (2 -> 3 in the 3-rank test, 1 -> 2 in the 2-rank test) and re-partitioned at every
//   layer build (rebalance threshold 1): the 200 steps after the restart give the uninterrupted
//   serial run's states and wall impacts bit for bit;
// - a corrupt piece (one byte flipped), a missing piece and a manifest naming too few grains are
//   reported on every rank as awj::mpi_error naming the rank and the file;
// - a solver without a skin, a rebalance threshold below 1 and a solver that has stepped before
//   distribute() are refused by name.
#include <awj/dem.hpp>
#include <awj/mpi/dem.hpp>

#include "check.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

#include <unistd.h>

using namespace awj;
using namespace awj_mpi_test;
using Decomposition = mpi::DemDecomposition<dem::HertzMindlin>;
using Solver = dem::Solver<dem::HertzMindlin>;

namespace {


const dem::elastic_material garnet_soft{1e7, 0.3};
constexpr double spacing = 1.05e-3;

// the bed: 16 x 8 x 6.5 lattice sites, periodic along x and y, a floor at z = 0 (longest along x:
// RCB cuts across x, so ghosts touch the floor too)
dem::solver_options bed_options() {
  dem::solver_options o;
  o.gravity_m_s2 = vec3(0, 0, -9.81);
  o.max_impact_speed_m_s = 2.0;
  o.skin_m = 5e-5;
  o.box = {vec3::Zero(), vec3(16 * spacing, 8 * spacing, 0), {true, true, false}};
  return o;
}
Solver bed_solver() {
  Solver s(dem::HertzMindlin(garnet_soft, garnet_soft, 0.5, 0.5), dem::HertzMindlin(garnet_soft, garnet_soft, 0.5, 0.5), {}, bed_options());
  s.add_wall(dem::PlaneWall(vec3::Zero(), vec3(0, 0, 1)));
  return s;
}
void fill_bed(Solver& s) {
  lcg u{2718281828};
  for (int k = 0; k < 6; ++k)
    for (int j = 0; j < 8; ++j)
      for (int i = 0; i < 16; ++i) {
        const vec3 x = spacing * vec3(i + 0.5, j + 0.5, k + 0.6);
        const vec3 v(0.8 + u() - 0.5, u() - 0.5, u() - 0.5);  // streaming along x across the cuts
        s.add_grain(x, v, 0.45e-3 + 0.05e-3 * u(), 4000);
      }
  for (int j = 0; j < 8; ++j)  // half a layer more: 832 grains
    for (int i = 0; i < 8; ++i) s.add_grain(spacing * vec3(2 * i + 0.5, j + 0.5, 6.6), vec3::Zero(), 0.475e-3, 4000);
}

// the gas: 8 x 8 x 8 sites, fully periodic, no gravity, no walls
Solver gas_solver() {
  dem::solver_options o;
  o.max_impact_speed_m_s = 2.0;
  o.skin_m = 5e-5;
  o.box = {vec3::Zero(), vec3::Constant(8 * spacing), {true, true, true}};
  return Solver(dem::HertzMindlin(garnet_soft, garnet_soft, 0.5, 0.5), dem::HertzMindlin(garnet_soft, garnet_soft, 0.5, 0.5), {}, o);
}
void fill_gas(Solver& s) {
  lcg u{31415926};
  for (int k = 0; k < 8; ++k)
    for (int j = 0; j < 8; ++j)
      for (int i = 0; i < 8; ++i)
        s.add_grain(spacing * vec3(i + 0.5, j + 0.5, k + 0.5), vec3(u() - 0.5, u() - 0.5, u() - 0.5), 0.45e-3 + 0.05e-3 * u(), 4000);
}


// rank 0: the distributed states against the serial solver's, grain by grain
void compare(const std::vector<Decomposition::grain_state>& got, Solver& serial, const std::string& what) {
  const auto ids = serial.ids();
  expect(got.size() == serial.size(), what + ": every grain is owned by exactly one rank (" + std::to_string(got.size()) + " of " +
                                          std::to_string(serial.size()) + ")");
  if (got.size() != serial.size()) return;
  std::size_t differ = 0;
  double worst = 0;
  const auto x = serial.positions(), v = serial.velocities(), w = serial.angular_velocities();
  for (std::size_t i = 0; i < got.size(); ++i) {
    if (got[i].id != ids[i] || !same_bits(got[i].x, x[i]) || !same_bits(got[i].v, v[i]) || !same_bits(got[i].w, w[i])) ++differ;
    worst = std::max(worst, (got[i].x - x[i]).norm());
  }
  char text[64];
  std::snprintf(text, sizeof text, "%.3e", worst);
  expect(differ == 0, what + ": " + std::to_string(differ) + " grains differ from the serial run (largest position difference " + text + " m)");
}

// every rank's wall impacts on rank 0, by grain and time
std::vector<dem::wall_impact> gather_impacts(MPI_Comm comm, Decomposition& d) {
  std::vector<dem::wall_impact> mine;
  d.take_impacts(mine);
  int rank = 0, size = 1;
  MPI_Comm_rank(comm, &rank);
  MPI_Comm_size(comm, &size);
  const int nb = static_cast<int>(mine.size() * sizeof(dem::wall_impact));
  std::vector<int> counts(static_cast<std::size_t>(size)), displs(static_cast<std::size_t>(size));
  MPI_Gather(&nb, 1, MPI_INT, counts.data(), 1, MPI_INT, 0, comm);
  int total = 0;
  for (int r = 0; rank == 0 && r < size; ++r) displs[static_cast<std::size_t>(r)] = total, total += counts[static_cast<std::size_t>(r)];
  std::vector<dem::wall_impact> all(static_cast<std::size_t>(total) / sizeof(dem::wall_impact));
  MPI_Gatherv(mine.data(), nb, MPI_BYTE, all.data(), counts.data(), displs.data(), MPI_BYTE, 0, comm);
  return all;
}
void by_grain_and_time(std::vector<dem::wall_impact>& v) {
  std::sort(v.begin(), v.end(), [](const dem::wall_impact& a, const dem::wall_impact& b) {
    return a.grain_id < b.grain_id || (a.grain_id == b.grain_id && a.time_s < b.time_s);
  });
}
// rank 0: the same impacts, field by field to the bit (each once: none lost, none twice)
void compare_impacts(std::vector<dem::wall_impact> got, std::vector<dem::wall_impact> want, const std::string& what) {
  by_grain_and_time(got);
  by_grain_and_time(want);
  expect(got.size() == want.size() && !want.empty(),
         what + ": " + std::to_string(got.size()) + " wall impacts against the serial run's " + std::to_string(want.size()));
  if (got.size() != want.size()) return;
  auto bits = [](double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; };
  std::size_t differ = 0;
  for (std::size_t i = 0; i < got.size(); ++i) {
    const auto &a = got[i], &b = want[i];
    if (a.grain_id != b.grain_id || !bits(a.time_s, b.time_s) || a.face != b.face || a.region != b.region || !same_bits(a.position_m, b.position_m) ||
        !bits(a.normal_speed_m_s, b.normal_speed_m_s) || !bits(a.tangential_speed_m_s, b.tangential_speed_m_s) || !bits(a.angle_rad, b.angle_rad) ||
        !bits(a.grain_mass_kg, b.grain_mass_kg) || !bits(a.grain_diameter_m, b.grain_diameter_m))
      ++differ;
  }
  expect(differ == 0, what + ": " + std::to_string(differ) + " wall impacts differ from the serial run's");
}

std::vector<char> read_all(const std::filesystem::path& p) {
  std::ifstream f(p, std::ios::binary);
  return std::vector<char>((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
}
void write_all(const std::filesystem::path& p, const std::vector<char>& b) {
  std::ofstream f(p, std::ios::binary | std::ios::trunc);
  f.write(b.data(), static_cast<std::streamsize>(b.size()));
}

// every rank must get mpi_error naming a rank and `file`
void expect_refused(MPI_Comm comm, const std::filesystem::path& dir, const std::string& file, const std::string& what) {
  Solver s = bed_solver();
  Decomposition d(comm, s);
  std::string msg;
  try {
    d.load(dir);
  } catch (const mpi_error& e) {
    msg = e.what();
  }
  expect(!msg.empty(), what + ": not refused");
  expect(msg.find(file) != std::string::npos && msg.find("rank ") != std::string::npos,
         what + ": the message names the rank and " + file + ": '" + msg + "'");
  expect(s.size() == 0 && s.steps() == 0, what + ": nothing was loaded");
  if (rank_of_world == 0) std::printf("%s: %s\n", what.c_str(), msg.c_str());
}
}  // namespace

int main(int argc, char** argv) {
  mpi::environment env(argc, argv);
  const MPI_Comm world = env.comm();
  const int rank = env.rank(), size = env.size();
  rank_of_world = rank;
  constexpr int steps = 400, restart_at = 200;

  // ---- bad input ----
  {
    dem::solver_options o = bed_options();
    o.skin_m = 0;
    Solver s(dem::HertzMindlin(garnet_soft, garnet_soft, 0.5, 0.5), dem::HertzMindlin(garnet_soft, garnet_soft, 0.5, 0.5), {}, o);
    std::string msg;
    try {
      Decomposition d(world, s);
    } catch (const invalid_argument& e) {
      msg = e.what();
    }
    expect(msg.find("skin_m") != std::string::npos, "a solver without a skin is refused by name: '" + msg + "'");
    Solver t = bed_solver();
    msg.clear();
    try {
      Decomposition d(world, t, {.rebalance_threshold = 0.5});
    } catch (const invalid_argument& e) {
      msg = e.what();
    }
    expect(msg.find("rebalance_threshold") != std::string::npos, "a rebalance threshold below 1 is refused by name: '" + msg + "'");
  }

  // ---- the serial reference (rank 0) and the step ----
  Solver serial = bed_solver();
  fill_bed(serial);
  const double dt = 0.5 * serial.stable_dt();
  std::vector<dem::wall_impact> serial_impacts;
  {
    // a solver that has stepped is refused (its forces and histories go across ranks through a
    // checkpoint)
    Solver s = bed_solver();
    if (rank == 0) {
      fill_bed(s);
      s.step(dt);
    }
    Decomposition d(world, s);
    std::string msg;
    try {
      d.distribute();
    } catch (const invalid_argument& e) {
      msg = e.what();
    }
    expect(msg.find("distribute") != std::string::npos, "distributing a solver that has stepped is refused by name: '" + msg + "'");
  }

  // ---- the bed across all ranks, uninterrupted ----
  {
    Solver s = bed_solver();
    if (rank == 0) fill_bed(s);
    Decomposition d(world, s);
    d.distribute();
    expect(d.stable_dt() == serial.stable_dt(), "the global stable step is the serial one");
    const long long after_distribution = d.migrations();
    for (int k = 0; k < steps; ++k) d.step(dt);
    long long moved = d.migrations() - after_distribution, all_moved = 0, builds = d.layer_builds();
    MPI_Allreduce(&moved, &all_moved, 1, MPI_LONG_LONG, MPI_SUM, world);
    if (size > 1) {
      expect(all_moved > 0, "grains changed ranks during the run");
      expect(builds > 2, "the layer was built again during the run (" + std::to_string(builds) + " builds)");
    }
    const auto got = d.gather(0);
    const auto impacts = gather_impacts(world, d);
    if (rank == 0) {
      for (int k = 0; k < steps; ++k) serial.step(dt);
      serial.take_impacts(serial_impacts);
      compare(got, serial, "bed on " + std::to_string(size) + " ranks after " + std::to_string(steps) + " steps");
      compare_impacts(impacts, serial_impacts, "bed on " + std::to_string(size) + " ranks");
      std::printf("bed: %zu wall impacts\n", serial_impacts.size());
      std::printf("bed: %d ranks, %lld migrations, %lld layer builds on rank 0, %lld partitions\n", size, all_moved, builds, d.partitions());
    }
  }

  // ---- momentum of the periodic gas, summed over the ranks ----
  {
    Solver s = gas_solver();
    if (rank == 0) fill_gas(s);
    Decomposition d(world, s);
    d.distribute();
    const double gdt = 0.5 * d.stable_dt();
    auto momentum = [&](double& scale) {
      // over the owned grains, then over the ranks (MPI_SUM of three doubles)
      double p[4] = {0, 0, 0, 0}, g[4];
      const auto m = s.masses();
      const auto v = s.velocities();
      for (std::size_t i = 0; i < s.size(); ++i)
        if (d.owned()[i]) {
          for (int a = 0; a < 3; ++a) p[a] += m[i] * v[i][a];
          p[3] += m[i] * v[i].norm();
        }
      MPI_Allreduce(p, g, 4, MPI_DOUBLE, MPI_SUM, world);
      scale = g[3];
      return vec3(g[0], g[1], g[2]);
    };
    double scale0 = 0, scale1 = 0;
    const vec3 p0 = momentum(scale0);
    constexpr int gas_steps = 300;
    for (int k = 0; k < gas_steps; ++k) d.step(gdt);
    const vec3 p1 = momentum(scale1);
    // Bound: the pair forces are exactly opposite (+F on one grain, -F on the other), so the
    // total momentum changes only by round-off: per half kick each grain's velocity is rounded
    // once (relative u = 2^-53 of m|v|) and its force is a sum of at most 13 pair terms (the
    // lattice's 12 neighbours and one more; relative 13 u of the terms, whose size h|F|/m is
    // below |v| here: the Hertz force of a 0.7 m/s impact of two of these grains peaks at 0.02 N,
    // h F / m < 0.02 m/s against |v| ~ 0.3 m/s), plus the sums over grains and ranks
    // (513 terms, 513 u). Worst case per step: 2 (1 + 13) u sum m|v|; over 300 steps and the two
    // totals: 300 * 28 u * S + 2 * 513 u * S, S = sum m|v| (the momentum scale). The measured
    // drift is a random walk of the roundings, well below this worst case.
    const double u = std::numeric_limits<double>::epsilon() / 2;
    const double bound = (gas_steps * 28.0 + 2 * 513.0) * u * std::max(scale0, scale1);
    const double drift = (p1 - p0).cwiseAbs().maxCoeff();
    expect(drift <= bound, "gas: total momentum drift " + std::to_string(drift) + " kg m/s within the round-off bound " +
                               std::to_string(bound));
    expect(scale1 > 0.3 * scale0, "gas: the grains still move (sum m|v| " + std::to_string(scale1) + " of " + std::to_string(scale0) + ")");
    if (rank == 0) std::printf("gas: momentum drift %.3e kg m/s, bound %.3e, scale %.3e\n", drift, bound, scale0);
  }

  // ---- checkpoint on size - 1 ranks at step 200, restart on all of them ----
  // one directory per rank count and run (the 1-, 2- and 3-rank tests may run at once, and so may
  // two builds' suites): the rank count and rank 0's process id
  long long pid = rank == 0 ? static_cast<long long>(::getpid()) : 0;
  MPI_Bcast(&pid, 1, MPI_LONG_LONG, 0, MPI_COMM_WORLD);
  const std::string tag = std::to_string(size) + "_" + std::to_string(pid);
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / ("awj_mpi_dem_ckpt_" + tag);
  const int writers = std::max(1, size - 1);
  if (rank == 0) std::filesystem::remove_all(dir);
  MPI_Barrier(world);
  {
    MPI_Comm sub = MPI_COMM_NULL;
    MPI_Comm_split(world, rank < writers ? 0 : MPI_UNDEFINED, rank, &sub);
    if (sub != MPI_COMM_NULL) {
      Solver s = bed_solver();
      if (rank == 0) fill_bed(s);
      Decomposition d(sub, s);
      d.distribute();
      for (int k = 0; k < restart_at; ++k) d.step(dt);
      d.save(dir);
      MPI_Comm_free(&sub);
    }
  }
  MPI_Barrier(world);
  {
    // re-partitioned at every layer build (threshold 1: any measured imbalance): the boxes move
    // and the states stay the serial run's
    Solver s = bed_solver();
    Decomposition d(world, s, {.rebalance_threshold = 1.0});
    d.load(dir);
    expect(s.steps() == restart_at, "the restart resumes at step " + std::to_string(restart_at));
    for (int k = restart_at; k < steps; ++k) d.step(dt);
    if (size > 1) expect(d.partitions() > 2, "re-partitioned during the run (" + std::to_string(d.partitions()) + " partitions)");
    const auto got = d.gather(0);
    const auto impacts = gather_impacts(world, d);  // those before the checkpoint travel in its pieces
    if (rank == 0) {
      compare(got, serial, "restart written on " + std::to_string(writers) + " ranks and resumed on " + std::to_string(size));
      compare_impacts(impacts, serial_impacts, "restart written on " + std::to_string(writers) + " ranks and resumed on " + std::to_string(size));
    }
  }

  // ---- bad checkpoints: refused on every rank, naming the rank and the file ----
  const std::string last = "piece-" + std::to_string(writers - 1) + ".awjckpt";
  const std::filesystem::path bad = std::filesystem::temp_directory_path() / ("awj_mpi_dem_bad_" + tag);
  auto copy_good = [&] {
    if (rank == 0) {
      std::filesystem::remove_all(bad);
      std::filesystem::copy(dir, bad);
    }
    MPI_Barrier(world);
  };
  copy_good();
  if (rank == 0) {
    std::vector<char> b = read_all(bad / last);
    b[b.size() / 2] = static_cast<char>(b[b.size() / 2] ^ 0x10);
    write_all(bad / last, b);
  }
  MPI_Barrier(world);
  expect_refused(world, bad, last, "a piece with one byte flipped");
  copy_good();
  if (rank == 0) std::filesystem::remove(bad / last);
  MPI_Barrier(world);
  expect_refused(world, bad, last, "a missing piece");
  copy_good();
  if (rank == 0) {
    // the manifest naming one grain fewer in the last piece than it holds
    std::vector<char> m = read_all(bad / "manifest.txt");
    std::string t(m.begin(), m.end());
    const std::size_t at = t.find(last);
    const std::size_t num = at + last.size() + 1, end = t.find('\n', num);
    t.replace(num, end - num, std::to_string(std::stoll(t.substr(num, end - num)) - 1));
    write_all(bad / "manifest.txt", std::vector<char>(t.begin(), t.end()));
  }
  MPI_Barrier(world);
  expect_refused(world, bad, last, "a manifest that disagrees with a piece");
  copy_good();
  if (rank == 0) std::filesystem::remove(bad / "manifest.txt");
  MPI_Barrier(world);
  expect_refused(world, bad, "manifest.txt", "a missing manifest");

  MPI_Barrier(world);
  if (rank == 0) {
    std::filesystem::remove_all(dir);
    std::filesystem::remove_all(bad);
  }
  int all = 0;
  MPI_Allreduce(&failures, &all, 1, MPI_INT, MPI_SUM, world);
  if (rank == 0) std::printf(all ? "%d failures\n" : "all passed\n", all);
  return all ? 1 : 0;
}
