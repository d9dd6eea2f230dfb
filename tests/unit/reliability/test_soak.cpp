// Soak: long runs chopped by restarts through checkpoint files, each restart into a freshly
// built scene; at every restart the bookkeeping is checked and the state compared with an
// uninterrupted run of the same length.
// awj-test: slow-only (every test here is in the "slow" suite: not compiled in the sanitizer build)
#include <doctest/doctest.h>

#include <filesystem>

#include "../approx.hpp"
#include "scenes.hpp"

using namespace rel;
namespace fs = std::filesystem;

namespace {
struct grain_books {
  real injected, present, exited, lost, ke;
  vec3 momentum;
};
grain_books books(nozzle_quick& c) {
  grain_books b{};
  auto& d = c.sim->dem();
  b.injected = c.sim->coupling<0>().injector().injected_mass_kg();
  b.momentum = vec3::Zero();
  for (std::size_t i = 0; i < d.size(); ++i) {
    b.present += d.masses()[i];
    b.momentum += d.masses()[i] * d.velocities()[i];
    b.ke += 0.5 * d.masses()[i] * d.velocities()[i].squaredNorm();
  }
  b.exited = c.tracker().exited_mass_kg();
  b.lost = c.tracker().lost_mass_kg();
  return b;
}
struct water_books {
  real initial, injected, present, removed, ke;
  vec3 momentum;
};
template <class W>
water_books books(const W& w) {
  water_books b{w.initial_mass_kg(), w.injected_mass_kg(), w.present_mass_kg(), w.removed_mass_kg(), 0, vec3::Zero()};
  for (std::size_t i = 0; i < w.size(); ++i)
    if (w.kinds()[i] != static_cast<std::uint8_t>(sph::kind::wall)) {
      b.momentum += w.masses()[i] * w.velocities()[i];
      b.ke += 0.5 * w.masses()[i] * w.velocities()[i].squaredNorm();
    }
  return b;
}
}  // namespace

TEST_CASE("reliability: soak - the coupled nozzle case and an SPH jet over thousands of steps with restarts keep their books" *
          doctest::test_suite("soak slow")) {
  const fs::path dir = fs::temp_directory_path() / ("awj_rel_soak_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  // Grains: 30000 steps (135 us) of the nozzle case (exit plane 3 mm down the tube, so that
  // grains leave within the soak), restarted every 5000 steps from the newest
  // checkpoint file into a new scene. Books: injected = present + exited + lost (each grain's
  // mass is booked once when it is added and once when it leaves: exact up to the round-off of
  // the sums, relative 1e-12 for a few hundred terms). Momentum and kinetic energy: those of the
  // uninterrupted run, bit for bit (the grains exchange momentum and energy with the prescribed
  // water and the walls, so neither is conserved; the check is that a restart neither loses nor
  // adds any).
  {
    nozzle_quick ref(1, 1.0 / 60, 150, true, 3e-3);
    auto run = std::make_unique<nozzle_quick>(1, 1.0 / 60, 150, true, 3e-3);
    run->sim->checkpoint_every(5000, dir / "grains");
    const real T = 30000 * 4.5037e-9;
    int restarts = 0;
    for (int leg = 1; leg <= 6; ++leg) {
      run->sim->run(leg * T / 6, [](NozzleSim&) {}, T);
      while (ref.sim->steps() < run->sim->steps()) ref.sim->step();
      const auto latest = io::latest_valid_checkpoint(dir / "grains");
      REQUIRE(!latest.empty());
      auto next = std::make_unique<nozzle_quick>(1, 1.0 / 60, 150, true, 3e-3);
      next->sim->load_checkpoint(latest);
      // continue the current leg from the checkpoint up to where `run` is
      while (next->sim->steps() < run->sim->steps()) next->sim->step();
      ++restarts;
      const grain_books a = books(*next), r = books(ref);
      CHECK(a.injected == awj::test::rel(a.present + a.exited + a.lost).epsilon(1e-12));
      CHECK(a.ke == r.ke);
      CHECK(a.momentum == r.momentum);
      CHECK(same_state(*next, ref));
      next->sim->checkpoint_every(5000, dir / "grains");
      run = std::move(next);
    }
    CHECK(restarts == 6);
    CHECK(run->sim->steps() >= 30000);
    CHECK(run->tracker().exits().size() > 0);
    CHECK(run->wear->total_impacts() > 100);
  }
  // Water: 3000 steps of the SPH jet (inlet, outflow), restarted every 500 steps. Books:
  // initial + injected = present + removed (round-off of sums of equal masses).
  {
    using WSim = Simulation<Water, none, none>;
    WSim ref(sph_jet(), none{}, none{});
    auto run = std::make_unique<WSim>(sph_jet(), none{}, none{});
    for (int leg = 1; leg <= 6; ++leg) {
      while (run->steps() < leg * 500) run->step();
      while (ref.steps() < run->steps()) ref.step();
      run->save_checkpoint(dir / "water.ckpt");
      auto next = std::make_unique<WSim>(sph_jet(), none{}, none{});
      next->load_checkpoint(dir / "water.ckpt");
      const water_books a = books(next->sph()), r = books(ref.sph());
      CHECK(a.initial + a.injected == awj::test::rel(a.present + a.removed).epsilon(1e-12));
      CHECK(a.ke == r.ke);
      CHECK(a.momentum == r.momentum);
      CHECK(same_state(next->sph(), ref.sph()));
      run = std::move(next);
    }
    CHECK(run->sph().removed_count() > 0);
  }
  // Metal: the eroding C45 bar (Johnson-Cook plasticity and damage, Mie-Gruneisen, erosion) over
  // 3000 steps, restarted every 500 steps from a file into a new scene. This part of the system
  // is closed (a free bar: no walls, no boundaries, no external force), so its energy budget is
  // tallied: initial kinetic = kinetic + internal (plastic work and bulk-viscosity heat included)
  // + hourglass + internal energy carried off by eroded elements. (Eroded nodes keep their mass
  // and speed, so their kinetic energy stays in the kinetic term.)
  {
    auto make = [] { return std::make_unique<Bar>(fem_bar()); };
    auto ref = make();
    auto run = make();
    const real E0 = [&] {
      real e = 0;
      for (index_t i = 0; i < run->node_count(); ++i) e += 0.5 * run->nodal_masses()[i] * run->velocities()[i].squaredNorm();
      return e;
    }();
    real worst = 0;
    for (int leg = 1; leg <= 6; ++leg) {
      while (run->steps() < leg * 500) run->step();
      while (ref->steps() < run->steps()) ref->step();
      io::checkpoint_writer w;
      run->save(w, "fem");
      w.save(dir / "metal.ckpt");
      auto next = make();
      next->load(io::checkpoint_reader(dir / "metal.ckpt"), "fem");
      const Bar& b = *next;
      const real E = b.kinetic_energy_J() + b.internal_energy_J() + b.hourglass_energy_J() + b.eroded().internal_energy_J;
      worst = std::max(worst, std::abs(E - E0) / E0);
      MESSAGE("leg " << leg << ": kinetic " << b.kinetic_energy_J() << " internal " << b.internal_energy_J() << " hourglass "
                     << b.hourglass_energy_J() << " eroded internal " << b.eroded().internal_energy_J << " (" << b.eroded().elements
                     << " elements) sum " << E << " of " << E0 << " J");
      CHECK(same_state(b, *ref));
      run = std::move(next);
    }
    CHECK(run->eroded().elements > 0);
    CHECK(worst < 2e-2);
  }
  fs::remove_all(dir);
}
