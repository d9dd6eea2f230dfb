// mpi: a wear map across ranks (awj::mpi::WearMapDecomposition) fed by the DEM across ranks
// (awj::mpi::DemDecomposition) on 1, 2 and 3 ranks, against the one-rank run as the independent
// reference (dem::Solver stepped alone on rank 0, its impacts added to a wear::WearMap in the order
// it reports them):
// - 64 grains (radii 0.45-0.5 mm, a stream of 0.8 m/s along x with random velocities up to 0.5
//   m/s, gravity) fall on a triangulated plate (a dem::MeshWall of 192 triangles) for 600 steps,
//   the impacts taken every 20 steps on every rank and added to the decomposed map: every face's
//   volume and impact count, gathered on rank 0, is the one-rank map's bit for bit. Bit for bit is
//   the claim: each face is owned by one rank, which adds its events in the one-rank order (time,
//   then grain id: dem::Solver reports a step's impacts per grain in id order);
// - conservation: the total impact count over the ranks is the number of impacts the one-rank run
//   reports (each impact summed once, none lost), and the total volume equals the sum of every
//   event's volume from the law, computed here event by event, within the round-off of summing n
//   terms in another order, n eps sum |v| (Higham 2002, "Accuracy and stability of numerical
//   algorithms", eq. 4.4);
// - on 2 and 3 ranks events go to another rank's faces (else the routing is not tested);
// - an event on a face outside the mesh, given on the last rank only, is raised on every rank as
//   awj::mpi_error naming that rank and the face, and no map changes.
#include <awj/dem.hpp>
#include <awj/mpi/dem.hpp>
#include <awj/mpi/wear.hpp>
#include <awj/wear.hpp>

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
using Solver = dem::Solver<dem::HertzMindlin>;
using Decomposition = mpi::DemDecomposition<dem::HertzMindlin>;
using Law = wear::Finnie1960;

namespace {

const dem::elastic_material garnet_soft{1e7, 0.3};
constexpr double spacing = 1.05e-3;

// the plate z = 0 over [-2, 10] x [-2, 6] mm, 12 x 8 squares of two triangles, normals up
geometry::TriangleMesh plate() {
  geometry::TriangleMesh m;
  const int nx = 12, ny = 8;
  for (int j = 0; j <= ny; ++j)
    for (int i = 0; i <= nx; ++i) m.vertices.push_back(vec3(-2e-3 + 1e-3 * i, -2e-3 + 1e-3 * j, 0));
  auto v = [&](int i, int j) { return static_cast<index_t>(j * (nx + 1) + i); };
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      m.triangles.push_back({v(i, j), v(i + 1, j), v(i + 1, j + 1)});
      m.triangles.push_back({v(i, j), v(i + 1, j + 1), v(i, j + 1)});
    }
  return m;
}
Solver solver() {
  dem::solver_options o;
  o.gravity_m_s2 = vec3(0, 0, -9.81);
  o.max_impact_speed_m_s = 2.0;
  o.skin_m = 5e-5;
  Solver s(dem::HertzMindlin(garnet_soft, garnet_soft, 0.5, 0.5), dem::HertzMindlin(garnet_soft, garnet_soft, 0.5, 0.5), {}, o);
  s.add_wall(dem::MeshWall(plate()));
  return s;
}
void fill(Solver& s) {
  lcg u{1618033988};
  for (int k = 0; k < 2; ++k)
    for (int j = 0; j < 4; ++j)
      for (int i = 0; i < 8; ++i) {
        const vec3 x = spacing * vec3(i + 0.5, j + 0.5, k + 0.6);
        const vec3 v(0.8 + u() - 0.5, u() - 0.5, u() - 1.0);
        s.add_grain(x, v, 0.45e-3 + 0.05e-3 * u(), 4000);
      }
}
Law law() { return Law(1e9); }
}  // namespace

int main(int argc, char** argv) {
  mpi::environment env(argc, argv);
  const MPI_Comm world = env.comm();
  const int rank = env.rank(), size = env.size();
  rank_of_world = rank;
  constexpr int steps = 600, batch = 20;

  {
    Solver s = solver();
    if (rank == 0) fill(s);
    Decomposition d(world, s);
    d.distribute();
    mpi::WearMapDecomposition<Law> wd(world, plate(), law());
    Solver serial = solver();
    fill(serial);
    wear::WearMap<Law> want(plate(), law());
    std::vector<dem::wall_impact> all_serial;
    for (int k = 0; k < steps; ++k) {
      const real dt = d.stable_dt();
      d.step(dt);
      if (rank == 0) serial.step(dt);
      if ((k + 1) % batch == 0) {
        std::vector<dem::wall_impact> mine;
        d.take_impacts(mine);
        wd.add_all(mine);
        if (rank == 0) {
          std::vector<dem::wall_impact> b;
          serial.take_impacts(b);
          want.add_all(b);
          all_serial.insert(all_serial.end(), b.begin(), b.end());
        }
      }
    }
    const wear::WearMap<Law> got = wd.gather(0);
    const real total = wd.total_volume_m3();
    const long long count = wd.total_impacts();
    long long sent = wd.sent_elsewhere(), gsent = 0;
    MPI_Reduce(&sent, &gsent, 1, MPI_LONG_LONG, MPI_SUM, 0, world);
    if (rank == 0) {
      std::size_t differ = 0, worn = 0;
      for (index_t f = 0; f < want.num_faces(); ++f) {
        if (!same_bits(got.volume_m3(f), want.volume_m3(f)) || got.impacts(f) != want.impacts(f)) ++differ;
        if (want.volume_m3(f) > 0) ++worn;
      }
      expect(differ == 0, std::to_string(differ) + " faces' volumes or impact counts differ from the one-rank map");
      expect(worn >= 10, "the stream wore " + std::to_string(worn) + " faces (the scene must spread its impacts)");
      expect(count == static_cast<long long>(all_serial.size()),
             std::to_string(count) + " impacts summed against the one-rank run's " + std::to_string(all_serial.size()));
      // the volume of every event from the law, summed here in the serial order
      real sum = 0, abs_sum = 0;
      for (const auto& e : all_serial) {
        const real v = law().volume_m3(wear::to_impact(e));
        sum += v;
        abs_sum += std::abs(v);
      }
      const real bound = static_cast<real>(all_serial.size() + want.num_faces()) * std::numeric_limits<real>::epsilon() * abs_sum;
      expect(sum > 0 && std::abs(total - sum) <= bound,
             "total volume " + sci(total) + " against the events' sum " + sci(sum) + " (bound " + sci(bound) + ")");
      if (size > 1) expect(gsent > 0, "no event went to another rank's face");
      std::printf("64 grains on a plate, %d ranks: %d steps, %zu impacts on %zu worn faces, %lld routed to another rank; faces bit for bit: %s; "
                  "total volume %s m3, against the events' sum: %s (bound %s)\n",
                  size, steps, all_serial.size(), worn, gsent, differ == 0 ? "yes" : "no", sci(total).c_str(), sci(std::abs(total - sum)).c_str(),
                  sci(bound).c_str());
    }
  }

  // ---- a bad face on the last rank: raised on every rank, nothing added ----
  {
    mpi::WearMapDecomposition<Law> wd(world, plate(), law());
    std::vector<dem::wall_impact> mine;
    dem::wall_impact ok{0.0, 1, 3, -1, vec3::Zero(), 1.0, 1.0, 0.785, 1e-6, 1e-3};
    mine.push_back(ok);
    if (rank == size - 1) {
      dem::wall_impact bad = ok;
      bad.face = 9999;
      mine.push_back(bad);
    }
    std::string msg;
    try {
      wd.add_all(mine);
    } catch (const mpi_error& e) {
      msg = e.what();
    }
    expect(msg.find("rank " + std::to_string(size - 1)) != std::string::npos && msg.find("9999") != std::string::npos,
           "a bad face on the last rank is raised on every rank naming it: '" + msg + "'");
    expect(wd.total_impacts() == 0, "nothing was added");
    if (rank == 0) std::printf("a bad face on rank %d: %s\n", size - 1, msg.c_str());
  }

  int all = 0;
  MPI_Allreduce(&failures, &all, 1, MPI_INT, MPI_SUM, world);
  if (rank == 0) std::printf("%s\n", all == 0 ? "all checks passed" : "FAILED");
  return all == 0 ? 0 : 1;
}
