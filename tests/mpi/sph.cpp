// mpi: the SPH water solver across ranks (awj::mpi::SphDecomposition) on 1, 2 and 3 ranks,
// against the one-rank solver (sph::Solver stepped alone on rank 0) as the reference:
// - a free block of 24 x 8 x 8 water particles (Tait, rho0 1000 kg/m3, the artificial sound
//   speed 50 m/s, ten times the stream; Wendland C2, h = 1.15 dx, delta-SPH 0.1, alpha 0.02 as
//   bench/sph_step) streaming at 5 m/s along x across the cuts with random velocities of
//   0.5 m/s, 300 symplectic steps: on one rank every particle's position, velocity and density
//   are the serial run's bit for bit; on 2 and 3 ranks they agree to round-off: after the first
//   step within the worst-case rounding of a reordered pair sum (bound below), after 300 steps
//   within 4 times the difference between the serial run and the serial run with its store
//   reordered at other steps for the velocities and densities (the same kind of perturbation,
//   the flow's own amplification of round-off measured on the serial solver), within the
//   worst-case rounding of the drifts for the positions (a few units in the last place apart);
// - particles changed ranks, the layer was built again and the boxes re-cut (2 and 3 ranks);
// - every particle is owned by exactly one rank, the total mass is the serial run's exactly and
//   the total momentum stays at its initial value to a round-off bound (below);
// - the same block with the predictor-corrector integrator (its sync points), 100 steps, the same
//   checks of the states;
// - a dam break in a tank (walls, gravity) for 300 steps: the same checks of the states, with
//   the walls' states sent to the ranks that hold them as ghosts;
// - a checkpoint of the block written by size - 1 ranks (1 when size is 1) at step 150,
//   restarted on all the ranks (2 -> 3 in the 3-rank test, 1 -> 2 in the 2-rank test) and
//   re-partitioned at every layer build: at step 300 the uninterrupted serial run's states (bit
//   for bit on one rank, to the block's round-off bounds on more); a corrupt piece (one byte
//   flipped), a missing piece, a manifest naming too few particles and a missing manifest are
//   reported on every rank as awj::mpi_error naming the rank and the file, and nothing is loaded;
// - an instability (a corner particle thrown into a uniformly streaming block, a density band of
//   1 %) found on the rank that owns the corner is raised on every rank: instability_error there,
//   mpi_error naming the rank on the others;
// - a ghost skin outside (0, 1], a rebalance threshold below 1, a periodic axis, an outflow box
//   and a solver that has stepped before distribute() are refused by name.
#include <awj/mpi/sph.hpp>
#include <awj/sph.hpp>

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
using Solver = sph::Solver<3, sph::WendlandC2<3>, eos::Tait, sph::MolteniColagrossi2009>;
using Decomposition = mpi::SphDecomposition<3, sph::WendlandC2<3>, eos::Tait, sph::MolteniColagrossi2009>;

namespace {


constexpr double dx = 1e-4, c0 = 50, stream = 5;
constexpr int nx = 24, ny = 8, nz = 8;

sph::solver_options<3> block_options(int reorder_every = 25, sph::integrator I = sph::integrator::symplectic) {
  sph::solver_options<3> s;  // bench/sph_step's block: h = 1.15 dx, alpha 0.02, delta-SPH 0.1
  s.dx_m = dx;
  s.h_m = 1.15 * dx;
  s.alpha = 0.02;
  s.reorder_every = reorder_every;
  s.time_integrator = I;
  return s;
}
Solver block_solver(int reorder_every = 25, sph::integrator I = sph::integrator::symplectic) {
  return Solver({}, eos::Tait(1000, c0), sph::MolteniColagrossi2009(0.1), block_options(reorder_every, I));
}
// a free block of 24 x 8 x 8 particles streaming along x at 5 m/s with random velocities of
// 0.5 m/s per component (uniform in [-0.5, 0.5] m/s), no gravity, no walls
void fill_block(Solver& s) {
  s.add_fluid_box(vec3::Zero(), vec3(nx * dx, ny * dx, nz * dx));
  lcg u{1618033988};
  auto v = s.particles().span<awj::field::velocity<3>>();
  for (auto& vi : v) vi = vec3(stream + u() - 0.5, u() - 0.5, u() - 0.5);
}


struct difference {
  std::size_t differ = 0, missing = 0;
  double x = 0, v = 0, rho = 0;
};
difference compare(const std::vector<Decomposition::particle_state>& got, const Solver& serial) {
  difference d;
  const auto ids = serial.ids();
  std::vector<std::size_t> at(ids.size());
  for (std::size_t i = 0; i < ids.size(); ++i) at[static_cast<std::size_t>(ids[i])] = i;
  if (got.size() != serial.size()) d.missing = serial.size() > got.size() ? serial.size() - got.size() : got.size() - serial.size();
  const auto x = serial.positions(), v = serial.velocities();
  const auto rho = serial.densities();
  for (std::size_t k = 0; k < got.size(); ++k) {
    if (static_cast<std::size_t>(got[k].id) >= at.size()) { ++d.missing; continue; }
    const std::size_t i = at[static_cast<std::size_t>(got[k].id)];
    if (!same_bits(got[k].x, x[i]) || !same_bits(got[k].v, v[i]) || !same_bits(got[k].rho, rho[i])) ++d.differ;
    d.x = std::max(d.x, (got[k].x - x[i]).norm());
    d.v = std::max(d.v, (got[k].v - v[i]).norm());
    d.rho = std::max(d.rho, std::abs(got[k].rho - rho[i]));
  }
  return d;
}

// the serial run's state in the gathered form, in id order
std::vector<Decomposition::particle_state> states_of(const Solver& s) {
  std::vector<Decomposition::particle_state> o;
  const auto ids = s.ids();
  for (std::size_t i = 0; i < s.size(); ++i)
    o.push_back({ids[i], s.positions()[i], s.velocities()[i], s.densities()[i], s.pressures()[i], s.masses()[i], s.kinds()[i]});
  std::sort(o.begin(), o.end(), [](const auto& a, const auto& b) { return a.id < b.id; });
  return o;
}

// The worst case of one step's velocity difference between two summation orders: a particle's
// acceleration is a sum of at most k pair terms t_ij (the half lists' terms of i and the
// scattered ones), and the same terms summed in two orders differ by at most 2 gamma_k sum_j
// |t_ij| <= 2 k u k t_max (Higham 2002, Accuracy and Stability of Numerical Algorithms, eq. 4.4,
// gamma_k = k u / (1 - k u)). Each term is m_j (p_i/rho_i^2 + p_j/rho_j^2 + Pi_ij) W'(r) x_ij / r,
// so |t_ij| <= m_max (2 p_max / rho_min^2 + Pi_max) W'_max with |Pi_ij| <= alpha h (2 c_max)
// |v_ij| r / (r^2 + eta^2) / (2 rho_min) <= 5 alpha c_max v_rel / rho_min (eta = 0.1 h,
// r / (r^2 + eta^2) <= 1 / (2 eta)), v_rel <= 2 max |v - U| for the stream U. The step's two half
// kicks add dt times the difference.
double first_step_bound(const Solver& s, double dt) {
  const auto m = s.masses();
  const auto p = s.pressures();
  const auto rho = s.densities();
  const auto v = s.velocities();
  double mmax = 0, pmax = 0, rmin = 1e300, vrel = 0;
  for (std::size_t i = 0; i < s.size(); ++i) {
    mmax = std::max(mmax, m[i]);
    pmax = std::max(pmax, std::abs(p[i]));
    rmin = std::min(rmin, rho[i]);
    vrel = std::max(vrel, 2 * (v[i] - vec3(stream, 0, 0)).norm());
  }
  // c_max from the EOS at the densest particle (Tait: c grows with rho)
  double rmax = 0;
  for (double r : rho) rmax = std::max(rmax, r);
  const double cmax = s.eos().sound_speed_m_s(rmax);
  const double h = s.smoothing_length_m();
  double dwmax = 0;
  for (int k = 1; k < 4000; ++k) dwmax = std::max(dwmax, std::abs(s.kernel().dW(k * s.support_radius_m() / 4000, h)));
  dwmax *= 1.01;  // the sampled maximum of a smooth W', from below: 1 % more
  const double tmax = mmax * (2 * pmax / (rmin * rmin) + 5 * s.options().alpha * cmax * vrel / rmin) * dwmax;
  // k: the most pairs of one particle in the serial run's lists
  const auto& pl = s.pair_lists();
  std::vector<int> count(s.size(), 0);
  for (std::size_t i = 0; i + 1 < pl.offsets.size(); ++i)
    for (auto k = pl.offsets[i]; k < pl.offsets[i + 1]; ++k) ++count[i], ++count[static_cast<std::size_t>(pl.indices[static_cast<std::size_t>(k)])];
  const double kmax = *std::max_element(count.begin(), count.end());
  const double u = std::numeric_limits<double>::epsilon() / 2;
  return dt * 2 * kmax * u * kmax * tmax;
}

struct momentum_total {
  vec3 p;
  double scale, mass;
  std::size_t count;
};
// sum m v, sum m |v|, sum m over the owned particles of every rank (MPI_SUM)
momentum_total totals(MPI_Comm comm, const Solver& s, const Decomposition& d) {
  double a[6] = {0, 0, 0, 0, 0, 0}, g[6];
  const auto m = s.masses();
  const auto v = s.velocities();
  for (std::size_t i = 0; i < s.size(); ++i)
    if (d.owned()[i]) {
      for (int k = 0; k < 3; ++k) a[k] += m[i] * v[i][k];
      a[3] += m[i] * v[i].norm();
      a[4] += m[i];
      a[5] += 1;
    }
  MPI_Allreduce(a, g, 6, MPI_DOUBLE, MPI_SUM, comm);
  return {vec3(g[0], g[1], g[2]), g[3], g[4], static_cast<std::size_t>(g[5])};
}

// one run of the block across the ranks against the serial run (rank 0); returns on every rank
void run_block(MPI_Comm world, sph::integrator I, int steps, const std::string& name) {
  int rank = 0, size = 1;
  MPI_Comm_rank(world, &rank);
  MPI_Comm_size(world, &size);
  Solver serial = block_solver(25, I);
  fill_block(serial);
  const double dt = 0.5 * serial.stable_dt();
  Solver other = block_solver(7, I);  // the same run with the store reordered at other steps
  fill_block(other);

  Solver s = block_solver(25, I);
  if (rank == 0) fill_block(s);
  Decomposition d(world, s);
  d.distribute();
  expect(d.stable_dt() == serial.stable_dt(), name + ": the global stable step is the serial one");
  const long long after = d.migrations(), partitions0 = d.partitions();
  const momentum_total p0 = totals(world, s, d);
  difference first;
  double bound1 = 0;
  for (int k = 0; k < steps; ++k) {
    d.step(dt);
    if (rank == 0) serial.step(dt), other.step(dt);
    if (k == 0) {
      const auto got = d.gather(0);
      if (rank == 0) first = compare(got, serial), bound1 = first_step_bound(serial, dt);
    }
  }
  const momentum_total p1 = totals(world, s, d);
  long long moved = d.migrations() - after, all_moved = 0;
  MPI_Allreduce(&moved, &all_moved, 1, MPI_LONG_LONG, MPI_SUM, world);
  if (size > 1) {
    expect(all_moved > 0, name + ": particles changed ranks during the run");
    expect(d.layer_builds() > 2, name + ": the layer was built again (" + std::to_string(d.layer_builds()) + " builds)");
    if (I == sph::integrator::symplectic)
      expect(d.partitions() > partitions0, name + ": the boxes were cut again as the block moved (" + std::to_string(d.partitions()) + " partitions)");
  }
  // Momentum (no walls, no gravity: conserved exactly but for round-off): the pair terms of i and j are -m_i (m_j P) x_ij and +m_j (m_i P) x_ij, opposite but
  // for their roundings (3 u each); per step the two half kicks round every velocity (u m|v| each,
  // 2 u S with S = sum m|v|) and the pair terms and their sums in any order change sum m v by at
  // most dt (k + 3) u sum_i m_i k t_max (first_step_bound's factors, here N m k t_max: every
  // particle's terms); the totals themselves are two sums of N terms (N u S each).
  const std::size_t N = serial.size();
  const auto got = d.gather(0);
  if (rank == 0) {
    const difference last = compare(got, serial);
    const difference reorder = compare(states_of(other), serial);
    expect(last.missing == 0 && got.size() == N, name + ": every particle is owned by exactly one rank (" + std::to_string(got.size()) + " of " + std::to_string(N) + ")");
    bool unique = true;
    for (std::size_t k = 0; k < got.size(); ++k) unique = unique && got[k].id == static_cast<awj::id_t>(k);
    expect(unique, name + ": each id once");
    if (size == 1) {
      expect(first.differ == 0 && last.differ == 0, name + ": one rank gives the serial run bit for bit (" + std::to_string(last.differ) + " particles differ)");
    } else {
      expect(first.v <= bound1, name + ": the first step's velocity difference " + sci(first.v) + " m/s within the worst-case rounding " + sci(bound1));
      // positions: a few units in the last place apart, where the ratio to the reordered serial
      // run is no measure; worst case per step, the drift adds dt times the velocities'
      // difference (within 4 x the reordered run's, asserted above) and the roundings of the
      // update (x + dt v: one; the predictor-corrector's x0 + dt/2 v and 2 x_half - x0: two), each
      // at most one ulp of the largest coordinate apart
      double xmax = 0;
      for (const auto& q : got) xmax = std::max(xmax, q.x.cwiseAbs().maxCoeff());
      const double ulp = std::nextafter(xmax, 1e300) - xmax;
      const double xbound = steps * ((I == sph::integrator::symplectic ? 1 : 2) * ulp + dt * 4 * reorder.v);
      expect(last.x <= xbound, name + ": position difference " + sci(last.x) + " m within the worst-case rounding " + sci(xbound));
      expect(last.v <= 4 * reorder.v, name + ": velocity difference " + sci(last.v) + " m/s within 4 x " + sci(reorder.v));
      expect(last.rho <= 4 * reorder.rho, name + ": density difference " + sci(last.rho) + " kg/m3 within 4 x " + sci(reorder.rho));
    }
    // the serial run's own order-dependence is round-off: a few units in the last place
    expect(reorder.x < 1e-12 * dx && reorder.v < 1e-12 * stream && reorder.rho < 1e-12 * 1000,
           name + ": the serial run under another order differs by round-off only");
    double serial_mass = 0;
    for (const auto& q : states_of(serial)) serial_mass += q.m;
    double got_mass = 0;
    for (const auto& q : got) got_mass += q.m;  // id order, as serial_mass
    expect(same_bits(got_mass, serial_mass), name + ": total mass is the serial run's exactly");
    std::printf("%s on %d ranks: %lld migrations, %lld layer builds, %lld partitions, imbalance %.3f; step 1 dv %.3e (bound %.3e); step %d dx %.3e dv %.3e drho %.3e; reordered serial dx %.3e dv %.3e drho %.3e\n",
                name.c_str(), size, all_moved, d.layer_builds(), d.partitions(), d.measured_imbalance(), first.v, bound1, steps, last.x, last.v, last.rho,
                reorder.x, reorder.v, reorder.rho);
  }
  double b = rank == 0 ? bound1 : 0;
  MPI_Bcast(&b, 1, MPI_DOUBLE, 0, world);
  // bound1 = dt 2 k u k t_max >= dt (k + 3) u k t_max (k >= 3): a velocity; times the total
  // mass, the pair terms' share of a step's momentum change
  const double u = std::numeric_limits<double>::epsilon() / 2;
  const double scale = std::max(p0.scale, p1.scale);
  const double mbound = steps * (2 * u * scale + p0.mass * b) + 2 * static_cast<double>(N) * u * scale;
  const double drift = (p1.p - p0.p).cwiseAbs().maxCoeff();
  expect(p1.count == N && p0.count == N, name + ": the owned particles add up to the block");
  expect(drift <= mbound, name + ": total momentum drift " + sci(drift) + " kg m/s within the round-off bound " + sci(mbound));
  if (rank == 0) std::printf("%s: momentum drift %.3e kg m/s, bound %.3e, scale %.3e\n", name.c_str(), drift, mbound, scale);
}
// A dam break: a column of 8 x 6 x 8 particles (dx = 1 mm) at rest in hydrostatic balance in
// the corner of an open-topped tank 16 x 6 x 12 dx (walls of Adami et al. 2012, three layers),
// gravity, c0 = 3 m/s (ten times sqrt(g H)), 300 steps of 0.8 of the first stable step (the
// front runs about 2 dx along the floor): the walls are spread over the ranks and their states
// travel as ghosts.
Solver dam_solver(int reorder_every) {
  sph::solver_options<3> o;
  o.dx_m = 1e-3;
  o.h_m = 1.15e-3;
  o.alpha = 0.02;
  o.gravity_m_s2 = vec3(0, 0, -9.81);
  o.reorder_every = reorder_every;
  Solver s({}, eos::Tait(1000, 3), sph::MolteniColagrossi2009(0.1), o);
  s.add_container(sph::ContainerBox<3>{vec3::Zero(), vec3(16e-3, 6e-3, 12e-3), {false, false, false, false, false, true}});
  return s;
}
void fill_dam(Solver& s) { s.add_fluid_box(vec3::Zero(), vec3(8e-3, 6e-3, 8e-3), true); }

void run_dam(MPI_Comm world) {
  int rank = 0, size = 1;
  MPI_Comm_rank(world, &rank);
  MPI_Comm_size(world, &size);
  constexpr int steps = 300;
  const std::string name = "dam break";
  Solver serial = dam_solver(25), other = dam_solver(7);
  fill_dam(serial);
  fill_dam(other);
  const double dt = 0.8 * serial.stable_dt();
  Solver s = dam_solver(25);  // every rank builds the tank; the water on rank 0
  if (rank == 0) fill_dam(s);
  Decomposition d(world, s);
  d.distribute();
  const long long after = d.migrations();
  for (int k = 0; k < steps; ++k) {
    d.step(dt);
    if (rank == 0) serial.step(dt), other.step(dt);
  }
  long long moved = d.migrations() - after, all_moved = 0, wall_ghosts = 0, all_wall_ghosts = 0;
  for (std::size_t i = 0; i < s.size(); ++i) wall_ghosts += !d.owned()[i] && s.kinds()[i] == static_cast<std::uint8_t>(sph::kind::wall);
  MPI_Allreduce(&moved, &all_moved, 1, MPI_LONG_LONG, MPI_SUM, world);
  MPI_Allreduce(&wall_ghosts, &all_wall_ghosts, 1, MPI_LONG_LONG, MPI_SUM, world);
  if (size > 1) {
    expect(all_moved > 0, name + ": particles changed ranks during the run");
    expect(all_wall_ghosts > 0, name + ": wall particles are ghosts on other ranks");
  }
  const auto got = d.gather(0);
  if (rank == 0) {
    const difference last = compare(got, serial);
    const difference reorder = compare(states_of(other), serial);
    expect(last.missing == 0 && got.size() == serial.size(), name + ": every particle is owned by exactly one rank (" + std::to_string(got.size()) + " of " + std::to_string(serial.size()) + ")");
    double front = 0;
    for (const auto& q : states_of(serial)) if (q.kind == static_cast<std::uint8_t>(sph::kind::fluid)) front = std::max(front, q.x[0]);
    expect(front > 9e-3, name + ": the front has run out along the floor (" + sci(front) + " m)");
    if (size == 1) {
      expect(last.differ == 0, name + ": one rank gives the serial run bit for bit (" + std::to_string(last.differ) + " particles differ)");
    } else {
      expect(last.v <= 4 * reorder.v, name + ": velocity difference " + sci(last.v) + " m/s within 4 x the serial run's under another order, " + sci(reorder.v));
      expect(last.rho <= 4 * reorder.rho, name + ": density difference " + sci(last.rho) + " kg/m3 within 4 x " + sci(reorder.rho));
      double xmax = 0;
      for (const auto& q : got) xmax = std::max(xmax, q.x.cwiseAbs().maxCoeff());
      const double ulp = std::nextafter(xmax, 1e300) - xmax;
      const double xbound = steps * (ulp + dt * 4 * reorder.v);  // as for the block
      expect(last.x <= xbound, name + ": position difference " + sci(last.x) + " m within the worst-case rounding " + sci(xbound));
    }
    expect(reorder.v < 1e-10 && reorder.rho < 1e-9, name + ": the serial run under another order differs by round-off only");
    std::printf("%s on %d ranks: %lld migrations, %lld wall ghosts, %lld layer builds, front %.3e m; dx %.3e dv %.3e drho %.3e; reordered serial dx %.3e dv %.3e drho %.3e\n",
                name.c_str(), size, all_moved, all_wall_ghosts, d.layer_builds(), front, last.x, last.v, last.rho, reorder.x, reorder.v, reorder.rho);
  }
}
std::vector<char> read_all(const std::filesystem::path& p) {
  std::ifstream f(p, std::ios::binary);
  return std::vector<char>((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
}
void write_all(const std::filesystem::path& p, const std::vector<char>& b) {
  std::ofstream f(p, std::ios::binary | std::ios::trunc);
  f.write(b.data(), static_cast<std::streamsize>(b.size()));
}
// every rank must get mpi_error naming a rank and `file`, and nothing loaded
void expect_refused(MPI_Comm comm, const std::filesystem::path& dir, const std::string& file, const std::string& what) {
  Solver s = block_solver();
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

// The block written at step 150 by size - 1 ranks (1 when size is 1), restarted on all the ranks
// (re-partitioned at every layer build: threshold 1) and stepped to 300: against the serial run
// as the uninterrupted block (bit for bit when written and resumed on one rank, else the block's
// round-off checks); then bad checkpoints refused.
void run_restart(MPI_Comm world) {
  int rank = 0, size = 1;
  MPI_Comm_rank(world, &rank);
  MPI_Comm_size(world, &size);
  constexpr int steps = 300, restart_at = 150;
  const std::string name = "restart";
  Solver serial = block_solver(), other = block_solver(7);
  fill_block(serial);
  fill_block(other);
  const double dt = 0.5 * serial.stable_dt();
  if (rank == 0)
    for (int k = 0; k < steps; ++k) serial.step(dt), other.step(dt);
  // one directory per run (rank 0's process id): runs of this test at once do not share it
  long long pid = rank == 0 ? static_cast<long long>(::getpid()) : 0;
  MPI_Bcast(&pid, 1, MPI_LONG_LONG, 0, world);
  const std::string tag = std::to_string(size) + "_" + std::to_string(pid);
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / ("awj_mpi_sph_ckpt_" + tag);
  const int writers = std::max(1, size - 1);
  if (rank == 0) std::filesystem::remove_all(dir);
  MPI_Barrier(world);
  {
    MPI_Comm sub = MPI_COMM_NULL;
    MPI_Comm_split(world, rank < writers ? 0 : MPI_UNDEFINED, rank, &sub);
    if (sub != MPI_COMM_NULL) {
      Solver s = block_solver();
      if (rank == 0) fill_block(s);
      Decomposition d(sub, s);
      d.distribute();
      for (int k = 0; k < restart_at; ++k) d.step(dt);
      d.save(dir);
      MPI_Comm_free(&sub);
    }
  }
  MPI_Barrier(world);
  {
    Solver s = block_solver();
    Decomposition d(world, s, {.rebalance_threshold = 1.0});
    d.load(dir);
    expect(s.steps() == restart_at, name + ": the restart resumes at step " + std::to_string(restart_at));
    for (int k = restart_at; k < steps; ++k) d.step(dt);
    const auto got = d.gather(0);
    if (rank == 0) {
      const difference last = compare(got, serial);
      const difference reorder = compare(states_of(other), serial);
      const std::string what = name + " written on " + std::to_string(writers) + " ranks and resumed on " + std::to_string(size);
      expect(last.missing == 0 && got.size() == serial.size(), what + ": every particle is owned by exactly one rank");
      if (size == 1) {
        expect(last.differ == 0, what + ": the uninterrupted run bit for bit (" + std::to_string(last.differ) + " particles differ)");
      } else {
        expect(last.v <= 4 * reorder.v, what + ": velocity difference " + sci(last.v) + " m/s within 4 x " + sci(reorder.v));
        expect(last.rho <= 4 * reorder.rho, what + ": density difference " + sci(last.rho) + " kg/m3 within 4 x " + sci(reorder.rho));
        double xmax = 0;
        for (const auto& q : got) xmax = std::max(xmax, q.x.cwiseAbs().maxCoeff());
        const double ulp = std::nextafter(xmax, 1e300) - xmax;
        const double xbound = steps * (ulp + dt * 4 * reorder.v);  // as for the block
        expect(last.x <= xbound, what + ": position difference " + sci(last.x) + " m within the worst-case rounding " + sci(xbound));
      }
      std::printf("%s: %lld partitions after the restart; dx %.3e dv %.3e drho %.3e\n", what.c_str(), d.partitions(), last.x, last.v, last.rho);
    }
  }
  // ---- bad checkpoints: refused on every rank, naming the rank and the file ----
  const std::string last = "piece-" + std::to_string(writers - 1) + ".awjckpt";
  const std::filesystem::path bad = std::filesystem::temp_directory_path() / ("awj_mpi_sph_bad_" + tag);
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
    // the manifest naming one particle fewer in the last piece than it holds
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
}
}  // namespace

int main(int argc, char** argv) {
  mpi::environment env(argc, argv);
  const MPI_Comm world = env.comm();
  const int rank = env.rank();
  rank_of_world = rank;

  // ---- bad input ----
  auto refused = [&](auto&& make, const std::string& name, const std::string& what) {
    std::string msg;
    try {
      make();
    } catch (const invalid_argument& e) {
      msg = e.what();
    }
    expect(msg.find(name) != std::string::npos, what + " is refused by name: '" + msg + "'");
  };
  {
    Solver s = block_solver();
    refused([&] { Decomposition d(world, s, {.ghost_skin = 0}); }, "ghost_skin", "a ghost skin of 0");
    refused([&] { Decomposition d(world, s, {.ghost_skin = 1.5}); }, "ghost_skin", "a ghost skin above 1");
    refused([&] { Decomposition d(world, s, {.rebalance_threshold = 0.5}); }, "rebalance_threshold", "a rebalance threshold below 1");
    sph::solver_options<3> o = block_options();
    o.periodic_axis = 0;
    o.periodic_lo_m = 0;
    o.periodic_hi_m = nx * dx;
    Solver periodic({}, eos::Tait(1000, c0), sph::MolteniColagrossi2009(0.1), o);
    refused([&] { Decomposition d(world, periodic); }, "periodic_axis", "a periodic axis");
    Solver out = block_solver();
    out.set_outflow({vec3::Constant(-1), vec3::Constant(1)});
    refused([&] { Decomposition d(world, out); }, "outflow", "an outflow box");
    Solver stepped = block_solver();
    if (rank == 0) {
      fill_block(stepped);
      stepped.step();
    }
    Decomposition d(world, stepped);
    refused([&] { d.distribute(); }, "distribute", "distributing a solver that has stepped");
  }

  // ---- an instability on some rank is raised on every rank ----
  {
    // the block streaming uniformly (no density change) but for its corner particle (id 0, at
    // x = dx/2, far from every cut) thrown into it at 20 m/s: the density leaves a band of 1 %
    // there first, on the rank that owns the corner
    sph::solver_options<3> o = block_options();
    o.density_ratio_min = 0.99;
    o.density_ratio_max = 1.01;
    Solver s({}, eos::Tait(1000, c0), sph::MolteniColagrossi2009(0.1), o);
    if (rank == 0) {
      s.add_fluid_box(vec3::Zero(), vec3(nx * dx, ny * dx, nz * dx));
      auto v = s.particles().span<awj::field::velocity<3>>();
      for (auto& vi : v) vi = vec3(stream, 0, 0);
      v[0] += vec3(20, 20, 20);
    }
    Decomposition d(world, s);
    d.distribute();
    int unstable = 0, others = 0, steps_taken = 0;
    try {
      for (; steps_taken < 200; ++steps_taken) d.step();
    } catch (const instability_error&) {
      unstable = 1;
    } catch (const mpi_error& e) {
      others = std::string(e.what()).find("rank ") != std::string::npos ? 1 : 0;
    }
    int found = 0, told = 0, caught = unstable + others, all_caught = 0;
    MPI_Allreduce(&unstable, &found, 1, MPI_INT, MPI_SUM, world);
    MPI_Allreduce(&others, &told, 1, MPI_INT, MPI_SUM, world);
    MPI_Allreduce(&caught, &all_caught, 1, MPI_INT, MPI_MIN, world);
    expect(found >= 1 && all_caught == 1, "an instability on some rank is raised on every rank");
    if (env.size() > 1) expect(told >= 1, "the ranks that did not find it get mpi_error naming the rank that did");
    if (rank == 0)
      std::printf("instability after %d steps: instability_error on %d of %d ranks, mpi_error on %d\n", steps_taken, found, env.size(), told);
  }

  run_block(world, sph::integrator::symplectic, 300, "block");
  run_block(world, sph::integrator::predictor_corrector, 100, "block (predictor-corrector)");
  run_dam(world);
  run_restart(world);

  int all = 0;
  MPI_Allreduce(&failures, &all, 1, MPI_INT, MPI_SUM, world);
  if (rank == 0) std::printf(all ? "%d failures\n" : "all passed\n", all);
  return all ? 1 : 0;
}
