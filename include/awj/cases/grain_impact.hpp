// awj/cases/grain_impact.hpp: one garnet grain (a rigid sphere, 180 um, 4100 kg/m3 by default)
// on a block of the study's C45 (c45.hpp: Johnson-Cook, Mie-Gruneisen, Johnson-Cook damage with
// element erosion, stiffness hourglass control), at a speed and an angle from the surface normal.
// The block is 2:1 (width : depth), graded 4:1 toward the impact point across and toward the top
// through the depth; Lysmer-Kuhlemeyer faces on the sides and bottom make the small block act as
// a large one. The grain starts half a micron above the top face.
//
// A case runs until the grain has left the block (0.05 us after its last contact) or end_s(); its
// measure() is the crater below the top plane on the live elements (fem/crater.hpp), the removed
// volume, the energy-balance estimate m v^2 / (2 H) (and with the normal speed), the impact
// record, and the energy audit: where the grain's kinetic energy went.
//
//   cases::grain_impact c{.speed_m_s = 300, .angle_deg = 30};
//   cases::grain_impact_run run(c);
//   while (run.solver().time_s() < c.end_s() && !run.grain_gone()) run.solver().step();
//   std::vector<std::string> row = cases::grain_impact_cells(c, run.measure(), "ok");
#pragma once
#include <algorithm>
#include <array>
#include <cmath>
#include <string>
#include <vector>

#include "../core/errors.hpp"
#include "../core/types.hpp"
#include "../core/units.hpp"
#include "../fem/crater.hpp"
#include "../fem/mesh.hpp"
#include "../fem/options.hpp"
#include "../io/csv.hpp"
#include "../io/vtk.hpp"
#include "c45.hpp"

namespace awj::cases {

/// One grain's impact on the C45 block (SI; header comment).
struct grain_impact {
  real grain_diameter_m = units::um(180);
  real grain_density_kg_m3 = 4100.0;
  real block_width_m = units::mm(0.4);  ///< the block's depth is half of it
  index_t n = 32;                       ///< elements across the block
  index_t nz = 16;                      ///< elements through the depth
  real hardness_Pa = units::GPa(2.0);   ///< target hardness of the m v^2 / (2 H) estimate (C45, about 200 HV)
  real hourglass_energy_limit = 0.1;    ///< hourglass / internal energy that stops the case
  real penalty_scale = 1.0;             ///< contact penalty factor (k = factor K sqrt(A_node))
  real speed_m_s = 100.0;
  real angle_deg = 0.0;  ///< from the surface normal

  real grain_mass_kg() const {
    const real R = 0.5 * grain_diameter_m;
    return grain_density_kg_m3 * 4.0 / 3.0 * units::pi * R * R * R;
  }
  /// Four diameters of normal travel and 0.3 us more: the grain is back out by then.
  real end_s() const { return 4.0 * grain_diameter_m / (speed_m_s * std::cos(units::deg(angle_deg))) + 0.3e-6; }
};

/// What a case measured (header comment).
struct grain_impact_result {
  real crater_depth_m = 0, crater_volume_m3 = 0, pile_up_m3 = 0;
  real removed_volume_m3 = 0;
  index_t eroded_elements = 0;
  real estimate_m3 = 0, estimate_normal_m3 = 0;  ///< m v^2 / (2 H), m (v cos a)^2 / (2 H)
  fem::impact_record impact;                     ///< the grain's first impact (empty if none)
  real smallest_element_m = 0;
  real grain_energy_lost_J = 0, internal_energy_J = 0, block_kinetic_J = 0, boundary_absorbed_J = 0, hourglass_J = 0, eroded_kinetic_J = 0;
};

/// The block, its solver and the grain of one case.
class grain_impact_run {
 public:
  explicit grain_impact_run(const grain_impact& c) : c_(c), s_(c45_workpiece(block(c), options(c))) {
    s_.non_reflecting_faces([](const vec3&, const vec3& nrm) { return nrm.z() < 0.5; });  // sides and bottom
    const real a = units::deg(c.angle_deg), R = 0.5 * c.grain_diameter_m;
    fem::rigid_sphere grain;
    grain.radius_m = R;
    grain.mass_kg = c.grain_mass_kg();
    grain.velocity_m_s = vec3(c.speed_m_s * std::sin(a), 0, -c.speed_m_s * std::cos(a));
    grain.position_m = vec3(0, 0, R + 0.5e-6) - grain.velocity_m_s.normalized() * 0.0;
    s_.add_sphere(grain);
  }

  c45_solver& solver() { return s_; }
  const c45_solver& solver() const { return s_; }
  /// The grain's first contact has ended more than 0.05 us ago.
  bool grain_gone() const { return !s_.impacts().empty() && !s_.impacts()[0].active && s_.time_s() > s_.impacts()[0].end_s + 0.05e-6; }

  grain_impact_result measure() {
    grain_impact_result r;
    // crater on the surface of the live elements (fem/crater.hpp): nodes of eroded elements
    // that fly free are not part of it (counting them gave a 275 um "depth" at 600 m/s, 30 deg)
    const fem::crater_measure cm = fem::measure_crater(s_, 0.0);
    r.crater_depth_m = cm.depth_m, r.crater_volume_m3 = cm.volume_m3, r.pile_up_m3 = cm.pile_up_m3;
    r.removed_volume_m3 = s_.eroded().volume_m3;
    r.eroded_elements = s_.eroded().elements;
    const real m = c_.grain_mass_kg(), v = c_.speed_m_s, a = units::deg(c_.angle_deg);
    r.estimate_m3 = m * v * v / (2 * c_.hardness_Pa);
    r.estimate_normal_m3 = m * std::pow(v * std::cos(a), 2) / (2 * c_.hardness_Pa);
    r.impact = s_.impacts().empty() ? fem::impact_record{} : s_.impacts()[0];
    const auto xs = fem::graded_coordinates(c_.block_width_m, c_.n, across());
    r.smallest_element_m = c_.block_width_m;
    for (std::size_t i = 0; i + 1 < xs.size(); ++i) r.smallest_element_m = std::min(r.smallest_element_m, xs[i + 1] - xs[i]);
    // energy audit: where the grain's kinetic energy went
    r.grain_energy_lost_J = 0.5 * m * v * v - 0.5 * m * s_.spheres()[0].velocity_m_s.squaredNorm();
    r.internal_energy_J = s_.internal_energy_J() + s_.eroded().internal_energy_J;
    r.block_kinetic_J = s_.kinetic_energy_J();
    r.boundary_absorbed_J = s_.nonreflecting_work_J();
    r.hourglass_J = s_.hourglass_energy_J();
    r.eroded_kinetic_J = s_.eroded().kinetic_energy_J;
    return r;
  }

  /// The block's surface with each face's von Mises stress (the crater's picture).
  io::vtk_surface crater_surface() {
    std::vector<std::array<index_t, 3>> tris;
    std::vector<index_t> owner;
    s_.surface_triangles(tris, owner);
    std::vector<double> vm(tris.size());
    for (std::size_t k = 0; k < tris.size(); ++k) vm[k] = s_.von_mises_Pa(owner[k]);
    io::vtk_surface surface(s_.positions(), tris);
    surface.cell_scalar("von_mises_Pa", vm);
    return surface;
  }

 private:
  static fem::grading across() { return {4.0, fem::grading::end::centre}; }
  static fem::hex_mesh block(const grain_impact& c) {
    const real w = c.block_width_m;
    const fem::grading g_z{4.0, fem::grading::end::max};
    return fem::box_mesh(vec3(-0.5 * w, -0.5 * w, -0.5 * w), vec3(w, w, 0.5 * w), {c.n, c.n, c.nz}, {across(), across(), g_z});
  }
  static fem::solver_options options(const grain_impact& c) {
    fem::solver_options opt;
    opt.hourglass_energy_limit = c.hourglass_energy_limit;
    opt.penalty_scale = c.penalty_scale;
    return opt;
  }
  grain_impact c_;
  c45_solver s_;
};

/// The columns of a table of cases (impacts.csv), micrometres, N, J, m/s, us, GPa.
inline std::vector<std::string> grain_impact_columns() {
  return {"speed_m_s", "angle_deg", "crater_depth_um", "max_depth_in_contact_um", "crater_volume_um3",
          "removed_volume_um3", "eroded_elements", "estimate_mv2_2H_um3", "estimate_normal_um3", "rebound_speed_m_s",
          "max_force_N", "contact_us", "smallest_element_um", "pile_up_um3", "grain_energy_lost_J",
          "internal_energy_J", "block_kinetic_J", "boundary_absorbed_J", "hourglass_J", "eroded_kinetic_J",
          "internal_per_crater_volume_GPa", "status"};
}

/// One case's row of grain_impact_columns(); `status` says how the case ended (its commas
/// become semicolons).
inline std::vector<std::string> grain_impact_cells(const grain_impact& c, const grain_impact_result& r, std::string status) {
  std::vector<std::string> cells;
  const fem::impact_record& i = r.impact;
  for (double x : {c.speed_m_s, c.angle_deg, units::to_um(r.crater_depth_m), units::to_um(i.max_crater_depth_m), r.crater_volume_m3 * 1e18,
                   r.removed_volume_m3 * 1e18, static_cast<double>(r.eroded_elements), r.estimate_m3 * 1e18, r.estimate_normal_m3 * 1e18,
                   i.rebound_velocity_m_s.norm(), i.max_force_N, units::to_us(i.end_s - i.start_s), units::to_um(r.smallest_element_m),
                   r.pile_up_m3 * 1e18, r.grain_energy_lost_J, r.internal_energy_J, r.block_kinetic_J, r.boundary_absorbed_J, r.hourglass_J,
                   r.eroded_kinetic_J, r.crater_volume_m3 > 0 ? r.internal_energy_J / r.crater_volume_m3 * 1e-9 : 0.0})
    cells.push_back(io::csv_table::format(x));
  std::replace(status.begin(), status.end(), ',', ';');
  cells.push_back(status);
  return cells;
}

}  // namespace awj::cases
