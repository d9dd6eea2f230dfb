// awj/models/divergent_jet.hpp: the abrasive jet at the workpiece as the focusing tube's bore
// carried ballistically over the standoff with a spread of directions (a JetProfile), the kerf
// case's default jet.
//
// At the tube's exit the grains fill the bore (radius a = d_t / 2) evenly: the tube's repeated
// wall collisions mix them across it (the reference study's trajectories; Momber & Kovacevic,
// "Principles of Abrasive Water Jet Machining", Springer 1998, ch. 4). Each leaves with a small
// transverse velocity: its two transverse components are taken as independent Gaussians of
// standard deviation sigma_theta v (sigma_theta the r.m.s. divergence angle per component). Over
// the standoff h a grain flies straight (drag changes its speed by under 1 % over a few mm and its
// direction not at all: nozzle_jet.hpp), so it lands displaced from its exit point by a 2-D
// Gaussian of standard deviation s = sigma_theta h. The landing flux is the bore's disc convolved
// with that Gaussian; averaged over the azimuth (the disc is round) it is
//   f(r) = 1 / (pi a^2) integral_0^a (r' / s^2) exp(-(r^2 + r'^2) / (2 s^2)) I0(r r' / s^2) dr'
//        = (1 - Q1(r / s, a / s)) / (pi a^2)                               (Q1: Marcum's Q)
// the probability that a grain landing at r left from inside the bore, per unit area. It
// integrates to one over the plane; its mean square radius is a^2 / 2 + 2 s^2 (the variances of
// the disc and of the spread add); on the axis f(0) = (1 - exp(-a^2 / (2 s^2))) / (pi a^2).
// Unlike a cone with a hard edge (jet_structure.hpp's profiles, all of whose grains land inside R),
// the fringe decays as a Gaussian beyond the bore: the kerf's top edge lies where the grains that
// reach the fringe have removed the edge depth (kerf_grid::edge_depth_m), so the top width grows
// with the energy the grains bring per unit length (pressure, abrasive flow, slower traverse) and
// with the standoff (s = sigma_theta h), while the bore's core, and with it the depth, changes
// little with standoff.
//
// The divergence is the kerf case's assumed one (cases::kerf_process::spreading_coefficient,
// C = tan 2 deg, not fitted): the Yanaida radius a + C h is read as the bore plus two standard
// deviations of the spread, sigma_theta = C / 2 (for_spreading). The grains' speed is uniform across the jet
// (the tube model's exit speed).
//
// Numerics: f is tabulated on `points` radii over [0, a + 8 s] (beyond, the flux is below
// exp(-32) of the axis value and is dropped) by Gauss-Legendre quadrature on panels of at most
// s / 4 across the bore (8 nodes each: the integrand is smooth on the scale s), with the scaled
// Bessel function exp(-z) I0(z) (nozzle_jet.hpp) so that no exponential overflows.
#pragma once
#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <vector>

#include "../core/errors.hpp"
#include "../core/types.hpp"
#include "../core/units.hpp"
#include "nozzle_jet.hpp"

namespace awj::models {

class DivergentBoreJet {
 public:
  /// bore_radius_m: a, the focusing tube's radius; spread_m: s = sigma_theta h, the standard
  /// deviation of a grain's landing displacement per transverse direction (0: the bore's disc
  /// itself, a hard edge); points: the radial table's size.
  DivergentBoreJet(real bore_radius_m, real spread_m, std::size_t points = 400)
      : a_(require_positive("bore_radius_m", bore_radius_m)), s_(require_non_negative("spread_m", spread_m)) {
    if (points < 16 || points > 100000) throw invalid_argument("points", static_cast<real>(points), "[16, 100000]");
    if (!(s_ <= 10 * a_)) throw invalid_argument("spread_m", s_, "[0, 10 bore_radius_m]");
    if (s_ < 1e-6 * a_) {  // the disc: the table is not needed
      support_ = a_;
      return;
    }
    support_ = a_ + 8 * s_;
    dr_ = support_ / static_cast<real>(points - 1);
    flux_.assign(points, 0);
    // 8-point Gauss-Legendre on [-1, 1]
    static constexpr std::array<real, 4> x{0.1834346424956498, 0.5255324099163290, 0.7966664774136267, 0.9602898564975363};
    static constexpr std::array<real, 4> w{0.3626837833783620, 0.3137066458778873, 0.2223810344533745, 0.1012285362903763};
    const std::size_t panels = std::max<std::size_t>(8, static_cast<std::size_t>(std::ceil(a_ / (0.25 * s_))));
    const real h = a_ / static_cast<real>(panels), s2 = s_ * s_;
    const real norm = 1 / (units::pi * a_ * a_ * s2);
    for (std::size_t k = 0; k < points; ++k) {
      const real r = dr_ * static_cast<real>(k);
      auto g = [&](real rp) {
        const real d = r - rp;
        return rp * std::exp(-d * d / (2 * s2)) * detail::scaled_bessel_i0(r * rp / s2);
      };
      real sum = 0;
      for (std::size_t p = 0; p < panels; ++p) {
        const real c = h * (static_cast<real>(p) + 0.5), half = 0.5 * h;
        for (std::size_t i = 0; i < 4; ++i) sum += w[i] * half * (g(c - half * x[i]) + g(c + half * x[i]));
      }
      flux_[k] = norm * sum;
    }
  }

  /// The kerf case's jet: the bore of a tube of diameter tube_diameter_m over standoff_m with
  /// sigma_theta = spreading_coefficient / 2 (the Yanaida radius a + C h as the bore plus two
  /// standard deviations of the spread; header).
  static DivergentBoreJet for_spreading(real tube_diameter_m, real spreading_coefficient, real standoff_m) {
    require_positive("tube_diameter_m", tube_diameter_m);
    require_non_negative("spreading_coefficient", spreading_coefficient);
    require_non_negative("standoff_m", standoff_m);
    return DivergentBoreJet(0.5 * tube_diameter_m, 0.5 * spreading_coefficient * standoff_m);
  }

  /// Fraction of the grain mass per m^2 at radius r (R, the cone's radius, does not enter).
  real flux_per_m2(real r, real /*R*/) const noexcept {
    if (flux_.empty()) return r <= a_ ? 1 / (units::pi * a_ * a_) : 0.0;
    if (!(r >= 0)) r = 0;
    const real u = r / dr_;
    const std::size_t i = static_cast<std::size_t>(u);
    if (i + 1 >= flux_.size()) return 0.0;
    const real t = u - static_cast<real>(i);
    return flux_[i] + t * (flux_[i + 1] - flux_[i]);
  }
  real support_radius_m(real /*R*/) const noexcept { return support_; }
  /// The radius of a parabolic jet with the same mean square radius (R^2 / 3):
  /// sqrt(3 (a^2 / 2 + 2 s^2)), the width the kerf's water sheet spreads over.
  real equivalent_radius_m(real /*R*/ = 0) const noexcept { return std::sqrt(3 * (0.5 * a_ * a_ + 2 * s_ * s_)); }
  real bore_radius_m() const noexcept { return a_; }
  real spread_m() const noexcept { return s_; }

 private:
  real a_ = 0, s_ = 0, support_ = 0, dr_ = 0;
  std::vector<real> flux_;
};

}  // namespace awj::models
