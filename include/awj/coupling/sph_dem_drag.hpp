// awj/coupling/sph_dem_drag.hpp: two-way drag between SPH water and DEM grains smaller than the
// SPH spacing (rung iii of the fidelity ladder), momentum-conserving to round-off.
//
// For each grain g at x_g, with the SPH kernel W and the water particles j within its support:
//   weights        w_j = V_j W(|x_g - x_j|, h) / sum_k V_k W_k,   V_j = m_j / rho_j   (sum to 1)
//   water velocity u_f = sum_j w_j u_j                                 (Shepard interpolation)
//   water density  rho_f = sum_j w_j rho_j
//   water fraction phi = min(1, sum_j V_j W_j)   (1 inside the water, -> 0 at its free surface)
//   drag           F_d = phi * DragLaw(rho_f, mu, eps = 1, d_g; u_f - v_g)
//   pressure force F_p = -V_g grad p,  grad p = sum_j V_j (p_j - p_f) grad W(x_g - x_j)
//                  (the difference form: zero in uniform pressure; Monaghan 2005, Rep. Prog. Phys.
//                  68, 1703, sec. 2.3), p_f = sum_j w_j p_j
// The grain gets F = F_d + F_p as its external force; the water gets -F, shared as
// a_j = -F w_j / m_j, so sum_j m_j a_j = -F exactly: over a step the impulse on the grains is minus
// the impulse on the water, to round-off (tests/unit/coupling). A grain with no water within the
// support feels still air (rho 1.2, mu 1.8e-5) and gives nothing back.
// The grain loop is serial: a nozzle holds hundreds of grains, and a serial scatter of the
// reactions is deterministic (no atomics, the same result on any thread count).
#pragma once
#include <cmath>
#include <cstdint>
#include <utility>

#include "../core/soa.hpp"
#include "../core/types.hpp"
#include "../io/checkpoint.hpp"
#include "../sph/boundary.hpp"
#include "drag.hpp"

namespace awj::coupling {

struct sph_dem_drag_options {
  real water_viscosity_Pa_s = 1.0e-3;
  real air_density_kg_m3 = 1.2;
  real air_viscosity_Pa_s = 1.8e-5;
  bool pressure_gradient = true;
};

template <class Drag>
class SphDemDrag {
  static_assert(DragLaw<Drag>, "awj: Drag does not model awj::coupling::DragLaw (needs vec3 force_N(const drag_state&, const vec3&) const)");

 public:
  explicit SphDemDrag(Drag drag = {}, sph_dem_drag_options p = {}) : drag_(std::move(drag)), p_(p) {
    require_positive("water_viscosity_Pa_s", p_.water_viscosity_Pa_s);
    require_positive("air_density_kg_m3", p_.air_density_kg_m3);
    require_positive("air_viscosity_Pa_s", p_.air_viscosity_Pa_s);
  }

  template <class Sim>
  void before_step(Sim& sim, real /*dt*/) {
    evaluate(sim.sph(), sim.dem());
  }
  /// before_step's work on an SPH solver (or a view of the water near the grains, as
  /// awj::mpi::SphDemDragDecomposition passes) and a DEM solver. active: per grain of the DEM's
  /// store, 0 for a grain to skip (a ghost copy of another rank's grain; its external force is
  /// left as it is); nullptr: every grain.
  template <class SPH, class DEM>
  void evaluate(SPH& sph, DEM& dem, const char* active = nullptr) {
    sph.update_search();  // index the particles present now (injection and outflow change them)
    [[maybe_unused]] const auto xs = sph.positions();  // unused (clang warns)
    const auto vs = sph.velocities();
    const auto rho = sph.densities();
    const auto p = sph.pressures();
    const auto m = sph.masses();
    const auto kd = sph.kinds();
    const auto acc = sph.external_acceleration();
    for (auto& a : acc) a.setZero();
    const auto& K = sph.kernel();
    constexpr auto fluid = static_cast<std::uint8_t>(sph::kind::fluid);
    const real h = sph.smoothing_length_m(), support = sph.support_radius_m();

    auto& g = dem.grains();
    const auto xg = g.template span<awj::field::position<3>>();
    const auto vg = g.template span<awj::field::velocity<3>>();
    const auto rg = g.template span<awj::field::radius>();
    const auto fext = dem.external_force();
    impulse_rate_grains_ = impulse_rate_water_ = vec3::Zero();
    for (std::size_t i = 0; i < xg.size(); ++i) {
      if (active && !active[i]) continue;
      real sw = 0, phi = 0, rho_f = 0, p_f = 0;
      vec3 u = vec3::Zero();
      sph.search().for_each_neighbour_of_point(xg[i], support, [&](index_t j, const vec3&, real r2) {
        if (kd[j] != fluid) return;  // water particles only
        const real V = m[j] / rho[j], W = K.W(std::sqrt(r2), h);
        sw += V * W;
        u += V * W * vs[j];
        rho_f += V * W * rho[j];
        p_f += V * W * p[j];
      });
      vec3 F = vec3::Zero();
      const real d = 2 * rg[i];
      if (sw > 0) {
        u /= sw;
        rho_f /= sw;
        p_f /= sw;
        phi = std::min<real>(1, sw);
        F = phi * drag_.force_N(drag_state{rho_f, p_.water_viscosity_Pa_s, 1.0, d}, u - vg[i]);
        if (p_.pressure_gradient) {
          vec3 grad = vec3::Zero();
          sph.search().for_each_neighbour_of_point(xg[i], support, [&](index_t j, const vec3& dx, real r2) {
            if (kd[j] != fluid || r2 == 0) return;
            const real r = std::sqrt(r2);
            grad += m[j] / rho[j] * (p[j] - p_f) * K.dW(r, h) / r * dx;
          });
          F -= units::pi * d * d * d / 6 * grad;
        }
        // the reaction, shared by the same weights
        sph.search().for_each_neighbour_of_point(xg[i], support, [&](index_t j, const vec3&, real r2) {
          if (kd[j] != fluid) return;
          const real w = m[j] / rho[j] * K.W(std::sqrt(r2), h) / sw;
          acc[j] -= F * (w / m[j]);
          impulse_rate_water_ -= F * w;
        });
      } else {
        F = drag_.force_N(drag_state{p_.air_density_kg_m3, p_.air_viscosity_Pa_s, 1.0, d}, -vg[i]);
      }
      fext[i] = F;
      if (sw > 0) impulse_rate_grains_ += F;
    }
  }

  /// Sum of the exchange forces of the last step on the grains in water and on the water (N);
  /// they are equal and opposite to round-off.
  const vec3& force_on_grains_N() const noexcept { return impulse_rate_grains_; }
  const vec3& force_on_water_N() const noexcept { return impulse_rate_water_; }

 private:
  Drag drag_;
  sph_dem_drag_options p_;
  vec3 impulse_rate_grains_ = vec3::Zero(), impulse_rate_water_ = vec3::Zero();

  // checkpoint: only the diagnostics of the last step (the forces are recomputed)
 public:
  void save(io::checkpoint_writer& w, const std::string& p) const {
    w.value<vec3>(p + ".force_on_grains_N", impulse_rate_grains_);
    w.value<vec3>(p + ".force_on_water_N", impulse_rate_water_);
  }
  void load(const io::checkpoint_reader& r, const std::string& p) {
    const vec3 a = r.value<vec3>(p + ".force_on_grains_N"), b = r.value<vec3>(p + ".force_on_water_N");
    impulse_rate_grains_ = a;
    impulse_rate_water_ = b;
  }
};

}  // namespace awj::coupling
