// mpi: two-way SPH-DEM penalty contact across ranks (awj::mpi::SphDemPenaltyDecomposition) on 1,
// 2 and 3 ranks, against the one-rank awj::Simulation of the same scene (coupling::SphDemPenalty
// between an sph::Solver and a dem::Solver, stepped alone on rank 0) as the reference:
// - five resolved grains (R = 1.5 dx to 2 dx, larger than the 100 um spacing; the 2 dx grain's
//   reach R + s exceeds the kernel support, so the penalty's own cell list is used) in holes of
//   radius R + s cut in a free water block (24 x 10 x 10 particles streaming at 5 m/s along x
//   across the cuts, as tests/mpi/sph.cpp), at rest or crossing the stream, 150 steps of a fixed
//   dt (half the initial global stable step, the same in every run);
// - every water particle's and grain's velocity and position agree with the serial run's within
//   4 times the largest difference between the serial run and the serial runs with the water's
//   store in other orders (reordered at other steps, the particles added in reverse order: the
//   same kind of perturbation, every sum in another order, and the flow's own amplification of it,
//   measured on the serial solvers; mpi/sph.hpp is itself equal to round-off only), plus the
//   rounding of one value (eps |v|, eps |x|), plus for the grains the round-off of their force's
//   sum over their partners in another order (below);
// - on 2 and 3 ranks water particles go to another rank's grains and reactions come back (else
//   the exchange is not tested);
// - at every step the water's momentum change is minus the grains' within the round-off bound
//   (4 k + n) eps S after k steps (n terms, S = sum |m v|: each step rounds each velocity a few
//   times, each by at most eps/2 |m v|, and the sums add n eps S; Higham 2002, "Accuracy and
//   stability of numerical algorithms", eq. 4.4), while the grains' momentum change is more than
//   1e6 times that bound: a reaction not returned to the particle's owner, or returned twice, fails;
// - a coupling made before the water's or the grains' distribute(), a zero or NaN step and (on several ranks)
//   steps that differ between the ranks are refused on every rank as awj::invalid_argument naming
//   the parameter, its value and its range, and the coupling steps afterwards.
#include <awj/coupling/sph_dem_penalty.hpp>
#include <awj/dem.hpp>
#include <awj/mpi/dem.hpp>
#include <awj/mpi/sph.hpp>
#include <awj/mpi/sph_dem_penalty.hpp>
#include <awj/simulation.hpp>
#include <awj/sph.hpp>

#include "check.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <string>
#include <utility>
#include <vector>

using namespace awj;
using namespace awj_mpi_test;
using Water = sph::Solver<3, sph::WendlandC2<3>, eos::Tait, sph::MolteniColagrossi2009>;
using SphD = mpi::SphDecomposition<3, sph::WendlandC2<3>, eos::Tait, sph::MolteniColagrossi2009>;
using Grains = dem::Solver<dem::HertzMindlin>;
using DemD = mpi::DemDecomposition<dem::HertzMindlin>;
using Coupled = mpi::SphDemPenaltyDecomposition<SphD, DemD>;

namespace {

constexpr double dx = 1e-4, c0 = 50, stream = 5, s_contact = 0.5 * dx, rho_g = 4100;
constexpr int nx = 24, ny = 10, nz = 10, n_grains = 5;
struct grain_set {
  vec3 x, v;
  double r;
};
grain_set grain(int k) {
  // along the block, the upstream sides (where the stream presses) across the water's cuts of 2
  // ranks (x near 1.2 mm) and 3 ranks (near 0.8 and 1.6 mm)
  const double at[n_grains] = {0.35, 0.85, 1.32, 1.72, 2.15};
  const double r[n_grains] = {1.5, 1.5, 2.0, 1.5, 1.5};
  return {vec3(at[k] * 1e-3, (0.5 + 0.02 * k) * 1e-3, (0.5 - 0.015 * k) * 1e-3), k % 2 ? vec3(-4, 3, 2) : vec3::Zero(), r[k] * dx};
}
Water water(int reorder_every) {
  sph::solver_options<3> s;
  s.dx_m = dx;
  s.h_m = 1.15 * dx;
  s.alpha = 0.02;
  s.reorder_every = reorder_every;
  return Water({}, eos::Tait(1000, c0), sph::MolteniColagrossi2009(0.1), s);
}
// the lattice less the holes: every particle centre starts at least one contact radius s from
// every grain surface. The particles get ids 0 .. N - 1 in lattice order, or N - 1 .. 0 when added
// in reverse order (reversed: the same particles, every store and pair sum in another order).
void fill_water(Water& s, bool reversed = false) {
  lcg u{1618033988};
  std::vector<std::pair<vec3, vec3>> at;
  for (int i = 0; i < nx; ++i)
    for (int j = 0; j < ny; ++j)
      for (int k = 0; k < nz; ++k) {
        const vec3 x((i + 0.5) * dx, (j + 0.5) * dx, (k + 0.5) * dx);
        const vec3 v(stream + u() - 0.5, u() - 0.5, u() - 0.5);
        bool free = true;
        for (int g = 0; g < n_grains; ++g) free = free && (x - grain(g).x).norm() >= grain(g).r + s_contact;
        if (free) at.emplace_back(x, v);
      }
  if (reversed) std::reverse(at.begin(), at.end());
  for (const auto& [x, v] : at) s.add_fluid_particle(x, v);
}
const dem::elastic_material garnet_soft{1e7, 0.3};
Grains grains() {
  dem::solver_options o;
  o.max_impact_speed_m_s = 20;
  o.skin_m = 2e-5;
  return Grains(dem::HertzMindlin(garnet_soft, garnet_soft, 0.5, 0.5), dem::HertzMindlin(garnet_soft, garnet_soft, 0.5, 0.5), {}, o);
}
void fill_grains(Grains& g) {
  for (int k = 0; k < n_grains; ++k) g.add_grain(grain(k).x, grain(k).v, grain(k).r, rho_g);
}
using Sim = Simulation<Water, Grains, none, coupling::SphDemPenalty>;
Sim serial(int reorder_every, bool reversed = false) {
  Water w = water(reorder_every);
  fill_water(w, reversed);
  Grains g = grains();
  fill_grains(g);
  return Sim(std::move(w), std::move(g), none{}, coupling::SphDemPenalty{});
}
struct state {
  std::vector<vec3> xw, vw, xg, vg;  // by id
};
state of(Sim& s, bool reversed = false) {
  state out;
  const auto ids = s.sph().ids();
  out.xw.resize(ids.size()), out.vw.resize(ids.size());
  for (std::size_t i = 0; i < ids.size(); ++i) {
    const std::size_t q = reversed ? ids.size() - 1 - static_cast<std::size_t>(ids[i]) : static_cast<std::size_t>(ids[i]);
    out.xw[q] = s.sph().positions()[i];
    out.vw[q] = s.sph().velocities()[i];
  }
  const auto gid = s.dem().ids();
  const auto gx = s.dem().grains().span<field::position<3>>();
  out.xg.resize(gid.size()), out.vg.resize(gid.size());
  for (std::size_t i = 0; i < gid.size(); ++i) {
    out.xg[static_cast<std::size_t>(gid[i])] = gx[i];
    out.vg[static_cast<std::size_t>(gid[i])] = s.dem().velocities()[i];
  }
  return out;
}
double largest(const std::vector<vec3>& a, const std::vector<vec3>& b) {
  double d = 0;
  for (std::size_t i = 0; i < std::min(a.size(), b.size()); ++i) d = std::max(d, (a[i] - b[i]).norm());
  return d;
}
// Per grain (by id), the sum of the magnitudes of its pair forces |F_j| at the serial run's
// present state, from the law of coupling/sph_dem_penalty.hpp's header over every fluid particle:
// the scale of the round-off of the grain's force summed in another order.
std::vector<double> pair_force_magnitudes(Sim& a) {
  const auto& w = a.sph();
  const real k = a.coupling<0>().stiffness_N_m(w), s = a.coupling<0>().contact_radius_m(w);
  const real zeta = a.coupling<0>().options().damping_ratio;
  const auto& g = a.dem().grains();
  const auto xg = g.span<field::position<3>>();
  const auto vg = g.span<field::velocity<3>>();
  const auto rg = g.span<field::radius>();
  const auto mg = g.span<field::mass>();
  const auto gid = g.span<field::id>();
  std::vector<double> out(xg.size(), 0.0);
  for (std::size_t i = 0; i < xg.size(); ++i)
    for (std::size_t j = 0; j < w.size(); ++j) {
      if (w.kinds()[j] != static_cast<std::uint8_t>(sph::kind::fluid)) continue;
      const vec3 d = w.positions()[j] - xg[i];
      const double r = d.norm(), delta = rg[i] + s - r;
      if (delta <= 0 || r == 0) continue;
      const double mred = w.masses()[j] * mg[i] / (w.masses()[j] + mg[i]);
      const double fn = std::max(0.0, k * delta - 2 * zeta * std::sqrt(k * mred) * (w.velocities()[j] - vg[i]).dot(d / r));
      out[static_cast<std::size_t>(gid[i])] += fn;
    }
  return out;
}
}  // namespace

int main(int argc, char** argv) {
  mpi::environment env(argc, argv);
  const MPI_Comm world = env.comm();
  const int rank = env.rank(), size = env.size();
  rank_of_world = rank;
  constexpr int steps = 150;
  constexpr double eps = std::numeric_limits<double>::epsilon();

  Water ws = water(25);
  if (rank == 0) fill_water(ws);
  SphD sd(world, ws);
  sd.distribute();
  Grains gs = grains();
  if (rank == 0) fill_grains(gs);
  DemD dd(world, gs);
  dd.distribute();
  Coupled c(world, sd, dd, coupling::SphDemPenalty{});
  const real dt = 0.5 * c.stable_dt();
  const auto m0 = c.momentum_parts();
  real scale = m0.water_scale_kg_m_s + m0.grains_scale_kg_m_s, worst_ratio = 0, drift = 0, bound_at = 0, grains_dp = 0;
  long long contacts = 0;
  real overlap = 0;
  for (int k = 0; k < steps; ++k) {
    c.step(dt);
    const auto t = c.last_evaluation();
    contacts = std::max(contacts, t.contacts);
    overlap = std::max(overlap, t.max_overlap_ratio);
    const auto m = c.momentum_parts();
    scale = std::max(scale, m.water_scale_kg_m_s + m.grains_scale_kg_m_s);
    const real bound = (4.0 * (k + 1) + static_cast<real>(nx * ny * nz + n_grains)) * eps * scale;
    const vec3 dw = m.water_kg_m_s - m0.water_kg_m_s, dg = m.grains_kg_m_s - m0.grains_kg_m_s;
    const real miss = (dw + dg).norm();
    if (miss / bound >= worst_ratio) worst_ratio = miss / bound, drift = miss, bound_at = bound;
    grains_dp = std::max(grains_dp, dg.norm());
    expect(miss <= bound, "step " + std::to_string(k) + ": the water's momentum change " + sci(dw.norm()) + " misses minus the grains' " +
                              sci(dg.norm()) + " by " + sci(miss) + " kg m/s, above its bound " + sci(bound));
  }
  const auto wg = sd.gather(0);
  const auto gg = dd.gather(0);
  long long sent = c.remote_particles(), back = c.remote_reactions(), gsent = 0, gback = 0;
  MPI_Reduce(&sent, &gsent, 1, MPI_LONG_LONG, MPI_SUM, 0, world);
  MPI_Reduce(&back, &gback, 1, MPI_LONG_LONG, MPI_SUM, 0, world);
  if (rank == 0) {
    // the serial run, and two with the water's store in other orders (reordered every 7 steps, the
    // particles added in reverse order)
    Sim a = serial(25), b = serial(7), br = serial(25, true);
    a.set_max_dt(dt);
    b.set_max_dt(dt);
    br.set_max_dt(dt);
    std::vector<double> force_sum(n_grains, 0.0);  // sum over steps of dt sum_j |F_j| per grain
    for (int k = 0; k < steps; ++k) {
      const auto f = pair_force_magnitudes(a);
      for (int g = 0; g < n_grains; ++g) force_sum[static_cast<std::size_t>(g)] += dt * f[static_cast<std::size_t>(g)];
      expect(a.step() == dt && b.step() == dt && br.step() == dt, "the serial runs take the fixed step");
    }
    const state sa = of(a), sb = of(b), sr = of(br, true);
    state got;
    got.xw.resize(sa.xw.size()), got.vw.resize(sa.vw.size()), got.xg.resize(sa.xg.size()), got.vg.resize(sa.vg.size());
    expect(wg.size() == sa.vw.size() && gg.size() == sa.vg.size(), "every particle and grain owned once");
    for (const auto& w : wg) got.xw.at(static_cast<std::size_t>(w.id)) = w.x, got.vw.at(static_cast<std::size_t>(w.id)) = w.v;
    for (const auto& g : gg) got.xg.at(static_cast<std::size_t>(g.id)) = g.x, got.vg.at(static_cast<std::size_t>(g.id)) = g.v;
    const double vmax = stream + 1 + 6, xmax = nx * dx * 1.2, elapsed = steps * dt;
    const double spread_vw = std::max(largest(sa.vw, sb.vw), largest(sa.vw, sr.vw)), spread_xw = std::max(largest(sa.xw, sb.xw), largest(sa.xw, sr.xw));
    const double spread_vg = std::max(largest(sa.vg, sb.vg), largest(sa.vg, sr.vg)), spread_xg = std::max(largest(sa.xg, sb.xg), largest(sa.xg, sr.xg));
    const double dvw = largest(got.vw, sa.vw), dxw = largest(got.xw, sa.xw), dvg = largest(got.vg, sa.vg), dxg = largest(got.xg, sa.xg);
    const double bound_vw = 4 * spread_vw + eps * vmax, bound_xw = 4 * spread_xw + eps * xmax;
    expect(dvw <= bound_vw, "water velocities " + sci(dvw) + " m/s from the serial run (bound " + sci(bound_vw) + ")");
    expect(dxw <= bound_xw, "water positions " + sci(dxw) + " m from the serial run (bound " + sci(bound_xw) + ")");
    // a grain's force sums its k partners' pair forces in another order (the received particles'
    // index): at most gamma_k sum_j |F_j| ~ k eps sum_j |F_j| apart (Higham 2002, eq. 4.4), k <= 66
    // (the lattice sites in a ball of the largest reach 2.5 dx: 4/3 pi 2.5^3 = 65.4); over the run
    // that moves its velocity by at most k eps sum_n dt sum_j |F_j| / m and its position by at most
    // that times the elapsed time, beside what the water's own round-off passes on (the spread).
    // This term is the worst case of every rounding adding with one sign, so it lies well above
    // the measured difference (a random walk of roundings, docs/mpi.md gives both); it is the
    // bound, not a fit.
    double order_v = 0, moved = 0;
    const auto gm = a.dem().grains().span<field::mass>();
    const auto gid = a.dem().ids();
    for (std::size_t i = 0; i < gid.size(); ++i) {
      order_v = std::max(order_v, 66 * eps * force_sum[static_cast<std::size_t>(gid[i])] / gm[i]);
      moved = std::max(moved, (sa.vg[static_cast<std::size_t>(gid[i])] - grain(static_cast<int>(gid[i])).v).norm());
    }
    const double bound_vg = 4 * spread_vg + eps * vmax + order_v, bound_xg = 4 * spread_xg + eps * xmax + order_v * elapsed;
    expect(dvg <= bound_vg, "grain velocities " + sci(dvg) + " m/s from the serial run (bound " + sci(bound_vg) + ")");
    expect(dxg <= bound_xg, "grain positions " + sci(dxg) + " m from the serial run (bound " + sci(bound_xg) + ")");
    expect(moved > 0.1, "the penalty changed a grain's velocity by " + sci(moved) + " m/s (the coupling must act)");
    expect(grains_dp > 1e6 * bound_at, "the grains' momentum changed by " + sci(grains_dp) + " kg m/s, not far above the round-off bound " + sci(bound_at));
    expect(contacts > 0 && overlap < 1, "contacts " + std::to_string(contacts) + ", largest overlap / s " + sci(overlap) + " (below 1: no centre reaches a grain)");
    if (size > 1) {
      expect(gsent > 0, "no water particle went to another rank's grain");
      expect(gback > 0, "no reaction went back to another rank");
    }
    std::printf("five resolved grains in the streaming block, %d ranks: %d steps of %s s, up to %lld contacts (largest overlap / s %s), %lld "
                "particles sent to other ranks' grains, %lld reactions back; water velocities %s m/s (reordered serial runs %s, bound %s), "
                "positions %s m (%s, bound %s); grains %s m/s (%s, bound %s), %s m (%s, bound %s); largest grain velocity change %s m/s; "
                "grains' momentum change %s kg m/s, water's misses minus it by %s kg m/s (bound %s)\n",
                size, steps, sci(dt).c_str(), contacts, sci(overlap).c_str(), gsent, gback, sci(dvw).c_str(), sci(spread_vw).c_str(),
                sci(bound_vw).c_str(), sci(dxw).c_str(), sci(spread_xw).c_str(), sci(bound_xw).c_str(), sci(dvg).c_str(), sci(spread_vg).c_str(),
                sci(bound_vg).c_str(), sci(dxg).c_str(), sci(spread_xg).c_str(), sci(bound_xg).c_str(), sci(moved).c_str(), sci(grains_dp).c_str(),
                sci(drift).c_str(), sci(bound_at).c_str());
  }

  // ---- bad input: refused on every rank by name, value and range ----
  {
    Water w1 = water(25);
    if (rank == 0) fill_water(w1);
    SphD s1(world, w1);
    Grains g1 = grains();
    if (rank == 0) fill_grains(g1);
    DemD d1(world, g1);
    const std::string early = invalid_argument_of([&] { Coupled bad(world, s1, d1, coupling::SphDemPenalty{}); });
    expect(names_all(early, {"layer_builds() of the water decomposition", "= 0", "distribute()"}), "a coupling before the water's distribute() is refused by name: '" + early + "'");
    s1.distribute();
    const std::string early_g = invalid_argument_of([&] { Coupled bad(world, s1, d1, coupling::SphDemPenalty{}); });
    expect(names_all(early_g, {"layer_builds() of the grain decomposition", "= 0", "distribute()"}), "a coupling before the grains' distribute() is refused by name: '" + early_g + "'");
    d1.distribute();
    Coupled c1(world, s1, d1, coupling::SphDemPenalty{});
    const std::string zero = invalid_argument_of([&] { c1.step(0.0); });
    expect(names_all(zero, {"dt_s", "0", "finite and > 0"}), "a zero step is refused by name: '" + zero + "'");
    const std::string nan = invalid_argument_of([&] { c1.step(std::numeric_limits<real>::quiet_NaN()); });
    expect(names_all(nan, {"dt_s", "nan", "finite and > 0"}), "a NaN step is refused by name: '" + nan + "'");
    if (size > 1) {
      const std::string split = invalid_argument_of([&] { c1.step(rank == 0 ? 1e-8 : 2e-8); });
      expect(names_all(split, {"dt_s", "the same on every rank"}), "steps that differ between the ranks are refused: '" + split + "'");
    }
    expect(c1.steps() == 0, "a refused step leaves the coupling where it was");
    const real dt1 = 0.5 * c1.stable_dt();
    expect(c1.step(dt1) == dt1 && c1.steps() == 1, "the coupling steps after the refusals");
    if (rank == 0) std::printf("refused: '%s'; '%s'; '%s'; '%s'\n", early.c_str(), early_g.c_str(), zero.c_str(), nan.c_str());
  }

  int all = 0;
  MPI_Allreduce(&failures, &all, 1, MPI_INT, MPI_SUM, world);
  if (rank == 0) std::printf("%s\n", all == 0 ? "all checks passed" : "FAILED");
  return all == 0 ? 0 : 1;
}
