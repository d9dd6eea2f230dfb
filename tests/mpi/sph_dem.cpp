// mpi: two-way SPH-DEM drag across ranks (awj::mpi::SphDemDragDecomposition) on 1, 2 and 3
// ranks, against the one-rank awj::Simulation of the same scene (coupling::SphDemDrag between an
// sph::Solver and a dem::Solver, stepped alone on rank 0) as the reference:
// - six grains (R = 40 um, smaller than the 100 um spacing, at rest or crossing the stream at up to
//   10 m/s) in the free water block of tests/mpi/sph.cpp (24 x 8 x 8 particles streaming at 5 m/s
//   along x across the cuts), 150 steps of a fixed dt (half the initial stable step, the same in
//   every run): every grain's velocity and every water particle's velocity agree with the serial
//   run's within 4 times the difference between the serial run and the serial run with the
//   water's store reordered at other steps (the same kind of perturbation, a reordered sum, and the
//   flow's own amplification of it, measured on the serial solvers; mpi/sph.hpp is itself equal to
//   round-off only), plus for the water the rounding of one velocity (eps |v|), for the grains the
//   round-off of their drag's sums over their partners in another order (k eps of the velocity
//   change, k the partner count; below);
// - on 2 and 3 ranks water particles go to another rank's grains (else the exchange is not tested);
// - the total momentum of water and grains (owned particles and grains, summed over the ranks)
//   stays at its initial value within (4 k + n) eps S after k steps (n terms, S = sum |m v|: each
//   step rounds each velocity a few times, each by at most eps/2 |m v|, and the sum adds n eps S;
//   Higham 2002, "Accuracy and stability of numerical algorithms", eq. 4.4): the drag's reaction
//   is returned whole, whichever ranks the grain and its water are on.
#include <awj/coupling/drag.hpp>
#include <awj/coupling/sph_dem_drag.hpp>
#include <awj/dem.hpp>
#include <awj/mpi/dem.hpp>
#include <awj/mpi/sph.hpp>
#include <awj/mpi/sph_dem.hpp>
#include <awj/simulation.hpp>
#include <awj/sph.hpp>

#include "check.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

using namespace awj;
using namespace awj_mpi_test;
using Water = sph::Solver<3, sph::WendlandC2<3>, eos::Tait, sph::MolteniColagrossi2009>;
using SphD = mpi::SphDecomposition<3, sph::WendlandC2<3>, eos::Tait, sph::MolteniColagrossi2009>;
using Grains = dem::Solver<dem::HertzMindlin>;
using DemD = mpi::DemDecomposition<dem::HertzMindlin>;
using Drag = coupling::SchillerNaumann1933;
using Coupled = mpi::SphDemDragDecomposition<Drag, SphD, DemD>;

namespace {

constexpr double dx = 1e-4, c0 = 50, stream = 5;
constexpr int nx = 24, ny = 8, nz = 8;
Water water(int reorder_every) {
  sph::solver_options<3> s;
  s.dx_m = dx;
  s.h_m = 1.15 * dx;
  s.alpha = 0.02;
  s.reorder_every = reorder_every;
  return Water({}, eos::Tait(1000, c0), sph::MolteniColagrossi2009(0.1), s);
}
void fill_water(Water& s) {
  s.add_fluid_box(vec3::Zero(), vec3(nx * dx, ny * dx, nz * dx));
  lcg u{1618033988};
  auto v = s.particles().span<awj::field::velocity<3>>();
  for (auto& vi : v) vi = vec3(stream + u() - 0.5, u() - 0.5, u() - 0.5);
}
const dem::elastic_material garnet_soft{1e7, 0.3};
Grains grains() {
  dem::solver_options o;
  o.max_impact_speed_m_s = 20;
  o.skin_m = 2e-5;
  return Grains(dem::HertzMindlin(garnet_soft, garnet_soft, 0.5, 0.5), dem::HertzMindlin(garnet_soft, garnet_soft, 0.5, 0.5), {}, o);
}
void fill_grains(Grains& g) {
  for (int k = 0; k < 6; ++k) {
    const vec3 x((0.2 + 0.4 * k) * 1e-3, (0.3 + 0.04 * k) * 1e-3, (0.5 - 0.03 * k) * 1e-3);
    const vec3 v = k % 2 ? vec3(-10, 3, 2) : vec3::Zero();
    g.add_grain(x, v, 40e-6, 4100);
  }
}
using Sim = Simulation<Water, Grains, none, coupling::SphDemDrag<Drag>>;
Sim serial(int reorder_every) {
  Water w = water(reorder_every);
  fill_water(w);
  Grains g = grains();
  fill_grains(g);
  return Sim(std::move(w), std::move(g), none{}, coupling::SphDemDrag<Drag>{});
}
struct velocities {
  std::vector<vec3> water, grains;  // by id
};
velocities of(Sim& s) {
  velocities out;
  const auto ids = s.sph().ids();
  out.water.resize(ids.size());
  for (std::size_t i = 0; i < ids.size(); ++i) out.water[static_cast<std::size_t>(ids[i])] = s.sph().velocities()[i];
  const auto gid = s.dem().ids();
  out.grains.resize(gid.size());
  for (std::size_t i = 0; i < gid.size(); ++i) out.grains[static_cast<std::size_t>(gid[i])] = s.dem().velocities()[i];
  return out;
}
double largest(const std::vector<vec3>& a, const std::vector<vec3>& b) {
  double d = 0;
  for (std::size_t i = 0; i < std::min(a.size(), b.size()); ++i) d = std::max(d, (a[i] - b[i]).norm());
  return d;
}
}  // namespace

int main(int argc, char** argv) {
  mpi::environment env(argc, argv);
  const MPI_Comm world = env.comm();
  const int rank = env.rank(), size = env.size();
  rank_of_world = rank;
  constexpr int steps = 150;

  Water ws = water(25);
  if (rank == 0) fill_water(ws);
  SphD sd(world, ws);
  sd.distribute();
  Grains gs = grains();
  if (rank == 0) fill_grains(gs);
  DemD dd(world, gs);
  dd.distribute();
  Coupled c(world, sd, dd, coupling::SphDemDrag<Drag>{});
  const real dt = 0.5 * c.stable_dt();
  const auto [p0, s0] = c.momentum_kg_m_s();
  real scale = s0, drift = 0, bound_at = 0;
  for (int k = 0; k < steps; ++k) {
    c.step(dt);
    const auto [p, s] = c.momentum_kg_m_s();
    scale = std::max(scale, s);
    const real bound = (4.0 * (k + 1) + static_cast<real>(nx * ny * nz + 6)) * std::numeric_limits<real>::epsilon() * scale;
    if (k == 0 || (p - p0).norm() * bound_at > drift * bound) drift = (p - p0).norm(), bound_at = bound;
    expect((p - p0).norm() <= bound, "step " + std::to_string(k) + ": momentum drift " + sci((p - p0).norm()) + " above its bound " + sci(bound));
  }
  const auto wg = sd.gather(0);
  const auto gg = dd.gather(0);
  long long sent = c.remote_particles(), gsent = 0;
  MPI_Reduce(&sent, &gsent, 1, MPI_LONG_LONG, MPI_SUM, 0, world);
  if (rank == 0) {
    Sim a = serial(25), b = serial(7);
    a.set_max_dt(dt);
    b.set_max_dt(dt);
    for (int k = 0; k < steps; ++k) {
      expect(a.step() == dt && b.step() == dt, "the serial runs take the fixed step");
    }
    const velocities va = of(a), vb = of(b);
    velocities got;
    got.water.resize(va.water.size());
    got.grains.resize(va.grains.size());
    expect(wg.size() == va.water.size() && gg.size() == va.grains.size(), "every particle and grain owned once");
    for (const auto& w : wg) got.water.at(static_cast<std::size_t>(w.id)) = w.v;
    for (const auto& g : gg) got.grains.at(static_cast<std::size_t>(g.id)) = g.v;
    const double vmax = stream + 1 + 10;
    const double spread_w = largest(va.water, vb.water), spread_g = largest(va.grains, vb.grains);
    const double dw = largest(got.water, va.water), dg = largest(got.grains, va.grains);
    const double eps_v = std::numeric_limits<double>::epsilon() * vmax;
    expect(dw <= 4 * spread_w + eps_v, "water velocities " + sci(dw) + " m/s from the serial run (bound " + sci(4 * spread_w + eps_v) + ")");
    double moved = 0;
    for (std::size_t i = 0; i < va.grains.size(); ++i) moved = std::max(moved, (va.grains[i] - (i % 2 ? vec3(-10, 3, 2) : vec3::Zero())).norm());
    // a grain's drag is a Shepard sum over its k partners taken in another order (the received
    // particles' index): at most gamma_k ~ k eps of it apart (Higham 2002, eq. 4.4), k <= 52 (the
    // lattice sites in a ball of the support 2.3 dx: 4/3 pi 2.3^3 = 51), so its velocity change
    // over the run is at most k eps |dv| apart, beside what the water's own round-off passes on
    const double bound_g = 4 * spread_g + 52 * std::numeric_limits<double>::epsilon() * moved;
    expect(dg <= bound_g, "grain velocities " + sci(dg) + " m/s from the serial run (bound " + sci(bound_g) + ")");
    expect(moved > 0.1, "the drag changed a grain's velocity by " + sci(moved) + " m/s (the coupling must act)");
    if (size > 1) expect(gsent > 0, "no water particle went to another rank's grain");
    std::printf("six grains in the streaming block, %d ranks: %d steps of %s s, %lld particles sent to other ranks' grains; water velocities %s m/s "
                "from the serial run (reordered serial run %s), grains %s m/s (%s, bound %s); largest grain velocity change %s m/s; momentum drift %s "
                "kg m/s (bound %s)\n",
                size, steps, sci(dt).c_str(), gsent, sci(dw).c_str(), sci(spread_w).c_str(), sci(dg).c_str(), sci(spread_g).c_str(), sci(bound_g).c_str(),
                sci(moved).c_str(), sci(drift).c_str(), sci(bound_at).c_str());
  }

  int all = 0;
  MPI_Allreduce(&failures, &all, 1, MPI_INT, MPI_SUM, world);
  if (rank == 0) std::printf("%s\n", all == 0 ? "all checks passed" : "FAILED");
  return all == 0 ? 0 : 1;
}
