#include <doctest/doctest.h>

#include <awj/io/atomic_file.hpp>
#include <awj/io/cli.hpp>
#include <awj/io/csv.hpp>
#include <awj/io/json.hpp>
#include <awj/io/vtk.hpp>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <nlohmann/json.hpp>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <system_error>
#include <vector>

namespace fs = std::filesystem;

static std::string slurp(const fs::path& p) {
  std::ifstream f(p);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

namespace {
// The test program's own scratch folder, removed with everything in it when the program ends.
struct scratch_root {
  fs::path path = fs::temp_directory_path() / ("awj_test_io_" + std::to_string(::getpid()));
  ~scratch_root() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
};
const fs::path& scratch_root_path() {
  static const scratch_root root;
  return root.path;
}
}  // namespace

static fs::path scratch(const char* name) {
  const fs::path d = scratch_root_path() / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

TEST_CASE("io: atomic_file leaves the old file untouched until commit, and no temporary behind") {
  const auto dir = scratch("atomic");
  const auto p = dir / "summary.json";
  awj::io::write_file_atomic(p, "old");
  {
    awj::io::atomic_file f(p);
    f.stream() << "new, but interrupted before commit";
    CHECK(slurp(p) == "old");  // the reader still sees the whole old file while writing
  }  // destroyed without commit: as if the run had been interrupted
  CHECK(slurp(p) == "old");
  {
    awj::io::atomic_file f(p);
    f.stream() << "new";
    f.commit();
  }
  CHECK(slurp(p) == "new");
  std::size_t files = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir)) ++files;
  CHECK(files == 1);  // no *.tmp.* left over
}

TEST_CASE("io: json writes nested objects arrays escapes and null for non-finite numbers") {
  awj::io::json_object inner;
  inner.set("p50", 561.0);
  awj::io::json_object o;
  o.set("name", "a\"b").set("n", 3).set("v", std::vector<double>{1.5, INFINITY, 2.0}).set("bad", NAN).set("inner", inner);
  o.set("n", 4);  // replaced in place: the key keeps its position
  const std::string s = o.dump();
  CHECK(s.find("\"name\": \"a\\\"b\"") != std::string::npos);
  CHECK(s.find("\"n\": 4") != std::string::npos);
  CHECK(s.find("\"n\": 3") == std::string::npos);
  CHECK(s.find("\"bad\": null") != std::string::npos);
  CHECK(s.find("\"p50\": 561") != std::string::npos);
  CHECK(s.find("name") < s.find("\"n\"")); // insertion order
  CHECK(s.find("\"n\"") < s.find("\"v\""));
  // read back by nlohmann's parser: the array's infinity is null as well
  const auto j = nlohmann::json::parse(s);
  REQUIRE(j["v"].size() == 3);
  CHECK(j["v"][0] == 1.5);
  CHECK(j["v"][1].is_null());
  CHECK(j["inner"]["p50"] == 561.0);
}

TEST_CASE("io: json numbers read back as the same doubles") {
  // doubles whose 10- or 15-digit texts are other doubles; std::strtod of the written text (the C
  // library's correctly rounded reader, not nlohmann's) must give each one bit for bit
  const std::vector<double> v{0.1 + 0.2, 1.0 / 3.0, 2.151473046875e-9, 6.02214076e23, -4.9406564584124654e-324,
                              1.7976931348623157e308, 600.0 * (1 + 1e-15)};
  awj::io::json_object o;
  for (std::size_t i = 0; i < v.size(); ++i) o.set("x" + std::to_string(i), v[i]);
  const std::string s = o.dump();
  for (std::size_t i = 0; i < v.size(); ++i) {
    const std::string key = "\"x" + std::to_string(i) + "\": ";
    const auto at = s.find(key);
    REQUIRE(at != std::string::npos);
    const double back = std::strtod(s.c_str() + at + key.size(), nullptr);
    CHECK(std::memcmp(&back, &v[i], sizeof back) == 0);
  }
}

TEST_CASE("io: read_json parses a summary and names the file it cannot parse") {
  const auto dir = scratch("read_json");
  awj::io::json_object o;
  o.set("speed_m_s", 558.25).set("count", 7);
  o.save(dir / "summary.json");
  const auto j = awj::io::read_json(dir / "summary.json");
  CHECK(j["speed_m_s"].get<double>() == 558.25);
  CHECK(j["count"].get<int>() == 7);
  awj::io::write_file_atomic(dir / "broken.json", "{\"speed_m_s\": 558.25,");
  CHECK_THROWS_WITH_AS((void)awj::io::read_json(dir / "broken.json"), doctest::Contains("broken.json"), awj::io_error);
  CHECK_THROWS_WITH_AS((void)awj::io::read_json(dir / "absent.json"), doctest::Contains("absent.json"), awj::io_error);
}

TEST_CASE("io: csv rows must match the header") {
  awj::io::csv_table t({"z_mm", "speed_m_s"});
  t.row({1.0, 580.5});
  CHECK(t.str() == "z_mm,speed_m_s\n1,580.5\n");
  CHECK_THROWS_AS(t.row({1.0}), awj::invalid_argument);
}

TEST_CASE("io: cli parses values, rejects unknown options and out-of-range values by name") {
  {
    const char* argv[] = {"prog", "--pressure-MPa", "200", "--out=x", "--quick", "--offset-mm", "-1.5"};
    awj::io::cli a(7, argv, "test");
    CHECK(a.number("--pressure-MPa", 360.0, "p", 0, 1000) == 200.0);
    CHECK(a.text("--out", "o", "out") == "x");
    CHECK(a.flag("--quick", "q"));
    CHECK(a.number("--offset-mm", 0.0, "offset", -10, 10) == -1.5);
    CHECK(a.number("--end-us", 50.0, "end", 0, 1e6) == 50.0);
    CHECK_FALSE(a.finish());
  }
  {
    const char* argv[] = {"prog", "--pressure-MPa", "2000"};
    awj::io::cli a(3, argv, "test");
    CHECK_THROWS_WITH_AS(a.number("--pressure-MPa", 360.0, "p", 0, 1000), doctest::Contains("--pressure-MPa"),
                         awj::invalid_argument);
  }
  {
    const char* argv[] = {"prog", "--pressure-MPa", "abc"};
    awj::io::cli a(3, argv, "test");
    CHECK_THROWS_AS(a.number("--pressure-MPa", 360.0, "p", 0, 1000), awj::invalid_argument);
  }
  {
    const char* argv[] = {"prog", "--typo", "1"};
    awj::io::cli a(3, argv, "test");
    CHECK_THROWS_WITH_AS(a.finish(), doctest::Contains("--typo"), awj::invalid_argument);
  }
  {
    const char* argv[] = {"prog", "--fidelity", "fast"};
    awj::io::cli a(3, argv, "test");
    CHECK_THROWS_AS(a.text("--fidelity", "reduced", "f", {"reduced", "one-way", "two-way"}), awj::invalid_argument);
  }
}

TEST_CASE("io: cli takes the last of repeated options and refuses a value given to a flag") {
  {
    // a default may depend on an option declared before it (values are returned at once)
    const char* argv[] = {"prog", "--dim", "2", "--n", "5", "--n=7", "--quick"};
    awj::io::cli a(7, argv, "test");
    const auto dim = a.integer("--dim", 3, "d", 2, 3);
    CHECK(dim == 2);
    CHECK(a.integer("--n", dim == 2 ? 20 : 12, "n", 1, 100) == 7);
    CHECK(a.integer("--per-a", dim == 2 ? 20 : 12, "per a", 1, 100) == 20);
    CHECK(a.flag("--quick", "q"));
    CHECK_FALSE(a.flag("--quiet", "q"));
    CHECK_FALSE(a.finish());
  }
  {
    // a flag followed by a word: the word is its value, refused by the flag's name
    const char* argv[] = {"prog", "--quick", "fast"};
    awj::io::cli a(3, argv, "test");
    CHECK_THROWS_WITH_AS(a.flag("--quick", "q"), doctest::Contains("invalid --quick = fast"), awj::invalid_argument);
  }
  {
    // "-5" is a value; "--out" after an option is the next option, so the value is missing
    const char* argv[] = {"prog", "--offset-mm", "-5", "--n", "--out", "x"};
    awj::io::cli a(6, argv, "test");
    CHECK(a.number("--offset-mm", 0.0, "o", -10, 10) == -5.0);
    CHECK_THROWS_WITH_AS(a.integer("--n", 1, "n", 1, 10), doctest::Contains("invalid --n = (missing)"), awj::invalid_argument);
  }
  {
    const char* argv[] = {"prog", "--help"};
    awj::io::cli a(2, argv, "test");
    (void)a.number("--x", 1.0, "x", 0, 2);
    CHECK(a.finish());
  }
}

TEST_CASE("io: vtk writers produce complete documents and check field lengths") {
  const std::vector<awj::vec3> x{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  const std::vector<double> rho{1000, 1001, 1002};
  awj::io::vtk_points<3> pts(x);
  pts.scalar("density", rho).vector("velocity", x);
  const auto s = pts.str();
  CHECK(s.find("NumberOfPoints=\"3\"") != std::string::npos);
  CHECK(s.find("Name=\"density\"") != std::string::npos);
  CHECK(s.rfind("</VTKFile>") != std::string::npos);
  CHECK_THROWS_AS(pts.scalar("bad", std::vector<double>{1.0}), awj::invalid_argument);

  const std::vector<std::array<awj::index_t, 3>> tri{{0, 1, 2}};
  awj::io::vtk_surface surf(x, tri);
  surf.cell_scalar("wear_depth_m", std::vector<double>{1e-9});
  CHECK(surf.str().find("NumberOfPolys=\"1\"") != std::string::npos);
  CHECK_THROWS_AS(awj::io::vtk_surface(x, std::vector<std::array<awj::index_t, 3>>{{0, 1, 3}}), awj::invalid_argument);

  awj::io::pvd_series pvd;
  pvd.add(0.0, "water_0000.vtu");
  pvd.add(1e-6, "water_0001.vtu");
  CHECK(pvd.str().find("water_0001.vtu") != std::string::npos);
}
