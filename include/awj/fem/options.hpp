// awj/fem/options.hpp: the FEM solver's options and records: solver_options (with the choice
// of the step bound, step_bound), the constraint masks (dof), the rigid-sphere impactor
// (rigid_sphere), its impacts (impact_record), the exterior faces (surface_face) and the
// erosion totals (erosion_totals).
#pragma once
#include <array>
#include <limits>

#include "../core/types.hpp"

namespace awj::fem {

/// Velocity components, as bit masks for constraints.
enum dof : unsigned { dof_x = 1u, dof_y = 2u, dof_z = 4u, dof_all = 7u };

/// A rigid sphere impactor moved by its contact force alone (a prescribed test impactor; DEM
/// grains use coupling::DemFemContact).
struct rigid_sphere {
  vec3 position_m = vec3::Zero();
  vec3 velocity_m_s = vec3::Zero();
  real radius_m = 90e-6;
  real mass_kg = 1.25e-8;
  vec3 force_N = vec3::Zero();  ///< contact force on the sphere in the last step (output)
};

/// One impact of one sphere: from first to last contact.
struct impact_record {
  index_t sphere = 0;
  real start_s = 0, end_s = 0;
  vec3 impact_velocity_m_s = vec3::Zero(), rebound_velocity_m_s = vec3::Zero();
  real max_force_N = 0;
  real max_crater_depth_m = 0;  ///< deepest displacement of a contacted node against the surface normal
  real eroded_volume_m3 = 0;    ///< reference volume of the elements eroded during the contact
  bool active = false;
};

/// One exterior face of the live elements: its four nodes in the element's face order (outward
/// normal (n1 - n0) x (n2 - n0)) and the element it belongs to.
struct surface_face {
  std::array<index_t, 4> n;
  index_t element;
};

/// What erosion removed so far (reference volume, mass, and the energies the elements carried).
struct erosion_totals {
  index_t elements = 0;
  real volume_m3 = 0, mass_kg = 0, kinetic_energy_J = 0, internal_energy_J = 0;
};

/// How the element stability limit of the step is estimated (element_loop.hpp).
enum class step_bound {
  element_eigenvalue,  ///< bound of the element's highest frequency: stable for any valid mesh (default)
  face_length          ///< LS-DYNA's V / largest face area: up to 1/0.733 longer, unstable on one-element-thick free sections
};

struct solver_options {
  real safety = 0.9;                   ///< fraction of the element stability limit used as the step
  step_bound bound = step_bound::element_eigenvalue;
  real q_quadratic = 1.5;              ///< bulk viscosity C0
  real q_linear = 0.06;                ///< bulk viscosity C1
  real hourglass_energy_limit = 0.1;   ///< hourglass / peak internal energy above which the run stops
  real hourglass_check_floor = 0.01;   ///< the hourglass checks start once internal energy > floor * peak total energy
  /// the three energy checks (hourglass energy, hourglass kinetic energy, energy balance) start
  /// once the body holds or has been given more than the energy of a uniform volumetric strain of
  /// this size, K eps^2 V / 2 (K the reference bulk modulus, V the body's volume): below it the
  /// energies of a body at rest are round-off (the density rho0 V / V differs from rho0 in the last
  /// bit, a pressure of K 1e-16) and so are their ratios; a blow-up grows exponentially through it
  real energy_check_strain = 1e-6;
  /// mean hourglass kinetic energy over the last hourglass_kinetic_window steps / peak internal
  /// energy above which the run stops; it sees free hourglass modes, which book no hourglass
  /// energy. 0.1: measured at most 0.05 in resolved contacts and 0.08 in the under-resolved
  /// stiffness-form contacts the hourglass-energy check passes, 0.28-1.6 with the control off
  /// (docs/stability.md)
  real hourglass_kinetic_limit = 0.1;
  /// energy created (balance above its initial value) / largest energy put in, above which the run
  /// stops; 0.05: stable runs drift by at most 3 % (docs/stability.md), a blow-up grows exponentially
  real energy_balance_limit = 0.05;
  real erosion_plastic_strain = std::numeric_limits<real>::infinity();
  real penalty_scale = 1.0;            ///< sphere contact stiffness factor
  vec3 surface_normal = vec3::UnitZ(); ///< outward normal used for crater depths of impacts
};

}  // namespace awj::fem
