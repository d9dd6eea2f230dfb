// awj/io/vtk.hpp: VTK XML output for ParaView: point clouds (.vtu, particles), triangle surfaces
// (.vtp, walls with per-face fields such as wear depth), meshes of cells (.vtu, the FEM solids)
// and time series (.pvd). Binary: the XML header names each array, and the arrays follow in one
// raw appended block (<AppendedData encoding="raw">, each array a UInt64 byte count and then its
// values, in the machine's byte order, which the header states). Values are written exactly
// (Float64 for reals, the integer type of the data for ids and classes). Written whole
// (temporary file + rename). 2D positions are written with z = 0.
#pragma once
#include <array>
#include <bit>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <ranges>
#include <span>
#include <string>
#include <type_traits>
#include <vector>

#include "../core/types.hpp"
#include "atomic_file.hpp"

namespace awj::io {

namespace detail {
/// VTK's name of the element type T (Float64, Int64, UInt8, ...).
template <class T>
constexpr const char* vtk_type_name() {
  if constexpr (std::is_same_v<T, double>) return "Float64";
  else if constexpr (std::is_same_v<T, float>) return "Float32";
  else if constexpr (std::is_integral_v<T> && std::is_signed_v<T>) {
    static_assert(sizeof(T) == 1 || sizeof(T) == 2 || sizeof(T) == 4 || sizeof(T) == 8);
    if constexpr (sizeof(T) == 1) return "Int8";
    else if constexpr (sizeof(T) == 2) return "Int16";
    else if constexpr (sizeof(T) == 4) return "Int32";
    else return "Int64";
  } else {
    static_assert(std::is_integral_v<T> && std::is_unsigned_v<T>, "VTK arrays hold reals or integers");
    if constexpr (sizeof(T) == 1) return "UInt8";
    else if constexpr (sizeof(T) == 2) return "UInt16";
    else if constexpr (sizeof(T) == 4) return "UInt32";
    else return "UInt64";
  }
}
/// One data array: its VTK type, components and raw bytes (tuples in order).
struct named_array {
  std::string name;
  const char* type;
  int components;
  std::string bytes;
};
template <class T>
named_array make_array(std::string name, int components, std::span<const T> values) {
  named_array a{std::move(name), vtk_type_name<T>(), components, std::string(values.size_bytes(), '\0')};
  if (!values.empty()) std::memcpy(a.bytes.data(), values.data(), values.size_bytes());
  return a;
}
template <int Dim>
std::vector<double> flatten(std::span<const vec<Dim>> v) {
  std::vector<double> d;
  d.reserve(v.size() * 3);
  for (const auto& x : v)
    for (int k = 0; k < 3; ++k) d.push_back(k < Dim ? static_cast<double>(x[k]) : 0.0);
  return d;
}
inline std::string xml_escaped(const std::string& s) {
  std::string o;
  for (char c : s) {
    switch (c) {
      case '&': o += "&amp;"; break;
      case '<': o += "&lt;"; break;
      case '>': o += "&gt;"; break;
      case '"': o += "&quot;"; break;
      default: o += c;
    }
  }
  return o;
}
/// A VTK XML document with raw appended data: array() writes a DataArray element that points into
/// the appended block and appends the array there; finish() closes the document.
class appended_document {
 public:
  explicit appended_document(const char* type) {
    xml_ = std::string("<?xml version=\"1.0\"?>\n<VTKFile type=\"") + type + "\" version=\"1.0\" byte_order=\"" +
           (std::endian::native == std::endian::little ? "LittleEndian" : "BigEndian") + "\" header_type=\"UInt64\">\n";
  }
  void text(const std::string& s) { xml_ += s; }
  void array(const named_array& a) {
    xml_ += "<DataArray type=\"" + std::string(a.type) + "\"";
    if (!a.name.empty()) xml_ += " Name=\"" + xml_escaped(a.name) + "\"";
    xml_ += " NumberOfComponents=\"" + std::to_string(a.components) + "\" format=\"appended\" offset=\"" +
            std::to_string(data_.size()) + "\"/>\n";
    const std::uint64_t n = a.bytes.size();
    data_.append(reinterpret_cast<const char*>(&n), sizeof n);
    data_ += a.bytes;
  }
  void arrays(const std::vector<named_array>& as) {
    for (const auto& a : as) array(a);
  }
  std::string finish(const char* type) const {
    return xml_ + "</" + type + ">\n<AppendedData encoding=\"raw\">\n_" + data_ + "\n</AppendedData>\n</VTKFile>\n";
  }

 private:
  std::string xml_, data_;
};
/// Cells of one VTK type with `nodes` nodes each: connectivity, offsets and types arrays.
inline void put_cells(appended_document& d, std::span<const std::int64_t> connectivity, std::size_t cells, int nodes,
                      std::uint8_t vtk_cell_type) {
  std::vector<std::int64_t> offsets(cells);
  for (std::size_t i = 0; i < cells; ++i) offsets[i] = static_cast<std::int64_t>((i + 1) * static_cast<std::size_t>(nodes));
  const std::vector<std::uint8_t> types(cells, vtk_cell_type);
  d.array(make_array<std::int64_t>("connectivity", 1, connectivity));
  d.array(make_array<std::int64_t>("offsets", 1, offsets));
  d.array(make_array<std::uint8_t>("types", 1, types));
}
}  // namespace detail

/// Particles as a VTK unstructured grid of vertices (.vtu), with point fields: reals (scalar,
/// vector) and integers (integer: ids, classes, kinds).
template <int Dim>
class vtk_points {
 public:
  explicit vtk_points(std::span<const vec<Dim>> positions) : x_(positions.begin(), positions.end()) {}
  vtk_points& scalar(std::string name, std::span<const double> v) {
    check(name, v.size());
    arrays_.push_back(detail::make_array<double>(std::move(name), 1, v));
    return *this;
  }
  vtk_points& vector(std::string name, std::span<const vec<Dim>> v) {
    check(name, v.size());
    const auto d = detail::flatten<Dim>(v);
    arrays_.push_back(detail::make_array<double>(std::move(name), 3, d));
    return *this;
  }
  /// An integer field (a contiguous range: std::vector, std::span), written with the type of its
  /// values (id_t: UInt64, std::uint8_t: UInt8).
  template <class R>
    requires std::ranges::contiguous_range<R> && std::is_integral_v<std::ranges::range_value_t<R>>
  vtk_points& integer(std::string name, const R& values) {
    using T = std::ranges::range_value_t<R>;
    const std::span<const T> v(std::ranges::data(values), std::ranges::size(values));
    check(name, v.size());
    arrays_.push_back(detail::make_array<T>(std::move(name), 1, v));
    return *this;
  }
  std::string str() const {
    const auto n = x_.size();
    detail::appended_document d("UnstructuredGrid");
    d.text("<UnstructuredGrid>\n<Piece NumberOfPoints=\"" + std::to_string(n) + "\" NumberOfCells=\"" + std::to_string(n) + "\">\n<PointData>\n");
    d.arrays(arrays_);
    d.text("</PointData>\n<Points>\n");
    const auto p = detail::flatten<Dim>(x_);
    d.array(detail::make_array<double>("", 3, p));
    d.text("</Points>\n<Cells>\n");
    std::vector<std::int64_t> conn(n);
    for (std::size_t i = 0; i < n; ++i) conn[i] = static_cast<std::int64_t>(i);
    detail::put_cells(d, conn, n, 1, 1);  // VTK_VERTEX
    d.text("</Cells>\n</Piece>\n");
    return d.finish("UnstructuredGrid");
  }
  void save(const std::filesystem::path& path) const { write_file_atomic(path, str()); }
  /// The point fields added so far (name, VTK type, components): what a parallel file (.pvtu)
  /// declares for the pieces (awj::mpi::save_pvtu).
  const std::vector<detail::named_array>& arrays() const noexcept { return arrays_; }
  std::size_t size() const noexcept { return x_.size(); }

 private:
  void check(const std::string& name, std::size_t n) const {
    if (n != x_.size()) throw invalid_argument("vtk field '" + name + "' length", n, "the number of points " + std::to_string(x_.size()));
  }
  std::vector<vec<Dim>> x_;
  std::vector<detail::named_array> arrays_;
};

/// A triangle surface as VTK polydata (.vtp) with per-face (cell) fields.
class vtk_surface {
 public:
  vtk_surface(std::span<const vec3> vertices, std::span<const std::array<index_t, 3>> triangles)
      : v_(vertices.begin(), vertices.end()), t_(triangles.begin(), triangles.end()) {
    for (const auto& t : t_)
      for (auto k : t)
        if (k < 0 || static_cast<std::size_t>(k) >= v_.size())
          throw invalid_argument("triangle vertex index", k, "[0, " + std::to_string(v_.size()) + ")");
  }
  vtk_surface& cell_scalar(std::string name, std::span<const double> v) {
    if (v.size() != t_.size()) throw invalid_argument("vtk cell field '" + name + "' length", v.size(), "the number of triangles " + std::to_string(t_.size()));
    cells_.push_back(detail::make_array<double>(std::move(name), 1, v));
    return *this;
  }
  std::string str() const {
    detail::appended_document d("PolyData");
    d.text("<PolyData>\n<Piece NumberOfPoints=\"" + std::to_string(v_.size()) + "\" NumberOfPolys=\"" + std::to_string(t_.size()) + "\">\n<CellData>\n");
    d.arrays(cells_);
    d.text("</CellData>\n<Points>\n");
    const auto p = detail::flatten<3>(v_);
    d.array(detail::make_array<double>("", 3, p));
    d.text("</Points>\n<Polys>\n");
    std::vector<std::int64_t> conn;
    conn.reserve(3 * t_.size());
    for (const auto& t : t_)
      for (auto k : t) conn.push_back(k);
    std::vector<std::int64_t> offsets(t_.size());
    for (std::size_t i = 0; i < t_.size(); ++i) offsets[i] = static_cast<std::int64_t>(3 * (i + 1));
    d.array(detail::make_array<std::int64_t>("connectivity", 1, conn));
    d.array(detail::make_array<std::int64_t>("offsets", 1, offsets));
    d.text("</Polys>\n</Piece>\n");
    return d.finish("PolyData");
  }
  void save(const std::filesystem::path& path) const { write_file_atomic(path, str()); }

 private:
  std::vector<vec3> v_;
  std::vector<std::array<index_t, 3>> t_;
  std::vector<detail::named_array> cells_;
};

/// A mesh of 8-node hexahedra (VTK_HEXAHEDRON, the FEM solids' elements, node order as
/// fem::hex_mesh) as a VTK unstructured grid (.vtu) with point vectors and cell scalars.
class vtk_hex_mesh {
 public:
  vtk_hex_mesh(std::span<const vec3> nodes, std::span<const std::array<index_t, 8>> cells)
      : x_(nodes.begin(), nodes.end()), c_(cells.begin(), cells.end()) {
    for (const auto& c : c_)
      for (auto k : c)
        if (k < 0 || static_cast<std::size_t>(k) >= x_.size())
          throw invalid_argument("hexahedron node index", k, "[0, " + std::to_string(x_.size()) + ")");
  }
  vtk_hex_mesh& point_vector(std::string name, std::span<const vec3> v) {
    if (v.size() != x_.size()) throw invalid_argument("vtk field '" + name + "' length", v.size(), "the number of points " + std::to_string(x_.size()));
    const auto d = detail::flatten<3>(v);
    points_.push_back(detail::make_array<double>(std::move(name), 3, d));
    return *this;
  }
  vtk_hex_mesh& cell_scalar(std::string name, std::span<const double> v) {
    if (v.size() != c_.size()) throw invalid_argument("vtk cell field '" + name + "' length", v.size(), "the number of cells " + std::to_string(c_.size()));
    cells_.push_back(detail::make_array<double>(std::move(name), 1, v));
    return *this;
  }
  std::string str() const {
    detail::appended_document d("UnstructuredGrid");
    d.text("<UnstructuredGrid>\n<Piece NumberOfPoints=\"" + std::to_string(x_.size()) + "\" NumberOfCells=\"" + std::to_string(c_.size()) + "\">\n<PointData>\n");
    d.arrays(points_);
    d.text("</PointData>\n<CellData>\n");
    d.arrays(cells_);
    d.text("</CellData>\n<Points>\n");
    const auto p = detail::flatten<3>(x_);
    d.array(detail::make_array<double>("", 3, p));
    d.text("</Points>\n<Cells>\n");
    std::vector<std::int64_t> conn;
    conn.reserve(8 * c_.size());
    for (const auto& c : c_)
      for (auto k : c) conn.push_back(k);
    detail::put_cells(d, conn, c_.size(), 8, 12);  // VTK_HEXAHEDRON
    d.text("</Cells>\n</Piece>\n");
    return d.finish("UnstructuredGrid");
  }
  void save(const std::filesystem::path& path) const { write_file_atomic(path, str()); }

 private:
  std::vector<vec3> x_;
  std::vector<std::array<index_t, 8>> c_;
  std::vector<detail::named_array> points_, cells_;
};

/// A ParaView time series (.pvd) listing frames by simulated time. Rewritten whole on each save(),
/// so it always lists the frames written so far.
class pvd_series {
 public:
  void add(double time_s, std::string relative_file) { frames_.emplace_back(time_s, std::move(relative_file)); }
  std::size_t size() const noexcept { return frames_.size(); }
  std::string str() const {
    std::string s = "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\">\n<Collection>\n";
    for (const auto& [t, f] : frames_) {
      char buf[32];
      std::snprintf(buf, sizeof buf, "%.9g", t);
      s += std::string("<DataSet timestep=\"") + buf + "\" part=\"0\" file=\"" + f + "\"/>\n";
    }
    s += "</Collection>\n</VTKFile>\n";
    return s;
  }
  void save(const std::filesystem::path& path) const { write_file_atomic(path, str()); }

 private:
  std::vector<std::pair<double, std::string>> frames_;
};

}  // namespace awj::io
