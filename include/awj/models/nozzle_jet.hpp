// awj/models/nozzle_jet.hpp: the abrasive jet at the workpiece from a nozzle run's exit
// distribution (a JetProfile with a speed across the jet), the kerf case's alternative to the
// assumed Yanaida cone.
//
// A recorded exit distribution (dem::recorded_exits: each grain's lateral offset from the axis at
// the focusing tube's exit, its velocity and diameter; exits.csv of examples/nozzle_mixing) is
// carried ballistically over the standoff h: a grain leaving at offset (x, y) with velocity
// (vx, vy, vz) lands at (x, y) + h (vx, vy) / vz. Over the standoff, drag changes a grain's speed
// by at most its slip times h over its drag relaxation length (about 40 m/s x 3 mm / 2 mm at the
// base point, under 10 % of the slip and 1 % of the speed), which is left out: speeds and
// directions are the exit's. The landing points, weighted by the grains' masses, give the radial
// flux profile by a Gaussian kernel density estimate in the plane, averaged over the azimuth:
//   f(r) = sum_i w_i exp(-(r^2 + r_i^2) / (2 b^2)) I0(r r_i / b^2) / (2 pi b^2),   sum w_i = 1,
// which integrates to 1 over the plane; b is Silverman's rule for two dimensions,
// b = sigma n^(-1/6), sigma^2 the mean of the landing points' variances in x and y
// (B. W. Silverman, "Density Estimation for Statistics and Data Analysis", Chapman & Hall 1986,
// eq. 4.14 with d = 2). The grain speed across the jet is the kernel-weighted mean speed of the
// grains at that radius, returned as a ratio to the jet's mass-weighted mean (speed_ratio), so
// that a kerf run can keep the nozzle's shape and take the level from the process point's tube
// model (cases/kerf_case.hpp). The tilt of the grains' paths (under half a degree for the recorded
// runs) does not enter the impact angle.
#pragma once
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <string>
#include <vector>

#include "../core/errors.hpp"
#include "../core/types.hpp"
#include "../core/units.hpp"
#include "../dem/recorded_source.hpp"

namespace awj::models {

namespace detail {
/// exp(-z) I0(z) for z >= 0 (std::cyl_bessel_i below 50, the asymptotic series above, where its
/// three terms are within 1e-7 relative).
inline real scaled_bessel_i0(real z) {
  if (z < 50) return std::cyl_bessel_i(0.0, z) * std::exp(-z);
  return (1.0 + 1.0 / (8 * z) + 9.0 / (128 * z * z)) / std::sqrt(2 * units::pi * z);
}
}  // namespace detail

class NozzleJet {
 public:
  /// exits: the recorded distribution; standoff_m >= 0 (the tube exit to the workpiece surface);
  /// density_kg_m3 weights each grain by its mass; bandwidth_m: the kernel's b (0: Silverman's
  /// rule); points: the radial table's size.
  NozzleJet(const dem::recorded_exits& exits, real standoff_m, real density_kg_m3 = 4100.0, real bandwidth_m = 0,
            std::size_t points = 400) {
    require_non_negative("standoff_m", standoff_m);
    require_non_negative("bandwidth_m", bandwidth_m);
    require_positive("density_kg_m3", density_kg_m3);
    if (points < 16 || points > 100000) throw invalid_argument("points", static_cast<real>(points), "[16, 100000]");
    const std::size_t n = exits.grains.size();
    if (n < 2) throw invalid_argument(exits.origin + ": grains", static_cast<real>(n), ">= 2 recorded exits");
    std::vector<real> x(n), y(n), w(n), s(n);
    real wsum = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const auto& g = exits.grains[i];
      const vec3& v = g.velocity_m_s;
      if (!(std::isfinite(g.offset_x_m) && std::isfinite(g.offset_y_m) && v.allFinite() && std::isfinite(g.diameter_m)))
        throw invalid_argument(exits.origin + ": grain " + std::to_string(i) + " position velocity or diameter", real(NAN), "finite");
      if (!(v.z() > 0)) throw invalid_argument(exits.origin + ": grain " + std::to_string(i) + " axial velocity vz_m_s", v.z(), "> 0");
      if (!(g.diameter_m > 0)) throw invalid_argument(exits.origin + ": grain " + std::to_string(i) + " diameter_m", g.diameter_m, "> 0");
      x[i] = g.offset_x_m + standoff_m * v.x() / v.z();
      y[i] = g.offset_y_m + standoff_m * v.y() / v.z();
      w[i] = density_kg_m3 * units::pi * g.diameter_m * g.diameter_m * g.diameter_m / 6.0;
      s[i] = v.norm();
      wsum += w[i];
    }
    real mx = 0, my = 0, vmean = 0;
    for (std::size_t i = 0; i < n; ++i) {
      w[i] /= wsum;
      mx += w[i] * x[i];
      my += w[i] * y[i];
      vmean += w[i] * s[i];
    }
    real vx = 0, vy = 0, r2 = 0;
    for (std::size_t i = 0; i < n; ++i) {
      vx += w[i] * (x[i] - mx) * (x[i] - mx);
      vy += w[i] * (y[i] - my) * (y[i] - my);
      r2 += w[i] * (x[i] * x[i] + y[i] * y[i]);
    }
    const real sigma = std::sqrt(0.5 * (vx + vy));
    if (!(sigma > 0)) throw invalid_argument(exits.origin + ": spread of the landing points (m)", sigma, "> 0 (grains at distinct points)");
    b_ = bandwidth_m > 0 ? bandwidth_m : sigma * std::pow(static_cast<real>(n), -1.0 / 6.0);
    mean_speed_ = vmean;
    rms_radius_ = std::sqrt(r2);
    std::vector<real> r(n);
    real rmax = 0;
    for (std::size_t i = 0; i < n; ++i) rmax = std::max(rmax, r[i] = std::hypot(x[i], y[i]));
    support_ = rmax + 6 * b_;  // the kernel at 6 b is 1.5e-8 of its peak
    dr_ = support_ / static_cast<real>(points - 1);
    flux_.assign(points, 0);
    ratio_.assign(points, 1);
    const real norm = 1 / (2 * units::pi * b_ * b_), inv2b2 = 1 / (2 * b_ * b_);
    for (std::size_t k = 0; k < points; ++k) {
      const real rk = dr_ * static_cast<real>(k);
      real f = 0, fv = 0;
      for (std::size_t i = 0; i < n; ++i) {
        const real z = rk * r[i] / (b_ * b_);
        const real kern = norm * std::exp(-(rk - r[i]) * (rk - r[i]) * inv2b2) * detail::scaled_bessel_i0(z);
        f += w[i] * kern;
        fv += w[i] * kern * s[i];
      }
      flux_[k] = f;
      ratio_[k] = f > 1e-300 ? fv / f / vmean : 1.0;
    }
  }

  /// Fraction of the grain mass per m^2 at radius r (R, the cone's radius, does not enter).
  real flux_per_m2(real r, real /*R*/) const noexcept { return lookup(flux_, r, 0.0); }
  real support_radius_m(real /*R*/) const noexcept { return support_; }
  /// Grain speed at radius r over the jet's mass-weighted mean speed.
  real speed_ratio(real r) const noexcept { return lookup(ratio_, r, ratio_.back()); }
  /// The radius of a parabolic jet with the same mass-weighted mean square radius (R^2 / 3):
  /// sqrt(3) r_rms, the jet width the kerf's water sheet spreads over.
  real equivalent_radius_m(real /*R*/ = 0) const noexcept { return std::sqrt(3.0) * rms_radius_; }
  real mean_speed_m_s() const noexcept { return mean_speed_; }
  real bandwidth_m() const noexcept { return b_; }

 private:
  real lookup(const std::vector<real>& t, real r, real beyond) const noexcept {
    if (!(r >= 0)) r = 0;
    const real u = r / dr_;
    const std::size_t i = static_cast<std::size_t>(u);
    if (i + 1 >= t.size()) return beyond;
    const real a = u - static_cast<real>(i);
    return t[i] + a * (t[i + 1] - t[i]);
  }

  real b_ = 0, mean_speed_ = 0, rms_radius_ = 0, support_ = 0, dr_ = 0;
  std::vector<real> flux_, ratio_;
};

}  // namespace awj::models
