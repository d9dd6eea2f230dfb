// awj/io/number_list.hpp: a comma-separated list of numbers from the command line, such as
// `--speeds 100,300,600`, refused by name when an item is not a number.
//
//   std::vector<real> speeds = io::parse_number_list("100,300,600", "--speeds");  // {100, 300, 600}
#pragma once
#include <cstdlib>
#include <string>
#include <vector>

#include "../core/errors.hpp"
#include "../core/types.hpp"

namespace awj::io {

/// The numbers of `text`, separated by single commas, in order; an empty text is an empty list.
/// An item that is not a whole number (strtod's syntax, nothing after it: an empty item, "fast",
/// "1e") throws awj::invalid_argument(name, text, "comma-separated numbers").
inline std::vector<real> parse_number_list(const std::string& text, const char* name) {
  std::vector<real> v;
  std::size_t p = 0;
  while (p < text.size()) {
    const std::size_t q = text.find(',', p);
    const std::string tok = text.substr(p, q == std::string::npos ? std::string::npos : q - p);
    char* end = nullptr;
    const real x = std::strtod(tok.c_str(), &end);
    if (end == tok.c_str() || *end != '\0') throw invalid_argument(name, text, "comma-separated numbers");
    v.push_back(x);
    if (q == std::string::npos) break;
    p = q + 1;
  }
  return v;
}

}  // namespace awj::io
