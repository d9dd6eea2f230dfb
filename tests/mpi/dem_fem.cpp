// mpi: DEM grains against an FEM body across ranks (awj::mpi::DemFemContactDecomposition) on 1, 2
// and 3 ranks, against the one-rank awj::Simulation of the same scene (coupling::DemFemContact
// between a dem::Solver and an fem::Solver, stepped alone on rank 0) as the independent reference:
// - nine garnet grains (R = 100 um, 3 x 3, 100-130 m/s down and 25-70 m/s across, spinning) strike a
//   free steel block (16 x 16 x 4 hexahedra of 50 um, linear elastic, no constraint, no gravity)
//   for 500 steps of the global stable step: every step's dt and contact count, every grain's
//   position, velocity and spin, every node's position and velocity, and every impact record are
//   the serial run's bit for bit. Bit for bit is the claim, not a tolerance: each grain's contacts
//   are evaluated once, by its owner, from the same face states as the serial run, and each node's
//   reactions are summed in the serial order (grain id, then order within the grain) on every rank
//   that holds the node (mpi/dem_fem.hpp);
// - on 2 and 3 ranks faces cross ranks (grains of one rank touch faces another rank owns) and
//   reactions go to other ranks (the test would not test the exchange otherwise);
// - the total momentum of grains and block (owned grains plus owned nodes, summed over the ranks)
//   stays at its initial value within its round-off bound at every step: each step rounds every
//   grain's and node's velocity a few times (the contact impulse, the two half kicks, the
//   drift's position feeds the forces back), each rounding at most eps/2 |m v|, and the momentum
//   sum adds its n eps S (S = sum |m v|; Higham 2002, "Accuracy and stability of numerical
//   algorithms", eq. 4.4): |p - p0| <= (4 k + n) eps S after k steps, S its largest value;
// - a grain placed inside the block (an overlap above max_overlap_fraction R) is raised on every
//   rank as awj::mpi_error naming the rank whose grain it is, before any phase steps.
#include <awj/coupling/dem_fem_contact.hpp>
#include <awj/dem.hpp>
#include <awj/fem.hpp>
#include <awj/mpi/dem_fem.hpp>
#include <awj/simulation.hpp>

#include "check.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

using namespace awj;
using namespace awj_mpi_test;

namespace {
using Law = dem::HertzMindlin;
using Grains = dem::Solver<Law>;
using HG = fem::FlanaganBelytschkoStiffness1981;
using Model = fem::LinearElastic;
using Body = fem::Solver<Model, eos::LinearBulk, HG>;
using DemD = mpi::DemDecomposition<Law>;
using FemD = mpi::FemDecomposition<Model, eos::LinearBulk, HG>;
using Contact = coupling::DemFemContact<Law>;
using Coupled = mpi::DemFemContactDecomposition<Law, DemD, FemD>;


const dem::elastic_material garnet{250e9, 0.27}, steel{210e9, 0.30};
constexpr real R = 100e-6, rho_g = 4100, E_s = 210e9, nu_s = 0.30, rho_s = 7850, h_el = 50e-6;

Grains grains() {
  dem::solver_options o;
  o.max_impact_speed_m_s = 150;
  o.skin_m = 20e-6;
  return Grains(Law(garnet, garnet, 0.7, 0.4), Law(garnet, steel, 0.7, 0.4), dem::NoRolling{}, o);
}
// 3 x 3 grains over the block's top face (z = 0), each at its own height, speed and spin
void fill(Grains& g, bool inside = false) {
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      const vec3 x((0.15 + 0.25 * i) * 1e-3, (0.15 + 0.25 * j) * 1e-3, R + (2 + 3 * (i + 2 * j)) * 1e-6);
      const vec3 v(45.0 * (1 - i) + 25, 30.0 * (j - 1) + 10, -100.0 - 10 * i - 5 * j);
      g.add_grain(inside && i == 2 && j == 2 ? vec3(x.x(), x.y(), 0.2 * R) : x, v, R, rho_g, vec3(2e5 * (j - 1), -1e5 * (i - 1), 3e5));
    }
}
fem::hex_mesh block() { return fem::box_mesh(vec3(0, 0, -4 * h_el), vec3(16 * h_el, 16 * h_el, 4 * h_el), {16, 16, 4}); }
// the point loads of 100 um grains on 50 um one-point hexahedra excite hourglass modes the
// stiffness form holds elastically; the hourglass checks are lifted as in the one-rank tests
// (tests/unit/coupling/test_dem_fem.cpp)
fem::solver_options body_options() {
  fem::solver_options o;
  o.hourglass_energy_limit = o.hourglass_kinetic_limit = 1e6;
  return o;
}
Model model() { return Model(E_s, nu_s); }
eos::LinearBulk bulk() { return eos::LinearBulk::from_E_nu(rho_s, E_s, nu_s); }
Contact contact() { return Contact(Law(garnet, steel, 0.7, 0.4)); }

bool same_impact(const dem::wall_impact& a, const dem::wall_impact& b) {
  return a.grain_id == b.grain_id && same_bits(a.time_s, b.time_s) && a.face == b.face && a.region == b.region &&
         same_bits(a.position_m, b.position_m) && same_bits(a.normal_speed_m_s, b.normal_speed_m_s) &&
         same_bits(a.tangential_speed_m_s, b.tangential_speed_m_s) && same_bits(a.angle_rad, b.angle_rad) &&
         same_bits(a.grain_mass_kg, b.grain_mass_kg) && same_bits(a.grain_diameter_m, b.grain_diameter_m);
}
}  // namespace

int main(int argc, char** argv) {
  mpi::environment env(argc, argv);
  const MPI_Comm world = env.comm();
  const int rank = env.rank(), size = env.size();
  rank_of_world = rank;
  constexpr int steps = 500;

  // ---- nine grains on a free block, against the one-rank Simulation ----
  {
    Grains gs = grains();
    if (rank == 0) fill(gs);
    DemD dd(world, gs);
    dd.distribute();
    FemD fd(world, block(), model(), bulk(), HG{}, fem::NoDamage{}, body_options());
    Coupled c(world, dd, fd, contact());
    // the reference: the same scene stepped alone on rank 0
    Grains g1 = grains();
    fill(g1);
    Simulation serial(none{}, std::move(g1), Body(block(), model(), bulk(), HG{}, fem::NoDamage{}, body_options()), contact());
    std::vector<dem::wall_impact> want;
    const auto [p0, s0] = c.momentum_kg_m_s();
    real scale = s0, drift = 0, bound_at_worst = 0;
    long long dt_differ = 0, contacts_differ = 0, touched = 0;
    for (int k = 0; k < steps; ++k) {
      const real dt = c.step();
      const long long n = c.contacts();
      if (rank == 0) {
        const real dt1 = serial.step();
        if (!same_bits(dt, dt1)) ++dt_differ;
        if (static_cast<long long>(serial.coupling<0>().contacts()) != n) ++contacts_differ;
        serial.coupling<0>().take_impacts(want);
      }
      if (n > 0) ++touched;
      const auto [p, s] = c.momentum_kg_m_s();
      scale = std::max(scale, s);
      const real terms = static_cast<real>(fd.global_node_count() + 9);
      const real bound = (4.0 * (k + 1) + terms) * std::numeric_limits<real>::epsilon() * scale;
      if (k == 0 || (p - p0).norm() * bound_at_worst > drift * bound) {
        drift = (p - p0).norm();
        bound_at_worst = bound;
      }
      expect((p - p0).norm() <= bound, "step " + std::to_string(k) + ": momentum drift " + sci((p - p0).norm()) + " kg m/s above its bound " + sci(bound));
    }
    const auto got = c.gather_impacts(0);
    const auto gstate = dd.gather(0);
    const auto x = fd.gather_positions(0), v = fd.gather_velocities(0);
    long long rf = c.remote_faces(), rr = c.remote_reactions(), grf = 0, grr = 0, mig = dd.migrations(), gmig = 0;
    MPI_Reduce(&rf, &grf, 1, MPI_LONG_LONG, MPI_SUM, 0, world);
    MPI_Reduce(&rr, &grr, 1, MPI_LONG_LONG, MPI_SUM, 0, world);
    MPI_Reduce(&mig, &gmig, 1, MPI_LONG_LONG, MPI_SUM, 0, world);
    if (rank == 0) {
      expect(dt_differ == 0, std::to_string(dt_differ) + " steps differ from the serial run's");
      expect(contacts_differ == 0, std::to_string(contacts_differ) + " steps' contact counts differ from the serial run's");
      expect(touched > 50, "the grains were in contact for " + std::to_string(touched) + " steps (the scene must be resolved over many)");
      const auto& sg = serial.dem().grains();
      const auto sid = sg.span<field::id>();
      const auto sx = sg.span<field::position<3>>();
      const auto sv = sg.span<field::velocity<3>>();
      const auto sw = sg.span<dem::grain_field::angular_velocity>();
      expect(gstate.size() == sid.size(), "every grain owned once: " + std::to_string(gstate.size()) + " of " + std::to_string(sid.size()));
      std::size_t gd = 0;
      for (std::size_t i = 0; i < std::min(gstate.size(), sid.size()); ++i)
        if (gstate[i].id != sid[i] || !same_bits(gstate[i].x, sx[i]) || !same_bits(gstate[i].v, sv[i]) || !same_bits(gstate[i].w, sw[i])) ++gd;
      expect(gd == 0, std::to_string(gd) + " grains differ from the serial run");
      const auto& sb = serial.fem();
      std::size_t nd = 0;
      expect(x.size() == static_cast<std::size_t>(sb.node_count()), "every node owned once");
      for (index_t i = 0; i < std::min<index_t>(sb.node_count(), static_cast<index_t>(x.size())); ++i)
        if (!same_bits(x[i], sb.positions()[i]) || !same_bits(v[i], sb.velocities()[i])) ++nd;
      expect(nd == 0, std::to_string(nd) + " nodes differ from the serial run");
      expect(got.size() == want.size() && want.size() >= 9, std::to_string(got.size()) + " impacts against the serial run's " + std::to_string(want.size()));
      std::size_t id = 0;
      for (std::size_t i = 0; i < std::min(got.size(), want.size()); ++i)
        if (!same_impact(got[i], want[i])) ++id;
      expect(id == 0, std::to_string(id) + " impacts differ from the serial run's");
      if (size > 1) {
        expect(grf > 0, "no face reached a grain of another rank");
        expect(grr > 0, "no reaction went to another rank");
      }
      std::printf("nine grains on a free block, %d ranks: %d steps, %lld in contact, %zu impacts, %lld faces and %lld reactions across ranks, "
                  "%lld grain migrations; grains, nodes and impacts bit for bit: %s; largest momentum drift %s kg m/s (bound %s)\n",
                  size, steps, touched, got.size(), grf, grr, gmig, gd == 0 && nd == 0 && id == 0 ? "yes" : "no", sci(drift).c_str(),
                  sci(bound_at_worst).c_str());
    }
  }

  // ---- a grain inside the block: raised on every rank ----
  {
    Grains gs = grains();
    if (rank == 0) fill(gs, true);
    DemD dd(world, gs);
    dd.distribute();
    FemD fd(world, block(), model(), bulk(), HG{}, fem::NoDamage{}, body_options());
    Coupled c(world, dd, fd, contact());
    std::string msg;
    try {
      c.step();
    } catch (const mpi_error& e) {
      msg = e.what();
    }
    expect(msg.find("rank ") != std::string::npos && msg.find("overlap") != std::string::npos && msg.find("grain id 8") != std::string::npos,
           "the overlap of grain 8 is raised on every rank with the rank: '" + msg + "'");
    if (rank == 0) std::printf("a grain inside the block: %s\n", msg.c_str());
  }

  int all = 0;
  MPI_Allreduce(&failures, &all, 1, MPI_INT, MPI_SUM, world);
  if (rank == 0) std::printf("%s\n", all == 0 ? "all checks passed" : "FAILED");
  return all == 0 ? 0 : 1;
}
