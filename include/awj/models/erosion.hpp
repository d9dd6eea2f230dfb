// awj/models/erosion.hpp: the erosion law the kerf model reads, as a policy.
//
// Concept models::ErosionLaw: `double volume_removed(mass_kg, speed_m_s, angle_rad) const`, the
// target volume (m^3) removed by grains of total mass m hitting at speed v and angle a measured
// FROM THE SURFACE (0 grazing, pi/2 normal). Linear in m (the kerf solver relies on it).
//
// FinnieBitter is local to models/ because the wear module (include/awj/wear/, wear::Finnie1960,
// wear::Oka2005) has no deformation term; its laws enter through WearLawErosion (wear_adaptor.hpp).
// The kerf case's default is RepeatedImpacts<FinnieBitter> (below): a grain strikes until its
// kinetic energy is spent, instead of once.
//
// FinnieBitter = Finnie's cutting wear + Bitter's deformation wear:
//   Finnie (1960), "Erosion of surfaces by solid particles", Wear 3, 87-103, as written in the
//   reference study (its Eq. 1), flow stress p:
//     Q_c = m v^2 / (8 p) (sin 2a - 3 sin^2 a)   for tan a < 1/3
//     Q_c = m v^2 / (24 p) cos^2 a               for tan a >= 1/3
//   which removes nothing at normal impact. Metals do lose material there (Hutchings 1981: about
//   a third of the peak), which Bitter (1963), "A study of erosion phenomena, part I", Wear 6, 5-21,
//   explains by deformation wear:
//     Q_d = m (v sin a - K)^2 / (2 eps)   for v sin a > K, else 0
//   with K the elastic-limit threshold speed and eps the deformation wear factor (J/m^3).
// Defaults (C45 steel): p = A + B = 553.1 + 600.8 MPa, the Johnson-Cook flow stress at unit
// plastic strain (Jaspers & Dautzenberg 2002, docs/reference-data.md); eps = p, the choice of
// Hashish's AWJ deformation-wear model (Hashish 1989, "A model for abrasive-waterjet (AWJ)
// machining", J. Eng. Mater. Technol. 111, 154-162: specific deformation energy = flow stress);
// K = 0 (for steel K is a few m/s, negligible against 700 m/s grains). The alternative
// c45_hutchings_ratio() sets eps so that normal impact removes a third of Finnie's peak, the ratio
// of low-speed grit blasting; with it the kerf case cannot reach the study's base-point depth
// even with no loss at all, with one impact or with repeated impacts (docs/models.md, "eps = p or
// Hutchings' ratio"). With eps = p the repeated-impact energy accounting is exact.
#pragma once
#include <algorithm>
#include <cmath>
#include <concepts>
#include <utility>

#include "../core/errors.hpp"

namespace awj::models {

template <class W>
concept ErosionLaw = std::copy_constructible<W> && requires(const W& w, double m, double v, double a) {
  { w.volume_removed(m, v, a) } -> std::convertible_to<double>;
};

/// Finnie (1960) cutting wear plus Bitter (1963) deformation wear (see the header comment).
class FinnieBitter {
 public:
  static constexpr double finnie_peak = 0.3027756377319946;  ///< max of sin 2a - 3 sin^2 a (a = 16.845 deg)
  static constexpr double c45_flow_stress_Pa = 553.1e6 + 600.8e6;

  /// flow stress p (Pa), deformation wear factor eps (J/m^3), threshold speed K (m/s).
  FinnieBitter(double flow_stress_Pa, double deformation_factor_J_m3, double threshold_speed_m_s = 0.0)
      : p_(require_positive("flow_stress_Pa", flow_stress_Pa)),
        eps_(require_positive("deformation_factor_J_m3", deformation_factor_J_m3)),
        K_(require_non_negative("threshold_speed_m_s", threshold_speed_m_s)),
        inv8p_(1.0 / (8.0 * p_)),
        inv2eps_(1.0 / (2.0 * eps_)) {}
  /// C45 with Hashish's AWJ choice eps = sigma_f = p (the kerf case's default, see above).
  FinnieBitter() : FinnieBitter(c45_flow_stress_Pa, c45_flow_stress_Pa, 0.0) {}
  /// C45 with eps set so that normal impact removes one third of Finnie's peak (Hutchings' ratio
  /// for grit-blasted metals): eps = 12 p / 0.30278 = 39.6 p.
  static FinnieBitter c45_hutchings_ratio() { return FinnieBitter(c45_flow_stress_Pa, 12.0 * c45_flow_stress_Pa / finnie_peak, 0.0); }

  /// Finnie's angle function: sin 2a - 3 sin^2 a below tan a = 1/3, cos^2 a / 3 above.
  static double finnie_angle_function(double a) noexcept {
    const double s = std::sin(a), c = std::cos(a);
    return (s < c / 3.0) ? 2.0 * s * c - 3.0 * s * s : c * c / 3.0;
  }
  double cutting_volume(double m, double v, double a) const noexcept { return m * v * v * inv8p_ * finnie_angle_function(a); }
  double deformation_volume(double m, double v, double a) const noexcept {
    const double vn = v * std::sin(a) - K_;
    return vn > 0 ? m * vn * vn * inv2eps_ : 0.0;
  }
  double volume_removed(double m, double v, double a) const noexcept {
    return cutting_volume(m, v, a) + deformation_volume(m, v, a);
  }

  /// Fraction of the grain's kinetic energy it keeps after one impact at angle a (from the
  /// surface): the normal component is lost (fully plastic impact: it is what Bitter's term
  /// deforms), and the horizontal cutting work is p psi Q_c = (m v^2 / 2) F(a), with
  /// F = finnie_angle_function: Finnie's force ratio K = 2 (tan a_c = K/6 = 1/3) and
  /// psi K = 8 of the study's 1/(8p) form give psi = 4, so p psi Q_c = m v^2 F(a) / 2.
  /// r(a) = cos^2 a - F(a), in [0, 1): 1 - 2a to first order at grazing, 0 at normal impact.
  static double retained_energy_fraction(double a) noexcept {
    const double c = std::cos(a);
    return std::max(c * c - finnie_angle_function(a), 0.0);
  }

  double flow_stress_Pa() const noexcept { return p_; }
  double deformation_factor_J_m3() const noexcept { return eps_; }

 private:
  double p_, eps_, K_, inv8p_, inv2eps_;
};

/// An erosion law that also says how much of the grain's kinetic energy survives one impact.
template <class W>
concept ImpactEnergyLaw = ErosionLaw<W> && requires(const W& w, double a) {
  { w.retained_energy_fraction(a) } -> std::convertible_to<double>;
};

/// Repeated impacts: a grain is not spent by one impact. After striking at angle a it keeps the
/// fraction r(a) of its kinetic energy (W::retained_energy_fraction) and, confined by the kerf
/// and carried by the water, strikes again at the same angle, until its energy is gone. For a
/// law whose volume is proportional to v^2 (FinnieBitter with K = 0) the k-th impact removes
/// Q_1 r^k, so the grain removes in all
///     Q = Q_1(v, a) / (1 - r(a))                                            (geometric series)
/// With FinnieBitter this tends to m v^2 / (8p) at grazing incidence (Q_1 ~ m v^2 2a / (8p),
/// 1 - r ~ 2a), where one impact removes almost nothing but costs almost no energy, and equals
/// Q_1 at normal incidence (r = 0). With eps = p the accounting is exact: the deformation work
/// eps Q_d plus the cutting work 4 p Q_c of all the impacts is the grain's m v^2 / 2 (test
/// "models: repeated impacts spend exactly the grain's kinetic energy ..."). This is the energy
/// picture of AWJ cutting of ductile metals (Hashish 1989, J. Eng. Mater. Technol. 111: the
/// material removed in the deformation zone is the grains' energy over the specific energy;
/// Momber & Kovacevic 1998, "Principles of Abrasive Water Jet Machining", ch. 6: grains strike
/// the cutting front repeatedly as they are deflected down it). The repeated impacts are
/// deposited where the first one lands (a local closure: the kerf wall a grain slides down has
/// the same slope over a few grain diameters); where they really land is not resolved.
template <class W>
class RepeatedImpacts {
  static_assert(ImpactEnergyLaw<W>,
                "awj: W does not model awj::models::ImpactEnergyLaw (needs volume_removed(m, v, a) and retained_energy_fraction(a))");

 public:
  explicit RepeatedImpacts(W law) : law_(std::move(law)) {}
  double volume_removed(double m, double v, double a) const {
    const double aa = std::max(a, min_angle_rad);  // the grazing limit is finite; avoid 0/0
    const double r = std::clamp(static_cast<double>(law_.retained_energy_fraction(aa)), 0.0, 1.0 - 1e-12);
    return law_.volume_removed(m, v, aa) / (1.0 - r);
  }
  const W& single_impact_law() const noexcept { return law_; }
  static constexpr double min_angle_rad = 1e-7;

 private:
  W law_;
};

/// Any callable f(mass_kg, speed_m_s, angle_rad) -> m^3 as an ErosionLaw.
template <class F>
struct CallableErosion {
  F f;
  double volume_removed(double m, double v, double a) const { return f(m, v, a); }
};
template <class F>
CallableErosion<F> erosion_from(F f) {
  return CallableErosion<F>{std::move(f)};
}

}  // namespace awj::models
