// awj/sph/diagnostics.hpp: the instability detector, run after every step, and the per-phase
// timers (Solver::enable_phase_timers).
//
// The detector throws awj::instability_error for the first (lowest-index) fluid particle with a
// non-finite position, velocity or density, a density ratio rho/rho0 outside
// [density_ratio_min, density_ratio_max], or a position more than dx/2 inside a container wall
// (every step) or a mesh wall (every mesh_check_every steps).
#pragma once

#include "solver.hpp"

namespace awj::sph {

// ---- per-phase timers ----
template <int Dim, class K, class E, class D, class Search>
double Solver<Dim, K, E, D, Search>::thread_cpu_s() noexcept {
#if defined(CLOCK_THREAD_CPUTIME_ID)
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
#else
  return static_cast<double>(std::clock()) / CLOCKS_PER_SEC;
#endif
}

template <int Dim, class K, class E, class D, class Search>
double Solver<Dim, K, E, D, Search>::wall_s() noexcept {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

template <int Dim, class K, class E, class D, class Search>
void Solver<Dim, K, E, D, Search>::tick_start() noexcept {
  if (!timing_) return;
  tw_ = wall_s();
  tc_ = thread_cpu_s();
}

// charges the time since the last tick to phase p
template <int Dim, class K, class E, class D, class Search>
void Solver<Dim, K, E, D, Search>::tick(phase p) noexcept {
  if (!timing_) return;
  const double w = wall_s(), c = thread_cpu_s();
  times_.wall_s[static_cast<std::size_t>(p)] += w - tw_;
  times_.cpu_s[static_cast<std::size_t>(p)] += c - tc_;
  tw_ = w;
  tc_ = c;
}

// the instability detector: the first offending particle (lowest index) is reported
template <int Dim, class K, class E, class D, class Search>
void Solver<Dim, K, E, D, Search>::detect() {
  const index_t n = static_cast<index_t>(P_.size());
  const auto x = P_.template span<awj::field::position<Dim>>();
  const auto v = P_.template span<awj::field::velocity<Dim>>();
  const auto rho = P_.template span<awj::field::density>();
  const auto kd = P_.template span<field::kind>();
  const auto id = P_.template span<awj::field::id>();
  const real lo = s_.density_ratio_min * rho0_, hi = s_.density_ratio_max * rho0_;
  const bool mesh_now = !meshes_.empty() && step_ % s_.mesh_check_every == 0;
  // inside a wall = past the first layer of wall particles (dx/2 behind the surface); a fluid
  // particle touching the surface is legitimately closer than dx/2 at an impact
  const real tol = 0.5 * s_.dx_m;
  index_t bad = n;
#pragma omp parallel for reduction(min : bad) schedule(static) if (n > parallel_threshold)
  for (index_t i = 0; i < n; ++i) {
    if (kd[i] != static_cast<std::uint8_t>(kind::fluid)) continue;
    bool ok = x[i].allFinite() && v[i].allFinite() && std::isfinite(rho[i]) && rho[i] >= lo && rho[i] <= hi;
    for (const auto& b : boxes_) ok = ok && b.penetration(x[i]) <= tol;
    if constexpr (Dim == 3)
      if (mesh_now)
        for (const auto& w : meshes_) ok = ok && w.penetration(x[i]) <= tol;
    if (!ok) bad = std::min(bad, i);
  }
  if (bad == n) return;
  const index_t i = bad;
  const std::string who = "SPH particle id " + std::to_string(id[i]);
  if (!x[i].allFinite()) throw instability_error(step_, t_, who, "position", std::nan(""), "finite");
  if (!v[i].allFinite()) throw instability_error(step_, t_, who, "velocity", std::nan(""), "finite");
  if (!std::isfinite(rho[i])) throw instability_error(step_, t_, who, "density", rho[i], "finite");
  if (rho[i] < lo || rho[i] > hi)
    throw instability_error(step_, t_, who, "density ratio rho/rho0", rho[i] / rho0_,
                            band_text());
  real depth = 0;
  for (const auto& b : boxes_) depth = std::max(depth, b.penetration(x[i]));
  if constexpr (Dim == 3)
    for (const auto& w : meshes_) depth = std::max(depth, w.penetration(x[i]));
  throw instability_error(step_, t_, who, "depth inside a wall [m]", depth, awj::detail::to_text(tol) + " (dx/2: the first wall-particle layer)");
}

template <int Dim, class K, class E, class D, class Search>
std::string Solver<Dim, K, E, D, Search>::band_text() const {
  char buf[96];
  std::snprintf(buf, sizeof buf, "[%g, %g]", s_.density_ratio_min, s_.density_ratio_max);
  return buf;
}

}  // namespace awj::sph
