// awj/fem/solver.hpp: explicit Lagrangian solid solver on 8-node hexahedra.
//
// Method (each step, central difference; Belytschko, Liu & Moran, "Nonlinear finite elements for
// continua and structures" (2000), box 6.1):
//   v^{n+1/2} = v^{n-1/2} + (dt^{n-1/2} + dt^{n+1/2}) / 2 a^n,  x^{n+1} = x^n + dt v^{n+1/2},
//   a^{n+1} = M^-1 (f_ext - f_int)(x^{n+1}, v^{n+1/2}), M lumped (each element's mass / 8 to its nodes).
// Element: one-point hexahedron with the Flanagan-Belytschko (1981) mean-strain gradient
//   b_I = (1/V) dV/dx_I, V the exact trilinear volume, both in closed form (element.hpp), so a
//   linear velocity field gives the exact rate of deformation on any mesh (patch test).
// Stress: Jaumann-rotated deviatoric stress from the ConstitutiveModel, pressure from the
//   EquationOfState with the internal energy integrated by the trapezoidal rule (one predictor-
//   corrector pass), bulk viscosity q = rho l (C0 l tr(D)^2 + C1 c |tr(D)|) in compression
//   (von Neumann & Richtmyer 1950, with the linear term of Landshoff 1955; C0 = 1.5, C1 = 0.06 as
//   in DYNA3D), hourglass forces from the HourglassControl policy.
// Step (default, step_bound::element_eigenvalue): dt = safety * min_e 2 / (w_e (xi_e + sqrt(1 + xi_e^2))),
//   the central-difference limit of a damped mode (Belytschko, Liu & Moran 2000, sec. 6.3) with
//   an upper bound w_e of the element's highest frequency under lumped mass rho V / 8 per node:
//     w_e^2 <= (8 / rho) (lambda+ tr G + 2 G_s lmax(G)) + 8 k_hg lmax(Gamma) / (rho V),
//   G = sum_I b_I b_I^T (b_I = dV/dx_I / V), from eps:C:eps = lambda tr(eps)^2 + 2 G_s |eps|^2 with
//   tr(eps)^2 <= |v|^2 tr G and |eps|^2 <= |v|^2 lmax(G) (Cauchy-Schwarz); lmax(G) <= tr G / 3 +
//   sqrt(2/3) |dev G| (exact when the two smaller eigenvalues are equal, e.g. any box); k_hg the
//   stiffness-form hourglass stiffness, Gamma the 4 x 4 Gram matrix of the hourglass vectors
//   (Gershgorin). Damping ratio xi_e = (8 / rho) (eta_q tr G + c_hg lmax(Gamma) / V) / (2 w_e),
//   eta_q = rho l (C0 l |tr D| + C1 c) the bulk viscosity's coefficient in compression, c_hg the
//   viscous-form hourglass damping. Bound for the mesh: the highest frequency of an assembly is at
//   most the largest element one (Irons & Treharne 1971), so the step is stable for any valid mesh.
//   It is exact for a free cube (uniform dilatation: w^2 = 4 (3 lambda + 2 G_s) / (rho h^2)), which
//   is (1 - nu) / (1 + nu) of (2 c_p / h)^2 (0.733 in dt at nu = 0.3), and conservative in the
//   interior of a regular mesh (where 2 c_p / h is the highest frequency).
//   step_bound::face_length (LS-DYNA's default for solids; Hallquist, LS-DYNA theory manual,
//   sec. 22): l_e = V / (largest face area), dt = l_e / (Q + sqrt(Q^2 + c_p^2)), Q = C1 c + C0 l
//   |tr D| in compression. It is about 1 / 0.733 longer, but a mesh one element thick with free
//   faces (and a single free element) is unstable above 0.733 of it (docs/stability.md).
// Failure: damage from the DamageModel; an element at D >= 1 (or above the optional erosion
//   plastic strain) is deleted; its volume, mass, kinetic and internal energy are booked in
//   eroded(). Nodes keep their lumped mass (total mass and momentum stay exact); a node left with
//   no live element flies free and is excluded from contact.
// Boundaries: fixed and symmetry (velocity components held at zero), prescribed velocities,
//   rigid planar walls (frictionless, kinematic), Lysmer & Kuhlemeyer (1969) viscous
//   non-reflecting faces t = -rho c_p (v.n) n - rho c_s (v - (v.n) n).
// Contact: rigid spheres (fem::rigid_sphere, a prescribed impactor) against the nodes of the
//   exterior faces of live elements, penalty k = penalty_scale * K * sqrt(A_node); the reaction
//   acts on the sphere; each impact is recorded (impact_record). DEM grains reach the live
//   surface through coupling::DemFemContact (surface_faces(), add_coupling_force()).
// Instability detection: non-positive Jacobian, non-finite acceleration, hourglass energy above
//   hourglass_energy_limit of the internal energy, hourglass kinetic energy above
//   hourglass_kinetic_limit of it, a user step above the transit limit: each an
//   awj::instability_error naming the element (or node) and the limit. The hourglass energy is
//   the work of the control's forces, so it is zero with the control off (kappa 0); the hourglass
//   kinetic energy, sum_e m_e / 16 sum_a |q_a|^2 / |gamma_a|^2 (on a parallelepiped the exact
//   share of the element's nodal kinetic energy in its four hourglass modes, between 0 and 1, 1/2
//   for uncorrelated nodal velocities, 0 for any linear field), is measured with or without
//   control: its mean over the last hourglass_kinetic_window steps above hourglass_kinetic_limit
//   of the peak internal energy stops the run (quantity "hourglass kinetic energy / peak internal
//   energy"). The mean, not the value of the step, because the first steps of any contact load
//   one node, whose motion is half hourglass (1/2 above) for a few steps; free hourglass modes
//   keep their energy, which nothing resists (docs/stability.md gives the measured margins). Energy balance: every step
//   B = KE + IE + HG + (IE + HG of eroded elements) + (boundary dashpots, rigid walls) - W, W the
//   work of the external forces, sphere contact and prescribed velocities (trapezoidal in the
//   forces, so a free mass under a constant force balances exactly); energy created, B - B(0),
//   above energy_balance_limit x the largest energy put in or held so far (max of B(0) + W and of
//   the held energies plus the spheres' kinetic energy), stops the run
//   (quantity "energy balance"). A blow-up creates energy exponentially; a stable explicit run
//   only drifts (docs/stability.md).
#pragma once
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "../core/errors.hpp"
#include "../core/types.hpp"
#include "../io/checkpoint.hpp"
#include "element.hpp"
#include "hourglass.hpp"
#include "material.hpp"
#include "mesh.hpp"
#include "options.hpp"

namespace awj::fem {

template <class Model, class Eos = LinearBulk, class Hourglass = FlanaganBelytschkoViscous, class Damage = NoDamage>
class Solver {
  static_assert(ConstitutiveModel<Model>,
                "awj: Model does not model awj::fem::ConstitutiveModel (needs state, initial_state(), shear_modulus_Pa(), "
                "update(state&, mat3& s, const mat3& de, dt, rho), equivalent_plastic_strain(state), temperature_K(state))");
  static_assert(EquationOfState<Eos>,
                "awj: Eos does not model awj::fem::EquationOfState (needs pressure_Pa(rho, e), sound_speed_m_s(rho, e), "
                "reference_density_kg_m3())");
  static_assert(HourglassControl<Hourglass>,
                "awj: Hourglass does not model awj::fem::HourglassControl (needs history_size, force(q, Q, hist, rho, c, V, k, dt))");
  static_assert(DamageModel<Damage>, "awj: Damage does not model awj::fem::DamageModel (needs enabled, increment(deps, triax, rate, T))");

 public:
  using state_type = typename Model::state;
  static constexpr int HS = Hourglass::history_size;
  /// steps over which the hourglass kinetic energy is averaged for hourglass_kinetic_limit: about
  /// three periods of the stiffness form's hourglass oscillation at kappa 0.05 (16 steps at the
  /// default safety), so the transient of a first contact is averaged out
  static constexpr int hourglass_kinetic_window = 50;

  Solver(hex_mesh mesh, Model model, Eos eos, Hourglass hg = Hourglass{}, Damage dmg = Damage{}, solver_options opt = {})
      : model_(model), eos_(eos), hg_(hg), dmg_(dmg), opt_(opt), mesh_(std::move(mesh)) {
    require_in_range("safety", opt.safety, 1e-3, 1.0);
    require_non_negative("q_quadratic", opt.q_quadratic);
    require_non_negative("q_linear", opt.q_linear);
    require_positive("hourglass_energy_limit", opt.hourglass_energy_limit);
    require_in_range("hourglass_check_floor", opt.hourglass_check_floor, 0.0, 1.0);
    require_in_range("energy_check_strain", opt.energy_check_strain, 0.0, 1e-2);
    require_positive("hourglass_kinetic_limit", opt.hourglass_kinetic_limit);
    require_positive("energy_balance_limit", opt.energy_balance_limit);
    require_positive("penalty_scale", opt.penalty_scale);
    if (!(opt.erosion_plastic_strain > 0)) throw invalid_argument("erosion_plastic_strain", opt.erosion_plastic_strain, "> 0");
    const real rho0 = eos_.reference_density_kg_m3();
    nn_ = mesh_.node_count();
    ne_ = mesh_.element_count();
    const auto N = static_cast<std::size_t>(nn_), E = static_cast<std::size_t>(ne_);
    x_ = mesh_.nodes;
    X0_ = mesh_.nodes;
    v_.assign(N, vec3::Zero());
    a_.assign(N, vec3::Zero());
    ext_.assign(N, vec3::Zero());
    fext_used_.assign(N, vec3::Zero());
    mass_.assign(N, 0.0);
    mask_.assign(N, 0);
    pmask_.assign(N, 0);
    pv_.assign(N, vec3::Zero());
    fc_.assign(N, vec3::Zero());
    fc_mark_.assign(N, 0);
    fc_last_.assign(N, vec3::Zero());
    fc_last_mark_.assign(N, 0);
    live_count_.assign(N, 0);
    V0_.resize(E);
    V_.resize(E);
    me_.resize(E);
    rho_.assign(E, rho0);
    e_.assign(E, 0.0);
    Eint_.assign(E, 0.0);
    s_.assign(E, mat3::Zero());
    p_.assign(E, 0.0);
    q_.assign(E, 0.0);
    dmg_v_.assign(E, 0.0);
    hge_.assign(E, 0.0);
    hgk_e_.assign(E, 0.0);
    dte_.assign(E, std::numeric_limits<real>::infinity());
    alive_.assign(E, 1);
    failed_.assign(E, 0);
    st_.assign(E, model_.initial_state());
    fe_.assign(8 * E, vec3::Zero());
    hist_.assign(HS > 0 ? HS * E : 1, 0.0);
    for (index_t e = 0; e < ne_; ++e) {
      std::array<vec3, 8> xe;
      for (int I = 0; I < 8; ++I) xe[I] = x_[conn(e)[I]];
      std::array<vec3, 8> dV;
      real minJ;
      const real V = volume_gradient(xe, dV, minJ);
      V0_[e] = V;
      V_[e] = V;
      me_[e] = rho0 * V;
      for (int I = 0; I < 8; ++I) {
        mass_[conn(e)[I]] += me_[e] / 8.0;
        ++live_count_[conn(e)[I]];
      }
    }
    // node -> (element, local node) lists for the gather of element forces
    node_ptr_.assign(N + 1, 0);
    for (const auto& c : mesh_.elements)
      for (index_t id : c) ++node_ptr_[id + 1];
    for (std::size_t i = 0; i < N; ++i) node_ptr_[i + 1] += node_ptr_[i];
    node_ref_.resize(node_ptr_.back());
    std::vector<index_t> fill(node_ptr_.begin(), node_ptr_.end() - 1);
    for (index_t e = 0; e < ne_; ++e)
      for (int I = 0; I < 8; ++I) node_ref_[fill[conn(e)[I]]++] = 8 * e + I;
    G_ = model_.shear_modulus_Pa();
    {
      real vol = 0;
      for (real v : V0_) vol += v;
      const real K0 = rho0 * std::pow(eos_.sound_speed_m_s(rho0, 0.0), 2);
      energy_floor_J_ = 0.5 * K0 * opt_.energy_check_strain * opt_.energy_check_strain * vol;
    }
    c_p0_ = std::sqrt((rho0 * std::pow(eos_.sound_speed_m_s(rho0, 0.0), 2) + 4.0 / 3.0 * G_) / rho0);
    c_s0_ = std::sqrt(G_ / rho0);
  }

  // ---------------------------------------------------------------- set-up
  /// Indices of the nodes whose reference position satisfies pred (set-up only).
  template <class Pred>
  std::vector<index_t> nodes_where(Pred pred) const {
    std::vector<index_t> r;
    for (index_t i = 0; i < nn_; ++i)
      if (pred(X0_[i])) r.push_back(i);
    return r;
  }
  /// Hold the velocity components in `mask` at zero (fixed: dof_all; symmetry: the normal one).
  void fix(const std::vector<index_t>& nodes, unsigned mask) {
    for (index_t i : nodes) mask_[check_node(i)] |= static_cast<unsigned char>(mask & dof_all);
  }
  /// Symmetry plane normal to `axis` (0, 1, 2) at `coordinate_m`: the normal velocity of the nodes
  /// on it is held at zero.
  void symmetry_plane(int axis, real coordinate_m, real tolerance_m = 1e-9) {
    if (axis < 0 || axis > 2) throw invalid_argument("symmetry axis", axis, "0, 1 or 2");
    fix(nodes_where([&](const vec3& p) { return std::abs(p[axis] - coordinate_m) <= tolerance_m; }), 1u << axis);
  }
  /// Prescribe the velocity components in `mask` of `nodes` (call again to change the value).
  void prescribe_velocity(const std::vector<index_t>& nodes, unsigned mask, const vec3& v_m_s) {
    for (index_t i : nodes) {
      pmask_[check_node(i)] = static_cast<unsigned char>(mask & dof_all);
      pv_[i] = v_m_s;
    }
  }
  /// Initial velocity of the given nodes (before the first step).
  void set_velocity(const std::vector<index_t>& nodes, const vec3& v_m_s) {
    for (index_t i : nodes) v_[check_node(i)] = v_m_s;
  }
  void set_velocity(const vec3& v_m_s) {
    for (auto& v : v_) v = v_m_s;
  }
  /// A constant external force on a node (N).
  void set_external_force(index_t node, const vec3& f_N) { ext_[check_node(node)] = f_N; }
  /// A frictionless rigid wall normal to `axis` at `coordinate_m`; the solid stays on the side
  /// `side` (+1: x[axis] >= coordinate, -1: <=).
  void rigid_wall(int axis, real coordinate_m, int side) {
    if (axis < 0 || axis > 2) throw invalid_argument("wall axis", axis, "0, 1 or 2");
    if (side != 1 && side != -1) throw invalid_argument("wall side", side, "+1 or -1");
    walls_.push_back({axis, coordinate_m, side, 0.0});
  }
  /// Lysmer-Kuhlemeyer viscous boundary on the exterior faces whose centroid and outward unit
  /// normal satisfy pred(centroid, normal) (reference configuration, set-up only).
  template <class Pred>
  index_t non_reflecting_faces(Pred pred) {
    rebuild_surface();
    index_t count = 0;
    for (const auto& f : surface_) {
      const vec3 c = 0.25 * (X0_[f.n[0]] + X0_[f.n[1]] + X0_[f.n[2]] + X0_[f.n[3]]);
      const vec3 an = 0.5 * (X0_[f.n[2]] - X0_[f.n[0]]).cross(X0_[f.n[3]] - X0_[f.n[1]]);
      const real A = an.norm();
      if (!(A > 0) || !pred(c, vec3(an / A))) continue;
      // dashpot matrix of the face's share at each node: rho A/4 (c_p n n^T + c_s (I - n n^T))
      const vec3 n = an / A;
      const real rho0 = eos_.reference_density_kg_m3();
      const mat3 C = rho0 * 0.25 * A * (c_p0_ * n * n.transpose() + c_s0_ * (mat3::Identity() - n * n.transpose()));
      for (int k = 0; k < 4; ++k) {
        bool found = false;
        for (auto& b : nrb_nodes_)
          if (b.node == f.n[k]) { b.C += C; found = true; }
        if (!found) nrb_nodes_.push_back({f.n[k], C});
      }
      ++count;
    }
    nrb_vold_.assign(nrb_nodes_.size(), vec3::Zero());
    return count;
  }
  index_t add_sphere(const rigid_sphere& s) {
    require_positive("sphere radius_m", s.radius_m);
    require_positive("sphere mass_kg", s.mass_kg);
    spheres_.push_back(s);
    sphere_contact_.push_back(-1);
    surface_dirty_ = true;
    return static_cast<index_t>(spheres_.size() - 1);
  }

  // ---------------------------------------------------------------- stepping
  /// The current transit (stability) limit of the step, before the safety factor.
  real transit_limit_s() {
    ensure_initialised();
    return dt_limit_;
  }
  real stable_dt_s() { return opt_.safety * transit_limit_s(); }
  /// The same, under the name a Simulation component provides (awj::Component).
  real stable_dt() { return stable_dt_s(); }

  /// One step with the automatic step; returns the step used.
  real step() {
    ensure_initialised();
    return advance(opt_.safety * dt_limit_);
  }
  /// One step with a user step; above the transit limit it raises instability_error.
  real step(real dt_s) {
    ensure_initialised();
    require_positive("dt_s", dt_s);
    if (dt_s > dt_limit_) {
      // the element whose limit binds (the sphere contact may bind instead: then the message says so)
      real lim_e = std::numeric_limits<real>::infinity();
      for (index_t e = 0; e < ne_; ++e)
        if (alive_[e] && dte_[e] < lim_e) {
          lim_e = dte_[e];
          dt_element_ = e;
        }
      const bool contact = dt_limit_ < lim_e;
      throw instability_error(steps_, t_, contact ? std::string("sphere contact penalty") : "element " + std::to_string(dt_element_), "time step", dt_s,
                              "the element stability limit " + awj::detail::to_text(dt_limit_) + " s");
    }
    return advance(dt_s);
  }
  /// Steps until time t_end_s (the last step shortened to land on it).
  void run_until(real t_end_s) {
    ensure_initialised();
    while (t_ < t_end_s * (1 - 1e-12)) {
      const real dt = std::min(opt_.safety * dt_limit_, t_end_s - t_);
      advance(dt);
    }
  }

  // ---------------------------------------------------------------- results
  real time_s() const { return t_; }
  index_t steps() const { return steps_; }
  index_t node_count() const { return nn_; }
  index_t element_count() const { return ne_; }
  const std::vector<vec3>& positions() const { return x_; }
  const std::vector<vec3>& reference_positions() const { return X0_; }
  const std::vector<vec3>& velocities() const { return v_; }  ///< at the last half step
  const std::vector<vec3>& accelerations() const { return a_; }
  const std::vector<real>& nodal_masses() const { return mass_; }
  const std::array<index_t, 8>& conn(index_t e) const { return mesh_.elements[static_cast<std::size_t>(e)]; }
  bool alive(index_t e) const { return alive_[e] != 0; }
  real volume_m3(index_t e) const { return V_[e]; }
  real reference_volume_m3(index_t e) const { return V0_[e]; }
  real density_kg_m3(index_t e) const { return rho_[e]; }
  real pressure_Pa(index_t e) const { return p_[e]; }
  real bulk_viscosity_Pa(index_t e) const { return q_[e]; }
  const mat3& deviatoric_stress_Pa(index_t e) const { return s_[e]; }
  mat3 stress_Pa(index_t e) const { return s_[e] - (p_[e] + q_[e]) * mat3::Identity(); }
  real von_mises_Pa(index_t e) const { return detail::von_mises(s_[e]); }
  real plastic_strain(index_t e) const { return model_.equivalent_plastic_strain(st_[e]); }
  real temperature_K(index_t e) const { return model_.temperature_K(st_[e]); }
  real damage(index_t e) const { return dmg_v_[e]; }
  const state_type& material_state(index_t e) const { return st_[e]; }
  const Model& model() const { return model_; }
  const std::vector<rigid_sphere>& spheres() const { return spheres_; }
  const std::vector<impact_record>& impacts() const { return impacts_; }
  const erosion_totals& eroded() const { return eroded_; }
  /// Resultant force the solid exerts on rigid wall w (N, along the wall axis, last step).
  real wall_force_N(std::size_t w) const { return walls_.at(w).force_N; }

  // Energies at the previous full step t - dt, where kinetic and internal energy are both known:
  real kinetic_energy_J() const { return ke_; }
  real internal_energy_J() const { return ie_sync_; }
  real hourglass_energy_J() const { return hg_sync_; }
  /// Kinetic energy in the elements' hourglass modes (J, at the last half step), measured with
  /// or without hourglass control: sum_e m_e / 16 sum_a |q_a|^2 / |gamma_a|^2.
  real hourglass_kinetic_energy_J() const { return hgk_; }
  real nonreflecting_work_J() const { return nrb_work_; }  ///< energy absorbed by the viscous boundaries
  /// Work done on the solid by external forces, sphere contact and prescribed velocities (J, to t - dt).
  real external_work_J() const { return eb_w_; }
  /// Energy created so far: the balance (see the header) minus its initial value (J, at t - dt).
  real energy_balance_error_J() const { return eb_err_; }
  /// The scale the balance is checked against: the largest energy put in or held so far (J).
  real energy_balance_scale_J() const { return eb_scale_; }
  real total_mass_kg() const {
    real m = 0;
    for (real x : mass_) m += x;
    return m;
  }
  vec3 momentum_kg_m_s() const {
    vec3 p = vec3::Zero();
    for (index_t i = 0; i < nn_; ++i) p += mass_[i] * v_[i];
    return p;
  }
  real max_von_mises_Pa() const {
    real m = 0;
    for (index_t e = 0; e < ne_; ++e)
      if (alive_[e]) m = std::max(m, von_mises_Pa(e));
    return m;
  }
  /// Exterior faces of the live elements (rebuilt when elements erode: the faces an eroded
  /// element uncovers are surface from the next call on).
  const std::vector<surface_face>& surface_faces() {
    rebuild_surface();
    return surface_;
  }
  /// Changes whenever the exterior surface is rebuilt (erosion, a restart): a coupling that
  /// indexes the faces rebuilds its index when it changes.
  std::uint64_t surface_generation() const noexcept { return surface_generation_; }
  /// Velocity of node i at the current time t^n (the solver keeps v^(n-1/2); this adds the half
  /// kick v^(n-1/2) + dt^(n-1/2) / 2 (a^n + f_c / m), a^n the acceleration of the internal and
  /// external forces and f_c the coupling force of the step just taken, the predictor of the
  /// coupling force of t^n, which is not known yet: exact at rest and for a steady contact).
  vec3 velocity_at_time_m_s(index_t i) const {
    check_node(i);
    return fc_last_mark_[i] ? vec3(v_[i] + 0.5 * dt_prev_ * (a_[i] + fc_last_[i] / mass_[i])) : vec3(v_[i] + 0.5 * dt_prev_ * a_[i]);
  }
  /// A force on node i from a coupling (N), at the current configuration: forces added between
  /// two steps act in the next step like the internal forces of this time (the central-difference
  /// kick by (dt^(n-1/2) + dt^(n+1/2)) / 2), their work is booked in external_work_J()
  /// (trapezoidal, as for the external forces), and they are cleared after that step.
  void add_coupling_force(index_t i, const vec3& f_N) {
    check_node(i);
    if (!fc_mark_[i]) {
      fc_mark_[i] = 1;
      fc_nodes_.push_back(i);
    }
    fc_[i] += f_N;
  }
  /// The energy (J) the couplings' bodies in contact can put in, e.g. the kinetic energy of the
  /// grains touching the body: it joins the peak energy the hourglass checks start from and the
  /// scale of the energy-balance check, as the rigid spheres' kinetic energy does (held until set
  /// again).
  void set_coupling_energy_scale_J(real e_J) { coupling_scale_J_ = e_J > 0 ? e_J : 0; }
  /// Exterior faces of the live elements as triangles, with the owning element of each.
  void surface_triangles(std::vector<std::array<index_t, 3>>& tris, std::vector<index_t>& owner) {
    rebuild_surface();
    tris.clear();
    owner.clear();
    for (const auto& f : surface_) {
      tris.push_back({f.n[0], f.n[1], f.n[2]});
      tris.push_back({f.n[0], f.n[2], f.n[3]});
      owner.push_back(f.element);
      owner.push_back(f.element);
    }
  }

 private:
  struct wall {
    int axis;
    real coord;
    int side;
    real force_N;
  };
  using face = surface_face;
  struct nrb_node {
    index_t node;
    mat3 C;  ///< dashpot matrix (N s / m)
  };

  index_t check_node(index_t i) const {
    if (i < 0 || i >= nn_) throw invalid_argument("node index", i, "[0, " + std::to_string(nn_ - 1) + "]");
    return i;
  }

  /// Exact volume, its gradient dV/dx_I and the centre Jacobian (element.hpp).
  static real volume_gradient(const std::array<vec3, 8>& xe, std::array<vec3, 8>& dV, real& centre_det) {
    hex_kinematics k;
    hex_kinematics_of(xe, k);
    dV = k.dV;
    centre_det = k.centre_jacobian;
    return k.volume;
  }

  void ensure_initialised() {
    if (initialised_) return;
    initialised_ = true;
    rebuild_surface();
    for (index_t i = 0; i < nn_; ++i) apply_constraints(i);
    compute_forces(0.0);
  }

  void apply_constraints(index_t i) {
    const unsigned m = mask_[i], pm = pmask_[i];
    for (int k = 0; k < 3; ++k) {
      if (pm & (1u << k)) v_[i][k] = pv_[i][k];
      if (m & (1u << k)) v_[i][k] = 0.0;
    }
  }

  real advance(real dt) {
    const real h = 0.5 * (dt_prev_ + dt);
    // coupling forces of t^n: the second half of the trapezoidal work of the step that ended at
    // t^n (with v^(n-1/2)), then they join the acceleration of t^n for the kick
    for (index_t i : fc_last_nodes_) {
      fc_last_[i].setZero();
      fc_last_mark_[i] = 0;
    }
    fc_last_nodes_.clear();
    if (!fc_nodes_.empty()) {
      real w = 0;
      for (index_t i : fc_nodes_) {
        w += fc_[i].dot(v_[i]);
        a_[i] += fc_[i] / mass_[i];
      }
      w_in_ += 0.5 * dt_prev_ * w;
    }
    for (std::size_t k = 0; k < nrb_nodes_.size(); ++k) nrb_vold_[k] = v_[nrb_nodes_[k].node];
    real ke = 0, wcon = 0;
#pragma omp parallel for reduction(+ : ke, wcon) if (nn_ > 4096)
    for (index_t i = 0; i < nn_; ++i) {
      const vec3 vold = v_[i];
      v_[i] += h * a_[i];
      if (mask_[i] | pmask_[i]) {
        const vec3 vfree = v_[i];
        apply_constraints(i);
        // work of the constraint's impulse J at t^n, trapezoidal like a force: J . (v^n-1/2 +
        // v^n+1/2) / 2 (zero on fixed and symmetry components)
        wcon += mass_[i] * (v_[i] - vfree).dot(0.5 * (vold + v_[i]));
      }
      // kinetic energy at t^n from the mean of the half-step velocities, in step with the
      // internal energy of t^n (a half-step kinetic energy is off by O(omega dt))
      ke += 0.125 * mass_[i] * (vold + v_[i]).squaredNorm();
    }
    w_in_ += wcon;
    // Lysmer-Kuhlemeyer dashpots, implicit (trapezoidal in v, unconditionally stable):
    // (m + h C / 2) v_new = (m - h C / 2) v_old + h m a, a without the dashpot force
    for (std::size_t k = 0; k < nrb_nodes_.size(); ++k) {
      const auto& b = nrb_nodes_[k];
      const index_t i = b.node;
      const vec3 vold = nrb_vold_[k];
      const mat3 M = mass_[i] * mat3::Identity();
      const vec3 vnew = (M + 0.5 * h * b.C).ldlt().solve((M - 0.5 * h * b.C) * vold + h * mass_[i] * a_[i]);
      ke -= 0.125 * mass_[i] * ((vold + v_[i]).squaredNorm() - (vold + vnew).squaredNorm());
      v_[i] = vnew;
      apply_constraints(i);
      const vec3 vm = 0.5 * (vold + v_[i]);
      nrb_work_ += vm.dot(b.C * vm) * h;
    }
    ke_ = ke;
    ie_sync_ = ie_;
    hg_sync_ = hge_total_;
    check_energy_balance();
    for (auto& w : walls_) {
      real impulse = 0;
      for (index_t i = 0; i < nn_; ++i) {
        const real xn = x_[i][w.axis] + dt * v_[i][w.axis];
        if (w.side * (xn - w.coord) < 0) {
          const real vn = (w.coord - x_[i][w.axis]) / dt;
          const real J = mass_[i] * (vn - v_[i][w.axis]);
          impulse += J;
          // the wall's work, trapezoidal like a force at t^n: -J (v^n-1/2 + v^n+1/2) / 2 is
          // dissipated (v^n-1/2 from the kick just made; a node pushed against the wall from rest
          // loses nothing, a node stopped from v loses m v^2 / 2)
          const real vprev = v_[i][w.axis] - h * a_[i][w.axis];
          wall_loss_ -= 0.5 * J * (vprev + vn);
          v_[i][w.axis] = vn;
        }
      }
      w.force_N = -impulse / dt;
    }
    // first half of the trapezoidal work of the forces of t^n over t^n .. t^n + dt
    real wf = 0;
#pragma omp parallel for reduction(+ : wf) if (nn_ > 4096)
    for (index_t i = 0; i < nn_; ++i) wf += fext_used_[i].dot(v_[i]);
    for (const auto& [i, fx] : extra_) wf += fx.dot(v_[i]);
    for (index_t i : fc_nodes_) {
      wf += fc_[i].dot(v_[i]);
      fc_last_[i] = fc_[i];
      fc_last_mark_[i] = 1;
      fc_[i].setZero();
      fc_mark_[i] = 0;
    }
    fc_last_nodes_.swap(fc_nodes_);
    fc_nodes_.clear();
    w_in_ += 0.5 * dt * wf;
    for (auto& s : spheres_) {
      s.velocity_m_s += h * s.force_N / s.mass_kg;
      s.position_m += dt * s.velocity_m_s;
    }
#pragma omp parallel for if (nn_ > 4096)
    for (index_t i = 0; i < nn_; ++i) x_[i] += dt * v_[i];
    t_ += dt;
    ++steps_;
    compute_forces(dt);
    dt_prev_ = dt;
    return dt;
  }

  void compute_forces(real dt) {
    const real C0 = opt_.q_quadratic, C1 = opt_.q_linear;
    real dt_min = std::numeric_limits<real>::infinity();
    index_t bad = ne_, any_failed = 0;
    real bad_det = 0;
    real ie = 0, hg = 0, hgk = 0;
#pragma omp parallel for reduction(min : dt_min, bad) reduction(+ : ie, hg, hgk, any_failed) schedule(static) if (ne_ > 512)
    for (index_t e = 0; e < ne_; ++e) {
      if (!alive_[e]) continue;
      const auto& cn = conn(e);
      std::array<vec3, 8> xe, ve, dV;
      for (int I = 0; I < 8; ++I) {
        xe[I] = x_[cn[I]];
        ve[I] = v_[cn[I]];
      }
      hex_kinematics kin;
      hex_kinematics_of(xe, kin);
      const real V = kin.volume;
      dV = kin.dV;
      if (!(kin.centre_jacobian > 0) || !(V > 0)) {
        if (e < bad) bad = e;
        continue;
      }
      const real iV = 1.0 / V;
      mat3 L = mat3::Zero();
      for (int I = 0; I < 8; ++I) L.noalias() += ve[I] * (iV * dV[I]).transpose();
      const mat3 D = 0.5 * (L + L.transpose());
      const mat3 W = 0.5 * (L - L.transpose());
      const real trD = D.trace();
      const real rho = me_[e] * iV;
      // characteristic length: volume over the largest face area
      real Amax = 0;
      for (const auto& f : hex_faces) {
        const real A = 0.5 * (xe[f[2]] - xe[f[0]]).cross(xe[f[3]] - xe[f[1]]).norm();
        Amax = std::max(Amax, A);
      }
      const real l = V / Amax;
      real Eint = Eint_[e];
      mat3 s = s_[e];
      if (dt > 0) {
        s += dt * (W * s - s * W);
        const mat3 s_rot = s;
        const mat3 de = dt * (D - (trD / 3.0) * mat3::Identity());
        const real dep = model_.update(st_[e], s, de, dt, rho);
        const real dVol = V - V_[e];
        const real ce = eos_.sound_speed_m_s(rho, e_[e]);
        const real cq = std::sqrt(ce * ce + 4.0 / 3.0 * G_ / rho);
        const real q = trD < 0 ? rho * l * (C0 * l * trD * trD + C1 * cq * (-trD)) : 0.0;
        // trapezoidal in q like the stress (the q of t^n acted over the first half of the step):
        // booking only the new q created energy at the onset of a shock (5 % of a Taylor bar's
        // kinetic energy in 13 steps, found by the energy-balance check)
        const real q_old = q_[e];
        q_[e] = q;
        Eint += 0.5 * ((s_rot + s).cwiseProduct(de)).sum() * V - 0.5 * (q_old + q) * dVol;
        const real p_old = p_[e];
        const real p_pred = eos_.pressure_Pa(rho, (Eint - p_old * dVol) / me_[e]);
        Eint -= 0.5 * (p_old + p_pred) * dVol;
        e_[e] = Eint / me_[e];
        p_[e] = eos_.pressure_Pa(rho, e_[e]);
        if constexpr (Damage::enabled) {
          if (dep > 0) {
            const real seq = detail::von_mises(s);
            const real triax = seq > 0 ? -p_[e] / seq : 0.0;
            dmg_v_[e] += dmg_.increment(dep, triax, dep / dt, model_.temperature_K(st_[e]));
          }
        }
        if (dmg_v_[e] >= 1.0 || model_.equivalent_plastic_strain(st_[e]) >= opt_.erosion_plastic_strain) {
          failed_[e] = 1;
          ++any_failed;
        }
      } else {
        p_[e] = eos_.pressure_Pa(rho, e_[e]);
      }
      s_[e] = s;
      Eint_[e] = Eint;
      V_[e] = V;
      rho_[e] = rho;
      const real ce = eos_.sound_speed_m_s(rho, e_[e]);
      const real c2 = ce * ce + 4.0 / 3.0 * G_ / rho;
      const real c = std::sqrt(c2);
      const mat3 sig = s - (p_[e] + q_[e]) * mat3::Identity();
      vec3* fe = &fe_[8 * e];
      real bb = 0;
      for (int I = 0; I < 8; ++I) {
        fe[I].noalias() = -(sig * dV[I]);
        bb += dV[I].squaredNorm();
      }
      bb *= iV * iV;
      // Flanagan-Belytschko hourglass shape vectors and velocities
      real qh[12], Qh[12];
      real gam[4][8];
      for (int a = 0; a < 4; ++a) {
        const vec3& hx = kin.hx[a];
        vec3 qa = vec3::Zero();
        for (int I = 0; I < 8; ++I) {
          gam[a][I] = 0.125 * (hbase(a, I) - iV * dV[I].dot(hx));
          qa += gam[a][I] * ve[I];
        }
        for (int k = 0; k < 3; ++k) qh[3 * a + k] = qa[k];
      }
      // kinetic energy of the hourglass modes (measured whatever the control, also with none):
      // the element's share of the nodal masses, m_e / 8, times |q_a|^2 / |gamma_a|^2 / 2
      {
        real t = 0;
        for (int a = 0; a < 4; ++a) {
          real gg = 0;
          for (int I = 0; I < 8; ++I) gg += gam[a][I] * gam[a][I];
          if (gg > 0) t += (qh[3 * a] * qh[3 * a] + qh[3 * a + 1] * qh[3 * a + 1] + qh[3 * a + 2] * qh[3 * a + 2]) / gg;
        }
        hgk_e_[e] = me_[e] / 16.0 * t;
        hgk += hgk_e_[e];
      }
      real* hist = HS > 0 ? &hist_[static_cast<std::size_t>(HS) * e] : nullptr;
      real Qold[12] = {};
      if constexpr (HS == 12)
        for (int k = 0; k < 12; ++k) Qold[k] = hist[k];
      const real khg = rho * c2 * V * bb;
      hg_.force(qh, Qh, hist, rho, c, V, khg, dt);
      real P = 0;
      for (int a = 0; a < 4; ++a) {
        const vec3 Qa(Qh[3 * a], Qh[3 * a + 1], Qh[3 * a + 2]);
        // work of the step: with a history (stiffness) form the force changes over the step, so
        // the trapezoidal rule makes the stored energy exact; the viscous force is constant
        const vec3 Qw = HS == 12 ? vec3(0.5 * (Qa + vec3(Qold[3 * a], Qold[3 * a + 1], Qold[3 * a + 2]))) : Qa;
        P += Qw.dot(vec3(qh[3 * a], qh[3 * a + 1], qh[3 * a + 2]));
        for (int I = 0; I < 8; ++I) fe[I] -= gam[a][I] * Qa;
      }
      hge_[e] += P * dt;
      hg += hge_[e];
      ie += Eint;
      real dte;
      if (opt_.bound == step_bound::element_eigenvalue) {
        // highest-frequency bound of the element (header comment): G = sum b b^T, b = dV / V
        mat3 Gm = mat3::Zero();
        for (int I = 0; I < 8; ++I) Gm.noalias() += dV[I] * dV[I].transpose();
        Gm *= iV * iV;
        const real trG = Gm.trace();  // = bb
        const mat3 devG = Gm - (trG / 3.0) * mat3::Identity();
        const real lmaxG = trG / 3.0 + std::sqrt(2.0 / 3.0 * devG.squaredNorm());
        const real lam = std::max<real>(0.0, ce * ce * rho - 2.0 / 3.0 * G_);
        real w2 = 8.0 / rho * (lam * trG + 2.0 * G_ * lmaxG);
        real damp = trD < 0 ? 8.0 / rho * (rho * l * (C0 * l * (-trD) + C1 * c)) * trG : 0.0;  // 2 xi w
        if constexpr (requires(const Hourglass& h) { h.stiffness_N_m(real(1)); } || requires(const Hourglass& h) { h.damping_N_s_m(real(1), real(1), real(1)); }) {
          real lmaxH = 0;  // Gershgorin bound of the Gram matrix of the hourglass vectors
          for (int a = 0; a < 4; ++a) {
            real row = 0;
            for (int b2 = 0; b2 < 4; ++b2) {
              real g = 0;
              for (int I = 0; I < 8; ++I) g += gam[a][I] * gam[b2][I];
              row += std::abs(g);
            }
            lmaxH = std::max(lmaxH, row);
          }
          if constexpr (requires(const Hourglass& h) { h.stiffness_N_m(real(1)); }) w2 += 8.0 * hg_.stiffness_N_m(khg) * lmaxH / (rho * V);
          if constexpr (requires(const Hourglass& h) { h.damping_N_s_m(real(1), real(1), real(1)); })
            damp += 8.0 * hg_.damping_N_s_m(rho, c, V) * lmaxH / (rho * V);
        }
        const real w = std::sqrt(w2), xi = 0.5 * damp / w;
        dte = 2.0 / (w * (xi + std::sqrt(1.0 + xi * xi)));
      } else {
        // LS-DYNA: transit time over V / largest face area with the bulk-viscosity correction
        const real Qb = trD < 0 ? C1 * c + C0 * l * (-trD) : 0.0;
        dte = l / (Qb + std::sqrt(Qb * Qb + c2));
      }
      dte_[e] = dte;
      dt_min = std::min(dt_min, dte);
    }
    if (bad < ne_) {
      std::array<vec3, 8> xe, dV;
      for (int I = 0; I < 8; ++I) xe[I] = x_[conn(bad)[I]];
      volume_gradient(xe, dV, bad_det);
      throw instability_error(steps_, t_, "element " + std::to_string(bad), "Jacobian determinant (centre)", bad_det, "> 0");
    }
    if (any_failed) {
      // the eroded elements' energies leave the live sums and are booked as eroded
      const auto [ie_gone, hg_gone] = erode_failed();
      ie -= ie_gone;
      hg -= hg_gone;
    }
    ie_ = ie;
    hge_total_ = hg;
    hgk_ = hgk;
    // the element whose transit limit is smallest, for messages (cheap: only when asked below)
    dt_limit_ = dt_min;
    real sphere_ke = 0;
    for (const auto& sp : spheres_) sphere_ke += 0.5 * sp.mass_kg * sp.velocity_m_s.squaredNorm();
    peak_energy_ = std::max(peak_energy_, ke_ + ie_ + sphere_ke + coupling_scale_J_);
    // against the peak internal energy so far: in a vibration the internal energy passes through
    // zero twice a period while the hourglass energy stored or spent does not
    peak_ie_ = std::max(peak_ie_, ie_);
    const bool energetic = peak_energy_ > energy_floor_J_;
    if (energetic && peak_ie_ > opt_.hourglass_check_floor * peak_energy_ && hge_total_ > opt_.hourglass_energy_limit * peak_ie_) {
      index_t worst = 0;
      for (index_t e = 0; e < ne_; ++e)
        if (hge_[e] > hge_[worst]) worst = e;
      throw instability_error(steps_, t_, "element " + std::to_string(worst) + " (largest share)",
                              "hourglass energy / peak internal energy", hge_total_ / peak_ie_,
                              awj::detail::to_text(opt_.hourglass_energy_limit));
    }
    // the hourglass kinetic energy (header comment): mean over the last window of steps since the
    // check started (earlier steps count as zero), against the same peak internal energy
    if (dt > 0 && energetic && peak_ie_ > opt_.hourglass_check_floor * peak_energy_) {
      hgk_sum_ += hgk_ - hgk_win_[hgk_pos_];
      hgk_win_[hgk_pos_] = hgk_;
      hgk_pos_ = (hgk_pos_ + 1) % hourglass_kinetic_window;
      const real mean = std::max<real>(0.0, hgk_sum_) / hourglass_kinetic_window;
      if (mean > opt_.hourglass_kinetic_limit * peak_ie_) {
        index_t worst = 0;
        for (index_t e = 0; e < ne_; ++e)
          if (alive_[e] && hgk_e_[e] > hgk_e_[worst]) worst = e;
        throw instability_error(steps_, t_, "element " + std::to_string(worst) + " (largest share)",
                                "hourglass kinetic energy / peak internal energy", mean / peak_ie_,
                                awj::detail::to_text(opt_.hourglass_kinetic_limit) + " (mean over the last " +
                                    std::to_string(hourglass_kinetic_window) + " steps)");
      }
    }
    contact_and_boundaries(dt);
    index_t badnode = nn_;
    real wf = 0;
#pragma omp parallel for reduction(min : badnode) reduction(+ : wf) if (nn_ > 4096)
    for (index_t i = 0; i < nn_; ++i) {
      vec3 f = ext_[i];
      fext_used_[i] = ext_[i];
      wf += ext_[i].dot(v_[i]);
      for (index_t k = node_ptr_[i]; k < node_ptr_[i + 1]; ++k) {
        const index_t r = node_ref_[k];
        if (alive_[r / 8]) f += fe_[r];
      }
      const vec3 a = mass_[i] > 0 ? vec3(f / mass_[i]) : vec3::Zero();
      if (!a.allFinite() && i < badnode) badnode = i;
      a_[i] = a;
    }
    // extra forces gathered serially (boundary and contact lists are short)
    for (const auto& [i, fx] : extra_) {
      a_[i] += fx / mass_[i];
      wf += fx.dot(v_[i]);
    }
    // second half of the trapezoidal work over the step just taken (forces of t^n+1, v^n+1/2)
    w_in_ += 0.5 * dt * wf;
    if (badnode < nn_)
      throw instability_error(steps_, t_, "node " + std::to_string(badnode), "acceleration", a_[badnode].norm(), "finite");
    if (!spheres_.empty()) dt_min = std::min(dt_limit_, contact_dt_limit_);
    dt_limit_ = dt_min;
    if (!(dt_limit_ > 0) || !std::isfinite(dt_limit_))
      throw instability_error(steps_, t_, "mesh", "transit limit", dt_limit_, "finite and > 0 (no live element left?)");
  }

  static real hbase(int a, int I) {
    const auto& s = corner_sign[I];
    switch (a) {
      case 0: return real(s[1] * s[2]);
      case 1: return real(s[0] * s[2]);
      case 2: return real(s[0] * s[1]);
      default: return real(s[0] * s[1] * s[2]);
    }
  }

  std::pair<real, real> erode_failed() {
    real ie_gone = 0, hg_gone = 0;
    for (index_t e = 0; e < ne_; ++e) {
      if (!failed_[e] || !alive_[e]) continue;
      alive_[e] = 0;
      failed_[e] = 0;
      ++eroded_.elements;
      eroded_.volume_m3 += V0_[e];
      eroded_.mass_kg += me_[e];
      eroded_.internal_energy_J += Eint_[e];
      eroded_hg_ += hge_[e];
      ie_gone += Eint_[e];
      hg_gone += hge_[e];
      for (index_t id : conn(e)) {
        eroded_.kinetic_energy_J += 0.5 * (me_[e] / 8.0) * v_[id].squaredNorm();
        --live_count_[id];
      }
      s_[e].setZero();
      p_[e] = q_[e] = 0;
      surface_dirty_ = true;
    }
    return {ie_gone, hg_gone};
  }

  /// The energy-balance check (header comment), at t^n with the energies of t^n.
  void check_energy_balance() {
    const real held = ke_ + ie_sync_ + hg_sync_ + eroded_.internal_energy_J + eroded_hg_ + nrb_work_ + wall_loss_;
    const real b = held - w_in_;
    if (!eb_started_) {
      eb_started_ = true;
      eb_b0_ = b;
    }
    eb_err_ = b - eb_b0_;
    eb_w_ = w_in_;
    // scale: the largest energy put in or held so far (the spheres' kinetic energy counts: it is
    // what contact can put in), never the round-off of a body still at rest
    real sphere_ke = 0;
    for (const auto& sp : spheres_) sphere_ke += 0.5 * sp.mass_kg * sp.velocity_m_s.squaredNorm();
    eb_scale_ = std::max({eb_scale_, eb_b0_ + w_in_, held + sphere_ke + coupling_scale_J_});
    if (!std::isfinite(b) || (eb_scale_ > energy_floor_J_ && eb_err_ > opt_.energy_balance_limit * eb_scale_)) {
      index_t fast = 0;
      for (index_t i = 1; i < nn_; ++i)
        if (v_[i].squaredNorm() > v_[fast].squaredNorm()) fast = i;
      throw instability_error(steps_, t_, "mesh (fastest node " + std::to_string(fast) + ")", "energy balance",
                              eb_scale_ > 0 ? eb_err_ / eb_scale_ : eb_err_,
                              awj::detail::to_text(opt_.energy_balance_limit) + " of the largest energy put in or held, " +
                                  awj::detail::to_text(eb_scale_) + " J");
    }
  }

  void rebuild_surface() {
    if (!surface_dirty_) return;
    surface_dirty_ = false;
    ++surface_generation_;
    struct key {
      std::array<index_t, 4> sorted;
      index_t element;
      int local;
    };
    std::vector<key> keys;
    keys.reserve(static_cast<std::size_t>(6 * ne_));
    for (index_t e = 0; e < ne_; ++e) {
      if (!alive_[e]) continue;
      for (int f = 0; f < 6; ++f) {
        key k{{}, e, f};
        for (int j = 0; j < 4; ++j) k.sorted[j] = conn(e)[hex_faces[f][j]];
        std::sort(k.sorted.begin(), k.sorted.end());
        keys.push_back(k);
      }
    }
    std::sort(keys.begin(), keys.end(), [](const key& a, const key& b) { return a.sorted < b.sorted; });
    surface_.clear();
    for (std::size_t i = 0; i < keys.size();) {
      std::size_t j = i + 1;
      while (j < keys.size() && keys[j].sorted == keys[i].sorted) ++j;
      if (j == i + 1) {
        face f{{}, keys[i].element};
        for (int k = 0; k < 4; ++k) f.n[k] = conn(keys[i].element)[hex_faces[keys[i].local][k]];
        surface_.push_back(f);
      }
      i = j;
    }
    // contact nodes with tributary areas (reference configuration) and penalty stiffness
    std::vector<real> area(static_cast<std::size_t>(nn_), 0.0);
    for (const auto& f : surface_) {
      const real A = 0.5 * (X0_[f.n[2]] - X0_[f.n[0]]).cross(X0_[f.n[3]] - X0_[f.n[1]]).norm();
      for (int k = 0; k < 4; ++k) area[f.n[k]] += 0.25 * A;
    }
    contact_nodes_.clear();
    const real K = eos_.reference_density_kg_m3() * std::pow(eos_.sound_speed_m_s(eos_.reference_density_kg_m3(), 0.0), 2);
    contact_dt_limit_ = std::numeric_limits<real>::infinity();
    for (index_t i = 0; i < nn_; ++i)
      if (area[i] > 0 && live_count_[i] > 0) {
        const real k = opt_.penalty_scale * K * std::sqrt(area[i]);
        contact_nodes_.push_back({i, k});
        contact_dt_limit_ = std::min(contact_dt_limit_, std::sqrt(mass_[i] / k));
      }
  }

  void contact_and_boundaries(real dt) {
    extra_.clear();
    (void)dt;
    if (spheres_.empty()) return;
    rebuild_surface();
    for (std::size_t si = 0; si < spheres_.size(); ++si) {
      auto& s = spheres_[si];
      s.force_N.setZero();
      const real R2 = s.radius_m * s.radius_m;
      real depth = 0;
      for (const auto& cn : contact_nodes_) {
        const vec3 d = x_[cn.node] - s.position_m;
        const real r2 = d.squaredNorm();
        if (r2 >= R2 || r2 <= 0) continue;
        const real r = std::sqrt(r2);
        const vec3 f = cn.k * (s.radius_m - r) * (d / r);
        extra_.push_back({cn.node, f});
        s.force_N -= f;
        depth = std::max(depth, -(x_[cn.node] - X0_[cn.node]).dot(opt_.surface_normal));
      }
      const bool touching = s.force_N.squaredNorm() > 0;
      index_t& rec = sphere_contact_[si];
      if (touching && rec < 0) {
        impact_record r;
        r.sphere = static_cast<index_t>(si);
        r.start_s = t_;
        r.impact_velocity_m_s = s.velocity_m_s;
        r.eroded_volume_m3 = -eroded_.volume_m3;  // completed at the end of the contact
        r.active = true;
        rec = static_cast<index_t>(impacts_.size());
        impacts_.push_back(r);
      }
      if (rec >= 0) {
        auto& r = impacts_[rec];
        if (touching) {
          r.max_force_N = std::max(r.max_force_N, s.force_N.norm());
          r.max_crater_depth_m = std::max(r.max_crater_depth_m, depth);
          r.end_s = t_;
        } else {
          r.rebound_velocity_m_s = s.velocity_m_s;
          r.eroded_volume_m3 += eroded_.volume_m3;
          r.active = false;
          rec = -1;
        }
      }
    }
  }

  struct contact_node {
    index_t node;
    real k;
  };

  Model model_;
  Eos eos_;
  Hourglass hg_;
  Damage dmg_;
  solver_options opt_;
  hex_mesh mesh_;
  index_t nn_ = 0, ne_ = 0;
  std::vector<vec3> x_, X0_, v_, a_, ext_, pv_, fext_used_;
  std::vector<real> mass_;
  std::vector<unsigned char> mask_, pmask_;
  std::vector<int> live_count_;
  std::vector<real> V0_, V_, me_, rho_, e_, Eint_, p_, q_, dmg_v_, hge_, dte_;
  std::vector<mat3> s_;
  std::vector<unsigned char> alive_, failed_;
  std::vector<state_type> st_;
  std::vector<vec3> fe_;
  std::vector<real> hist_;
  std::vector<index_t> node_ptr_, node_ref_;
  std::vector<wall> walls_;
  std::vector<nrb_node> nrb_nodes_;
  std::vector<vec3> nrb_vold_;
  std::vector<std::pair<index_t, vec3>> extra_;
  std::vector<face> surface_;
  std::vector<contact_node> contact_nodes_;
  std::vector<rigid_sphere> spheres_;
  std::vector<index_t> sphere_contact_;
  // coupling forces added since the last step, the nodes they act on and their marks
  std::vector<vec3> fc_;
  std::vector<unsigned char> fc_mark_;
  std::vector<index_t> fc_nodes_;
  // the coupling forces of the last step (velocity_at_time_m_s's predictor)
  std::vector<vec3> fc_last_;
  std::vector<unsigned char> fc_last_mark_;
  std::vector<index_t> fc_last_nodes_;
  std::uint64_t surface_generation_ = 0;
  std::vector<impact_record> impacts_;
  erosion_totals eroded_;
  bool surface_dirty_ = true, initialised_ = false;
  real G_ = 0, c_p0_ = 0, c_s0_ = 0, energy_floor_J_ = 0, coupling_scale_J_ = 0;
  real t_ = 0, dt_prev_ = 0, dt_limit_ = 0, contact_dt_limit_ = std::numeric_limits<real>::infinity();
  index_t steps_ = 0, dt_element_ = 0;
  real ke_ = 0, ie_ = 0, hge_total_ = 0, ie_sync_ = 0, hg_sync_ = 0, nrb_work_ = 0, peak_energy_ = 0, peak_ie_ = 0;
  // energy balance: work put in, eroded hourglass energy, wall losses, B(0), created energy, scale
  real w_in_ = 0, eroded_hg_ = 0, wall_loss_ = 0, eb_b0_ = 0, eb_err_ = 0, eb_scale_ = 0, eb_w_ = 0;
  bool eb_started_ = false;
  real hgk_ = 0;
  // hourglass kinetic energy of the last hourglass_kinetic_window steps (ring), their sum, the
  // next slot; per element for the message
  std::array<real, hourglass_kinetic_window> hgk_win_{};
  real hgk_sum_ = 0;
  int hgk_pos_ = 0;
  std::vector<real> hgk_e_;

  // ---- checkpoint (docs/reliability.md) ----------------------------------------------------
  // The state: nodal kinematics, prescribed velocities and constraints, element stresses,
  // energies, material state (plastic strain, temperature, ...), damage, erosion flags and
  // totals, hourglass histories, the exterior surface and its contact nodes, rigid spheres and
  // their impacts, energies, time and step bookkeeping. The mesh, models and options are the
  // scene's: node, element, wall and non-reflecting-node counts are checked.
 public:
  void save(io::checkpoint_writer& w, const std::string& p) const {
    static_assert(io::bitwise_v<state_type>, "awj: the material state must be stored byte for byte");
    w.text(p + ".kind", "awj::fem::Solver");
    w.value<index_t>(p + ".nodes", nn_);
    w.value<index_t>(p + ".elements", ne_);
    w.value<std::uint64_t>(p + ".walls", walls_.size());
    w.value<std::uint64_t>(p + ".nrb_nodes", nrb_nodes_.size());
#define AWJ_FEM_CKPT(F) w.vector(p + "." #F, F)
    AWJ_FEM_CKPT(x_); AWJ_FEM_CKPT(v_); AWJ_FEM_CKPT(a_); AWJ_FEM_CKPT(ext_); AWJ_FEM_CKPT(pv_); AWJ_FEM_CKPT(mass_);
    AWJ_FEM_CKPT(mask_); AWJ_FEM_CKPT(pmask_); AWJ_FEM_CKPT(live_count_); AWJ_FEM_CKPT(V_); AWJ_FEM_CKPT(me_);
    AWJ_FEM_CKPT(rho_); AWJ_FEM_CKPT(e_); AWJ_FEM_CKPT(Eint_); AWJ_FEM_CKPT(p_); AWJ_FEM_CKPT(q_); AWJ_FEM_CKPT(dmg_v_);
    AWJ_FEM_CKPT(hge_); AWJ_FEM_CKPT(s_); AWJ_FEM_CKPT(alive_); AWJ_FEM_CKPT(failed_); AWJ_FEM_CKPT(st_); AWJ_FEM_CKPT(fe_);
    AWJ_FEM_CKPT(hist_); AWJ_FEM_CKPT(walls_); AWJ_FEM_CKPT(nrb_vold_); AWJ_FEM_CKPT(extra_); AWJ_FEM_CKPT(surface_);
    AWJ_FEM_CKPT(contact_nodes_); AWJ_FEM_CKPT(spheres_); AWJ_FEM_CKPT(sphere_contact_); AWJ_FEM_CKPT(impacts_);
#undef AWJ_FEM_CKPT
    w.value<erosion_totals>(p + ".eroded", eroded_);
    w.value<std::uint8_t>(p + ".flags", static_cast<std::uint8_t>((surface_dirty_ ? 1 : 0) | (initialised_ ? 2 : 0)));
    const std::array<real, 12> sc{t_, dt_prev_, dt_limit_, contact_dt_limit_, ke_, ie_, hge_total_, ie_sync_, hg_sync_, nrb_work_, peak_energy_, peak_ie_};
    w.value<std::array<real, 12>>(p + ".scalars", sc);
    w.value<std::array<index_t, 2>>(p + ".counters", std::array<index_t, 2>{steps_, dt_element_});
    w.vector(p + ".fext_used_", fext_used_);
    w.value<std::array<real, 8>>(p + ".energy_balance",
                                 std::array<real, 8>{w_in_, eroded_hg_, wall_loss_, eb_b0_, eb_err_, eb_scale_, eb_started_ ? 1.0 : 0.0, eb_w_});
    std::vector<real> hk(hgk_win_.begin(), hgk_win_.end());
    hk.push_back(hgk_sum_);
    hk.push_back(static_cast<real>(hgk_pos_));
    hk.push_back(hgk_);
    w.vector(p + ".hourglass_kinetic", hk);
    std::vector<std::pair<index_t, vec3>> fc;
    for (index_t i : fc_nodes_) fc.emplace_back(i, fc_[i]);
    w.vector(p + ".coupling_forces", fc);
    std::vector<std::pair<index_t, vec3>> fl;
    for (index_t i : fc_last_nodes_) fl.emplace_back(i, fc_last_[i]);
    w.vector(p + ".coupling_forces_last", fl);
  }
  /// Restores a state written by save() into a solver built on the same mesh with the same set-up;
  /// every array is read and its length checked before any member changes.
  void load(const io::checkpoint_reader& r, const std::string& p) {
    if (r.text(p + ".kind") != "awj::fem::Solver") throw io_error(r.origin(), "section '" + p + "' is not an FEM solver");
    r.expect<index_t>(p + ".nodes", nn_, "the number of FEM nodes");
    r.expect<index_t>(p + ".elements", ne_, "the number of FEM elements");
    r.expect<std::uint64_t>(p + ".walls", walls_.size(), "the number of FEM rigid walls");
    r.expect<std::uint64_t>(p + ".nrb_nodes", nrb_nodes_.size(), "the FEM non-reflecting boundary");
    const auto N = static_cast<std::size_t>(nn_), E = static_cast<std::size_t>(ne_);
    auto get = [&](const char* name, auto& into, std::size_t n) {
      into = r.template vector<typename std::remove_reference_t<decltype(into)>::value_type>(p + "." + name);
      if (n != static_cast<std::size_t>(-1) && into.size() != n)
        throw io_error(r.origin(), std::string("FEM checkpoint: array ") + name + " has the wrong length");
    };
    const std::size_t any = static_cast<std::size_t>(-1);
    decltype(x_) x; get("x_", x, N);
    decltype(v_) v; get("v_", v, N);
    decltype(a_) a; get("a_", a, N);
    decltype(ext_) ext; get("ext_", ext, N);
    decltype(pv_) pv; get("pv_", pv, N);
    decltype(mass_) mass; get("mass_", mass, N);
    decltype(mask_) mask; get("mask_", mask, N);
    decltype(pmask_) pmask; get("pmask_", pmask, N);
    decltype(live_count_) live; get("live_count_", live, N);
    decltype(V_) V; get("V_", V, E);
    decltype(me_) me; get("me_", me, E);
    decltype(rho_) rho; get("rho_", rho, E);
    decltype(e_) e; get("e_", e, E);
    decltype(Eint_) Ei; get("Eint_", Ei, E);
    decltype(p_) pr; get("p_", pr, E);
    decltype(q_) q; get("q_", q, E);
    decltype(dmg_v_) dm; get("dmg_v_", dm, E);
    decltype(hge_) hg; get("hge_", hg, E);
    decltype(s_) s; get("s_", s, E);
    decltype(alive_) alive; get("alive_", alive, E);
    decltype(failed_) failed; get("failed_", failed, E);
    decltype(st_) st; get("st_", st, E);
    decltype(fe_) fe; get("fe_", fe, 8 * E);
    decltype(hist_) hist; get("hist_", hist, hist_.size());
    decltype(walls_) walls; get("walls_", walls, walls_.size());
    decltype(nrb_vold_) nrbv; get("nrb_vold_", nrbv, nrb_vold_.size());
    decltype(extra_) extra; get("extra_", extra, any);
    decltype(surface_) surf; get("surface_", surf, any);
    decltype(contact_nodes_) cn; get("contact_nodes_", cn, any);
    decltype(spheres_) sph; get("spheres_", sph, any);
    decltype(sphere_contact_) sc; get("sphere_contact_", sc, sph.size());
    decltype(impacts_) imp; get("impacts_", imp, any);
    for (const auto& [i, f] : extra)
      if (i < 0 || i >= nn_) throw io_error(r.origin(), "FEM checkpoint: contact force on a node out of range");
    for (const auto& f : surf)
      for (index_t i : f.n)
        if (i < 0 || i >= nn_ || f.element < 0 || f.element >= ne_) throw io_error(r.origin(), "FEM checkpoint: surface face out of range");
    for (const auto& c : cn)
      if (c.node < 0 || c.node >= nn_) throw io_error(r.origin(), "FEM checkpoint: contact node out of range");
    const auto er = r.template value<erosion_totals>(p + ".eroded");
    const auto flags = r.template value<std::uint8_t>(p + ".flags");
    const auto scal = r.template value<std::array<real, 12>>(p + ".scalars");
    const auto cnt = r.template value<std::array<index_t, 2>>(p + ".counters");
    decltype(fext_used_) fu; get("fext_used_", fu, N);
    const auto eb = r.template value<std::array<real, 8>>(p + ".energy_balance");
    // the hourglass kinetic energy window (absent from checkpoints written before the check:
    // then it restarts empty, as at the start of a run)
    std::vector<real> hk;
    if (r.has(p + ".hourglass_kinetic")) {
      hk = r.template vector<real>(p + ".hourglass_kinetic");
      if (hk.size() != hgk_win_.size() + 3 || !(hk[hgk_win_.size() + 1] >= 0 && hk[hgk_win_.size() + 1] < hourglass_kinetic_window))
        throw io_error(r.origin(), "FEM checkpoint: hourglass kinetic energy window has the wrong length or position");
    }
    if (!std::isfinite(scal[0]) || cnt[0] < 0) throw io_error(r.origin(), "FEM checkpoint: time or step out of range");
    std::vector<std::pair<index_t, vec3>> fc;
    if (r.has(p + ".coupling_forces")) fc = r.template vector<std::pair<index_t, vec3>>(p + ".coupling_forces");
    std::vector<std::pair<index_t, vec3>> fl;
    if (r.has(p + ".coupling_forces_last")) fl = r.template vector<std::pair<index_t, vec3>>(p + ".coupling_forces_last");
    for (const auto* list : {&fc, &fl})
      for (const auto& [i, f] : *list)
        if (i < 0 || i >= nn_ || !f.allFinite()) throw io_error(r.origin(), "FEM checkpoint: coupling force on a node out of range or not finite");
    x_ = std::move(x); v_ = std::move(v); a_ = std::move(a); ext_ = std::move(ext); pv_ = std::move(pv); mass_ = std::move(mass);
    mask_ = std::move(mask); pmask_ = std::move(pmask); live_count_ = std::move(live); V_ = std::move(V); me_ = std::move(me);
    rho_ = std::move(rho); e_ = std::move(e); Eint_ = std::move(Ei); p_ = std::move(pr); q_ = std::move(q); dmg_v_ = std::move(dm);
    hge_ = std::move(hg); s_ = std::move(s); alive_ = std::move(alive); failed_ = std::move(failed); st_ = std::move(st);
    fe_ = std::move(fe); hist_ = std::move(hist); walls_ = std::move(walls); nrb_vold_ = std::move(nrbv); extra_ = std::move(extra);
    surface_ = std::move(surf); contact_nodes_ = std::move(cn); spheres_ = std::move(sph); sphere_contact_ = std::move(sc);
    impacts_ = std::move(imp);
    eroded_ = er;
    surface_dirty_ = (flags & 1) != 0;
    initialised_ = (flags & 2) != 0;
    t_ = scal[0]; dt_prev_ = scal[1]; dt_limit_ = scal[2]; contact_dt_limit_ = scal[3]; ke_ = scal[4]; ie_ = scal[5];
    hge_total_ = scal[6]; ie_sync_ = scal[7]; hg_sync_ = scal[8]; nrb_work_ = scal[9]; peak_energy_ = scal[10]; peak_ie_ = scal[11];
    steps_ = cnt[0];
    dt_element_ = cnt[1];
    fext_used_ = std::move(fu);
    w_in_ = eb[0]; eroded_hg_ = eb[1]; wall_loss_ = eb[2]; eb_b0_ = eb[3]; eb_err_ = eb[4]; eb_scale_ = eb[5];
    eb_started_ = eb[6] != 0;
    eb_w_ = eb[7];
    for (index_t i : fc_nodes_) {
      fc_[i].setZero();
      fc_mark_[i] = 0;
    }
    fc_nodes_.clear();
    for (const auto& [i, f] : fc) add_coupling_force(i, f);
    for (index_t i : fc_last_nodes_) {
      fc_last_[i].setZero();
      fc_last_mark_[i] = 0;
    }
    fc_last_nodes_.clear();
    for (const auto& [i, f] : fl) {
      fc_last_[i] = f;
      fc_last_mark_[i] = 1;
      fc_last_nodes_.push_back(i);
    }
    ++surface_generation_;  // the restored surface is another one for any index built on the old
    hgk_win_.fill(0.0);
    hgk_sum_ = 0;
    hgk_pos_ = 0;
    if (!hk.empty()) {
      std::copy(hk.begin(), hk.begin() + hourglass_kinetic_window, hgk_win_.begin());
      hgk_sum_ = hk[hgk_win_.size()];
      hgk_pos_ = static_cast<int>(hk[hgk_win_.size() + 1]);
      hgk_ = hk[hgk_win_.size() + 2];
    }
  }
};

}  // namespace awj::fem
