// tests/mpi/check.hpp: what every MPI test program shares: a failure count that the program's
// exit status reports, bit-for-bit comparisons, a compact number format, a random sequence that
// is the same on every rank, and the message of a refused call.
#pragma once
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <initializer_list>
#include <string>

#include <awj/core/errors.hpp>
#include <awj/core/types.hpp>

namespace awj_mpi_test {
inline int failures = 0;
inline int rank_of_world = 0;
inline void expect(bool ok, const std::string& what) {
  if (!ok) {
    std::printf("FAIL (rank %d): %s\n", rank_of_world, what.c_str());
    ++failures;
  }
}
inline bool same_bits(const awj::vec3& a, const awj::vec3& b) { return std::memcmp(a.data(), b.data(), 3 * sizeof(double)) == 0; }
inline bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof(double)) == 0; }
inline std::string sci(double x) {
  char t[32];
  std::snprintf(t, sizeof t, "%.3e", x);
  return t;
}
/// The message of the awj::invalid_argument f() throws ("" when it throws none).
template <class F>
std::string invalid_argument_of(F&& f) {
  try {
    f();
  } catch (const awj::invalid_argument& e) {
    return e.what();
  }
  return "";
}
/// Every part of `parts` is in msg.
inline bool names_all(const std::string& msg, std::initializer_list<const char*> parts) {
  for (const char* p : parts)
    if (msg.find(p) == std::string::npos) return false;
  return true;
}
struct lcg {  // 64-bit LCG (Knuth's MMIX constants), top 53 bits: the same numbers on every rank
  std::uint64_t s;
  double operator()() {
    s = s * 6364136223846793005ULL + 1442695040888963407ULL;
    return static_cast<double>(s >> 11) / 9007199254740992.0;
  }
};
}  // namespace awj_mpi_test
