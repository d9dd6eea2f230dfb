// mpi: particle frames of a decomposition as parallel VTK files (awj::mpi::save_pvtu): 256 grains
// of a DemDecomposition, spread by rank 0 and stepped 20 times, written at steps 0 and 20 as one
// .vtu piece per rank (its owned grains, with their velocities and ids) and a .pvtu per frame,
// with the .pvd series from rank 0. tests/mpi/check_pvtu.py then reads the series with VTK's own
// parallel reader (vtkXMLPUnstructuredGridReader) and checks that each frame holds every grain
// once (the total count, the ids 0..255 each once) with the fields declared; here, a piece that
// cannot be written (its file is a folder) is raised on every rank naming the rank and the file.
//   test_mpi_vtk <folder>
#include <awj/dem.hpp>
#include <awj/io/vtk.hpp>
#include <awj/mpi/dem.hpp>
#include <awj/mpi/vtk.hpp>

#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

using namespace awj;
using Solver = dem::Solver<dem::HertzMindlin>;
using Decomposition = mpi::DemDecomposition<dem::HertzMindlin>;

namespace {
const dem::elastic_material garnet_soft{1e7, 0.3};
io::vtk_points<3> piece_of(Decomposition& d) {
  const auto& g = d.solver().grains();
  const auto x = g.span<field::position<3>>();
  const auto v = g.span<field::velocity<3>>();
  const auto id = g.span<field::id>();
  std::vector<vec3> px, pv;
  std::vector<awj::id_t> pid;
  for (std::size_t i = 0; i < x.size(); ++i)
    if (d.owned()[i]) px.push_back(x[i]), pv.push_back(v[i]), pid.push_back(id[i]);
  io::vtk_points<3> p(px);
  p.vector("velocity_m_s", pv).integer("id", pid);
  return p;
}
}  // namespace

int main(int argc, char** argv) {
  mpi::environment env(argc, argv);
  const MPI_Comm world = env.comm();
  const int rank = env.rank(), size = env.size();
  if (argc < 2) return 2;
  const std::filesystem::path out = argv[1];
  dem::solver_options o;
  o.max_impact_speed_m_s = 2.0;
  o.skin_m = 5e-5;
  o.box = {vec3::Zero(), vec3::Constant(8 * 1.05e-3), {true, true, true}};
  Solver s(dem::HertzMindlin(garnet_soft, garnet_soft, 0.5, 0.5), dem::HertzMindlin(garnet_soft, garnet_soft, 0.5, 0.5), {}, o);
  if (rank == 0)
    for (int k = 0; k < 4; ++k)
      for (int j = 0; j < 8; ++j)
        for (int i = 0; i < 8; ++i) s.add_grain(1.05e-3 * vec3(i + 0.5, j + 0.5, 2 * k + 0.5), vec3(0.8, 0.1 * (j - 4), 0.05 * (i - 4)), 0.45e-3, 4000);
  Decomposition d(world, s);
  d.distribute();
  const real dt = d.stable_dt();
  io::pvd_series series;
  int failures = 0;
  for (int k = 0; k <= 20; ++k) {
    if (k % 20 == 0) {
      char stem[32];
      std::snprintf(stem, sizeof stem, "grains_%06d", k);
      mpi::save_pvtu(world, piece_of(d), out, stem);
      if (rank == 0) {
        series.add(k * dt, std::string(stem) + ".pvtu");
        series.save(out / "grains.pvd");
      }
    }
    if (k < 20) d.step(dt);
  }
  // a piece that cannot be written: its file is a folder on the last rank
  std::filesystem::create_directories(out / "bad");
  if (rank == size - 1) std::filesystem::create_directories(out / "bad" / mpi::pvtu_piece_name("frame", size - 1));
  MPI_Barrier(world);
  std::string msg;
  try {
    mpi::save_pvtu(world, piece_of(d), out / "bad", "frame");
  } catch (const mpi_error& e) {
    msg = e.what();
  }
  const std::string want = "rank " + std::to_string(size - 1);
  if (msg.find(want) == std::string::npos || msg.find(mpi::pvtu_piece_name("frame", size - 1)) == std::string::npos) {
    std::printf("FAIL (rank %d): an unwritable piece is raised naming %s and its file: '%s'\n", rank, want.c_str(), msg.c_str());
    ++failures;
  }
  if (std::filesystem::exists(out / "bad" / "frame.pvtu")) {
    std::printf("FAIL (rank %d): a .pvtu was written for a frame with a missing piece\n", rank);
    ++failures;
  }
  if (rank == 0) std::printf("an unwritable piece: %s\n", msg.c_str());
  int all = 0;
  MPI_Allreduce(&failures, &all, 1, MPI_INT, MPI_SUM, world);
  return all == 0 ? 0 : 1;
}
