// awj/dem/injector.hpp: grains fed at a mass flow rate through an inlet disc.
//
// Each call to inject(solver, dt) raises the target mass by rate * dt and adds grains while the
// injected mass plus the next grain's mass stays within the target; so at all times
// 0 <= rate * t - injected mass < mass of the largest grain of the distribution (when the inlet is
// not blocked: a grain that cannot be placed after `attempts` tries waits for the next call).
// Diameters are drawn (by number) from a sieve range [d_min, d_max] with a law: uniform,
// normal truncated to the range (rejection), or Rosin-Rammler truncated to the range (inverse CDF:
// F(d) = 1 - exp(-(d/d63)^n), Rosin & Rammler 1933). Or by MASS from a sieve analysis
// (size_distribution::sieve: the cumulative mass fraction passing each sieve, interpolated
// linearly in d between sieves, the usual reading of a sieve curve): the injector then chooses the
// bin (between two sieves) of each grain by the largest mass deficit, the bin whose injected mass
// is furthest below its share w_i of the total M, so that the deficit D_i = w_i M - M_i of every
// bin stays within [-m_max, (K - 1) m_max] at all times (m_max the largest grain mass, K the bins
// with mass): a chosen bin had D_i >= 0 (the largest of numbers that sum to zero), so it falls to
// at least -(1 - w_i) m >= -m_max, and a bin not chosen only rises; the sum is zero, so none
// exceeds (K - 1) m_max. Inside a bin the mass is uniform in d, so the number density is
// proportional to d^-3 (inverse CDF d = (a^-2 - U (a^-2 - b^-2))^-1/2). Positions are uniform over the disc (radius
// sqrt(u) R_inlet, shrunk by the grain radius so the grain lies within the inlet); a position is
// accepted only if the new grain overlaps no existing grain. Velocity: speed along the direction.
#pragma once
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "../core/errors.hpp"
#include "../core/soa.hpp"
#include "../core/types.hpp"
#include "../io/checkpoint.hpp"

namespace awj::dem {

struct size_distribution {
  enum class law { uniform, normal, rosin_rammler, sieve };
  real min_diameter_m;
  real max_diameter_m;
  law kind = law::uniform;
  real mean_diameter_m = 0;    ///< normal: mean; rosin_rammler: d63 (the 63.2 % size)
  real spread = 0;             ///< normal: standard deviation (m); rosin_rammler: exponent n
  std::vector<real> sieve_diameters_m{};  ///< sieve: aperture sizes, increasing
  std::vector<real> passing_fraction{};   ///< sieve: cumulative MASS fraction passing each sieve

  static size_distribution uniform(real dmin, real dmax) { return {dmin, dmax, law::uniform, 0, 0}; }
  static size_distribution normal(real dmin, real dmax, real mean, real sd) { return {dmin, dmax, law::normal, mean, sd}; }
  static size_distribution rosin_rammler(real dmin, real dmax, real d63, real n) { return {dmin, dmax, law::rosin_rammler, d63, n}; }
  /// A sieve analysis, by mass: passing[k] is the mass fraction finer than diameters_m[k]
  /// (non-decreasing; normalised to the range, so mass in the pan or above the top sieve is not
  /// represented). Linear in d between sieves.
  static size_distribution sieve(std::vector<real> diameters_m, std::vector<real> passing) {
    const real lo = diameters_m.empty() ? 0.0 : diameters_m.front(), hi = diameters_m.empty() ? 0.0 : diameters_m.back();
    return {lo, hi, law::sieve, 0, 0, std::move(diameters_m), std::move(passing)};
  }

  /// sieve: number of bins (sieve intervals) and the mass fraction of bin k.
  std::size_t bins() const noexcept { return kind == law::sieve && sieve_diameters_m.size() > 1 ? sieve_diameters_m.size() - 1 : 0; }
  real bin_mass_fraction(std::size_t k) const noexcept {
    return (passing_fraction[k + 1] - passing_fraction[k]) / (passing_fraction.back() - passing_fraction.front());
  }
  /// sieve: a diameter in bin k with the mass uniform in d (number density ~ d^-3); u in [0, 1).
  real diameter_in_bin(std::size_t k, real u) const noexcept {
    const real a = sieve_diameters_m[k], b = sieve_diameters_m[k + 1];
    const real ia = 1 / (a * a), ib = 1 / (b * b);
    return std::min(b, std::max(a, 1 / std::sqrt(ia - u * (ia - ib))));
  }

  void validate() const {
    if (kind == law::sieve) {
      if (sieve_diameters_m.size() < 2 || passing_fraction.size() != sieve_diameters_m.size())
        throw invalid_argument("size distribution sieve sizes (count)", static_cast<real>(sieve_diameters_m.size()),
                               ">= 2, with one passing fraction per sieve (" + std::to_string(passing_fraction.size()) + " given)");
      for (std::size_t k = 0; k < sieve_diameters_m.size(); ++k) {
        require_positive("size distribution sieve diameter " + std::to_string(k), sieve_diameters_m[k]);
        require_in_range("size distribution passing fraction " + std::to_string(k), passing_fraction[k], 0.0, 1.0);
        if (k > 0 && !(sieve_diameters_m[k] > sieve_diameters_m[k - 1]))
          throw invalid_argument("size distribution sieve diameter " + std::to_string(k), sieve_diameters_m[k],
                                 "> the previous sieve " + awj::detail::to_text(sieve_diameters_m[k - 1]) + " (increasing)");
        if (k > 0 && passing_fraction[k] < passing_fraction[k - 1])
          throw invalid_argument("size distribution passing fraction " + std::to_string(k), passing_fraction[k],
                                 ">= the previous one " + awj::detail::to_text(passing_fraction[k - 1]) + " (cumulative)");
      }
      if (!(passing_fraction.back() > passing_fraction.front()))
        throw invalid_argument("size distribution passing fraction at the top sieve", passing_fraction.back(),
                               "> the fraction at the bottom sieve " + awj::detail::to_text(passing_fraction.front()));
    }
    require_positive("size distribution min_diameter_m", min_diameter_m);
    if (!(max_diameter_m >= min_diameter_m && std::isfinite(max_diameter_m)))
      throw invalid_argument("size distribution max_diameter_m", max_diameter_m, ">= min_diameter_m = " + awj::detail::to_text(min_diameter_m));
    if (kind == law::normal) {
      require_positive("size distribution mean_diameter_m", mean_diameter_m);
      require_positive("size distribution spread (standard deviation, m)", spread);
    }
    if (kind == law::rosin_rammler) {
      require_positive("size distribution mean_diameter_m (d63)", mean_diameter_m);
      require_positive("size distribution spread (Rosin-Rammler exponent)", spread);
    }
  }

  template <class Rng>
  real sample(Rng& rng) const {
    std::uniform_real_distribution<real> u(0, 1);
    switch (kind) {
      case law::uniform:
        return min_diameter_m + (max_diameter_m - min_diameter_m) * u(rng);
      case law::normal: {
        std::normal_distribution<real> g(mean_diameter_m, spread);
        for (int k = 0; k < 100000; ++k) {
          const real d = g(rng);
          if (d >= min_diameter_m && d <= max_diameter_m) return d;
        }
        throw invalid_argument("size distribution normal law", "no sample in the sieve range in 1e5 draws",
                               "a mean and spread that put mass inside [min_diameter_m, max_diameter_m]");
      }
      case law::rosin_rammler: {
        auto cdf = [&](real d) { return 1 - std::exp(-std::pow(d / mean_diameter_m, spread)); };
        const real f0 = cdf(min_diameter_m), f1 = cdf(max_diameter_m);
        const real f = f0 + (f1 - f0) * u(rng);
        return mean_diameter_m * std::pow(-std::log1p(-f), 1 / spread);
      }
      case law::sieve: {
        // independent draws by number: bin k with probability ~ its number of grains per unit
        // mass, w_k / (b - a) * (a^-2 - b^-2) / 2, then the d^-3 density inside it
        real total = 0;
        for (std::size_t k = 0; k < bins(); ++k) total += number_weight(k);
        real pick = total * u(rng);
        std::size_t k = 0;
        for (; k + 1 < bins(); ++k) {
          pick -= number_weight(k);
          if (pick < 0) break;
        }
        return diameter_in_bin(k, u(rng));
      }
    }
    return min_diameter_m;
  }

 private:
  real number_weight(std::size_t k) const noexcept {
    const real a = sieve_diameters_m[k], b = sieve_diameters_m[k + 1];
    return bin_mass_fraction(k) / (b - a) * (1 / (a * a) - 1 / (b * b)) / 2;
  }
};

struct injector_options {
  vec3 centre_m;
  vec3 direction;              ///< disc normal = injection direction (normalised)
  real inlet_radius_m;
  real mass_flow_kg_s;
  size_distribution sizes;
  real density_kg_m3;
  real speed_m_s;
  std::uint64_t seed = 1;
  int attempts = 20;           ///< placement tries per grain per call
};

class Injector {
 public:
  explicit Injector(injector_options o) : o_(o), rng_(o.seed), size_rng_(o.seed ^ 0x9e3779b97f4a7c15ULL) {
    if (!o_.centre_m.allFinite()) throw invalid_argument("injector centre_m", "non-finite", "finite coordinates");
    const real len = o_.direction.norm();
    if (!(len > 0 && std::isfinite(len))) throw invalid_argument("injector direction length", len, "finite and > 0");
    o_.direction /= len;
    require_positive("injector inlet_radius_m", o_.inlet_radius_m);
    require_non_negative("injector mass_flow_kg_s", o_.mass_flow_kg_s);
    o_.sizes.validate();
    if (o_.sizes.max_diameter_m >= 2 * o_.inlet_radius_m)
      throw invalid_argument("size distribution max_diameter_m", o_.sizes.max_diameter_m,
                             "< the inlet diameter " + awj::detail::to_text(2 * o_.inlet_radius_m));
    require_positive("injector density_kg_m3", o_.density_kg_m3);
    require_non_negative("injector speed_m_s", o_.speed_m_s);
    if (o_.attempts < 1) throw invalid_argument("injector attempts", o_.attempts, ">= 1");
    u_ = o_.direction.unitOrthogonal();
    w_ = o_.direction.cross(u_);
    by_bin_kg_.assign(o_.sizes.bins(), 0.0);
    next_d_ = draw_size();
  }

  /// Adds the grains due over the next dt_s; returns how many were added.
  template <class Solver>
  int inject(Solver& s, real dt_s) {
    require_non_negative("injector dt_s", dt_s);
    target_kg_ += o_.mass_flow_kg_s * dt_s;
    int added = 0;
    std::uniform_real_distribution<real> u(0, 1);
    for (;;) {
      const real r = 0.5 * next_d_;
      const real m = 4.0 / 3.0 * 3.14159265358979323846 * r * r * r * o_.density_kg_m3;
      if (injected_kg_ + m > target_kg_) break;
      bool placed = false;
      for (int a = 0; a < o_.attempts && !placed; ++a) {
        const real rho = (o_.inlet_radius_m - r) * std::sqrt(u(rng_)), phi = 2 * 3.14159265358979323846 * u(rng_);
        const vec3 p = o_.centre_m + rho * (std::cos(phi) * u_ + std::sin(phi) * w_);
        if (free_at(s, p, r)) {
          s.add_grain(p, o_.speed_m_s * o_.direction, r, o_.density_kg_m3);
          placed = true;
        }
      }
      if (!placed) break;  // inlet blocked: try again at the next call
      injected_kg_ += m;
      if (!by_bin_kg_.empty()) by_bin_kg_[next_bin_] += m;
      ++count_;
      ++added;
      next_d_ = draw_size();
    }
    return added;
  }

  real injected_mass_kg() const noexcept { return injected_kg_; }
  real target_mass_kg() const noexcept { return target_kg_; }
  std::int64_t injected_count() const noexcept { return count_; }
  /// Mass of the largest grain the distribution can produce (the granularity of the rate).
  real max_grain_mass_kg() const noexcept {
    const real r = 0.5 * o_.sizes.max_diameter_m;
    return 4.0 / 3.0 * 3.14159265358979323846 * r * r * r * o_.density_kg_m3;
  }
  const injector_options& options() const noexcept { return o_; }
  /// The smallest grain it can add (the size distribution's smallest diameter / 2) and the grains' density.
  real smallest_radius_m() const noexcept { return 0.5 * o_.sizes.min_diameter_m; }
  real density_kg_m3() const noexcept { return o_.density_kg_m3; }
  /// Sieve distributions: the mass injected in each bin (between sieves k and k + 1), kg.
  const std::vector<real>& injected_mass_by_bin_kg() const noexcept { return by_bin_kg_; }

 private:
  /// The next grain's diameter: drawn from the law, or for a sieve curve (by mass) in the bin of
  /// the largest mass deficit w_k M - M_k (bins without mass never), d^-3 inside the bin.
  real draw_size() {
    if (by_bin_kg_.empty()) return o_.sizes.sample(size_rng_);
    std::size_t best = 0;
    real most = -std::numeric_limits<real>::infinity();
    for (std::size_t k = 0; k < by_bin_kg_.size(); ++k) {
      const real w = o_.sizes.bin_mass_fraction(k);
      if (!(w > 0)) continue;
      const real deficit = w * injected_kg_ - by_bin_kg_[k];
      if (deficit > most) {
        most = deficit;
        best = k;
      }
    }
    next_bin_ = best;
    std::uniform_real_distribution<real> u(0, 1);
    return o_.sizes.diameter_in_bin(best, u(size_rng_));
  }

  template <class Solver>
  static bool free_at(Solver& s, const vec3& p, real r) {
    const auto& g = s.grains();
    const auto x = g.template span<awj::field::position<3>>();
    const auto rad = g.template span<awj::field::radius>();
    for (std::size_t i = 0; i < x.size(); ++i) {
      const real c = r + rad[i];
      if ((x[i] - p).squaredNorm() < c * c) return false;
    }
    return true;
  }

  injector_options o_;
  std::mt19937_64 rng_, size_rng_;  // positions; sizes (a stream of their own: the size sequence
                                    // does not depend on how many placement tries were needed)
  vec3 u_, w_;
  real next_d_ = 0, injected_kg_ = 0, target_kg_ = 0;
  std::vector<real> by_bin_kg_;
  std::size_t next_bin_ = 0;
  std::int64_t count_ = 0;

  // ---- checkpoint (docs/reliability.md): both random-number streams (standard text form, exact), the
  // size of the next grain, the mass targets and the count. The options belong to the scene.
 public:
  void save(io::checkpoint_writer& w, const std::string& p) const {
    w.rng(p + ".rng", rng_);
    w.rng(p + ".size_rng", size_rng_);
    w.value<real>(p + ".next_diameter_m", next_d_);
    w.value<real>(p + ".injected_kg", injected_kg_);
    w.value<real>(p + ".target_kg", target_kg_);
    w.value<std::int64_t>(p + ".count", count_);
  }
  void load(const io::checkpoint_reader& r, const std::string& p) {
    auto a = r.rng<std::mt19937_64>(p + ".rng");
    auto b = r.rng<std::mt19937_64>(p + ".size_rng");
    const real d = r.value<real>(p + ".next_diameter_m"), inj = r.value<real>(p + ".injected_kg"), tgt = r.value<real>(p + ".target_kg");
    const auto n = r.value<std::int64_t>(p + ".count");
    if (!(d >= o_.sizes.min_diameter_m && d <= o_.sizes.max_diameter_m) || !(inj >= 0) || !std::isfinite(tgt) || n < 0)
      throw io_error(r.origin(), "injector checkpoint out of range for this size distribution");
    rng_ = a;
    size_rng_ = b;
    next_d_ = d;
    injected_kg_ = inj;
    target_kg_ = tgt;
    count_ = n;
  }
};

}  // namespace awj::dem
