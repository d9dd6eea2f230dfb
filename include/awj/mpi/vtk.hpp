// awj/mpi/vtk.hpp: particle frames of a decomposition as parallel VTK files: one .vtu piece per
// rank (its owned particles), a .pvtu naming the pieces, and a .pvd series of the .pvtu frames
// kept by rank 0. Needs MPI; not part of <awj/awj.hpp>.
//
//   io::vtk_points<3> piece(owned_positions);  piece.vector("velocity_m_s", owned_velocities);
//   awj::mpi::save_pvtu(comm, piece, dir, "grains_000010");   // collective
//   if (rank == 0) { series.add(t, "grains_000010.pvtu"); series.save(dir / "grains.pvd"); }
//
// Each rank writes <stem>_<rank>.vtu whole (io::write_file_atomic); once every piece is written,
// rank 0 writes <stem>.pvtu (whole): the point fields' names, types and components as its own
// piece declares them (every rank builds its piece with the same fields) and one <Piece> per rank.
// ParaView and VTK's vtkXMLPUnstructuredGridReader read it as one data set. A failure on any
// rank (a piece that cannot be written) is raised on every rank as awj::mpi_error naming the rank
// and the file, and rank 0 writes no .pvtu then.
#pragma once
#include <mpi.h>

#include <filesystem>
#include <string>

#include "../io/atomic_file.hpp"
#include "../io/vtk.hpp"
#include "exchange.hpp"

namespace awj::mpi {

/// The file of rank r's piece of the frame `stem`.
inline std::string pvtu_piece_name(const std::string& stem, int r) { return stem + "_" + std::to_string(r) + ".vtu"; }

/// Collective: this rank's piece as <dir>/<stem>_<rank>.vtu, then, from rank 0, <dir>/<stem>.pvtu
/// listing every rank's piece. dir must exist (or be creatable by rank 0) on a file system every
/// rank sees.
template <int Dim>
void save_pvtu(MPI_Comm comm, const io::vtk_points<Dim>& piece, const std::filesystem::path& dir, const std::string& stem) {
  int rank = 0, size = 1;
  MPI_Comm_rank(comm, &rank);
  MPI_Comm_size(comm, &size);
  std::string failure;
  try {
    if (rank == 0) std::filesystem::create_directories(dir);
  } catch (const std::exception& e) {
    failure = detail::failure_at(rank, dir, e);
  }
  detail::raise_everywhere(comm, failure);
  const std::filesystem::path mine = dir / pvtu_piece_name(stem, rank);
  try {
    piece.save(mine);
  } catch (const std::exception& e) {
    failure = detail::failure_at(rank, mine, e);
  }
  detail::raise_everywhere(comm, failure);
  const std::filesystem::path all = dir / (stem + ".pvtu");
  if (rank == 0) {
    try {
      std::string s = "<?xml version=\"1.0\"?>\n<VTKFile type=\"PUnstructuredGrid\" version=\"0.1\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n"
                      "<PUnstructuredGrid GhostLevel=\"0\">\n<PPointData>\n";
      for (const auto& a : piece.arrays())
        s += std::string("<PDataArray type=\"") + a.type + "\" Name=\"" + io::detail::xml_escaped(a.name) + "\" NumberOfComponents=\"" +
             std::to_string(a.components) + "\"/>\n";
      s += "</PPointData>\n<PPoints>\n<PDataArray type=\"Float64\" NumberOfComponents=\"3\"/>\n</PPoints>\n";
      for (int r = 0; r < size; ++r) s += "<Piece Source=\"" + io::detail::xml_escaped(pvtu_piece_name(stem, r)) + "\"/>\n";
      s += "</PUnstructuredGrid>\n</VTKFile>\n";
      io::write_file_atomic(all, s);
    } catch (const std::exception& e) {
      failure = detail::failure_at(rank, all, e);
    }
  }
  detail::raise_everywhere(comm, failure);
}

}  // namespace awj::mpi
