// bench/fem_step: element updates per second of the explicit FEM solver on the study's plate
// (10 x 10 x 2 mm C45, Johnson-Cook + Mie-Gruneisen, viscous hourglass control), 100 x 100 x 10 =
// 1e5 hexahedra, loaded by a velocity patch on the top face so that part of it flows plastically.
//   fem_step --benchmark_format=json --benchmark_out=fem_step.json
// Counter element_updates_per_second = elements x steps / wall time.
#include <benchmark/benchmark.h>

#include <awj/cases/c45.hpp>
#include <awj/fem.hpp>

namespace {
using namespace awj;
using namespace awj::fem;

void BM_fem_step_plate_JC(benchmark::State& state) {
  const index_t n = state.range(0), nzl = state.range(1);
  auto mesh = box_mesh(vec3(-5e-3, -5e-3, -2e-3), vec3(10e-3, 10e-3, 2e-3), {n, n, nzl});
  // C45 of docs/reference-data.md (Jaspers & Dautzenberg 2002), as the cases use it
  Solver<JohnsonCook1983, eos::MieGruneisen> s(std::move(mesh), JohnsonCook1983(cases::c45_johnson_cook()), eos::MieGruneisen(7850, 4569, 1.49, 2.17));
  s.fix(s.nodes_where([](const vec3& p) { return p.z() < -2e-3 + 1e-9; }), dof_all);
  auto patch = s.nodes_where([](const vec3& p) { return p.z() > -1e-9 && p.head<2>().norm() < 1e-3; });
  s.prescribe_velocity(patch, dof_z, vec3(0, 0, -50.0));
  for (int k = 0; k < 20; ++k) s.step();  // warm-up: plastic zone forms, buffers sized
  index_t steps = 0;
  for (auto _ : state) {
    s.step();
    ++steps;
  }
  state.counters["element_updates_per_second"] =
      benchmark::Counter(static_cast<double>(s.element_count()) * static_cast<double>(steps), benchmark::Counter::kIsRate);
  state.counters["elements"] = static_cast<double>(s.element_count());
}
BENCHMARK(BM_fem_step_plate_JC)->Args({100, 10})->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
