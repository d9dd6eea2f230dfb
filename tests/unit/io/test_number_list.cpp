// io::parse_number_list (awj/io/number_list.hpp): the examples' comma-separated lists.
#include <doctest/doctest.h>

#include <awj/core/errors.hpp>
#include <awj/io/number_list.hpp>
#include <string>
#include <vector>

using namespace awj;

TEST_CASE("io: a comma-separated number list parses in order and a bad item is refused by name with the whole list") {
  // strtod's values, exactly: 0.1 is the double nearest 1/10
  CHECK(io::parse_number_list("100,300,600", "--speeds") == std::vector<real>{100, 300, 600});
  CHECK(io::parse_number_list("0,30", "--angles-deg") == std::vector<real>{0, 30});
  CHECK(io::parse_number_list("-1.5,2e3,0.1", "--x") == std::vector<real>{-1.5, 2000, 0.1});
  CHECK(io::parse_number_list("", "--x").empty());
  for (const std::string bad : {"100,fast", ",100", "100,,300", "1e", "100 m/s", "300;600"}) {
    CAPTURE(bad);
    CHECK_THROWS_WITH_AS(io::parse_number_list(bad, "--speeds"), ("awj: invalid --speeds = " + bad + "; valid range: comma-separated numbers").c_str(),
                         awj::invalid_argument);
  }
}
