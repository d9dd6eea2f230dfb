// awj/sph/diffusion.hpp: density diffusion ("delta-SPH") policies and the sph::DensityDiffusion
// concept.
//
// With continuity density the weakly-compressible scheme carries high-frequency pressure noise
// (checker-boarding) that nothing damps; a diffusive term in the continuity equation removes it:
//   drho_i/dt += 2 delta h c0 sum_j psi_ij (x_ji . grad_i W_ij) / (r_ij^2 + eta^2) V_j,
// eta = 0.1 h, V_j = m_j / rho_j, x_ji = x_j - x_i (Molteni & Colagrossi 2009, Comput. Phys.
// Commun. 180:861, eq. 8). The policies give psi_ij; the solver applies the term between fluid
// particles only (walls carry extrapolated, not transported, densities).
//
// A policy D models sph::DensityDiffusion when it provides
//   static constexpr bool enabled
//   real delta() const                            the dimensionless coefficient (about 0.1)
//   real psi(real rho_i, real rho_j, const vec<Dim>& x_ji) const
// and may provide psi_components(rho_i, rho_j, x0, x1, x2), the same from the components of x_ji
// (x2 = 0 in 2D): the solver's pair loops use it when present, because a vector object built per
// pair keeps GCC from vectorising them.
//
//  - NoDiffusion: the plain scheme (psi = 0); for the stability tests.
//  - MolteniColagrossi2009: psi = rho_j - rho_i (eq. 8 of the paper). It also diffuses the
//    hydrostatic density gradient, which makes a still tank creep near the free surface.
//  - Fourtakas2019<Dim>: psi = (rho_j - rho_i) - (rho_j^H - rho_i^H), only the dynamic part
//    (Fourtakas, Dominguez, Vacondio & Rogers 2019, Comput. Fluids 190:346, eq. 11-12, as used in
//    DualSPHysics). The hydrostatic difference from the Tait law,
//    rho0 ((1 + rho0 g.x_ji / C_B)^(1/gamma) - 1) with C_B = rho0 c0^2 / gamma, is taken to first
//    order, rho0 g.x_ji / c0^2 (relative error of order (gamma - 1) p / (rho0 c0^2): 3e-5 at 10 m
//    depth in water).
#pragma once
#include <concepts>

#include "../core/errors.hpp"
#include "../core/types.hpp"

namespace awj::sph {

template <class D, int Dim>
concept DensityDiffusion = requires(const D& d, real rho, const vec<Dim>& x) {
  { D::enabled } -> std::convertible_to<bool>;
  { d.delta() } -> std::convertible_to<real>;
  { d.psi(rho, rho, x) } -> std::convertible_to<real>;
};

struct NoDiffusion {
  static constexpr bool enabled = false;
  static constexpr const char* name = "none";
  real delta() const noexcept { return 0; }
  template <int Dim>
  real psi(real, real, const vec<Dim>&) const noexcept { return 0; }
  real psi_components(real, real, real, real, real) const noexcept { return 0; }
};

class MolteniColagrossi2009 {
 public:
  static constexpr bool enabled = true;
  static constexpr const char* name = "MolteniColagrossi2009";
  MolteniColagrossi2009() = default;
  explicit MolteniColagrossi2009(real delta) : delta_(require_in_range("delta-SPH delta", delta, 0.0, 1.0)) {}
  real delta() const noexcept { return delta_; }
  template <int Dim>
  real psi(real rho_i, real rho_j, const vec<Dim>&) const noexcept { return rho_j - rho_i; }
  real psi_components(real rho_i, real rho_j, real, real, real) const noexcept { return rho_j - rho_i; }

private:
  real delta_ = 0.1;
};

template <int Dim>
class Fourtakas2019 {
 public:
  static constexpr bool enabled = true;
  static constexpr const char* name = "Fourtakas2019";
  Fourtakas2019(real delta, real rho0_kg_m3, real c0_m_s, const vec<Dim>& gravity_m_s2)
      : delta_(require_in_range("delta-SPH delta", delta, 0.0, 1.0)) {
    require_positive("Fourtakas2019 rho0_kg_m3", rho0_kg_m3);
    require_positive("Fourtakas2019 c0_m_s", c0_m_s);
    if (!gravity_m_s2.allFinite()) throw invalid_argument("Fourtakas2019 gravity_m_s2", "non-finite", "finite");
    k_ = gravity_m_s2 * (rho0_kg_m3 / (c0_m_s * c0_m_s));
  }
  real delta() const noexcept { return delta_; }
  real psi(real rho_i, real rho_j, const vec<Dim>& x_ji) const noexcept { return (rho_j - rho_i) - k_.dot(x_ji); }
  real psi_components(real rho_i, real rho_j, real x0, real x1, real x2) const noexcept {
    if constexpr (Dim == 3) return (rho_j - rho_i) - (k_[0] * x0 + k_[1] * x1 + k_[Dim - 1] * x2);
    else { (void)x2; return (rho_j - rho_i) - (k_[0] * x0 + k_[1] * x1); }
  }

 private:
  real delta_;
  vec<Dim> k_;
};

}  // namespace awj::sph
