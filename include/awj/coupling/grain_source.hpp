// awj/coupling/grain_source.hpp: GrainSource, a Simulation coupling that injects DEM grains from
// a dem::Injector (or any source with inject(solver, dt)) before each step.
#pragma once
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <span>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include <limits>

#include "../core/types.hpp"
#include "../core/units.hpp"
#include "../io/checkpoint.hpp"

namespace awj::coupling {

template <class Injector>
class GrainSource {
 public:
  explicit GrainSource(Injector inj) : inj_(std::move(inj)) {}
  template <class Sim>
  void before_step(Sim& sim, real dt) {
    inj_.inject(sim.dem(), dt);
  }
  /// The step bound of the smallest grain the source can add (dem::Solver::step_bound_for), for a
  /// source that tells it (smallest_radius_m() and density_kg_m3(), as dem::Injector does); else
  /// no bound. The DEM's own bound only knows the grains present, and grains are added within a
  /// step: without this bound the first grain would enter at a step set by no grain. A
  /// sub-cycled DEM's bound is its sub-steps' limit times max_substeps(), as its own stable_dt().
  template <class Sim>
  real stable_dt(Sim& sim) const {
    if constexpr (requires { inj_.smallest_radius_m(); inj_.density_kg_m3(); }) {
      const real r = inj_.smallest_radius_m(), rho = inj_.density_kg_m3();
      const real bound = sim.dem().step_bound_for(r, 4.0 / 3.0 * units::pi * r * r * r * rho, rho);
      // a sub-cycled DEM (awj::subcycled) steps a new grain in sub-steps of its own bound
      if constexpr (requires { sim.dem().max_substeps(); }) return sim.dem().max_substeps() * bound;
      else return bound;
    } else {
      return std::numeric_limits<real>::infinity();
    }
  }
  const Injector& injector() const noexcept { return inj_; }
  // checkpoint: the injector's state
  void save(io::checkpoint_writer& w, const std::string& p) const { inj_.save(w, p + ".injector"); }
  void load(const io::checkpoint_reader& r, const std::string& p) { inj_.load(r, p + ".injector"); }

 private:
  Injector inj_;
};

}  // namespace awj::coupling
