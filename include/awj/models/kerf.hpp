// awj/models/kerf.hpp: kerf cross-section evolution on a height field (Boost.MultiArray).
//
// The workpiece surface across the cut is a height field: depth d(y) >= 0 below the original
// surface at nodes y_j = -W + j dy. The jet (axis vertical, grains falling straight down) crosses
// the section while it traverses: with the jet axis at distance x_c along the cut, the grain mass
// reaching the section per unit area and per unit x_c is
//   Phi(y, x_c) = (m_dot_a / u_traverse) f(sqrt(x_c^2 + y^2), R)          (f: a JetProfile)
// and x_c runs over the footprint, -X..X (X the profile's support). A surface element of slope
// s = dd/dy is hit at the angle a = atan(1/|s|) from the surface; the grains landing on its
// horizontal projection dy remove Phi dy e(v, a) of volume (e = erosion per kg, a wear::WearLaw),
// which lowers it vertically by Phi e (the area factor sqrt(1+s^2) cancels between the inclined
// area and the normal recession). So d obeys the Hamilton-Jacobi equation
//   dd/dx_c = Phi(y, x_c) e(v(d), atan(1/|grad d|))                            (1)
// the classical surface-evolution form of abrasive-jet kerf models (e.g. ten Thije Boonkkamp &
// Jansen 2002, "An analytical solution for mechanical etching of glass by powder blasting",
// J. Eng. Math. 43; Slikkerveer et al. 2000, Wear 236).
//
// The cutting front: the section sits x_c behind the jet, so its history d(y, x_c) is the steady
// front in the jet's frame, and the front's slope along the cut is dd/dx_c, the recession rate
// itself. With kerf_grid::front_slope (the default) the impact angle takes both slopes,
// |grad d|^2 = (dd/dy)^2 + (dd/dx_c)^2, which makes (1) implicit in the rate (solved per node,
// front_rate); without it, the slope across the cut alone. cut() records the centre line's front
// and its drag-back angle (kerf_result).
//
// The grains' speed at depth is a policy (SpeedLoss): KerfWaterSheet (kerf_water.hpp: the water
// sheet running down the front, the kerf case's), LinearSpeedLoss v = v0 - beta d (a retarding
// force proportional to the grain speed, dv/dd = -beta), ExponentialSpeedLoss v = v0 exp(-d/lambda)
// (drag quadratic in speed), NoSpeedLoss. A policy with intercepted_fraction(depth_m) (KerfWaterSheet:
// grain-grain interference) also removes that fraction of the arriving grains from the flux.
//
// Numerics: explicit Euler in x_c with the Lax-Friedrichs flux for (1) (Osher & Shu 1991,
// "High-order essentially nonoscillatory schemes for Hamilton-Jacobi equations", SIAM J. Numer.
// Anal. 28), its dissipation bounded over all slopes: monotone, first order in dy and dx_c. The step obeys dx_c max|dH/dp| <= cfl dy
// and max |dd| <= depth_step dy; the edges use linear extrapolation (a plane stays a plane).
#pragma once
#include <algorithm>
#include <boost/multi_array.hpp>
#include <cmath>
#include <concepts>
#include <cstdint>
#include <cstddef>
#include <string>
#include <type_traits>
#include <vector>

#include "../core/errors.hpp"
#include "../core/types.hpp"
#include "../core/units.hpp"
#include "../wear/wear_law.hpp"
#include "jet_structure.hpp"

namespace awj::models {

/// Grain speed after the grain has gone `depth_m` into the kerf.
template <class S>
concept SpeedLoss = requires(const S& s, real v0, real d) {
  { s.speed_m_s(v0, d) } -> std::convertible_to<real>;
};

/// No loss: v = v0 (the kerf never stops deepening; for tests).
struct NoSpeedLoss {
  real speed_m_s(real v0, real) const noexcept { return v0; }
};

/// v = max(v0 - beta d, 0): a retarding force proportional to speed (dv/dd = -beta).
class LinearSpeedLoss {
 public:
  explicit LinearSpeedLoss(real beta_per_s) : beta_(require_positive("beta_per_s", beta_per_s)) {}
  real speed_m_s(real v0, real d) const noexcept { return std::max(v0 - beta_ * d, 0.0); }
  real beta_per_s() const noexcept { return beta_; }

 private:
  real beta_;
};

/// v = v0 exp(-d / lambda): drag quadratic in speed (dv/dd = -v / lambda).
class ExponentialSpeedLoss {
 public:
  explicit ExponentialSpeedLoss(real length_m) : inv_l_(1.0 / require_positive("length_m", length_m)) {}
  real speed_m_s(real v0, real d) const noexcept { return v0 * std::exp(-d * inv_l_); }

 private:
  real inv_l_;
};

/// The cross-section grid and the step controls.
struct kerf_grid {
  real half_width_m = units::mm(1.5);  ///< nodes span [-W, W]
  real cell_m = units::um(10);         ///< node spacing dy
  real cfl = 0.8;                      ///< dx_c max|dH/dp| / dy (LLF is monotone for <= 1)
  real depth_step = 0.25;              ///< max depth change per step, in cells
  real edge_depth_m = units::um(10);   ///< a node is "cut" when deeper than this (top width)
  /// true: in cut(), the impact angle sees the front's slope along the cut (dd/dx_c, the recession
  /// rate itself) as well as the slope across it, so grains strike the inclined cutting front;
  /// false: the slope across the cut only (the section struck as if the surface were level along
  /// the cut).
  bool front_slope = true;
  void validate() const {
    require_positive("half_width_m", half_width_m);
    require_positive("cell_m", cell_m);
    if (!(half_width_m / cell_m >= 4 && half_width_m / cell_m <= 1e6))
      throw invalid_argument("half_width_m / cell_m", half_width_m / cell_m, "[4, 1e6]");
    require_in_range("cfl", cfl, 1e-3, 1.0);
    require_in_range("depth_step", depth_step, 1e-3, 1.0);
    require_positive("edge_depth_m", edge_depth_m);
  }
};

/// One traverse of the jet over the section.
struct kerf_pass {
  real grain_speed_m_s = 500.0;                   ///< grain speed at the workpiece surface
  real abrasive_mass_flow_kg_s = units::kg_per_min(0.18);
  real traverse_speed_m_s = units::mm_per_min(80);
  real jet_radius_m = units::mm(0.6);             ///< R of the JetProfile (Yanaida)
  void validate() const {
    require_positive("grain_speed_m_s", grain_speed_m_s);
    require_non_negative("abrasive_mass_flow_kg_s", abrasive_mass_flow_kg_s);
    require_positive("traverse_speed_m_s", traverse_speed_m_s);
    require_positive("jet_radius_m", jet_radius_m);
  }
};

/// The profile after a pass, and its depth and top width.
struct kerf_result {
  std::vector<real> y_m, depth_m;  ///< the whole profile, depth positive downward
  real max_depth_m = 0;
  real top_width_m = 0;           ///< width at the original surface (depth > edge_depth_m)
  std::int64_t steps = 0;
  /// The cutting front on the kerf's centre line in the jet's frame: at distance behind_jet_m[i]
  /// behind the jet axis (negative: ahead of it) the centre line is front_depth_m[i] deep.
  std::vector<real> behind_jet_m, front_depth_m;
  /// Drag-back (jet lag) angle: the centre-line front's mean inclination from the jet axis between
  /// 10 % and 90 % of the final depth, atan(dx / dd), degrees (0: a vertical front).
  real jet_lag_deg = 0;
};

/// The drag-back angle of a centre-line front (kerf_result::jet_lag_deg): atan of the distance
/// along the cut over the depth between the points at 10 % and 90 % of the final depth, each
/// interpolated linearly. Returns 0 for a front shallower than one node step.
inline real jet_lag_deg(const std::vector<real>& behind_jet_m, const std::vector<real>& front_depth_m) {
  if (behind_jet_m.size() != front_depth_m.size())
    throw invalid_argument("front_depth_m.size()", static_cast<real>(front_depth_m.size()),
                           "behind_jet_m.size() = " + std::to_string(behind_jet_m.size()));
  if (front_depth_m.size() < 2 || !(front_depth_m.back() > 0)) return 0;
  const real D = front_depth_m.back();
  auto at = [&](real level) {
    for (std::size_t i = 1; i < front_depth_m.size(); ++i)
      if (front_depth_m[i] >= level) {
        const real d0 = front_depth_m[i - 1], d1 = front_depth_m[i];
        const real t = d1 > d0 ? (level - d0) / (d1 - d0) : 1.0;
        return behind_jet_m[i - 1] + t * (behind_jet_m[i] - behind_jet_m[i - 1]);
      }
    return behind_jet_m.back();
  };
  const real dx = at(0.9 * D) - at(0.1 * D);
  return std::atan2(dx, 0.8 * D) * 180.0 / units::pi;
}

template <class W, class P = ParabolicProfile, class S = LinearSpeedLoss>
class KerfSection {
  static_assert(wear::WearLaw<W>, "awj: W does not model awj::wear::WearLaw (needs volume_m3(const wear::impact&) and name)");
  static_assert(JetProfile<P>,
                "awj: P does not model awj::models::JetProfile (needs flux_per_m2(r, R) and support_radius_m(R))");
  static_assert(SpeedLoss<S>, "awj: S does not model awj::models::SpeedLoss (needs speed_m_s(v0, depth_m))");

 public:
  /// grain_diameter_m: the diameter every impact carries (size-dependent laws such as
  /// wear::Oka2005 read it; the kerf case's 0.18 mm garnet by default). The law's volume must be
  /// linear in the grain mass: the section reads it per kg.
  KerfSection(W wear, P profile, S loss, kerf_grid grid, real grain_diameter_m = units::mm(0.18))
      : wear_(wear), profile_(profile), loss_(loss), g_(grid), d_grain_(require_positive("grain_diameter_m", grain_diameter_m)) {
    g_.validate();
    n_ = static_cast<std::size_t>(std::llround(2.0 * g_.half_width_m / g_.cell_m)) + 1;
    dy_ = 2.0 * g_.half_width_m / static_cast<real>(n_ - 1);
    d_.resize(boost::extents[static_cast<long>(n_) + 2]);  // one ghost node each side
    rate_.resize(boost::extents[static_cast<long>(n_)]);
    phi_.resize(boost::extents[static_cast<long>(n_)]);
    std::fill(d_.data(), d_.data() + d_.num_elements(), 0.0);
  }

  std::size_t nodes() const noexcept { return n_; }
  real cell_m() const noexcept { return dy_; }
  real y_m(std::size_t j) const noexcept { return -g_.half_width_m + dy_ * static_cast<real>(j); }
  real depth_m(std::size_t j) const noexcept { return d_[static_cast<long>(j) + 1]; }
  /// Set the initial surface (depth at every node), e.g. an inclined plane for the tests.
  template <class F>
  void set_depth(F&& depth_of_y) {
    for (std::size_t j = 0; j < n_; ++j) d_[static_cast<long>(j) + 1] = depth_of_y(y_m(j));
  }

  /// Advance (1) from tau0 to tau1 with grain speed v0 at the surface and the flux callable
  /// phi(y_m, tau) (kg per m^2 of horizontal area per unit tau). Returns the number of steps.
  /// With front_slope, tau is the jet's position along the cut in metres (as in cut()): the
  /// surface's slope along the cut is then the recession rate dd/dtau itself, and the impact
  /// angle atan(1 / |grad d|) takes both slopes, which makes (1) implicit in the rate; it is solved
  /// at each node by bracketing and regula falsi to 1e-12 relative (front_rate). `trace`, when given, receives
  /// (tau, depth of the middle node) after every step. `speed_ratio`, when given, scales v0 at
  /// each node: the grains reaching (y, tau) arrive at v0 speed_ratio(y, tau) (a jet whose speed
  /// varies across it).
  template <class Flux, class Trace = std::nullptr_t, class Ratio = std::nullptr_t>
  std::int64_t advance(Flux&& phi, real v0, real tau0, real tau1, bool front_slope = false, Trace trace = nullptr,
                       Ratio speed_ratio = nullptr) {
    require_positive("grain speed v0", v0);
    if (!(tau1 > tau0)) throw invalid_argument("tau1 - tau0", tau1 - tau0, "> 0");
    const real max_dtau = (tau1 - tau0) / 200.0;  // resolve the footprint's passage in time
    const long n = static_cast<long>(n_);
    real tau = tau0;
    std::int64_t steps = 0;
    while (tau < tau1) {
      fill_ghosts();
      real a_max = 0, r_max = 0;
      for (long j = 0; j < n; ++j) phi_[j] = phi(y_m(static_cast<std::size_t>(j)), tau);
      for (long j = 0; j < n; ++j) {
        real f = phi_[j];
        if (f == 0.0) { rate_[j] = 0.0; continue; }
        const long k = j + 1;
        if constexpr (requires(const S& s, real d) {
                        { s.intercepted_fraction(d) } -> std::convertible_to<real>;
                      })
          f *= 1 - loss_.intercepted_fraction(d_[k]);
        const real qm = (d_[k] - d_[k - 1]) / dy_, qp = (d_[k + 1] - d_[k]) / dy_;
        real vs = v0;
        if constexpr (!std::is_same_v<Ratio, std::nullptr_t>) vs = v0 * speed_ratio(y_m(static_cast<std::size_t>(j)), tau);
        const real v = loss_.speed_m_s(vs, d_[k]);
        const real sy = std::abs(0.5 * (qm + qp));
        const real H = front_slope ? front_rate(f, v, sy) : f * erosion_per_kg(v, sy);
        const real a = f * slope_sensitivity(v, qm, qp);
        rate_[j] = H + 0.5 * a * (qp - qm);
        a_max = std::max(a_max, a);
        r_max = std::max(r_max, std::abs(rate_[j]));
      }
      real dtau = std::min(max_dtau, tau1 - tau);
      if (a_max > 0) dtau = std::min(dtau, g_.cfl * dy_ / a_max);
      if (r_max > 0) dtau = std::min(dtau, g_.depth_step * dy_ / r_max);
      for (long j = 0; j < n; ++j) {
        d_[j + 1] += dtau * rate_[j];
        if (!std::isfinite(d_[j + 1]))
          throw instability_error(steps, tau, "kerf node " + std::to_string(j), "depth_m", d_[j + 1], "finite");
      }
      tau += dtau;
      ++steps;
      if constexpr (!std::is_same_v<Trace, std::nullptr_t>) trace(tau, d_[static_cast<long>(n_ / 2) + 1]);
      if (steps > 50'000'000)
        throw instability_error(steps, tau, "kerf section", "steps", static_cast<real>(steps), "50e6 (step size collapsed)");
    }
    return steps;
  }

  /// One traverse of the jet over the section (x_c from -X to X), starting from the current surface.
  /// A profile with speed_ratio(r) (NozzleJet) sets the grains' speed across the jet:
  /// pass.grain_speed_m_s times that ratio.
  kerf_result cut(const kerf_pass& pass) {
    pass.validate();
    const real R = pass.jet_radius_m;
    const real X = profile_.support_radius_m(R);
    const real line_mass = pass.abrasive_mass_flow_kg_s / pass.traverse_speed_m_s;  // kg per m of cut
    const P prof = profile_;
    auto phi = [prof, line_mass, R](real y, real xc) { return line_mass * prof.flux_per_m2(std::sqrt(xc * xc + y * y), R); };
    kerf_result r;
    // x_c is how far the jet axis has passed the section: from X before it to X past it, so the
    // section lies x_c behind the jet, and the section's history is the steady front in the
    // jet's frame
    auto trace = [&r](real xc, real d) {
      r.behind_jet_m.push_back(xc);
      r.front_depth_m.push_back(d);
    };
    r.behind_jet_m.push_back(-X);
    r.front_depth_m.push_back(depth_m(n_ / 2));
    if constexpr (requires(const P& q, real x) {
                    { q.speed_ratio(x) } -> std::convertible_to<real>;
                  }) {
      auto ratio = [prof](real y, real xc) { return prof.speed_ratio(std::sqrt(xc * xc + y * y)); };
      r.steps = pass.abrasive_mass_flow_kg_s > 0 ? advance(phi, pass.grain_speed_m_s, -X, X, g_.front_slope, trace, ratio) : 0;
    } else {
      r.steps = pass.abrasive_mass_flow_kg_s > 0 ? advance(phi, pass.grain_speed_m_s, -X, X, g_.front_slope, trace) : 0;
    }
    measure(r);
    r.jet_lag_deg = jet_lag_deg(r.behind_jet_m, r.front_depth_m);
    return r;
  }

  /// Fill a result with the current profile, its maximum depth and its top width.
  void measure(kerf_result& r) const {
    r.y_m.resize(n_);
    r.depth_m.resize(n_);
    r.max_depth_m = 0;
    for (std::size_t j = 0; j < n_; ++j) {
      r.y_m[j] = y_m(j);
      r.depth_m[j] = depth_m(j);
      r.max_depth_m = std::max(r.max_depth_m, r.depth_m[j]);
    }
    // Outermost crossings of the edge depth, interpolated linearly between nodes.
    const real e = g_.edge_depth_m;
    r.top_width_m = 0;
    std::size_t lo = 0, hi = n_ - 1;
    while (lo < n_ && r.depth_m[lo] <= e) ++lo;
    while (hi > 0 && r.depth_m[hi] <= e) --hi;
    if (lo >= n_ || hi < lo) return;
    auto cross = [&](std::size_t out, std::size_t in) {
      const real t = (e - r.depth_m[out]) / (r.depth_m[in] - r.depth_m[out]);
      return r.y_m[out] + t * (r.y_m[in] - r.y_m[out]);
    };
    const real yl = lo == 0 ? r.y_m[0] : cross(lo - 1, lo);
    const real yr = hi == n_ - 1 ? r.y_m[n_ - 1] : cross(hi + 1, hi);
    r.top_width_m = yr - yl;
  }

 private:
  /// The recession rate q = f e(v, atan(1 / sqrt(sy^2 + q^2))) of a node whose slope across the cut
  /// is sy and along the cut q itself (front_slope). g(q) = q - f e(...) is negative at q = 0
  /// and positive once q exceeds f times the law's largest volume per kg, so a root is
  /// bracketed (by doubling from f e at the lateral slope alone) and found by the Illinois
  /// variant of regula falsi (superlinear, keeps the bracket) to 1e-12 relative.
  real front_rate(real f, real v, real sy) const {
    auto g = [&](real q) { return q - f * erosion_per_kg(v, std::sqrt(sy * sy + q * q)); };
    real lo = 0, hi = f * erosion_per_kg(v, sy);
    if (!(hi > 0)) return 0;
    real glo = -hi, ghi = g(hi);
    int grow = 0;
    while (ghi < 0) {
      lo = hi;
      glo = ghi;
      hi *= 2;
      ghi = g(hi);
      if (++grow > 200 || !std::isfinite(ghi)) throw instability_error(0, 0, "kerf front", "recession rate bracket", hi, "a finite root");
    }
    int side = 0;
    for (int it = 0; it < 200 && hi - lo > 1e-12 * hi; ++it) {
      const real q = (lo * ghi - hi * glo) / (ghi - glo);
      const real gq = g(q);
      if (gq == 0) return q;
      if (gq < 0) {
        lo = q;
        glo = gq;
        if (side == -1) ghi *= 0.5;
        side = -1;
      } else {
        hi = q;
        ghi = gq;
        if (side == 1) glo *= 0.5;
        side = 1;
      }
    }
    return 0.5 * (lo + hi);
  }
  /// Erosion per kg at speed v on a surface of slope magnitude s (impact angle atan(1/s)).
  real erosion_per_kg(real v, real s) const { return volume_per_kg(v, std::atan2(1.0, s)); }
  /// The law's volume for 1 kg of grains at speed v and angle a from the surface.
  real volume_per_kg(real v, real a) const {
    wear::impact e;
    e.mass_kg = 1.0;
    e.speed_m_s = v;
    e.angle_rad = a;
    e.diameter_m = d_grain_;
    return wear_.volume_m3(e);
  }
  /// Local bound on |dH/dp| per unit flux for slopes p between qm and qp:
  /// max of |de/da| sin^2 a (dp/da = -1/sin^2 a for |p| = cot a) over the impact angles those
  /// slopes span (up to normal impact when qm and qp differ in sign), sampled on 3 angle
  /// intervals. Sampling only the node's own two slopes misses the maximum in between and lets
  /// a one-node spike grow; bounding over all slopes smears the kerf (both were tried).
  real slope_sensitivity(real v, real qm, real qp) const {
    const real am = std::atan2(1.0, std::abs(qm)), ap = std::atan2(1.0, std::abs(qp));
    real lo = std::min(am, ap), hi = std::max(am, ap);
    if ((qm < 0) != (qp < 0)) hi = 0.5 * units::pi;
    constexpr int m = 3;
    if (hi - lo < 1e-9) {  // one slope: a central difference
      const real h = 1e-5, l = std::max(lo - h, 0.0), u = std::min(lo + h, 0.5 * units::pi);
      const real s = std::sin(lo);
      return std::abs(volume_per_kg(v, u) - volume_per_kg(v, l)) / (u - l) * s * s;
    }
    const real h = (hi - lo) / m;
    real A = 0, e_prev = volume_per_kg(v, lo);
    for (int i = 1; i <= m; ++i) {
      const real a = lo + h * i, e = volume_per_kg(v, a);
      const real s = std::sin(std::max(a, lo + h * (i - 1)));
      A = std::max(A, std::abs(e - e_prev) / h * s * s);
      e_prev = e;
    }
    return A;
  }
  void fill_ghosts() {
    const long n = static_cast<long>(n_);
    d_[0] = 2.0 * d_[1] - d_[2];
    d_[n + 1] = 2.0 * d_[n] - d_[n - 1];
  }

  W wear_;
  P profile_;
  S loss_;
  kerf_grid g_;
  real d_grain_;
  std::size_t n_ = 0;
  real dy_ = 0;
  boost::multi_array<real, 1> d_, rate_, phi_;
};

}  // namespace awj::models
