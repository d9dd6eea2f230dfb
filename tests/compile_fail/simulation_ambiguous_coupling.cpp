// Two couplings of one type cannot be reached by type: coupling<Cp>() must say so and point to
// coupling<I>().
// expect: awj: coupling<Cp>\(\) needs exactly one coupling of type Cp
#include <awj/simulation.hpp>

namespace {
struct body {
  double stable_dt() const { return 1; }
  void step(double) {}
  double time_s() const { return 0; }
};
struct nudge {
  template <class Sim>
  void before_step(Sim&, double) {}
};
}  // namespace

int main() {
  awj::Simulation<body, awj::none, awj::none, nudge, nudge> sim(body{}, awj::none{}, awj::none{}, nudge{}, nudge{});
  sim.coupling<nudge>();
  return 0;
}
