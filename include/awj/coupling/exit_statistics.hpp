// awj/coupling/exit_statistics.hpp: the grains that leave a run through its exit and their
// statistics: grain_exit (one exit, as a replay of the exit flow needs it), the grain classes
// (a: the water first; b: a wall first; as in Du et al.), quantiles and standard errors,
// exit_flow_steadiness (is the exit flow steady) and compare_classes_at_equal_size (do the
// classes leave at different speeds at equal grain size).
#pragma once
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <span>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include <Eigen/LU>

#include "../core/errors.hpp"
#include "../core/types.hpp"
#include "../core/units.hpp"

namespace awj::coupling {

enum class grain_class : std::uint8_t { unknown = 0, a_jet_first = 1, b_wall_first = 2 };

/// One grain leaving through the tube exit: what the exit statistics need and what a replay of
/// the exit flow on a workpiece needs (dem::RecordedGrainSource): where it crossed, its whole
/// velocity and its size. Nozzle frame: the axis is z through x = y = 0, +z towards the exit.
struct grain_exit {
  real time_s;  ///< the DEM solver's time at the exit
  id_t id;
  real speed_m_s;        ///< |v| at the exit plane
  real axial_speed_m_s;  ///< v . axis
  real mass_kg;
  grain_class cls;
  vec3 position_m = vec3::Zero();    ///< the grain's centre at the first step past the exit plane
  vec3 velocity_m_s = vec3::Zero();  ///< its velocity then (speed_m_s = |velocity_m_s|)
  real diameter_m = 0;               ///< 2 x its radius
};

/// The f-quantile (f in [0, 1]) of sorted values, linearly interpolated between the order
/// statistics at f (n - 1) (NaN for no values): p10, p50, p90 of exit and impact statistics.
inline real quantile_of_sorted(std::span<const real> sorted, real f) noexcept {
  if (sorted.empty()) return NAN;
  const real at = f * static_cast<real>(sorted.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(at));
  const auto hi = std::min(sorted.size() - 1, lo + 1);
  return sorted[lo] + (at - static_cast<real>(lo)) * (sorted[hi] - sorted[lo]);
}

/// The mean of v and its standard error (sample standard deviation / sqrt(n); NaN below 2 values).
struct mean_and_error {
  real mean = NAN, standard_error = NAN;
};
inline mean_and_error mean_and_standard_error(std::span<const real> v) noexcept {
  mean_and_error r;
  if (v.empty()) return r;
  real sum = 0;
  for (real x : v) sum += x;
  const real n = static_cast<real>(v.size());
  r.mean = sum / n;
  if (v.size() < 2) return r;
  real sq = 0;
  for (real x : v) sq += (x - r.mean) * (x - r.mean);
  r.standard_error = std::sqrt(sq / (n - 1) / n);
  return r;
}

/// Is a run's exit flow statistically steady? Two tests, each against its own counting noise:
/// - speed: the exits in time order, split into an early and a late half; the drift is the late
///   mean speed minus the early one, with the standard error sqrt(se_early^2 + se_late^2) of two
///   independent means; steady when |drift| <= 2 se (a two-sided test at about 95 %).
/// - rate: the numbers of exits n3, n4 in the last two quarters of [first exit, end] (equal
///   lengths); for a steady flow both are Poisson with the same mean, so n4 - n3 has variance
///   n3 + n4; steady when |n4 - n3| <= 2 sqrt(n3 + n4). The exited mass rate over the last quarter
///   is also reported against the feed (grains lost through another opening keep it below 1).
/// Fewer than 8 exits: nothing is steady (the fields stay NaN / 0).
struct exit_steadiness {
  std::size_t exits = 0;
  real early_mean_speed_m_s = NAN, early_standard_error_m_s = NAN;
  real late_mean_speed_m_s = NAN, late_standard_error_m_s = NAN;
  real speed_drift_m_s = NAN, speed_drift_standard_error_m_s = NAN;
  bool speed_steady = false;
  real quarter_s = NAN;                   ///< length of each of the last two quarters
  std::size_t third_quarter_exits = 0, last_quarter_exits = 0;
  real last_quarter_exit_rate_kg_s = NAN;  ///< exited mass in the last quarter / its length
  real feed_rate_kg_s = NAN;
  bool rate_steady = false;
  bool steady() const noexcept { return speed_steady && rate_steady; }
  /// last_quarter_exit_rate_kg_s / feed_rate_kg_s
  real exit_to_feed() const noexcept { return last_quarter_exit_rate_kg_s / feed_rate_kg_s; }
};

/// The steadiness of the exits up to end_time_s (the run's simulated time) of a run fed at
/// feed_rate_kg_s (exit_steadiness).
inline exit_steadiness exit_flow_steadiness(const std::vector<grain_exit>& exits, real feed_rate_kg_s, real end_time_s) {
  if (!(feed_rate_kg_s > 0 && std::isfinite(feed_rate_kg_s))) throw invalid_argument("exit steadiness feed_rate_kg_s", feed_rate_kg_s, "finite and > 0");
  if (!std::isfinite(end_time_s)) throw invalid_argument("exit steadiness end_time_s", end_time_s, "finite");
  for (const auto& x : exits)
    if (!(x.time_s <= end_time_s))
      throw invalid_argument("exit steadiness end_time_s", end_time_s, ">= every exit's time (one exits at " + awj::detail::to_text(x.time_s) + " s)");
  exit_steadiness r;
  r.exits = exits.size();
  r.feed_rate_kg_s = feed_rate_kg_s;
  if (exits.size() < 8) return r;
  std::vector<grain_exit> e(exits.begin(), exits.end());
  std::stable_sort(e.begin(), e.end(), [](const grain_exit& a, const grain_exit& b) { return a.time_s < b.time_s; });
  std::vector<real> speed(e.size());
  for (std::size_t k = 0; k < e.size(); ++k) speed[k] = e[k].speed_m_s;
  const std::size_t half = e.size() / 2;
  const auto early = mean_and_standard_error(std::span<const real>(speed).first(half));
  const auto late = mean_and_standard_error(std::span<const real>(speed).subspan(half));
  r.early_mean_speed_m_s = early.mean, r.early_standard_error_m_s = early.standard_error;
  r.late_mean_speed_m_s = late.mean, r.late_standard_error_m_s = late.standard_error;
  r.speed_drift_m_s = r.late_mean_speed_m_s - r.early_mean_speed_m_s;
  r.speed_drift_standard_error_m_s = std::hypot(r.early_standard_error_m_s, r.late_standard_error_m_s);
  r.speed_steady = std::abs(r.speed_drift_m_s) <= 2 * r.speed_drift_standard_error_m_s;
  const real t0 = e.front().time_s;
  r.quarter_s = 0.25 * (end_time_s - t0);
  const real t3 = end_time_s - 2 * r.quarter_s, t4 = end_time_s - r.quarter_s;
  real m4 = 0;
  for (const auto& x : e) {
    if (x.time_s >= t4) ++r.last_quarter_exits, m4 += x.mass_kg;
    else if (x.time_s >= t3) ++r.third_quarter_exits;
  }
  if (r.quarter_s > 0) r.last_quarter_exit_rate_kg_s = m4 / r.quarter_s;
  const real n3 = static_cast<real>(r.third_quarter_exits), n4 = static_cast<real>(r.last_quarter_exits);
  r.rate_steady = r.quarter_s > 0 && n3 + n4 > 0 && std::abs(n4 - n3) <= 2 * std::sqrt(n3 + n4);
  return r;
}

/// Diameter of a sphere of mass_kg and density_kg_m3: cbrt(6 m / (pi rho)).
inline real sphere_diameter_m(real mass_kg, real density_kg_m3) noexcept { return std::cbrt(6 * mass_kg / (units::pi * density_kg_m3)); }

/// Do the two classes leave at different speeds once their sizes are accounted for? The exit
/// speed of a grain driven by drag down a long tube falls with its diameter (the slip at the exit
/// grows with d: docs/validation/nozzle-mixing.md), so two classes that mix sizes differently differ by size as
/// well as by history. The comparison fits, by ordinary least squares over the exits of classes a
/// and b,
///     v = b0 + b1 (d - mean d) + b2 [class b],
/// one straight line in the diameter d (d = cbrt(6 m / (pi rho)) from the exit's mass and the
/// grains' density), shared by both classes, shifted by b2 for class b: b2 is the class-b minus
/// class-a speed at equal size. Its standard error is the usual s^2 (X^T X)^-1 of the fit
/// (s^2: the residual variance on n - 3 degrees of freedom). The raw difference of the class
/// means comes with the standard error of two independent means. Assumes the size dependence is
/// close to linear over the sieve range and the same for both classes; residual_sd_m_s says how
/// well the line explains the speeds. NaN where a class has fewer than 2 exits (raw) or the fit
/// is singular (adjusted: fewer than 4 exits, or one diameter only).
struct class_speed_comparison {
  std::size_t class_a_exits = 0, class_b_exits = 0;
  real class_a_mean_diameter_m = NAN, class_b_mean_diameter_m = NAN;
  real raw_difference_m_s = NAN, raw_standard_error_m_s = NAN;            ///< mean(b) - mean(a)
  real adjusted_difference_m_s = NAN, adjusted_standard_error_m_s = NAN;  ///< b2: b - a at equal diameter
  real speed_per_diameter_m_s_per_m = NAN, speed_per_diameter_standard_error_m_s_per_m = NAN;  ///< b1
  real residual_sd_m_s = NAN;  ///< s
};

/// compare_classes_at_equal_size: the exits of classes a and b (unknown ones are left out), of
/// grains of density_kg_m3.
inline class_speed_comparison compare_classes_at_equal_size(const std::vector<grain_exit>& exits, real density_kg_m3) {
  if (!(density_kg_m3 > 0 && std::isfinite(density_kg_m3)))
    throw invalid_argument("class comparison density_kg_m3", density_kg_m3, "finite and > 0");
  class_speed_comparison r;
  std::vector<real> va, vb, d;
  std::vector<real> v, isb;
  real sda = 0, sdb = 0;
  for (const auto& e : exits) {
    if (e.cls == grain_class::unknown) continue;
    const real di = sphere_diameter_m(e.mass_kg, density_kg_m3);
    const bool b = e.cls == grain_class::b_wall_first;
    (b ? vb : va).push_back(e.speed_m_s);
    (b ? sdb : sda) += di;
    d.push_back(di), v.push_back(e.speed_m_s), isb.push_back(b ? 1 : 0);
  }
  r.class_a_exits = va.size(), r.class_b_exits = vb.size();
  if (!va.empty()) r.class_a_mean_diameter_m = sda / static_cast<real>(va.size());
  if (!vb.empty()) r.class_b_mean_diameter_m = sdb / static_cast<real>(vb.size());
  const auto ma = mean_and_standard_error(va), mb = mean_and_standard_error(vb);
  r.raw_difference_m_s = mb.mean - ma.mean;
  r.raw_standard_error_m_s = std::hypot(ma.standard_error, mb.standard_error);
  const std::size_t n = v.size();
  if (n < 4 || va.empty() || vb.empty()) return r;
  real dbar = 0;
  for (real x : d) dbar += x;
  dbar /= static_cast<real>(n);
  // normal equations in scaled units (diameter in units of its spread) so X^T X is well conditioned
  real dscale = 0;
  for (real x : d) dscale = std::max(dscale, std::abs(x - dbar));
  if (!(dscale > 1e-9 * dbar)) return r;  // one diameter (to round-off): no slope to fit
  Eigen::Matrix3d xtx = Eigen::Matrix3d::Zero();
  Eigen::Vector3d xty = Eigen::Vector3d::Zero();
  for (std::size_t k = 0; k < n; ++k) {
    const Eigen::Vector3d x(1.0, (d[k] - dbar) / dscale, isb[k]);
    xtx += x * x.transpose();
    xty += x * v[k];
  }
  const Eigen::FullPivLU<Eigen::Matrix3d> lu(xtx);
  if (lu.rank() < 3) return r;
  const Eigen::Matrix3d inv = lu.inverse();
  const Eigen::Vector3d beta = inv * xty;
  real ss = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const real res = v[k] - (beta[0] + beta[1] * (d[k] - dbar) / dscale + beta[2] * isb[k]);
    ss += res * res;
  }
  const real s2 = ss / static_cast<real>(n - 3);
  r.residual_sd_m_s = std::sqrt(s2);
  r.adjusted_difference_m_s = beta[2];
  r.adjusted_standard_error_m_s = std::sqrt(s2 * inv(2, 2));
  r.speed_per_diameter_m_s_per_m = beta[1] / dscale;
  r.speed_per_diameter_standard_error_m_s_per_m = std::sqrt(s2 * inv(1, 1)) / dscale;
  return r;
}

}  // namespace awj::coupling
