// mpi: the FEM solver across ranks (awj::mpi::FemDecomposition) on 1, 2 and 3 ranks, against the
// one-rank solver as the independent reference (fem::Solver stepped alone on rank 0, with its own
// energy-balance and hourglass checks on):
// - a Johnson-Cook steel block (12 x 4 x 4 mm, 12 x 4 x 4 hexahedra, long along x so RCB cuts
//   across x) on a fixed base, struck on the middle of its top face by a punch (a prescribed
//   velocity of 60 m/s on the top nodes with 4 mm <= x <= 8 mm, across the cuts), 300 steps of
//   the automatic step: every node's position and velocity and every element's stress, pressure
//   and plastic strain are the serial run's bit for bit, and so is the step. Bit for bit is the
//   claim, not a tolerance: each node sums its elements' forces in ascending global element id
//   on every rank that holds it (mpi/fem.hpp), so no round-off differs;
// - the global energies (kinetic, internal, hourglass, eroded) equal the serial run's sums of the
//   same terms to the round-off of summing them in another order: |sum - sum'| <= n eps sum |t|
//   (n terms, eps = 2^-52; Higham 2002, "Accuracy and stability of numerical algorithms", eq. 4.4);
// - a Taylor bar (a quarter of a 7.62 mm x 25.4 mm round bar, 336 hexahedra, symmetry planes x = 0
//   and y = 0) hitting a rigid wall at 208 m/s, 200 steps: the same, bit for bit, and the energies;
//   run_until to 3.3 us lands on the serial run_until's time and states bit for bit;
// - the same block with erosion at a plastic strain of 0.12 for 500 steps: the eroded elements are
//   the serial run's (and, on 2 and 3 ranks, owned by more than one rank: erosion across a
//   partition boundary), the states stay bit for bit, the union of the ranks' live surfaces is the
//   serial surface face for face, and the eroded mass and energies equal the serial totals to the
//   round-off bound above;
// - a checkpoint of that run written on size - 1 ranks (1 on one rank) at step 250 and resumed on
//   all the ranks (2 -> 3 in the 3-rank test, 1 -> 2 in the 2-rank test): the 250 steps after the
//   restart give the uninterrupted serial run's states bit for bit; a piece with one byte flipped
//   and a missing piece are refused on every rank as awj::mpi_error naming the rank and the file;
// - a corner node driven at 10^6 m/s breaks an instability check on the ranks holding its element
//   only; it is raised on every rank as awj::mpi_error with the lowest such rank's message, naming
//   the element by its global id; a rigid sphere (its contact does not run across ranks), wrong element weights and a mesh with
//   fewer elements than ranks are refused by name.
#include <awj/fem/solver.hpp>
#include <awj/mpi/fem.hpp>

#include "check.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <set>
#include <string>
#include <vector>

#include <unistd.h>

using namespace awj;
using namespace awj_mpi_test;
using Model = fem::JohnsonCook1983;
using Decomposition = mpi::FemDecomposition<Model>;
using Solver = fem::Solver<Model>;

namespace {

constexpr double rho = 7830.0, punch_m_s = 60.0;
fem::hex_mesh block() { return fem::box_mesh(vec3::Zero(), vec3(12e-3, 4e-3, 4e-3), {12, 4, 4}); }
Model steel() { return Model(Model::parameters{}); }
eos::LinearBulk bulk() { return eos::LinearBulk::from_E_nu(rho, Model::parameters{}.E_Pa, Model::parameters{}.poisson); }
fem::solver_options options(double erosion) {
  fem::solver_options o;
  o.erosion_plastic_strain = erosion;
  return o;
}
// the scene, by position, on a solver of either kind
void set_up(Solver& s) {
  s.fix(s.nodes_where([](const vec3& p) { return p.z() < 1e-9; }), fem::dof_all);
  s.prescribe_velocity(s.nodes_where([](const vec3& p) { return p.z() > 4e-3 - 1e-9 && p.x() > 4e-3 - 1e-9 && p.x() < 8e-3 + 1e-9; }),
                       fem::dof_all, vec3(0, 0, -punch_m_s));
}

struct element_row {
  vec3 diag, off, pe;  // (s_xx, s_yy, s_zz), (s_xy, s_xz, s_yz), (p, plastic strain, alive)
};
element_row row_of(const Solver& s, index_t e) {
  const mat3& d = s.deviatoric_stress_Pa(e);
  return {vec3(d(0, 0), d(1, 1), d(2, 2)), vec3(d(0, 1), d(0, 2), d(1, 2)), vec3(s.pressure_Pa(e), s.plastic_strain(e), s.alive(e) ? 1.0 : 0.0)};
}

// rank 0: the distributed states against the serial solver's, node by node and element by element
void compare(Decomposition& d, const Solver& serial, const std::string& what) {
  const auto x = d.gather_positions(0), v = d.gather_velocities(0);
  const auto& s = d.solver();
  const auto diag = d.gather_elements(0, [&](index_t e) { return row_of(s, e).diag; });
  const auto off = d.gather_elements(0, [&](index_t e) { return row_of(s, e).off; });
  const auto pe = d.gather_elements(0, [&](index_t e) { return row_of(s, e).pe; });
  if (d.rank() != 0) return;
  expect(x.size() == static_cast<std::size_t>(serial.node_count()), what + ": every node is owned by one rank");
  expect(diag.size() == static_cast<std::size_t>(serial.element_count()), what + ": every element is owned by one rank");
  if (x.size() != static_cast<std::size_t>(serial.node_count()) || diag.size() != static_cast<std::size_t>(serial.element_count())) return;
  std::size_t nd = 0, ed = 0;
  double worst = 0;
  for (index_t i = 0; i < serial.node_count(); ++i) {
    if (!same_bits(x[i], serial.positions()[i]) || !same_bits(v[i], serial.velocities()[i])) ++nd;
    worst = std::max(worst, (x[i] - serial.positions()[i]).norm());
  }
  for (index_t e = 0; e < serial.element_count(); ++e) {
    const auto r = row_of(serial, e);
    if (!same_bits(diag[e], r.diag) || !same_bits(off[e], r.off) || !same_bits(pe[e], r.pe)) ++ed;
  }
  expect(nd == 0, what + ": " + std::to_string(nd) + " nodes differ from the serial run (largest position difference " + sci(worst) + " m)");
  expect(ed == 0, what + ": " + std::to_string(ed) + " elements' stress or plastic strain differ from the serial run");
}

// |a - b| <= n eps sum|t| (the round-off of a sum of n terms in another order)
void expect_sum(double got, double want, double abs_sum, std::size_t n, const std::string& what) {
  const double bound = static_cast<double>(n) * std::numeric_limits<double>::epsilon() * abs_sum;
  expect(std::abs(got - want) <= bound, what + ": " + sci(got) + " against the serial " + sci(want) + " (bound " + sci(bound) + ")");
}

void compare_energies(const Decomposition& d, const Solver& s, const std::string& what) {
  const auto g = d.energies();
  if (d.rank() != 0) return;
  double ke = 0, ie = 0, hg = 0, aie = 0, ahg = 0;
  for (index_t i = 0; i < s.node_count(); ++i) ke += 0.5 * s.nodal_masses()[i] * s.velocities()[i].squaredNorm();
  for (index_t e = 0; e < s.element_count(); ++e)
    if (s.alive(e)) {
      ie += s.internal_energy_J(e), aie += std::abs(s.internal_energy_J(e));
      hg += s.hourglass_energy_J(e), ahg += std::abs(s.hourglass_energy_J(e));
    }
  const auto n = static_cast<std::size_t>(s.element_count());
  expect(ke > 0 && ie > 0, what + ": the block moves and deforms");
  expect_sum(g.kinetic_J, ke, ke, static_cast<std::size_t>(s.node_count()), what + ": kinetic energy");
  expect_sum(g.internal_J, ie, aie, n, what + ": internal energy");
  expect_sum(g.hourglass_J, hg, ahg, n, what + ": hourglass energy");
  const auto& er = s.eroded();
  expect(g.eroded_elements == er.elements, what + ": " + std::to_string(g.eroded_elements) + " eroded elements against the serial " +
                                               std::to_string(er.elements));
  expect_sum(g.eroded_mass_kg, er.mass_kg, er.mass_kg, n, what + ": eroded mass");
  expect_sum(g.eroded_internal_J, er.internal_energy_J, std::abs(er.internal_energy_J) + 1e-300, n, what + ": eroded internal energy");
  expect_sum(g.eroded_kinetic_J, er.kinetic_energy_J, er.kinetic_energy_J, 8 * n, what + ": eroded kinetic energy");
  std::printf("%s on %d ranks: kinetic %.17g J (serial %.17g), internal %.17g J (serial %.17g), %lld eroded, eroded kinetic %.17g J (serial %.17g)\n",
              what.c_str(), d.size(), g.kinetic_J, ke, g.internal_J, ie, static_cast<long long>(g.eroded_elements), g.eroded_kinetic_J,
              er.kinetic_energy_J);
}

// the union of the ranks' owned live surfaces on rank 0, as sorted quads
std::multiset<std::array<index_t, 5>> quads(const std::vector<fem::surface_face>& f) {
  std::multiset<std::array<index_t, 5>> r;
  for (const auto& q : f) {
    std::array<index_t, 5> k{q.n[0], q.n[1], q.n[2], q.n[3], q.element};
    std::sort(k.begin(), k.begin() + 4);
    r.insert(k);
  }
  return r;
}
std::vector<fem::surface_face> gather_surface(MPI_Comm comm, Decomposition& d) {
  const auto mine = d.owned_surface_faces();
  const int nb = static_cast<int>(mine.size() * sizeof(fem::surface_face));
  std::vector<int> counts(static_cast<std::size_t>(d.size())), displs(static_cast<std::size_t>(d.size()));
  MPI_Gather(&nb, 1, MPI_INT, counts.data(), 1, MPI_INT, 0, comm);
  int total = 0;
  for (int r = 0; d.rank() == 0 && r < d.size(); ++r) displs[static_cast<std::size_t>(r)] = total, total += counts[static_cast<std::size_t>(r)];
  std::vector<fem::surface_face> all(static_cast<std::size_t>(total) / sizeof(fem::surface_face));
  MPI_Gatherv(mine.data(), nb, MPI_BYTE, all.data(), counts.data(), displs.data(), MPI_BYTE, 0, comm);
  return all;
}

template <class F>
void expect_refused(MPI_Comm comm, F f, const std::string& name, const std::string& what) {
  std::string msg;
  try {
    f();
  } catch (const std::exception& e) {
    msg = e.what();
  }
  expect(msg.find(name) != std::string::npos, what + " is refused naming " + name + " (got: " + (msg.empty() ? "no error" : msg) + ")");
  MPI_Barrier(comm);
}
}  // namespace

int main(int argc, char** argv) {
  mpi::environment env(argc, argv);
  const MPI_Comm world = MPI_COMM_WORLD;
  int rank = 0, size = 1;
  MPI_Comm_rank(world, &rank);
  MPI_Comm_size(world, &size);
  rank_of_world = rank;

  // ---- the punch without erosion: 300 steps bit for bit ----
  {
    constexpr int steps = 300;
    Solver serial(block(), steel(), bulk(), fem::FlanaganBelytschkoViscous1981(), fem::NoDamage(), options(std::numeric_limits<double>::infinity()));
    set_up(serial);
    if (rank == 0)
      for (int k = 0; k < steps; ++k) serial.step();
    Decomposition d(world, block(), steel(), bulk(), fem::FlanaganBelytschkoViscous1981(), fem::NoDamage(), options(std::numeric_limits<double>::infinity()));
    set_up(d.solver());
    if (size > 1) {
      int ghosts = static_cast<int>(d.ghost_element_count()), any = 0;
      MPI_Allreduce(&ghosts, &any, 1, MPI_INT, MPI_MIN, world);
      expect(any > 0, "every rank holds ghost elements (the cuts cross the block)");
    }
    std::printf("rank %d: %lld owned elements, %lld ghost elements, %lld halo nodes\n", rank, static_cast<long long>(d.owned_element_count()),
                static_cast<long long>(d.ghost_element_count()), static_cast<long long>(d.halo_node_count()));
    for (int k = 0; k < steps; ++k) d.step();
    double t = d.solver().time_s();
    if (rank == 0) expect(same_bits(t, serial.time_s()), "the time after 300 global steps is the serial run's (" + sci(t) + " s)");
    compare(d, serial, "punch, " + std::to_string(steps) + " steps");
    compare_energies(d, serial, "punch");
  }

  // ---- a Taylor bar on a rigid wall: symmetry planes x = 0 and y = 0, the wall at z = 0 ----
  {
    constexpr int steps = 200;
    constexpr double R = 3.81e-3;
    auto bar = [] { return fem::quarter_cylinder_mesh(R, 25.4e-3, 3, 2, 16, 0.0, fem::grading{2.0, fem::grading::end::min}); };
    auto bar_set_up = [](Solver& s) {
      s.symmetry_plane(0, 0.0, 1e-9 * R);
      s.symmetry_plane(1, 0.0, 1e-9 * R);
      s.rigid_wall(2, 0.0, +1);
      s.set_velocity(vec3(0, 0, -208.0));
    };
    Solver serial(bar(), steel(), bulk());
    bar_set_up(serial);
    if (rank == 0)
      for (int k = 0; k < steps; ++k) serial.step();
    Decomposition d(world, bar(), steel(), bulk());
    bar_set_up(d.solver());
    for (int k = 0; k < steps; ++k) d.step();
    compare(d, serial, "Taylor bar, " + std::to_string(steps) + " steps");
    compare_energies(d, serial, "Taylor bar");
    // run_until, the last step shortened to land on the end time, as the solver's own
    Solver serial_t(bar(), steel(), bulk());
    bar_set_up(serial_t);
    const double t_end = 3.3e-6;
    if (rank == 0) serial_t.run_until(t_end);
    Decomposition dt(world, bar(), steel(), bulk());
    bar_set_up(dt.solver());
    dt.run_until(t_end);
    if (rank == 0) expect(dt.solver().steps() == serial_t.steps() && same_bits(dt.solver().time_s(), serial_t.time_s()),
                          "run_until lands on the serial run's time in its number of steps");
    compare(dt, serial_t, "Taylor bar run_until");
  }

  // ---- erosion across the partition boundaries ----
  {
    constexpr int steps = 500;
    constexpr double erosion = 0.12;
    Solver serial(block(), steel(), bulk(), fem::FlanaganBelytschkoViscous1981(), fem::NoDamage(), options(erosion));
    set_up(serial);
    if (rank == 0)
      for (int k = 0; k < steps; ++k) serial.step();
    Decomposition d(world, block(), steel(), bulk(), fem::FlanaganBelytschkoViscous1981(), fem::NoDamage(), options(erosion));
    set_up(d.solver());
    for (int k = 0; k < steps; ++k) d.step();
    compare(d, serial, "punch with erosion");
    compare_energies(d, serial, "punch with erosion");
    // the ranks owning an eroded element
    int mine = 0;
    for (index_t e = 0; e < d.solver().element_count(); ++e)
      if (d.owns_element(e) && !d.solver().alive(e)) mine = 1;
    int owners = 0;
    MPI_Allreduce(&mine, &owners, 1, MPI_INT, MPI_SUM, world);
    if (rank == 0) expect(serial.eroded().elements > 0, "elements eroded in the serial run (" + std::to_string(serial.eroded().elements) + ")");
    if (size > 1) expect(owners > 1, "eroded elements on " + std::to_string(owners) + " ranks (erosion across a partition boundary)");
    const auto surface = gather_surface(world, d);
    if (rank == 0) {
      const auto got = quads(surface), want = quads(serial.surface_faces());
      expect(got == want, "the ranks' live surfaces (" + std::to_string(got.size()) + " faces) are the serial surface (" +
                              std::to_string(want.size()) + " faces)");
    }
    // ---- a checkpoint written on size - 1 ranks (1 on one rank) at step 250, resumed on all ----
    const int writers = size > 1 ? size - 1 : 1, restart_at = 250;
    // folders unique to this run (rank 0's process id), so that runs at the same time do not meet
    long long pid = static_cast<long long>(getpid());
    MPI_Bcast(&pid, 1, MPI_LONG_LONG, 0, world);
    const std::string tag = std::to_string(size) + "_" + std::to_string(pid);
    const std::filesystem::path dir = std::filesystem::temp_directory_path() / ("awj_mpi_fem_ckpt_" + tag);
    if (rank == 0) std::filesystem::remove_all(dir);
    MPI_Barrier(world);
    {
      MPI_Comm sub = MPI_COMM_NULL;
      MPI_Comm_split(world, rank < writers ? 0 : MPI_UNDEFINED, rank, &sub);
      if (sub != MPI_COMM_NULL) {
        Decomposition w(sub, block(), steel(), bulk(), fem::FlanaganBelytschkoViscous1981(), fem::NoDamage(), options(erosion));
        set_up(w.solver());
        for (int k = 0; k < restart_at; ++k) w.step();
        w.save(dir);
        MPI_Comm_free(&sub);
      }
    }
    MPI_Barrier(world);
    {
      Decomposition r(world, block(), steel(), bulk(), fem::FlanaganBelytschkoViscous1981(), fem::NoDamage(), options(erosion));
      set_up(r.solver());
      r.load(dir);
      expect(r.solver().steps() == restart_at, "the restart resumes at step " + std::to_string(restart_at));
      for (int k = restart_at; k < steps; ++k) r.step();
      const std::string what = "restart written on " + std::to_string(writers) + " ranks and resumed on " + std::to_string(size);
      compare(r, serial, what);
      compare_energies(r, serial, what);
    }
    // a piece with one byte flipped and a missing piece: refused on every rank naming the file
    const std::string last = "piece-" + std::to_string(writers - 1) + ".awjckpt";
    for (int bad = 0; bad < 2; ++bad) {
      const std::filesystem::path broken = std::filesystem::temp_directory_path() / ("awj_mpi_fem_bad_" + tag);
      if (rank == 0) {
        std::filesystem::remove_all(broken);
        std::filesystem::copy(dir, broken);
        if (bad == 0) {
          std::fstream f(broken / last, std::ios::in | std::ios::out | std::ios::binary);
          f.seekg(0, std::ios::end);
          const auto n = static_cast<std::streamoff>(f.tellg());
          f.seekg(n / 2);
          char c = 0;
          f.get(c);
          f.seekp(n / 2);
          f.put(static_cast<char>(c ^ 0x10));
        } else {
          std::filesystem::remove(broken / last);
        }
      }
      MPI_Barrier(world);
      Decomposition r(world, block(), steel(), bulk(), fem::FlanaganBelytschkoViscous1981(), fem::NoDamage(), options(erosion));
      set_up(r.solver());
      std::string msg;
      bool is_mpi = false;
      try {
        r.load(broken);
      } catch (const mpi_error& e) {
        msg = e.what(), is_mpi = true;
      } catch (const std::exception& e) {
        msg = e.what();
      }
      expect(is_mpi && msg.find(last) != std::string::npos && msg.find("rank ") != std::string::npos,
             std::string(bad == 0 ? "a piece with one byte flipped" : "a missing piece") + " is refused on every rank naming the rank and " + last +
                 " (got: " + msg + ")");
      expect(r.solver().steps() == 0, "nothing is loaded from a broken checkpoint");
      MPI_Barrier(world);
      if (rank == 0) std::filesystem::remove_all(broken);
    }
    if (rank == 0) std::filesystem::remove_all(dir);
  }

  // ---- a failure on one rank is raised on every rank ----
  {
    Decomposition d(world, block(), steel(), bulk());
    set_up(d.solver());
    // the corner node at the origin's opposite top corner (x = 0, y = 4, z = 4 mm) at 10^6 m/s
    // along +x: its element inverts in the first step, on the rank(s) holding it only
    const auto corner = d.solver().nodes_where([](const vec3& p) { return (p - vec3(0, 4e-3, 4e-3)).norm() < 1e-9; });
    d.solver().prescribe_velocity(corner, fem::dof_all, vec3(1e6, 0, 0));
    // the lowest rank holding the corner's element: the first to fail (its message is raised)
    int holder = corner.empty() ? size : rank, first = size;
    MPI_Allreduce(&holder, &first, 1, MPI_INT, MPI_MIN, world);
    std::string msg;
    bool is_mpi = false;
    try {
      for (int k = 0; k < 3; ++k) d.step();
    } catch (const mpi_error& e) {
      msg = e.what();
      is_mpi = true;
    } catch (const std::exception& e) {
      msg = e.what();
    }
    // the first check the driven corner breaks (hourglass kinetic energy or the Jacobian) is
    // raised, with the rank's message, on every rank, the same text everywhere
    // naming the corner's element by its global id, 180 (i = 0, j = 3, k = 3 of 12 x 4 x 4)
    const std::string want = "awj: rank " + std::to_string(first) + ": instability at step ";
    expect(is_mpi && msg.rfind(want, 0) == 0 && msg.find("element 180 ") != std::string::npos,
           "a corner driven at 10^6 m/s is raised on every rank as mpi_error starting '" + want + "' naming element 180 (got: " + msg + ")");
    long long len[2] = {static_cast<long long>(msg.size()), -static_cast<long long>(msg.size())}, ext[2];
    MPI_Allreduce(len, ext, 2, MPI_LONG_LONG, MPI_MIN, world);
    expect(ext[0] == -ext[1], "every rank got the same message");
    MPI_Barrier(world);
  }

  // ---- bad input ----
  {
    mpi::fem_options o;
    o.element_weights.assign(5, 1.0);
    expect_refused(world, [&] { Decomposition(world, block(), steel(), bulk(), fem::FlanaganBelytschkoViscous1981(), fem::NoDamage(), {}, o); }, "element_weights.size()",
                   "element weights of the wrong length");
    o.element_weights.assign(192, 1.0);
    o.element_weights[7] = -1.0;
    expect_refused(world, [&] { Decomposition(world, block(), steel(), bulk(), fem::FlanaganBelytschkoViscous1981(), fem::NoDamage(), {}, o); }, "element_weights[7]", "a negative element weight");
    {
      Decomposition d(world, block(), steel(), bulk());
      set_up(d.solver());
      fem::rigid_sphere ball;
      ball.radius_m = 1e-3;
      ball.mass_kg = 1e-3;
      ball.position_m = vec3(6e-3, 2e-3, 5.5e-3);
      d.solver().add_sphere(ball);
      expect_refused(world, [&] { d.step(); }, "rigid spheres", "a rigid sphere on a decomposition");
    }
    if (size > 1)
      expect_refused(world, [&] { Decomposition(world, fem::box_mesh(vec3::Zero(), vec3::Constant(1e-3), {1, 1, 1}), steel(), bulk()); },
                     "mesh element count", "a mesh with fewer elements than ranks");
  }

  int all = 0;
  MPI_Allreduce(&failures, &all, 1, MPI_INT, MPI_SUM, world);
  if (rank == 0) std::printf(all ? "%d failures\n" : "all passed\n", all);
  return all ? 1 : 0;
}
