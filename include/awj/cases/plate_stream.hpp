// awj/cases/plate_stream.hpp: the workpiece of the reference study under a stream of grains.
//
// The plate of the study (docs/reference-study.md): C45, 10 x 10 x 2 mm, Johnson-Cook plasticity with a
// Mie-Gruneisen EOS, non-reflecting sides (here also the bottom: the study's plate is a piece of a
// 20 mm slab). Grains (mesh-80 garnet, rigid spheres, 180 um, 4100 kg/m3) arrive normal to the
// top face at the jet's abrasive mass flow: one grain every m_grain / mdot seconds, each at a
// uniformly random point of the jet footprint (the focusing-tube diameter, 1.02 mm, Table 1), with
// a fixed seed (the run is reproducible). Optionally the water's load is added as a pressure on
// the top face: a Gaussian p0 exp(-2 r^2 / d^2) with p0 = rho_w v^2 / 2 (the stagnation pressure
// of the study, 179.7 MPa at 600 m/s) whose integral is rho_w (pi d^2 / 4) v^2, the momentum flux
// of a water jet of diameter d turned through 90 degrees; ramped up linearly over the first us.
//
// Measured: the resultant force of the grains (and the water) on the plate, z component, at
// every step; its mean over the run against the grains' momentum flux mdot (1 + e_eff) v, where
// e_eff is the mean rebound-to-impact ratio of the normal velocities of the grains that hit; the
// peak von Mises stress of any element (the fine mesh resolves the grain contacts) and the peak
// von Mises of the stress averaged over cells of the study's element size (10 mm / 80 = 125 um:
// the study's 102 400 elements are 80 x 80 x 16 cubes of 125 um), which is what a mesh like the
// study's can show.
// Not modelled: grain-grain collisions (a rebounding grain passes through incoming ones), the
// water's interaction with the grains, traverse of the jet.
#pragma once
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "../core/errors.hpp"
#include "../core/units.hpp"
#include "../fem/crater.hpp"
#include "../fem/material.hpp"
#include "../fem/mesh.hpp"
#include "../fem/solver.hpp"
#include "c45.hpp"

namespace awj::cases {

struct plate_stream_case {
  real width_m = 10e-3, thickness_m = 2e-3;
  real footprint_diameter_m = 1.02e-3;  ///< jet footprint: the focusing-tube diameter d1 (Table 1)
  real core_width_m = 1.12e-3;          ///< uniform fine zone under the footprint
  real core_element_m = 40e-6;          ///< element size in it (and of the top layer)
  index_t n_outer = 6;                  ///< graded elements on each side of the core
  index_t nz = 10;                      ///< layers through the thickness, graded from core_element_m at the top
  real grain_diameter_m = 180e-6, grain_density_kg_m3 = 4100;
  real grain_speed_m_s = 600;
  real mass_flow_kg_s = 0.18 / 60.0;  ///< 0.18 kg/min, the largest abrasive flow of Table 2
  real end_time_s = 40e-6;
  real water_speed_m_s = 0;            ///< 0: no water load
  real water_diameter_m = 0.33e-3;     ///< water jet diameter at the plate (orifice d3)
  real water_density_kg_m3 = 998.2;
  real water_ramp_s = 1e-6;
  real study_cell_m = 125e-6;          ///< averaging cell for the study-resolution von Mises
  real hourglass_limit = 0.3;
  real hourglass_kinetic_limit = 0.1;   ///< fem::solver_options::hourglass_kinetic_limit
  std::uint64_t seed = 1;
  fem::JohnsonCook1983::parameters jc = c45();

  /// C45 of docs/reference-data.md: Jaspers & Dautzenberg 2002 Johnson-Cook, E 210 GPa, nu 0.30, c_p 486.
  static fem::JohnsonCook1983::parameters c45() { return c45_johnson_cook(); }
};

struct plate_stream_sample {
  real time_s, force_z_N, grain_force_z_N, max_von_mises_Pa;
  index_t grains_in_contact;
};

struct plate_stream_result {
  std::vector<plate_stream_sample> history;  ///< one row per step
  index_t elements = 0, steps = 0, grains_released = 0, grains_hit = 0, grains_completed = 0;
  real grain_mass_kg = 0, release_interval_s = 0, smallest_element_m = 0, end_time_s = 0;
  real grain_impulse_N_s = 0;          ///< time integral of the grains' force on the plate (z)
  real mean_grain_force_N = 0;         ///< grain_impulse / end_time
  real mean_force_N = 0, min_force_N = 0, peak_force_N = 0;  ///< total (grains + water), over the run after the ramp
  real momentum_flux_N = 0;            ///< mdot v (grains stopped dead)
  real e_eff = 0;                      ///< mean v_z,final / v of the grains whose contact is over
  real predicted_mean_grain_force_N = 0;  ///< mdot (1 + e_eff) v
  real water_force_N = 0;              ///< integral of the water pressure (full load)
  real peak_von_mises_Pa = 0, peak_von_mises_study_cells_Pa = 0;
  real max_plastic_strain = 0;
  real hourglass_to_internal = 0;      ///< hourglass / internal energy at the end (incl. eroded)
  real peak_hourglass_to_internal = 0; ///< its largest value once the internal energy is > 1 % of the grains' energy so far
  real eroded_volume_m3 = 0, crater_volume_m3 = 0, crater_depth_m = 0;
  std::string status = "ok";
};

namespace detail {
/// splitmix64 (Steele, Lea & Flood 2014): a small, portable, seeded generator.
inline real uniform01(std::uint64_t& s) {
  std::uint64_t z = (s += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  z ^= z >> 31;
  return static_cast<real>(z >> 11) * (1.0 / 9007199254740992.0);
}
}  // namespace detail

inline plate_stream_result run_plate_stream(const plate_stream_case& c) {
  require_positive("width_m", c.width_m);
  require_positive("thickness_m", c.thickness_m);
  require_in_range("footprint_diameter_m", c.footprint_diameter_m, 1e-6, c.width_m);
  require_in_range("core_width_m", c.core_width_m, c.footprint_diameter_m, c.width_m);
  require_positive("core_element_m", c.core_element_m);
  require_positive("grain_diameter_m", c.grain_diameter_m);
  require_positive("grain_density_kg_m3", c.grain_density_kg_m3);
  require_positive("grain_speed_m_s", c.grain_speed_m_s);
  require_positive("mass_flow_kg_s", c.mass_flow_kg_s);
  require_positive("end_time_s", c.end_time_s);
  require_non_negative("water_speed_m_s", c.water_speed_m_s);
  require_positive("study_cell_m", c.study_cell_m);
  if (c.nz < 1) throw invalid_argument("nz", c.nz, ">= 1");
  const index_t n_core = std::max<index_t>(1, static_cast<index_t>(std::lround(c.core_width_m / c.core_element_m)));
  const auto xs = fem::core_graded_coordinates(c.width_m, c.core_width_m, n_core, c.n_outer);
  // z: top layer core_element_m thick, growing geometrically to the bottom
  const real rz = fem::geometric_ratio_for(c.thickness_m, c.core_element_m, c.nz);
  std::vector<real> zs{0.0};
  {
    std::vector<real> dz;
    real t = c.core_element_m;
    for (index_t k = 0; k < c.nz; ++k, t *= rz) dz.push_back(t);
    for (auto it = dz.rbegin(); it != dz.rend(); ++it) zs.push_back(zs.back() + *it);
    zs.back() = c.thickness_m;
  }
  auto mesh = fem::box_mesh(vec3(-0.5 * c.width_m, -0.5 * c.width_m, -c.thickness_m), {xs, xs, zs});
  fem::solver_options opt;
  opt.hourglass_energy_limit = c.hourglass_limit;
  opt.hourglass_kinetic_limit = c.hourglass_kinetic_limit;
  // the C45 workpiece (c45.hpp) with the case's Johnson-Cook parameters
  c45_solver s = c45_workpiece(std::move(mesh), opt, c.jc);
  s.non_reflecting_faces([](const vec3&, const vec3& n) { return n.z() < 0.5; });  // sides and bottom

  plate_stream_result r;
  r.elements = s.element_count();
  r.smallest_element_m = c.core_element_m;
  const real R = 0.5 * c.grain_diameter_m;
  r.grain_mass_kg = c.grain_density_kg_m3 * 4.0 / 3.0 * units::pi * R * R * R;
  r.release_interval_s = r.grain_mass_kg / c.mass_flow_kg_s;
  r.momentum_flux_N = c.mass_flow_kg_s * c.grain_speed_m_s;

  // water load: nodal forces of the top face from the tributary areas (reference configuration)
  std::vector<index_t> top = s.nodes_where([](const vec3& p) { return p.z() > -1e-12; });
  std::vector<real> top_load(top.size(), 0.0);
  if (c.water_speed_m_s > 0) {
    const real p0 = 0.5 * c.water_density_kg_m3 * c.water_speed_m_s * c.water_speed_m_s, d = c.water_diameter_m;
    // nodal load: the exact integral of the (separable) Gaussian over the node's tributary
    // rectangle (half-way to its neighbours on the tensor grid), so that the loads tile the
    // top face: int exp(-2 u^2 / d^2) du over [a, b] = d sqrt(pi / 8) (erf(sqrt 2 b / d) - erf(sqrt 2 a / d))
    auto span = [&](real x) {
      const real u = x + 0.5 * c.width_m;
      const std::size_t i = static_cast<std::size_t>(std::lower_bound(xs.begin(), xs.end(), u - 1e-9 * c.width_m) - xs.begin());
      const real a = i > 0 ? 0.5 * (xs[i] + xs[i - 1]) : xs[i], b = i + 1 < xs.size() ? 0.5 * (xs[i] + xs[i + 1]) : xs[i];
      const real k = std::sqrt(2.0) / d, h = 0.5 * c.width_m;
      return d * std::sqrt(units::pi / 8.0) * (std::erf(k * (b - h)) - std::erf(k * (a - h)));
    };
    for (std::size_t k = 0; k < top.size(); ++k) {
      const vec3& X = s.reference_positions()[top[k]];
      top_load[k] = p0 * span(X.x()) * span(X.y());
      r.water_force_N += top_load[k];
    }
  }

  // study-resolution cells (reference centroids, fixed for the run)
  const index_t ncx = std::max<index_t>(1, static_cast<index_t>(std::ceil(c.width_m / c.study_cell_m)));
  const index_t ncz = std::max<index_t>(1, static_cast<index_t>(std::ceil(c.thickness_m / c.study_cell_m)));
  std::vector<index_t> cell_of(static_cast<std::size_t>(s.element_count()));
  for (index_t e = 0; e < s.element_count(); ++e) {
    vec3 cen = vec3::Zero();
    for (index_t id : s.conn(e)) cen += 0.125 * s.reference_positions()[id];
    auto bin = [&](real u, real len, index_t n) { return std::clamp<index_t>(static_cast<index_t>(std::floor(u / len * real(n))), 0, n - 1); };
    const index_t i = bin(cen.x() + 0.5 * c.width_m, c.width_m, ncx), j = bin(cen.y() + 0.5 * c.width_m, c.width_m, ncx),
                  k = bin(-cen.z(), c.thickness_m, ncz);
    cell_of[static_cast<std::size_t>(e)] = i + ncx * (j + ncx * k);
  }
  std::vector<mat3> cell_s(static_cast<std::size_t>(ncx * ncx * ncz));
  std::vector<real> cell_v(cell_s.size());
  auto study_cell_peak = [&]() {
    std::fill(cell_s.begin(), cell_s.end(), mat3::Zero());
    std::fill(cell_v.begin(), cell_v.end(), 0.0);
    for (index_t e = 0; e < s.element_count(); ++e) {
      if (!s.alive(e)) continue;
      const auto k = static_cast<std::size_t>(cell_of[static_cast<std::size_t>(e)]);
      cell_s[k] += s.volume_m3(e) * s.deviatoric_stress_Pa(e);
      cell_v[k] += s.volume_m3(e);
    }
    real m = 0;
    for (std::size_t k = 0; k < cell_s.size(); ++k)
      if (cell_v[k] > 0) m = std::max(m, awj::fem::detail::von_mises(cell_s[k] / cell_v[k]));
    return m;
  };

  std::uint64_t rng = c.seed;
  real next_release = 0;
  bool first = true;
  real fmin = std::numeric_limits<real>::infinity(), fmax = 0, fsum = 0, tsum = 0;
  const real gap = 0.5e-6;  // the grain starts just above the surface
  try {
    while (s.time_s() < c.end_time_s * (1 - 1e-12)) {
      while (s.time_s() >= next_release - 1e-15) {
        // uniform in the footprint disc: r = R_f sqrt(u), theta = 2 pi u'
        const real rr = 0.5 * c.footprint_diameter_m * std::sqrt(detail::uniform01(rng));
        const real th = 2 * units::pi * detail::uniform01(rng);
        fem::rigid_sphere g;
        g.radius_m = R;
        g.mass_kg = r.grain_mass_kg;
        // released at next_release; if the step overshot it, placed where it would be now
        const real late = s.time_s() - next_release;
        g.position_m = vec3(rr * std::cos(th), rr * std::sin(th), R + gap - c.grain_speed_m_s * late);
        g.velocity_m_s = vec3(0, 0, -c.grain_speed_m_s);
        s.add_sphere(g);
        ++r.grains_released;
        next_release += r.release_interval_s;
      }
      if (c.water_speed_m_s > 0) {
        const real ramp = std::min<real>(1.0, s.time_s() / std::max<real>(c.water_ramp_s, 1e-30));
        for (std::size_t k = 0; k < top.size(); ++k) s.set_external_force(top[k], vec3(0, 0, -ramp * top_load[k]));
      }
      const real dt = std::min(s.stable_dt_s(), c.end_time_s - s.time_s());
      s.step(dt);
      // force of the grains on the plate, z, counted positive pushing down: the contact force
      // on the spheres, z (the solver applies the opposite force to the contact nodes)
      real fdown = 0;
      index_t in_contact = 0;
      for (const auto& g : s.spheres()) {
        fdown += g.force_N.z();
        if (g.force_N.squaredNorm() > 0) ++in_contact;
      }
      r.grain_impulse_N_s += fdown * dt;
      const real ramp = c.water_speed_m_s > 0 ? std::min<real>(1.0, s.time_s() / std::max<real>(c.water_ramp_s, 1e-30)) : 0.0;
      const real ftot = fdown + ramp * r.water_force_N;
      const real vm = s.max_von_mises_Pa();
      r.peak_von_mises_Pa = std::max(r.peak_von_mises_Pa, vm);
      r.history.push_back({s.time_s(), ftot, fdown, vm, in_contact});
      if (s.time_s() >= c.water_ramp_s || c.water_speed_m_s == 0) {
        fmin = std::min(fmin, ftot);
        fmax = std::max(fmax, ftot);
        fsum += ftot * dt;
        tsum += dt;
      }
      {
        const real ie = s.internal_energy_J() + s.eroded().internal_energy_J;
        const real grains_in = 0.5 * real(r.grains_released) * r.grain_mass_kg * c.grain_speed_m_s * c.grain_speed_m_s;
        if (ie > 0.01 * grains_in) r.peak_hourglass_to_internal = std::max(r.peak_hourglass_to_internal, s.hourglass_energy_J() / ie);
      }
      if (first || s.steps() % 10 == 0) r.peak_von_mises_study_cells_Pa = std::max(r.peak_von_mises_study_cells_Pa, study_cell_peak());
      first = false;
    }
  } catch (const instability_error& e) {
    r.status = std::string("stopped: ") + e.what();
  }
  r.steps = s.steps();
  r.end_time_s = s.time_s();
  r.mean_grain_force_N = r.end_time_s > 0 ? r.grain_impulse_N_s / r.end_time_s : 0;
  r.mean_force_N = tsum > 0 ? fsum / tsum : 0;
  r.min_force_N = std::isfinite(fmin) ? fmin : 0;
  r.peak_force_N = fmax;
  r.grains_hit = static_cast<index_t>(s.impacts().size());
  // restitution of each grain whose contact is over: final upward over impact (downward) speed
  std::vector<unsigned char> busy(s.spheres().size(), 0);
  for (const auto& im : s.impacts())
    if (im.active) busy[static_cast<std::size_t>(im.sphere)] = 1;
  real esum = 0;
  for (std::size_t k = 0; k < s.spheres().size(); ++k) {
    if (busy[k] || s.spheres()[k].force_N.squaredNorm() > 0) continue;
    ++r.grains_completed;
    esum += s.spheres()[k].velocity_m_s.z() / c.grain_speed_m_s;
  }
  r.e_eff = r.grains_completed > 0 ? esum / real(r.grains_completed) : 0;
  r.predicted_mean_grain_force_N = c.mass_flow_kg_s * (1 + r.e_eff) * c.grain_speed_m_s;
  for (index_t e = 0; e < s.element_count(); ++e) r.max_plastic_strain = std::max(r.max_plastic_strain, s.plastic_strain(e));
  r.eroded_volume_m3 = s.eroded().volume_m3;
  {
    const real ie = s.internal_energy_J() + s.eroded().internal_energy_J;
    r.hourglass_to_internal = ie > 0 ? s.hourglass_energy_J() / ie : 0;
  }
  const fem::crater_measure cm = fem::measure_crater(s, 0.0);
  r.crater_volume_m3 = cm.volume_m3;
  r.crater_depth_m = cm.depth_m;
  return r;
}

}  // namespace awj::cases
