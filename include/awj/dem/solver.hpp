// awj/dem/solver.hpp: the DEM solver for the garnet grains.
//
//   dem::Solver<dem::HertzMindlin> s(grain_law, wall_law);        // grain-grain, grain-wall laws
//   s.add_grain(x, v, radius, density);  s.add_wall(dem::PlaneWall(p, n));
//   for (...) { fill s.external_force(); s.step(dt); s.take_impacts(events); }
//
// This header holds the class (its public API, its state) and the step's outline; each method is
// in the file named for it, which documents its method:
//   options.hpp         solver_options, the grain fields (dem::grain_field), max_wall_contacts
//   integrator.hpp      the time-step bound and velocity Verlet for translation and rotation:
//                       step(), the half kicks, the drift
//   contact_loop.hpp    the grain-grain contact loop over the half lists (per-thread chunks, local
//                       grains and the gather of the others), the AVX-512 dispatch, the wall
//                       contacts and the second half kick fused in
//   wall_contacts.hpp   wall contacts, wall impacts (wall_impact) and sliding records (wall_slide),
//                       moving walls
//   lists.hpp           Verlet half lists with a skin, the reverse lists, the contact histories
//                       carried over by grain id
//   instability.hpp     the non-finite state and too-deep overlap errors (awj::instability_error)
//   checkpoint.hpp      save() and load()
// (and contact/*.hpp, walls.hpp, grid.hpp: the laws, wall shapes and search it is given).
// Grains in SoA (awj::SoA): position, velocity, angular velocity, force, torque, external force
// (filled by couplings), radius, mass, moment of inertia (2/5 m R^2), id, wall contacts.
// A step: first half kick and drift, walls moved, half lists rebuilt when a grain has moved more
// than half the skin, contact and wall forces with the second half kick and the finiteness check.
// Every grain sums its contacts in a fixed order: the results do not depend on the number of
// threads.
//
// Each part header includes this one, and this one includes every part at its end, so that
// whichever is included first the class and all of its members are defined. The members are
// defined inline, as a definition in the class would be.
#pragma once
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <span>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "../core/errors.hpp"
#include "../core/openmp.hpp"
#include "../core/soa.hpp"
#include "../core/types.hpp"
#include "../io/checkpoint.hpp"
#include "../neighbour/csr.hpp"
#include "contact/concepts.hpp"
#include "contact/hertz_mindlin.hpp"
#include "contact/vector_loop.hpp"
#include "contact/rolling.hpp"
#include "grid.hpp"
#include "options.hpp"
#include "wall_impact.hpp"
#include "walls.hpp"

namespace awj::dem {

template <class Law, class Rolling = NoRolling, class Search = PeriodicGrid>
class Solver {
  static_assert(ContactLaw<Law>,
                "awj: Law does not model awj::dem::ContactLaw (needs a copyable `history` type, "
                "force(contact_state, history&) -> contact_force, contact_time_s(R, m, v), rayleigh_time_s(R, rho))");
  static_assert(RollingResistance<Rolling>,
                "awj: Rolling does not model awj::dem::RollingResistance (needs a copyable `history` type "
                "and torque(contact_state, contact_force, history&) -> vec3)");

 public:
  struct contact_history {
    [[no_unique_address]] typename Law::history law{};
    [[no_unique_address]] typename Rolling::history rolling{};
  };
  struct wall_slot {
    contact_history history{};
    vec3 normal = vec3::Zero();
    int wall = -1;
    int region = -1;    ///< mesh region of the face touched at the last evaluation (-1: analytic wall)
    index_t face = -1;  ///< mesh face touched at the last evaluation (-1: analytic wall)
    // the open sliding record (wall_slide) of this contact on that face: its start and its sums
    // of |v_t| dt, F_n |v_t| dt and F_n dt over the evaluations since
    real slide_since_s = 0;
    real slide_m = 0, load_slide_N_m = 0, impulse_N_s = 0;
  };
  struct wall_slots {
    std::array<wall_slot, max_wall_contacts> slot{};
    int count = 0;
  };
  struct wall_contacts { using type = wall_slots; static constexpr const char* name = "wall_contacts"; };

  using position = awj::field::position<3>;
  using velocity = awj::field::velocity<3>;
  using force = awj::field::force<3>;
  using store_type = SoA<position, velocity, grain_field::angular_velocity, force, grain_field::torque, grain_field::external_force,
                         awj::field::radius, awj::field::mass, grain_field::inertia, awj::field::id, wall_contacts>;

  Solver(Law grain_law, Law wall_law, Rolling rolling = Rolling{}, solver_options options = {})
      : law_(grain_law), wall_law_(wall_law), rolling_(rolling), opt_(options) {
    if (!opt_.gravity_m_s2.allFinite()) throw invalid_argument("gravity_m_s2", "non-finite", "finite");
    require_positive("max_impact_speed_m_s", opt_.max_impact_speed_m_s);
    require_in_range("contact_time_fraction", opt_.contact_time_fraction, 1e-6, 1.0);
    require_in_range("rayleigh_fraction", opt_.rayleigh_fraction, 1e-6, 1.0);
    require_in_range("max_overlap_fraction", opt_.max_overlap_fraction, 1e-6, 1.0);
    require_non_negative("skin_m", opt_.skin_m);
    opt_.box.validate();
    img_ = minimum_image(opt_.box);
  }

  // ---- grains ----
  /// Adds a solid sphere; returns its id. omega: initial angular velocity (rad/s).
  id_t add_grain(const vec3& x_m, const vec3& v_m_s, real radius_m, real density_kg_m3, const vec3& omega_rad_s = vec3::Zero()) {
    if (!x_m.allFinite()) throw invalid_argument("grain position x_m", "non-finite", "finite coordinates");
    if (!v_m_s.allFinite()) throw invalid_argument("grain velocity v_m_s", "non-finite", "finite");
    if (!omega_rad_s.allFinite()) throw invalid_argument("grain angular velocity omega_rad_s", "non-finite", "finite");
    require_positive("grain radius_m", radius_m);
    require_positive("grain density_kg_m3", density_kg_m3);
    const std::size_t i = g_.push_back();
    const real m = 4.0 / 3.0 * 3.14159265358979323846 * radius_m * radius_m * radius_m * density_kg_m3;
    g_.template span<position>()[i] = wrap(x_m);
    g_.template span<velocity>()[i] = v_m_s;
    g_.template span<grain_field::angular_velocity>()[i] = omega_rad_s;
    g_.template span<force>()[i] = vec3::Zero();
    g_.template span<grain_field::torque>()[i] = vec3::Zero();
    g_.template span<grain_field::external_force>()[i] = vec3::Zero();
    g_.template span<awj::field::radius>()[i] = radius_m;
    g_.template span<awj::field::mass>()[i] = m;
    g_.template span<grain_field::inertia>()[i] = 0.4 * m * radius_m * radius_m;
    g_.template span<awj::field::id>()[i] = next_id_;
    store_changed();  // the new grain touches nothing (force 0 is its force); the lists must grow
    return next_id_++;
  }
  /// Removes every grain i with remove[i] true (outflow); keeps the order of the others.
  std::size_t remove_grains(std::span<const char> remove) {
    const std::size_t k = g_.compact(remove);
    if (k) store_changed();  // forces and wall contacts moved with their grains
    return k;
  }
  /// Reorders the grains (entry i becomes old entry new_to_old[i]); histories follow by id.
  void permute_grains(std::span<const index_t> new_to_old) {
    g_.permute(new_to_old);
    store_changed();
  }
  /// Call after moving grains or changing radii/masses by hand (not needed for external forces).
  void grains_changed() noexcept {
    store_changed();
    forces_valid_ = false;
  }

  /// Call after adding, removing or reordering grains through grains() with all their fields
  /// (forces, torques and wall contacts included: a grain handed over from another solver): the
  /// lists are rebuilt, the forces kept.
  void grains_exchanged() noexcept { store_changed(); }

  /// One grain-grain contact's history, by the ids of its grains (lo < hi).
  struct pair_history {
    id_t lo, hi;
    contact_history history;
  };
  /// Appends the history of every touching pair (at the last force evaluation) to out.
  void contact_histories(std::vector<pair_history>& out) const;
  /// The lists rebuilt now, then every pair's history taken from `records` (a pair of grains in
  /// the store and in its list: touching, with that history; every other pair: not touching).
  void set_contact_histories(std::span<const pair_history> records);

  store_type& grains() noexcept { return g_; }
  const store_type& grains() const noexcept { return g_; }
  std::size_t size() const noexcept { return g_.size(); }
  std::span<vec3> external_force() noexcept { return g_.template span<grain_field::external_force>(); }
  // Field views (valid until grains are added or removed). Positions/velocities may be written by
  // a coupling; call grains_changed() after moving grains by hand.
  std::span<vec3> positions() noexcept { return g_.template span<position>(); }
  std::span<vec3> velocities() noexcept { return g_.template span<velocity>(); }
  std::span<vec3> angular_velocities() noexcept { return g_.template span<grain_field::angular_velocity>(); }
  std::span<const vec3> forces() const noexcept { return g_.template span<force>(); }  ///< contact forces, N
  std::span<const vec3> torques() const noexcept { return g_.template span<grain_field::torque>(); }
  std::span<const real> radii() const noexcept { return g_.template span<awj::field::radius>(); }
  std::span<const real> masses() const noexcept { return g_.template span<awj::field::mass>(); }
  std::span<const id_t> ids() const noexcept { return g_.template span<awj::field::id>(); }

  // ---- walls ----
  /// Adds a wall (static, or moving as a rigid body with `motion`); returns its index.
  int add_wall(const PlaneWall& w, const wall_motion& motion = {}) { return add_numbered(planes_, w, motion); }
  int add_wall(const CylinderWall& w, const wall_motion& motion = {}) { return add_numbered(cylinders_, w, motion); }
  int add_wall(MeshWall w, const wall_motion& motion = {}) { return add_numbered(meshes_, std::move(w), motion); }
  /// Changes the motion of wall `wall` from now on (centre_m in the current world frame).
  void set_wall_motion(int wall, const wall_motion& motion) {
    motion.validate();
    if (!for_wall(wall, [&](auto& wl) { wl.motion = motion; }))
      throw invalid_argument("wall index", wall, "[0, " + std::to_string(wall_count_) + ")");
  }
  wall_motion motion_of_wall(int wall) const {
    wall_motion m;
    if (!const_cast<Solver*>(this)->for_wall(wall, [&](auto& wl) { m = wl.motion; }))
      throw invalid_argument("wall index", wall, "[0, " + std::to_string(wall_count_) + ")");
    return m;
  }
  /// Where wall `wall` is now: world = rotation * (the wall as added) + translation_m.
  wall_pose pose_of_wall(int wall) const {
    wall_pose p;
    if (!const_cast<Solver*>(this)->for_wall(wall, [&](auto& wl) { p = wl.pose; }))
      throw invalid_argument("wall index", wall, "[0, " + std::to_string(wall_count_) + ")");
    return p;
  }

  // ---- time ----
  real time_s() const noexcept { return time_; }
  std::int64_t steps() const noexcept { return step_; }
  const solver_options& options() const noexcept { return opt_; }
  const Law& law() const noexcept { return law_; }
  const Law& wall_law() const noexcept { return wall_law_; }

  /// The largest step step() accepts (infinite without grains; integrator.hpp).
  real stable_dt();
  /// The step bound one grain of radius_m, mass_kg and density_kg_m3 sets (the minimum of the
  /// contact-time bound with its twin and with a wall at max_impact_speed_m_s, and the Rayleigh
  /// bound): stable_dt() is its minimum over the grains present; a grain source bounds the step
  /// by the smallest grain it can add (coupling::GrainSource).
  real step_bound_for(real radius_m, real mass_kg, real density_kg_m3) const;
  /// Advances every grain by dt_s (velocity Verlet; integrator.hpp).
  void step(real dt_s);
  /// step(dt_s) in two halves, for a layer that overwrites some grains' states in between (the
  /// ghost copies of a domain decomposition, awj/mpi/dem.hpp): begin_step (first half kick,
  /// drift, walls moved), then the caller may write positions, velocities and angular velocities,
  /// then end_step (the lists checked against the positions as they are then, forces, second half
  /// kick). The two in a row are step(dt_s), to the bit.
  void begin_step(real dt_s);
  void end_step(real dt_s);

  /// Evaluates every contact force and torque at the current state; the histories advance by dt_s.
  /// Public for the contact-kernel benchmark; step() calls it.
  ///
  /// Half lists: each touching pair is evaluated once, by its owner (the grain of lower id); its
  /// force, the lever part n x F and the rolling torque go to both grains (evaluate_forces: into
  /// per-grain sums, or stored per contact for grains at a thread's chunk boundary). No grain is
  /// written by two threads, no atomics, and every sum has the same order with any thread count.
  void compute_forces(real dt_s) { evaluate_forces(dt_s, false, 0); }


  /// The solver's state into section p of a checkpoint (checkpoint.hpp).
  void save(io::checkpoint_writer& w, const std::string& p) const;
  /// Restores a state written by save() into a solver built with the same scene. Everything is
  /// read and checked before any member changes (on error the solver is untouched).
  void load(const io::checkpoint_reader& r, const std::string& p);

  /// Wall impacts since the last take_impacts() (or since the start).
  std::span<const wall_impact> impacts() const noexcept { return impacts_; }
  /// Appends the wall impacts since the last call to out and forgets them.
  void take_impacts(std::vector<wall_impact>& out) {
    out.insert(out.end(), impacts_.begin(), impacts_.end());
    impacts_.clear();
  }
  std::size_t total_impacts() const noexcept { return total_impacts_; }
  /// The deepest overlap (m) of a sphere of radius r_m at c_m with any wall, 0 if it touches
  /// none (e.g. to place a new grain clear of the walls).
  real wall_overlap_m(const vec3& c_m, real r_m) const;

  /// Closed sliding records (wall_slide) since the last take_slides() (or since the start).
  std::span<const wall_slide> slides() const noexcept { return slides_; }
  /// Appends the closed sliding records since the last call to out and forgets them.
  void take_slides(std::vector<wall_slide>& out) {
    out.insert(out.end(), slides_.begin(), slides_.end());
    slides_.clear();
  }
  /// Closes the sliding record of every wall contact still open, at the current time (grains in
  /// store order, contacts in slot order); the contacts go on with new records from now. After
  /// it, take_slides() holds all the sliding so far. The sums are split, not changed: a record
  /// cut here and its continuation add up to the uncut record (to round-off; wall_contacts.hpp).
  void cut_slides();
  std::size_t total_slides() const noexcept { return total_slides_; }

  /// Number of grain-grain contacts (touching pairs) at the last force evaluation.
  /// Whether the grain-grain contacts run the vector loop (the law and rolling model are written
  /// over lanes, solver_options::use_simd is set and the CPU has AVX-512) or the portable one.
  bool uses_vector_loop() const noexcept {
#if AWJ_SIMD_AVX512
    return simd_capable && opt_.use_simd && simd::cpu_has_avx512();
#else
    return false;
#endif
  }
  std::size_t contact_count() const noexcept {
    std::size_t c = 0;
    for (char t : touching_) c += t ? 1 : 0;
    return c;
  }
  /// Number of list rebuilds so far.
  std::int64_t rebuild_count() const noexcept { return rebuilds_; }
  /// Entries of the half lists (candidate pairs within R_i + R_j + skin, each once).
  std::size_t list_entries() const noexcept { return hnb_.size(); }

  /// Calls f(i, j, overlap_m, normal) for each touching pair, i < j (current positions; the
  /// normal points from j to i; lists.hpp); f(i, j, overlap_m, normal, history) when f takes the
  /// contact law's history (const Law::history&) as well: the contact's state at the last force
  /// evaluation (its stored elastic energy, its largest overlap).
  template <class F>
  void for_each_contact(F&& fn);

 private:
  /// compute_forces(); packed: the packed grain state was written by kick_drift_pack() of this
  /// step; kick_h > 0: with the second half kick by kick_h (contact_loop.hpp).
  void evaluate_forces(real dt_s, bool packed, real kick_h);

  void store_changed() noexcept {
    lists_dirty_ = true;
    dt_bound_valid_ = false;
  }

  template <class W>
  struct numbered {
    W wall;
    int index;
    wall_motion motion{};
    wall_pose pose{};
    bool posed = false;  ///< pose differs from the identity (queries go through the wall frame)
  };
  template <class List, class W>
  int add_numbered(List& list, W&& w, const wall_motion& motion) {
    motion.validate();
    list.push_back({std::forward<W>(w), wall_count_, motion, wall_pose{}, false});
    return wall_count_++;
  }
  template <class F>
  bool for_wall(int wall, F&& f) {
    for (auto& wl : planes_) if (wl.index == wall) { f(wl); return true; }
    for (auto& wl : cylinders_) if (wl.index == wall) { f(wl); return true; }
    for (auto& wl : meshes_) if (wl.index == wall) { f(wl); return true; }
    return false;
  }
  /// The touches of a sphere with a (possibly moved) wall, in the world frame.
  template <class WL, class Out>
  static int touches_of(const WL& wl, const vec3& c, real r, Out& out, int room) noexcept;
  /// Moves the moving walls over dt (rigid motion about their moving centres).
  void move_walls(real dt);

  vec3 wrap(vec3 p) const noexcept {
    for (int a = 0; a < 3; ++a)
      if (opt_.box.periodic[a]) {
        const real L = img_.length[a];
        if (p[a] < opt_.box.lo_m[a]) p[a] += L * std::ceil((opt_.box.lo_m[a] - p[a]) / L);
        if (p[a] >= opt_.box.hi_m[a]) p[a] -= L * std::floor((p[a] - opt_.box.lo_m[a]) / L);
      }
    return p;
  }

  /// A half kick of one grain over h (velocity from the contact and external forces and gravity,
  /// spin from the torque), written back: the arithmetic both half kicks of a step share.
  struct half_kick {
    std::span<vec3> v, w;
    std::span<const vec3> f, fe, tq;
    std::span<const real> m, I;
    vec3 g;
    AWJ_DEM_INLINE void operator()(index_t i, real h, vec3& vi, vec3& wi) const noexcept;
  };
  half_kick kicker() noexcept;

  /// First half kick, drift (periodic wrap, largest displacement since the list build against
  /// half the skin) and the packed grain state of the contact loop, in one pass over the grains
  /// (the arithmetic of a kick then a drift, per grain).
  void kick_drift_pack(real h, real dt);

  // the instability errors (instability.hpp)
  void throw_nonfinite(index_t bad);
  [[noreturn]] void throw_overlap(index_t i);
  real wall_overlap_fraction(index_t i) const;

  // wall contacts (wall_contacts.hpp)
  /// Wall contacts of grain i: forces into fi/ti, slots updated, new touches queued as impacts.
  int wall_forces(index_t i, const vec3& xi, const vec3& vi, const vec3& wi, real ri, real mi, real dt, wall_slots& slots,
                  vec3& fi, vec3& ti, bool& too_deep);
  static wall_slide slide_record(const wall_slot& o, id_t grain, real end_s) noexcept;
  void collect_slides();
  void collect_impacts();

  void ensure_lists() {
    if (!lists_dirty_) return;
    rebuild();
  }

  // the half lists (lists.hpp)
  void index_half_lists();
  void rebuild();

  /// The grain state the contact loop reads, contiguous per grain (96 bytes).
  struct packed_grain {
    vec3 x;
    real r;
    vec3 v;
    real m;
    vec3 w;
    real pad;
  };
  /// Per contact: the force on the owner and n x F, one 64-byte line (the gather of the other
  /// sides reads one line per contact).
  struct alignas(64) contact_out {
    vec3 force_N = vec3::Zero();
    vec3 lever = vec3::Zero();
    real pad[2] = {0, 0};
  };
  /// Doubles of a contact's history (the law's, then the rolling model's).
  static constexpr int history_doubles =
      detail::history_doubles<typename Law::history> + detail::history_doubles<typename Rolling::history>;
  /// The vector contact loop runs the law and the rolling model over lanes (both written over a
  /// lane type: VectorContactLaw, VectorRolling) on the solver's records.
  static constexpr bool simd_capable = [] {
    if constexpr (VectorContactLaw<Law> && VectorRolling<Rolling>)
      return (history_doubles == 0 || sizeof(contact_history) == history_doubles * sizeof(real)) &&
             sizeof(packed_grain) == 12 * sizeof(real) && sizeof(vec3) == 3 * sizeof(real) && sizeof(contact_out) == 8 * sizeof(real);
    else
      return false;
  }();

  Law law_, wall_law_;
  Rolling rolling_;
  solver_options opt_;
  minimum_image img_;
  store_type g_;
  static_assert(GrainSearch<Search>,
                "awj: Search does not model awj::dem::GrainSearch (needs build(x, cell_size_m, periodic_box), neighbour_lists(radius_m, CSR&))");
  Search search_;
  neighbour::CSR lists_;                       // full lists from the search (scratch)
  std::vector<index_t> hoff_, hnb_;            // half lists (owner = lower id)
  std::vector<index_t> roff_, rown_, rfill_;   // reverse lists: offsets, owner per entry
  std::vector<std::int32_t> rk_;               // reverse lists: contact index per entry
  // 32-bit copies read by the contact loop and the gather every step (hnb_ stays 64-bit: the
  // checkpoint format and the rebuild's history transfer)
  std::vector<std::int32_t> nb32_;             // the half lists' neighbours
  std::vector<std::int32_t> hown_;             // owner of each half-list contact (the vector loop)
  std::vector<index_t> rlo_, rhi_;             // per grain: lowest and highest owner in its reverse list
  std::vector<char> done_;                     // per grain: its other sides gathered in the fused pass
  std::vector<packed_grain> packed_;
  std::vector<contact_out> cout_;
  std::vector<vec3> croll_;  // per contact: rolling torque on the owner
  std::vector<contact_out> acc_;  // per grain: the sums of its contacts' force and n x F so far
  std::vector<vec3> accm_;        // per grain: the sum of its contacts' rolling torques so far
  std::vector<char> local_;       // per grain: all its contacts are done by its own thread
  int local_team_ = 0;            // the team size local_ was set for (0: to be set)
  bool acc_clean_ = true;         // every accumulator is zero
  std::vector<index_t> id_index_;
  std::vector<contact_history> hist_, old_hist_;
  std::vector<char> touching_, old_touch_;
  std::vector<index_t> old_offsets_, old_nbr_;
  std::vector<id_t> ids_at_build_, old_ids_;
  std::vector<std::pair<id_t, index_t>> id_sorted_;
  std::vector<vec3> x_ref_;
  std::vector<numbered<PlaneWall>> planes_;
  std::vector<numbered<CylinderWall>> cylinders_;
  std::vector<numbered<MeshWall>> meshes_;
  int wall_count_ = 0;
  std::vector<unsigned char> pending_count_;
  std::vector<wall_impact> pending_;
  std::vector<wall_impact> impacts_;
  std::size_t total_impacts_ = 0;
  std::vector<unsigned char> pending_slide_count_;
  std::vector<wall_slide> pending_slides_;
  std::vector<wall_slide> slides_;
  std::size_t total_slides_ = 0;
  id_t next_id_ = 0;
  real time_ = 0, current_time_ = 0, skin_ = 0, dt_bound_ = 0;
  std::int64_t step_ = 0, rebuilds_ = 0;
  bool lists_dirty_ = true, forces_valid_ = false, dt_bound_valid_ = false;
};

}  // namespace awj::dem

#include "checkpoint.hpp"
#include "contact_loop.hpp"
#include "instability.hpp"
#include "integrator.hpp"
#include "lists.hpp"
#include "wall_contacts.hpp"
