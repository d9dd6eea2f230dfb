// mpi: SPH water against an FEM body across ranks (awj::mpi::SphFemPenaltyDecomposition) on 1, 2
// and 3 ranks, against the one-rank awj::Simulation of the same scene (coupling::SphFemPenalty
// between an sph::Solver and an fem::Solver, stepped alone on rank 0) as the reference:
// - a water block (12 x 6 x 4 particles of 50 um at 250, 10 and -40 m/s) strikes a free steel
//   block (16 x 16 x 4 hexahedra of 50 um, linear elastic, no constraint, no gravity; the oblique
//   impact of tests/unit/coupling/test_sph_fem.cpp) and slides along it across the water's cuts,
//   150 steps of a fixed dt (half the initial global stable step, the same in every run; every
//   step it is checked to stay below the decomposition's stable_dt()). The water's cuts are kept
//   and its ghost skin is thin, so its layer is built again every few steps and particles in
//   contact become ghosts of ranks that did not hold them (their contact memory must follow);
// - every water particle's and node's velocity and position agree with the serial run's within
//   4 times the largest difference between the serial run and the serial runs with the water's
//   store in other orders (reordered every step, every 7 steps, and the particles added in
//   reverse order): the same kind of perturbation, every sum in another order (the SPH's pair
//   sums, and the nodes' coupling forces, summed in the particles' store order by the serial
//   coupling and in particle-id order across ranks) with the flow's own amplification of it,
//   plus the rounding of one value (eps |v|, eps |x|). The measured differences are 0.5 to 1.1
//   of that spread (docs/mpi.md); 4 is the allowance for the decomposition's perturbation being
//   larger than the references';
// - after every step every ghost copy's velocity is its owner's bit for bit (the contact kicks
//   every copy alike, from the owner's memory);
// - the decomposition's stable_dt() is the same on every rank and within 1e-12 of the serial
//   run's, the precision to which sph::Solver::step takes a step as its stable step (it is a
//   minimum of functions of states that agree to round-off);
// - on 2 and 3 ranks faces go to other ranks' water and reactions to other ranks' nodes;
// - at every step the body's momentum change is minus the water's within the round-off bound
//   (4 k + n) eps S after k steps (n terms, S = sum |m v|; Higham 2002, "Accuracy and stability
//   of numerical algorithms", eq. 4.4), while the body's momentum change is more than 1e6 times
//   that bound: a reaction not returned to the nodes' holders, or given twice, fails;
// - a water particle placed past the block's surface is raised on every rank as awj::mpi_error
//   naming the rank and the particle, before any phase steps;
// - a coupling made before the water's distribute(), a negative or infinite step and (on several
//   ranks) steps that differ between the ranks are refused on every rank as awj::invalid_argument
//   naming the parameter, its value and its range, and the coupling steps afterwards.
#include <awj/coupling/sph_fem_penalty.hpp>
#include <awj/fem.hpp>
#include <awj/mpi/fem.hpp>
#include <awj/mpi/sph.hpp>
#include <awj/mpi/sph_fem_penalty.hpp>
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

namespace {
using Water = sph::Solver<3, sph::WendlandC2<3>, eos::Tait, sph::MolteniColagrossi2009>;
using SphD = mpi::SphDecomposition<3, sph::WendlandC2<3>, eos::Tait, sph::MolteniColagrossi2009>;
using HG = fem::FlanaganBelytschkoStiffness1981;
using Model = fem::LinearElastic;
using Body = fem::Solver<Model, eos::LinearBulk, HG>;
using FemD = mpi::FemDecomposition<Model, eos::LinearBulk, HG>;
using Coupled = mpi::SphFemPenaltyDecomposition<SphD, FemD>;

constexpr real dx = 50e-6, rho_w = 1000, c0 = 1480, E_s = 210e9, nu_s = 0.30, rho_s = 7850, h_el = 50e-6;
constexpr int nx = 12, ny = 6, nz = 4, n_water = nx * ny * nz;
const vec3 v_water(250, 10, -40);

Water water(int reorder_every) {
  sph::solver_options<3> s;
  s.dx_m = dx;
  s.h_m = 1.3 * dx;
  s.alpha = 0.1;
  s.reorder_every = reorder_every;
  return Water({}, eos::Tait(rho_w, c0), sph::MolteniColagrossi2009(0.1), s);
}
// the block of water over the steel block, its lowest layer 0.6 dx above z = 0 (the contact
// begins at s = dx / 2); inside: one particle 0.2 dx below the surface. The particle of lattice
// index q = (i ny + j) nz + k gets id q, or N - 1 - q when added in reverse order (reversed: the
// same particles, every store and pair sum in another order).
void fill_water(Water& w, bool inside = false, bool reversed = false) {
  const real x0 = 0.1 * 16 * h_el, y0 = 0.5 * (16 * h_el - ny * dx);
  for (int q0 = 0; q0 < n_water; ++q0) {
    const int q = reversed ? n_water - 1 - q0 : q0;
    const int i = q / (ny * nz), j = (q / nz) % ny, k = q % nz;
    const bool sunk = inside && i == nx - 1 && j == ny - 1 && k == 0;
    w.add_fluid_particle(vec3(x0 + (i + 0.5) * dx, y0 + (j + 0.5) * dx, sunk ? -0.2 * dx : 0.6 * dx + k * dx), v_water);
  }
}
fem::hex_mesh block() { return fem::box_mesh(vec3(0, 0, -4 * h_el), vec3(16 * h_el, 16 * h_el, 4 * h_el), {16, 16, 4}); }
// the water's point loads are under-resolved on the elements as the grains' are: the hourglass
// checks lifted, as in tests/unit/coupling/test_sph_fem.cpp
fem::solver_options body_options() {
  fem::solver_options o;
  o.hourglass_energy_limit = o.hourglass_kinetic_limit = 1e6;
  return o;
}
Model model() { return Model(E_s, nu_s); }
eos::LinearBulk bulk() { return eos::LinearBulk::from_E_nu(rho_s, E_s, nu_s); }
Body plate() { return Body(block(), model(), bulk(), HG{}, fem::NoDamage{}, body_options()); }

using Sim = Simulation<Water, none, Body, coupling::SphFemPenalty>;
Sim serial(int reorder_every, bool reversed = false) {
  Water w = water(reorder_every);
  fill_water(w, false, reversed);
  return Sim(std::move(w), none{}, plate(), coupling::SphFemPenalty{});
}
struct state {
  std::vector<vec3> xw, vw, xn, vn;  // water by id, nodes by index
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
  out.xn.assign(s.fem().positions().begin(), s.fem().positions().end());
  out.vn.assign(s.fem().velocities().begin(), s.fem().velocities().end());
  return out;
}
// The ghost copies whose velocity is not their owner's bit for bit (on rank 0; elsewhere 0): the
// contact kicks every copy of a particle alike. Collective.
long long ghosts_apart(MPI_Comm comm, SphD& d) {
  struct row {
    awj::id_t id;
    std::int32_t owned;
    double v[3];
  };
  std::vector<row> mine;
  const auto& s = d.solver();
  for (std::size_t j = 0; j < s.size(); ++j)
    mine.push_back({s.ids()[j], static_cast<std::int32_t>(d.owned()[j]), {s.velocities()[j][0], s.velocities()[j][1], s.velocities()[j][2]}});
  int rank = 0, size = 1;
  MPI_Comm_rank(comm, &rank);
  MPI_Comm_size(comm, &size);
  const int nb = static_cast<int>(mine.size() * sizeof(row));
  std::vector<int> counts(static_cast<std::size_t>(size)), displs(static_cast<std::size_t>(size));
  MPI_Gather(&nb, 1, MPI_INT, counts.data(), 1, MPI_INT, 0, comm);
  int total = 0;
  if (rank == 0)
    for (int r = 0; r < size; ++r) displs[static_cast<std::size_t>(r)] = total, total += counts[static_cast<std::size_t>(r)];
  std::vector<row> all(static_cast<std::size_t>(total) / sizeof(row));
  MPI_Gatherv(mine.data(), nb, MPI_BYTE, all.data(), counts.data(), displs.data(), MPI_BYTE, 0, comm);
  std::vector<const row*> owner(all.size(), nullptr);
  for (const row& r : all)
    if (r.owned) owner.at(static_cast<std::size_t>(r.id)) = &r;
  long long apart = 0;
  for (const row& r : all)
    if (!r.owned && std::memcmp(r.v, owner.at(static_cast<std::size_t>(r.id))->v, sizeof r.v) != 0) ++apart;
  return apart;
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
  constexpr double eps = std::numeric_limits<double>::epsilon();

  // ---- a water block on a free steel block, against the one-rank Simulation ----
  {
    Water ws = water(25);
    if (rank == 0) fill_water(ws);
    // a thin ghost skin and the first cuts kept: the water's layer is built again every few steps
    // and the sliding water crosses the cuts, so particles in contact change ranks and become
    // ghosts of ranks that did not hold them (their contact memory must follow them)
    mpi::sph_options so;
    so.ghost_skin = 0.05;
    so.rebalance_threshold = std::numeric_limits<real>::infinity();
    SphD sd(world, ws, so);
    sd.distribute();
    FemD fd(world, block(), model(), bulk(), HG{}, fem::NoDamage{}, body_options());
    Coupled c(world, sd, fd, coupling::SphFemPenalty{});
    // the references, stepped alongside on rank 0 for the stable steps: the serial run and three
    // with the water's store reordered at other steps (every 1, 3 and 7 steps)
    Sim a = serial(25), b1 = serial(1), b7 = serial(7), br = serial(25, true);
    Sim* bs[3] = {&b1, &b7, &br};
    const real dt = 0.5 * c.stable_dt();
    a.set_max_dt(dt);
    for (Sim* b : bs) b->set_max_dt(dt);
    const auto m0 = c.momentum_parts();
    real scale = m0.water_scale_kg_m_s + m0.body_scale_kg_m_s, worst_ratio = 0, drift = 0, bound_at = 0, body_dp = 0;
    real dt_rel = 0, dt_min = std::numeric_limits<real>::infinity();
    long long dt_split = 0;
    long long touched = 0, contacts = 0, ghost_steps = 0;
    real overlap = 0;
    const real terms = static_cast<real>(n_water + fd.global_node_count());
    for (int k = 0; k < steps; ++k) {
      const real dt_c = c.stable_dt();
      double lo = dt_c, hi = dt_c;
      MPI_Allreduce(MPI_IN_PLACE, &lo, 1, MPI_DOUBLE, MPI_MIN, world);
      MPI_Allreduce(MPI_IN_PLACE, &hi, 1, MPI_DOUBLE, MPI_MAX, world);
      if (!same_bits(lo, hi)) ++dt_split;
      dt_min = std::min(dt_min, dt_c);
      expect(dt <= dt_c, "step " + std::to_string(k) + ": the fixed step " + sci(dt) + " s is above the stable step " + sci(dt_c));
      if (rank == 0) {
        // the stable step is a minimum over the particles of functions of their states, which
        // agree with the serial run's to round-off: the two agree to round-off too, and within
        // 1e-12 of it, the precision to which sph::Solver::step takes a step as its stable step
        // (dt <= stable_dt (1 + 1e-12))
        const real da = a.stable_dt();
        dt_rel = std::max(dt_rel, std::abs(dt_c - da) / da);
        expect(std::abs(dt_c - da) <= 1e-12 * da, "step " + std::to_string(k) + ": stable step " + sci(dt_c) + " s against the serial " + sci(da));
        expect(a.step() == dt, "the serial run takes the fixed step");
        for (Sim* b : bs) expect(b->step() == dt, "the reordered serial runs take the fixed step");
      }
      c.step(dt);
      const auto t = c.last_evaluation();
      if (t.contacts > 0) ++touched;
      contacts = std::max(contacts, t.contacts);
      overlap = std::max(overlap, t.max_overlap_ratio);
      const auto m = c.momentum_parts();
      scale = std::max(scale, m.water_scale_kg_m_s + m.body_scale_kg_m_s);
      const real bound = (4.0 * (k + 1) + terms) * eps * scale;
      const vec3 dw = m.water_kg_m_s - m0.water_kg_m_s, db = m.body_kg_m_s - m0.body_kg_m_s;
      const real miss = (dw + db).norm();
      if (miss / bound >= worst_ratio) worst_ratio = miss / bound, drift = miss, bound_at = bound;
      body_dp = std::max(body_dp, db.norm());
      ghost_steps += ghosts_apart(world, sd) > 0 ? 1 : 0;
      expect(miss <= bound, "step " + std::to_string(k) + ": the body's momentum change " + sci(db.norm()) + " misses minus the water's " +
                                sci(dw.norm()) + " by " + sci(miss) + " kg m/s, above its bound " + sci(bound));
    }
    const auto wg = sd.gather(0);
    const auto xn = fd.gather_positions(0), vn = fd.gather_velocities(0);
    long long rf = c.remote_faces(), rr = c.remote_reactions(), grf = 0, grr = 0, layers = sd.layer_builds(), mig = sd.migrations(), gmig = 0;
    MPI_Reduce(&rf, &grf, 1, MPI_LONG_LONG, MPI_SUM, 0, world);
    MPI_Reduce(&rr, &grr, 1, MPI_LONG_LONG, MPI_SUM, 0, world);
    MPI_Reduce(&mig, &gmig, 1, MPI_LONG_LONG, MPI_SUM, 0, world);
    if (rank == 0) {
      const state sa = of(a);
      double svw = 0, sxw = 0, svn = 0, sxn = 0;  // the largest difference of a reordered run
      for (Sim* b : bs) {
        const state sb = of(*b, b == &br);
        svw = std::max(svw, largest(sa.vw, sb.vw)), sxw = std::max(sxw, largest(sa.xw, sb.xw));
        svn = std::max(svn, largest(sa.vn, sb.vn)), sxn = std::max(sxn, largest(sa.xn, sb.xn));
      }
      state got;
      got.xw.resize(sa.xw.size()), got.vw.resize(sa.vw.size());
      expect(wg.size() == sa.vw.size() && xn.size() == sa.xn.size(), "every particle and node owned once");
      for (const auto& w : wg) got.xw.at(static_cast<std::size_t>(w.id)) = w.x, got.vw.at(static_cast<std::size_t>(w.id)) = w.v;
      got.xn = xn, got.vn = vn;
      const double vmax = v_water.norm() + 10, xmax = 16 * h_el * 1.5;
      const double bvw = 4 * svw + eps * vmax, bxw = 4 * sxw + eps * xmax, bvn = 4 * svn + eps * vmax, bxn = 4 * sxn + eps * xmax;
      const double dvw = largest(got.vw, sa.vw), dxw = largest(got.xw, sa.xw), dvn = largest(got.vn, sa.vn), dxn = largest(got.xn, sa.xn);
      expect(dvw <= bvw, "water velocities " + sci(dvw) + " m/s from the serial run (bound " + sci(bvw) + ")");
      expect(dxw <= bxw, "water positions " + sci(dxw) + " m from the serial run (bound " + sci(bxw) + ")");
      expect(dvn <= bvn, "node velocities " + sci(dvn) + " m/s from the serial run (bound " + sci(bvn) + ")");
      expect(dxn <= bxn, "node positions " + sci(dxn) + " m from the serial run (bound " + sci(bxn) + ")");
      expect(dt_split == 0, std::to_string(dt_split) + " stable steps differ between the ranks");
      expect(ghost_steps == 0, "in " + std::to_string(ghost_steps) + " steps some ghost copy's velocity was not its owner's bit for bit");
      expect(touched > 50, "the water was in contact for " + std::to_string(touched) + " steps (the impact must be resolved over many)");
      expect(overlap < 1, "largest overlap / s " + sci(overlap) + " (below 1: no centre reaches the surface)");
      expect(body_dp > 1e6 * bound_at, "the body's momentum changed by " + sci(body_dp) + " kg m/s, not far above the round-off bound " + sci(bound_at));
      if (size > 1) {
        expect(grf > 0, "no face reached another rank's water");
        expect(grr > 0, "no reaction went to another rank");
        expect(layers > 1, "the water's layer was not built again (the contact memory must follow the particles)");
      }
      std::printf("a water block on a free steel block, %d ranks: %d steps of %s s (stable step at least %s s), %lld in contact, up to %lld "
                  "contacts (largest overlap / s %s), %lld faces and %lld reactions across ranks, %lld layer builds, %lld migrations; "
                  "water velocities %s m/s (reordered serial runs %s, bound %s), positions %s m (%s, bound %s); nodes %s m/s (%s, bound %s), "
                  "%s m (%s, bound %s); stable step within %s of the serial; body momentum change %s kg m/s, water's misses minus it by %s "
                  "kg m/s (bound %s)\n",
                  size, steps, sci(dt).c_str(), sci(dt_min).c_str(), touched, contacts, sci(overlap).c_str(), grf, grr, layers, gmig,
                  sci(dvw).c_str(), sci(svw).c_str(), sci(bvw).c_str(), sci(dxw).c_str(), sci(sxw).c_str(), sci(bxw).c_str(), sci(dvn).c_str(),
                  sci(svn).c_str(), sci(bvn).c_str(), sci(dxn).c_str(), sci(sxn).c_str(), sci(bxn).c_str(), sci(dt_rel).c_str(), sci(body_dp).c_str(),
                  sci(drift).c_str(), sci(bound_at).c_str());
    }
  }

  // ---- a water particle past the surface: raised on every rank ----
  {
    Water ws = water(25);
    if (rank == 0) fill_water(ws, true);
    SphD sd(world, ws);
    sd.distribute();
    FemD fd(world, block(), model(), bulk(), HG{}, fem::NoDamage{}, body_options());
    Coupled c(world, sd, fd, coupling::SphFemPenalty{});
    std::string msg;
    try {
      c.step();
    } catch (const mpi_error& e) {
      msg = e.what();
    }
    const std::string id = "water particle id " + std::to_string((nx - 1) * ny * nz + (ny - 1) * nz);
    expect(msg.find("rank ") != std::string::npos && msg.find(id) != std::string::npos && msg.find("overlap") != std::string::npos,
           "the sunk particle is raised on every rank with the rank: '" + msg + "'");
    if (rank == 0) std::printf("a water particle past the surface: %s\n", msg.c_str());
  }

  // ---- bad input: refused on every rank by name, value and range ----
  {
    Water w1 = water(25);
    if (rank == 0) fill_water(w1);
    SphD s1(world, w1);
    FemD f1(world, block(), model(), bulk(), HG{}, fem::NoDamage{}, body_options());
    const std::string early = invalid_argument_of([&] { Coupled bad(world, s1, f1, coupling::SphFemPenalty{}); });
    expect(names_all(early, {"layer_builds() of the water decomposition", "= 0", "distribute()"}), "a coupling before the water's distribute() is refused by name: '" + early + "'");
    s1.distribute();
    Coupled c1(world, s1, f1, coupling::SphFemPenalty{});
    const std::string neg = invalid_argument_of([&] { c1.step(-1e-9); });
    expect(names_all(neg, {"dt_s", "-1e-09", "finite and > 0"}), "a negative step is refused by name: '" + neg + "'");
    const std::string inf = invalid_argument_of([&] { c1.step(std::numeric_limits<real>::infinity()); });
    expect(names_all(inf, {"dt_s", "inf", "finite and > 0"}), "an infinite step is refused by name: '" + inf + "'");
    if (size > 1) {
      const std::string split = invalid_argument_of([&] { c1.step(rank == size - 1 ? 1e-9 : 2e-9); });
      expect(names_all(split, {"dt_s", "the same on every rank"}), "steps that differ between the ranks are refused: '" + split + "'");
    }
    expect(c1.steps() == 0, "a refused step leaves the coupling where it was");
    const real dt1 = 0.5 * c1.stable_dt();
    expect(c1.step(dt1) == dt1 && c1.steps() == 1, "the coupling steps after the refusals");
    if (rank == 0) std::printf("refused: '%s'; '%s'; '%s'\n", early.c_str(), neg.c_str(), inf.c_str());
  }

  int all = 0;
  MPI_Allreduce(&failures, &all, 1, MPI_INT, MPI_SUM, world);
  if (rank == 0) std::printf("%s\n", all == 0 ? "all checks passed" : "FAILED");
  return all == 0 ? 0 : 1;
}
