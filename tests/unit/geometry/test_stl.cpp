// STL input/output: round trips (binary, ASCII) and one specific error per class of bad input.
#include <doctest/doctest.h>

#include <awj/geometry.hpp>
#include <cstring>
#include <filesystem>
#include <unistd.h>

#include "../approx.hpp"

using namespace awj;
using geometry::parse_stl;

namespace {
geometry::TriangleMesh cube() {
  geometry::TriangleMesh m;
  m.vertices = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};
  m.triangles = {{0, 2, 1}, {0, 3, 2}, {4, 5, 6}, {4, 6, 7}, {0, 1, 5}, {0, 5, 4},
                 {1, 2, 6}, {1, 6, 5}, {2, 3, 7}, {2, 7, 6}, {3, 0, 4}, {3, 4, 7}};
  return m;
}
std::string facet(const vec3& a, const vec3& b, const vec3& c, const char* normal = "0 0 0") {
  char buf[512];
  std::snprintf(buf, sizeof buf, " facet normal %s\n  outer loop\n   vertex %.17g %.17g %.17g\n   vertex %.17g %.17g %.17g\n   vertex %.17g %.17g %.17g\n  endloop\n endfacet\n",
                normal, a[0], a[1], a[2], b[0], b[1], b[2], c[0], c[1], c[2]);
  return buf;
}
std::string ascii_of(const geometry::TriangleMesh& m) {
  std::string s = "solid test\n";
  for (index_t f = 0; f < m.num_faces(); ++f) s += facet(m.corner(f, 0), m.corner(f, 1), m.corner(f, 2));
  return s + "endsolid test\n";
}
bool same_faces(const geometry::TriangleMesh& a, const geometry::TriangleMesh& b, double tol) {
  if (a.num_faces() != b.num_faces()) return false;
  for (index_t f = 0; f < a.num_faces(); ++f)
    for (int k = 0; k < 3; ++k)
      if ((a.corner(f, k) - b.corner(f, k)).norm() > tol) return false;
  return true;
}
}  // namespace

TEST_CASE("geometry: STL ASCII round trip of the nozzle is exact and keeps the regions") {
  const auto nz = geometry::make_nozzle({});
  const auto dir = std::filesystem::temp_directory_path() / ("awj_stl_" + std::to_string(::getpid()));
  geometry::write_stl_ascii(dir / "nozzle.stl", nz.mesh);
  const auto m = geometry::read_stl(dir / "nozzle.stl");
  std::filesystem::remove_all(dir);
  CHECK(m.num_vertices() == nz.mesh.num_vertices());  // welding restores the shared vertices
  CHECK(m.num_faces() == nz.mesh.num_faces());
  CHECK(m.region_names == nz.mesh.region_names);
  // faces come back grouped by region (one solid per region): compare as multisets per region
  for (int r = 0; r < geometry::Nozzle::num_regions; ++r)
    CHECK(geometry::region_area_m2(m, r) == awj::test::rel(geometry::region_area_m2(nz.mesh, r)).epsilon(1e-14));
  CHECK(m.signed_volume() == awj::test::rel(nz.mesh.signed_volume()).epsilon(1e-13));  // %.17g: exact doubles
  CHECK(geometry::check_topology(m).ok());
}

TEST_CASE("geometry: STL binary round trip of the nozzle keeps faces to float precision and the regions") {
  const auto nz = geometry::make_nozzle({});
  const auto dir = std::filesystem::temp_directory_path() / ("awj_stlb_" + std::to_string(::getpid()));
  geometry::write_stl_binary(dir / "nozzle.stl", nz.mesh);
  CHECK(std::filesystem::file_size(dir / "nozzle.stl") == 84 + 50 * static_cast<std::uintmax_t>(nz.mesh.num_faces()));
  const auto m = geometry::read_stl(dir / "nozzle.stl");
  std::filesystem::remove_all(dir);
  CHECK(m.num_vertices() == nz.mesh.num_vertices());
  // float32 keeps 24 bits: |x| < 0.1 m -> error below 0.1 * 2^-24 = 6e-9 m per coordinate.
  CHECK(same_faces(m, nz.mesh, 1.1e-8));
  CHECK(m.region == nz.mesh.region);
  // a cube (coordinates exact in float) comes back bit for bit, also through ASCII
  const auto c = cube();
  CHECK(same_faces(parse_stl(geometry::stl_binary_string(c)), c, 0.0));
  CHECK(same_faces(parse_stl(geometry::stl_ascii_string(c)), c, 0.0));
  CHECK(parse_stl(geometry::stl_binary_string(c)).num_vertices() == 8);
}

TEST_CASE("geometry: STL truncated and malformed files give their specific errors") {
  const auto c = cube();
  const std::string bin = geometry::stl_binary_string(c), asc = ascii_of(c);
  CHECK_THROWS_WITH_AS(parse_stl(bin.substr(0, bin.size() - 7)), doctest::Contains("truncated: the header announces 12 triangles (684 bytes), the file has 677 bytes"), io_error);
  CHECK_THROWS_WITH_AS(parse_stl(bin + "xyz"), doctest::Contains("3 trailing bytes"), io_error);
  CHECK_THROWS_WITH_AS(parse_stl(bin.substr(0, 40)), doctest::Contains("shorter than the 84-byte binary STL header"), io_error);
  CHECK_THROWS_WITH_AS(parse_stl(asc.substr(0, asc.size() / 2)), doctest::Contains("unexpected end of file"), io_error);
  std::string bad = asc;
  bad.replace(bad.find("vertex"), 6, "vertx ");
  CHECK_THROWS_WITH_AS(parse_stl(bad), doctest::Contains("line 4: expected 'vertex', found 'vertx'"), io_error);
  bad = asc;
  bad.replace(bad.find("vertex 0 ") + 7, 1, "0.0.1");
  CHECK_THROWS_WITH_AS(parse_stl(bad), doctest::Contains("expected a number (coordinate), found '0.0.1'"), io_error);
  CHECK_THROWS_WITH_AS(parse_stl(std::string()), doctest::Contains("shorter than the 84-byte"), io_error);
  CHECK_THROWS_WITH_AS(parse_stl("solid x\nendsolid x\n"), doctest::Contains("no triangles"), io_error);
  CHECK_THROWS_WITH_AS(geometry::read_stl("/nonexistent/awj.stl"), doctest::Contains("cannot open"), io_error);
}

TEST_CASE("geometry: STL NaN coordinates are refused with the triangle and where it is") {
  const auto c = cube();
  std::string asc = ascii_of(c);
  const auto at = asc.find("vertex", asc.find("facet", asc.find("facet") + 1));  // second triangle
  asc.replace(at + 7, 1, "nan");
  CHECK_THROWS_WITH_AS(parse_stl(asc), doctest::Contains("triangle 1 (line 11): non-finite coordinate 'nan'"), io_error);
  std::string bin = geometry::stl_binary_string(c);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  std::memcpy(bin.data() + 84 + 50 * 5 + 12 + 4, &nan, 4);  // triangle 5, first corner, y
  CHECK_THROWS_WITH_AS(parse_stl(bin), doctest::Contains("triangle 5 (byte offset 334): non-finite coordinate"), io_error);
}

TEST_CASE("geometry: STL degenerate, duplicate, open, non-manifold and flipped triangles are refused") {
  auto c = cube();
  {  // degenerate: two equal corners
    auto m = c;
    m.triangles.push_back({0, 0, 1});
    CHECK_THROWS_WITH_AS(parse_stl(ascii_of(m)), doctest::Contains("triangle 12 (line 86) is degenerate (two corners coincide)"), io_error);
  }
  {  // degenerate: collinear corners
    auto m = c;
    m.vertices.push_back({0.5, 0, 0});
    m.triangles.push_back({0, 8, 1});
    CHECK_THROWS_WITH_AS(parse_stl(ascii_of(m)), doctest::Contains("is degenerate (zero area: collinear corners)"), io_error);
  }
  {  // duplicate
    auto m = c;
    m.triangles.push_back({2, 1, 0});
    CHECK_THROWS_WITH_AS(parse_stl(ascii_of(m)), doctest::Contains("triangle 12 (line 86) duplicates triangle 0 (line 2)"), io_error);
  }
  {  // open: one face missing opens its three edges
    auto m = c;
    m.triangles.erase(m.triangles.begin() + 3);
    CHECK_THROWS_WITH_AS(parse_stl(ascii_of(m)), doctest::Contains("open edge"), io_error);
    CHECK_THROWS_WITH_AS(parse_stl(ascii_of(m)), doctest::Contains("3 open edge(s) in all: the surface is not closed"), io_error);
    geometry::stl_read_options o;
    o.require_closed = false;
    CHECK(parse_stl(ascii_of(m), "open", o).num_faces() == 11);  // an open patch when asked for
  }
  {  // non-manifold: a fin on an edge
    auto m = c;
    m.vertices.push_back({0.5, -1, -1});
    m.triangles.push_back({0, 1, 8});
    m.triangles.push_back({1, 0, 8});
    geometry::stl_read_options o;
    o.reject_duplicates = false;
    CHECK_THROWS_WITH_AS(parse_stl(ascii_of(m), "fin", o), doctest::Contains("non-manifold edge (0, 0, 0) - (1, 0, 0)"), io_error);
  }
  {  // inconsistent orientation: one face flipped
    auto m = c;
    std::swap(m.triangles[7][1], m.triangles[7][2]);
    CHECK_THROWS_WITH_AS(parse_stl(ascii_of(m)), doctest::Contains("inconsistent orientation"), io_error);
    CHECK_THROWS_WITH_AS(parse_stl(ascii_of(m)), doctest::Contains("triangle 7 (line 51)"), io_error);
  }
  {  // stored normal against the winding
    std::string s = "solid n\n";
    for (index_t f = 0; f < c.num_faces(); ++f) {
      const vec3 n = f == 4 ? -c.normal(f) : c.normal(f);
      char nb[96];
      std::snprintf(nb, sizeof nb, "%g %g %g", n[0], n[1], n[2]);
      s += facet(c.corner(f, 0), c.corner(f, 1), c.corner(f, 2), nb);
    }
    s += "endsolid n\n";
    CHECK_THROWS_WITH_AS(parse_stl(s), doctest::Contains("triangle 4 (line 30): the stored facet normal (-0, 1, -0) points against"), io_error);
  }
}

TEST_CASE("geometry: STL corners that differ by round-off are welded, exact mode keeps them apart") {
  auto c = cube();
  std::string s = "solid w\n";
  for (index_t f = 0; f < c.num_faces(); ++f) {
    const vec3 jitter = vec3(1e-9, -1e-9, 0.5e-9) * static_cast<double>(f % 3);
    s += facet(c.corner(f, 0) + jitter, c.corner(f, 1) + jitter, c.corner(f, 2) + jitter);
  }
  s += "endsolid w\n";
  const auto m = parse_stl(s);  // default tolerance 1e-6 of the diagonal = 1.7e-6
  CHECK(m.num_vertices() == 8);
  CHECK(geometry::check_topology(m).ok());
  geometry::stl_read_options exact;
  exact.weld_tolerance_m = 0;
  CHECK_THROWS_WITH_AS(parse_stl(s, "w", exact), doctest::Contains("open edge"), io_error);
}

TEST_CASE("geometry: STL several ASCII solids become named regions") {
  auto c = cube();
  std::string s = "solid top\n";
  for (index_t f = 0; f < 6; ++f) s += facet(c.corner(f, 0), c.corner(f, 1), c.corner(f, 2));
  s += "endsolid top\nsolid rest\n";
  for (index_t f = 6; f < 12; ++f) s += facet(c.corner(f, 0), c.corner(f, 1), c.corner(f, 2));
  s += "endsolid rest\n";
  const auto m = parse_stl(s);
  REQUIRE(m.region_names.size() == 2);
  CHECK(m.region_names[0] == "top");
  CHECK(m.region_names[1] == "rest");
  CHECK(m.region[5] == 0);
  CHECK(m.region[6] == 1);
}
