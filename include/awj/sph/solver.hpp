// awj/sph/solver.hpp: the weakly-compressible SPH water solver.
//
//   using namespace awj::sph;
//   solver_options<3> s; s.dx_m = 2e-5; s.h_m = 1.3 * s.dx_m;
//   Solver<3, WendlandC2<3>, eos::Tait, MolteniColagrossi2009> sim({}, eos::Tait(1000, 1480), MolteniColagrossi2009(0.1), s);
//   sim.add_inlet(...); sim.set_outflow(...);
//   while (sim.time_s() < t_end) sim.step();        // dt = stable_dt() each step
//
// This header holds the class (its public API, its state) and the step's outline; each method is
// in the file named for it, which documents its equations and sources:
//   options.hpp           solver_options<Dim>, the integrator and density choices, the particle fields
//   integrators.hpp       the time step and the two integrators, symplectic (kick-drift-kick) and
//                         predictor-corrector (Monaghan 1989), one force evaluation per step each
//   pair_loops.hpp        the density, pressure and force passes: continuity + delta-SPH,
//                         momentum with Monaghan's artificial viscosity and Morris's laminar term,
//                         XSPH, summation density
//   pair_lists.hpp        the neighbour lists of the pair loops: owned half lists, slab colours,
//                         the Verlet skin
//   wall/adami2012.hpp    the wall particles' states, Adami, Hu & Adams (2012)
//   sources.hpp           inlet, outflow, periodic images
//   diagnostics.hpp       the instability detector and the per-phase timers
//   checkpoint.hpp        save() and load()
// (and kernels.hpp, diffusion.hpp, boundary.hpp, awj/eos/: the policies and shapes it is given).
// A step: integrate, inflow/outflow, neighbour lists, density, pressures and wall states, forces,
// integrate, detector. Every loop is a gather or a fixed-order reduction: the results do not
// depend on the number of threads.
//
// Each part header includes this one, and this one includes every part at its end, so that
// whichever is included first the class and all of its members are defined.
#pragma once
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <ctime>
#include <cstdio>
#include <limits>
#include <span>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "../core/errors.hpp"
#include "../core/simd.hpp"
#include "../core/soa.hpp"
#include "../core/types.hpp"
#include "../io/checkpoint.hpp"
#include "../neighbour/brute_force.hpp"
#include "../neighbour/cell_list.hpp"
#include "../neighbour/csr.hpp"
#include "../neighbour/search.hpp"
#include "boundary.hpp"
#include "diffusion.hpp"
#include "../eos.hpp"
#include "kernels.hpp"
#include "options.hpp"

// The pair loops vectorise (GCC 12, AVX-512: gathers, one scatter per pair) only when sqrt need not
// set errno, i.e. under -fno-math-errno (part of -ffast-math; clang's default): with errno GCC
// splits each sqrt into a branch and a libm call, and the loop stays scalar. A function attribute
// optimize("no-math-errno") does not reach the inlined loop bodies (checked with -fopt-info-vec),
// so the flag is a compile option: the project's own targets set it (CMakeLists.txt,
// awj_project_options) and docs/performance.md asks downstream builds to set it too.
// AWJ_SPH_NO_SIMD (or AWJ_NO_SIMD, core/simd.hpp) keeps the SPH pair loops on the portable path.
#if AWJ_SIMD_AVX512 && !defined(AWJ_SPH_NO_SIMD)
#define AWJ_SPH_AVX512 1
#define AWJ_SPH_AVX512_TARGET AWJ_AVX512_TARGET
#else
#define AWJ_SPH_AVX512 0
#endif
#define AWJ_SPH_INLINE AWJ_ALWAYS_INLINE

namespace awj::sph {

struct SymplecticStepper;
struct PredictorCorrectorStepper;

template <int Dim, class K, class E, class D = MolteniColagrossi2009, class Search = neighbour::CellList<Dim>>
class Solver {
  static_assert(Kernel<K>, "awj: K does not model awj::sph::Kernel (needs static dim, support(h), W(r,h), dW(r,h))");
  static_assert(K::dim == Dim, "awj: the kernel's dim differs from the solver's Dim");
  static_assert(eos::EquationOfState<E>,
                "awj: E does not model awj::eos::EquationOfState (needs pressure_Pa(rho), pressure_Pa(rho, e), sound_speed_m_s(rho), "
                "sound_speed_m_s(rho, e), density_kg_m3(p), reference_density_kg_m3(), reference_sound_speed_m_s())");
  static_assert(neighbour::Search<Search, Dim, std::int32_t>,
                "awj: Search does not model awj::neighbour::Search<S, Dim, std::int32_t> (needs default construction, build(x, cell) "
                "or build(x), size(), neighbour_lists(radius, CSR32&), for_each_neighbour_of_point(q, radius, f))");
  static_assert(DensityDiffusion<D, Dim>, "awj: D does not model awj::sph::DensityDiffusion (needs enabled, delta(), psi(rho_i, rho_j, x_ji))");

 public:
  using point = vec<Dim>;
  using Store = ParticleStore<Dim>;
  /// Loops over fewer particles run serially (the results do not depend on it: every loop is a
  /// gather or an exact reduction). A step runs ~15 parallel loops, and on a loaded machine each
  /// fork/join waits for a descheduled thread: on 2 cores busy with other builds the 3D dam break
  /// (5 300 particles) took 180 ms/step on 2 threads against 22 ms/step on 1. Below 16 384 particles a
  /// step costs a few ms serially, so little is lost on an idle machine either.
  static constexpr index_t parallel_threshold = 16384;

  Solver(K kernel, E eos, D diffusion, solver_options<Dim> s) : K_(kernel), eos_(eos), diff_(diffusion), s_(s) {
    require_positive("solver_options.dx_m", s_.dx_m);
    require_positive("solver_options.h_m", s_.h_m);
    if (s_.h_m < 0.5 * s_.dx_m || s_.h_m > 3 * s_.dx_m)
      throw invalid_argument("solver_options.h_m", s_.h_m, "[0.5, 3] * dx_m = [" + awj::detail::to_text(0.5 * s_.dx_m) + ", " + awj::detail::to_text(3 * s_.dx_m) + "]");
    if (!s_.gravity_m_s2.allFinite()) throw invalid_argument("solver_options.gravity_m_s2", "non-finite", "finite");
    require_non_negative("solver_options.alpha", s_.alpha);
    require_non_negative("solver_options.kinematic_viscosity_m2_s", s_.kinematic_viscosity_m2_s);
    require_positive("solver_options.viscous_eta2_factor", s_.viscous_eta2_factor);
    require_in_range("solver_options.xsph_epsilon", s_.xsph_epsilon, 0.0, 1.0);
    require_in_range("solver_options.cfl", s_.cfl, 1e-3, 1.0);
    require_in_range("solver_options.force_factor", s_.force_factor, 1e-3, 1.0);
    require_in_range("solver_options.viscous_factor", s_.viscous_factor, 1e-3, 1.0);
    require_in_range("solver_options.density_ratio_min", s_.density_ratio_min, 0.0, 1.0);
    require_in_range("solver_options.density_ratio_max", s_.density_ratio_max, 1.0, 100.0);
    if (s_.wall_layers < 0 || s_.wall_layers > 10) throw invalid_argument("solver_options.wall_layers", s_.wall_layers, "[0, 10]");
    if (s_.reorder_every < 0) throw invalid_argument("solver_options.reorder_every", s_.reorder_every, ">= 0");
    require_in_range("solver_options.neighbour_skin", s_.neighbour_skin, 0.0, 1.0);
    if (s_.mesh_check_every < 1) throw invalid_argument("solver_options.mesh_check_every", s_.mesh_check_every, ">= 1");
    if (s_.periodic_axis < -1 || s_.periodic_axis >= Dim) throw invalid_argument("solver_options.periodic_axis", s_.periodic_axis, "-1 or [0, Dim)");
    if (s_.periodic_axis >= 0 && !(s_.periodic_hi_m - s_.periodic_lo_m > 2 * K_.support(s_.h_m)))
      throw invalid_argument("solver_options.periodic_hi_m - periodic_lo_m", s_.periodic_hi_m - s_.periodic_lo_m, "> 2 * support radius");
    if (s_.wall_layers == 0) s_.wall_layers = static_cast<int>(std::ceil(K_.support(s_.h_m) / s_.dx_m - 1e-9));
    rho0_ = eos_.reference_density_kg_m3();
    c0_ = eos_.reference_sound_speed_m_s();
    // cavitation: with a pressure floor the density is not allowed below the floor's density
    // (a stretched, cavitated particle keeps rho_cav instead of tearing the continuity density
    // down without a restoring pressure); without a floor this is -infinity
    const real rc = eos_.density_kg_m3(-std::numeric_limits<real>::max());
    rho_cav_ = std::isfinite(rc) && rc > 0 ? rc : -std::numeric_limits<real>::infinity();
  }

  // ---------------- scene set-up ----------------

  /// One fluid particle; mass = rho dx^Dim unless given. Returns its index.
  std::size_t add_fluid_particle(const point& x, const point& v, real rho_kg_m3 = 0, real mass_kg = 0) {
    if (!x.allFinite() || !v.allFinite()) throw invalid_argument("fluid particle position/velocity", "non-finite", "finite");
    const real rho = rho_kg_m3 > 0 ? rho_kg_m3 : rho0_;
    const real m = mass_kg > 0 ? mass_kg : rho0_ * cell_volume();
    const std::size_t i = push(x, v, m, rho, kind::fluid);
    initial_mass_ += m;
    return i;
  }

  /// Fills [lo, hi] with fluid on the lattice lo + (k + 1/2) dx, at rest. hydrostatic: the density
  /// follows p = rho0 |g| (H - z) from the top face hi (along -gravity) through the EOS, and the
  /// mass is rho0 dx^Dim (so that the column weighs what it should).
  std::size_t add_fluid_box(const point& lo, const point& hi, bool hydrostatic = false) {
    std::array<long, Dim> n{};
    for (int a = 0; a < Dim; ++a) {
      if (!(hi[a] > lo[a])) throw invalid_argument("fluid box hi - lo along axis " + std::to_string(a), hi[a] - lo[a], "> 0");
      n[static_cast<std::size_t>(a)] = static_cast<long>(std::lround((hi[a] - lo[a]) / s_.dx_m));
    }
    const real g = s_.gravity_m_s2.norm();
    const point gdir = g > 0 ? point(s_.gravity_m_s2 / g) : point(point::Zero());
    // top of the column: the box corner furthest against gravity
    real top = 0;
    for (int a = 0; a < Dim; ++a) top += -gdir[a] * (gdir[a] < 0 ? hi[a] : lo[a]);
    std::size_t count = 0;
    std::array<long, Dim> i{};
    while (true) {
      point x;
      for (int a = 0; a < Dim; ++a) x[a] = lo[a] + (static_cast<real>(i[static_cast<std::size_t>(a)]) + 0.5) * s_.dx_m;
      real rho = rho0_;
      if (hydrostatic && g > 0) rho = eos_.density_kg_m3(rho0_ * g * (top - (-gdir).dot(x)));
      add_fluid_particle(x, point::Zero(), rho, rho0_ * cell_volume());
      ++count;
      int a = 0;
      for (; a < Dim; ++a) {
        if (++i[static_cast<std::size_t>(a)] < n[static_cast<std::size_t>(a)]) break;
        i[static_cast<std::size_t>(a)] = 0;
      }
      if (a == Dim) break;
    }
    return count;
  }

  /// Boundary particles at the given points (mass rho0 dx^Dim). No inside-wall detection for them.
  void add_wall_particles(std::span<const point> pts) {
    for (const auto& p : pts) {
      if (!p.allFinite()) throw invalid_argument("wall particle position", "non-finite", "finite");
      push(p, point::Zero(), rho0_ * cell_volume(), rho0_, kind::wall);
      ++n_walls_;
    }
  }
  /// Walls on the closed faces of an axis-aligned box holding the fluid; also registered for the
  /// inside-wall detector.
  void add_container(ContainerBox<Dim> box) {
    box.thickness_m = s_.wall_layers * s_.dx_m;
    const auto pts = box_wall_points(box, s_.dx_m, s_.wall_layers);
    add_wall_particles(pts);
    boxes_.push_back(box);
  }
  /// Walls behind the faces of a triangle mesh (normals into the wall), registered for the
  /// inside-wall detector.
  /// (A member template, so that an explicit instantiation of a 2D solver leaves it out with
  /// every compiler: clang 14 instantiates a constrained member whose constraint fails.)
  template <int MeshDim = Dim>
    requires(MeshDim == 3 && MeshDim == Dim)
  void add_mesh_wall(const geometry::TriangleMesh& mesh) {
    const auto pts = mesh_wall_points(mesh, s_.dx_m, s_.wall_layers);
    add_wall_particles(pts);
    MeshWall w{mesh, {}, s_.wall_layers * s_.dx_m};
    for (index_t f = 0; f < mesh.num_faces(); ++f) w.unit_normals.push_back(mesh.normal(f));
    meshes_.push_back(std::move(w));
  }

  /// One circular inlet (at most one per solver): its buffer is filled at once (sources.hpp).
  void add_inlet(const CircularInlet<Dim>& in);
  /// Fluid particles leaving the box are removed and counted (sources.hpp).
  void set_outflow(const OutflowBox<Dim>& box);

  // ---------------- time stepping ----------------

  /// The largest stable step for the current state (CFL with c + |v|, force and viscous limits).
  real stable_dt() const;
  /// One step of the stable size.
  real step() {
    tick_start();
    const real dt = stable_dt();
    tick(phase::time_step);
    no_sync none;
    advance(dt, none);
    return dt;
  }
  /// One step of a user-chosen size; a step above stable_dt() is refused.
  void step(real dt_s) { step(dt_s, no_sync{}); }
  /// The same, calling sync(p) at each sync_point p of the step (options.hpp): a domain
  /// decomposition's refresh of its ghost copies (awj/mpi/sph.hpp). Called three times a step,
  /// never inside a pair loop.
  template <class Sync>
  void step(real dt_s, Sync&& sync) {
    tick_start();
    const real lim = stable_dt();
    tick(phase::time_step);
    if (!(dt_s > 0) || !(dt_s <= lim * (1 + 1e-12)))
      throw invalid_argument("time step dt_s", dt_s, "(0, stable_dt() = " + awj::detail::to_text(lim) + "] s (CFL, force and viscous limits)");
    advance(dt_s, sync);
  }

  // ---------------- state ----------------
  real time_s() const noexcept { return t_; }
  std::int64_t steps() const noexcept { return step_; }
  std::size_t size() const noexcept { return P_.size(); }
  std::size_t fluid_count() const { return count_kind(kind::fluid); }
  Store& particles() noexcept { return P_; }
  const Store& particles() const noexcept { return P_; }
  std::span<const point> positions() const noexcept { return P_.template span<awj::field::position<Dim>>(); }
  std::span<const point> velocities() const noexcept { return P_.template span<awj::field::velocity<Dim>>(); }
  std::span<const real> densities() const noexcept { return P_.template span<awj::field::density>(); }
  std::span<const real> pressures() const noexcept { return P_.template span<awj::field::pressure>(); }
  std::span<const real> masses() const noexcept { return P_.template span<awj::field::mass>(); }
  std::span<const id_t> ids() const noexcept { return P_.template span<awj::field::id>(); }
  std::span<const std::uint8_t> kinds() const noexcept { return P_.template span<field::kind>(); }
  /// Per-particle external acceleration [m/s^2], filled by a coupling before each step (kept
  /// until overwritten); applied as two half kicks in the step, i.e. an impulse m a dt.
  std::span<point> external_acceleration() noexcept { return P_.template span<field::external_acceleration<Dim>>(); }
  const K& kernel() const noexcept { return K_; }
  const E& eos() const noexcept { return eos_; }
  real smoothing_length_m() const noexcept { return s_.h_m; }
  real support_radius_m() const noexcept { return K_.support(s_.h_m); }
  const solver_options<Dim>& options() const noexcept { return s_; }
  /// The neighbour search, indexed on the current positions (rebuilt by update_search() if the
  /// positions were changed since the last step). Use for_each_neighbour_of_point to interpolate.
  const Search& search() const noexcept { return search_; }
  void update_search() { build_search(); }
  /// Shepard-normalised fluid velocity at a point (zero vector where no fluid is within reach).
  point interpolate_velocity(const point& q) const {
    const auto x = P_.template span<awj::field::velocity<Dim>>();
    const auto m = masses();
    const auto rho = densities();
    const auto kd = kinds();
    real sw = 0;
    point sv = point::Zero();
    search_.for_each_neighbour_of_point(q, support_radius_m(), [&](index_t j, const point&, real r2) {
      if (kd[j] != static_cast<std::uint8_t>(kind::fluid) && kd[j] != static_cast<std::uint8_t>(kind::inlet)) return;
      const real w = K_.W(std::sqrt(r2), s_.h_m) * m[j] / rho[j];
      sw += w;
      sv += w * x[j];
    });
    return sw > 0 ? point(sv / sw) : point(point::Zero());
  }

  // mass balance: initial + injected = present + removed (exact per particle; sums to round-off)
  real initial_mass_kg() const noexcept { return initial_mass_; }
  real injected_mass_kg() const noexcept { return injected_mass_; }
  real removed_mass_kg() const noexcept { return removed_mass_; }
  /// Momentum the removed particles carried out, sum m v at removal (kg m/s): with the injected
  /// momentum and the forces on the water, the water's momentum balance across its open ends.
  const point& removed_momentum_kg_m_s() const noexcept { return removed_momentum_; }
  /// Mass-weighted mean speed of the removed particles, sum m |v| / sum m at removal (m/s; NaN
  /// before the first removal): the speed at which the water leaves through the outflow.
  real removed_mean_speed_m_s() const noexcept { return removed_mass_ > 0 ? removed_mass_speed_ / removed_mass_ : real(NAN); }
  std::int64_t injected_count() const noexcept { return injected_count_; }
  std::int64_t removed_count() const noexcept { return removed_count_; }
  /// Mass of the fluid and inlet-buffer particles now present.
  real present_mass_kg() const {
    const auto m = masses();
    const auto kd = kinds();
    real s = 0;
    for (std::size_t i = 0; i < P_.size(); ++i)
      if (kd[i] != static_cast<std::uint8_t>(kind::wall)) s += m[i];
    return s;
  }
  std::size_t present_count() const { return P_.size() - count_kind(kind::wall); }
  /// Design mass flow of inlet k [kg/s] (particle mass times emission rate).
  real inlet_mass_flow_kg_s(std::size_t k = 0) const { return inlets_.at(k).mass_flow; }
  /// Per-phase timers (off by default; a few clock reads per step when on): where a step's time
  /// goes, for the benchmark and profiling. phase_times() accumulates from the last reset.
  void enable_phase_timers(bool on = true) noexcept { timing_ = on; }
  const PhaseTimes& phase_times() const noexcept { return times_; }
  void reset_phase_times() noexcept { times_ = {}; }
  /// Directed neighbour pairs within the support evaluated by the last pair passes (each pair of
  /// the half lists counts twice; pairs with no fluid particle are not evaluated).
  index_t neighbour_pairs() const noexcept { return 2 * half_.total(); }
  /// The half lists of the last pair passes: every pair closer than the support with at least one
  /// fluid particle, once (indices into the store, valid until the next step).
  const neighbour::CSR32& pair_lists() const noexcept { return half_; }
  /// Number of neighbour-list builds so far (one per step without a skin).
  std::int64_t neighbour_list_builds() const noexcept { return list_builds_; }
  /// Number of times a step has reordered the store in the search's cell order
  /// (solver_options::reorder_every): indices into the store held outside it are stale then.
  std::int64_t store_permutations() const noexcept { return permutations_; }
  /// To be called after the store was replaced or changed from outside (particles() assigned or
  /// resized: a domain decomposition's migration, awj/mpi/sph.hpp): the next step builds its
  /// lists anew, and the wall particles are counted again.
  void particles_exchanged() {
    lists_valid_ = false;
    x_build_.clear();
    ghost_src_.clear();
    n_real_ = P_.size();
    n_walls_ = count_kind(kind::wall);
    half_ = neighbour::CSR32{};
    csr_ = neighbour::CSR32{};
  }
  std::size_t inlet_count() const noexcept { return inlets_.size(); }
  bool has_outflow() const noexcept { return has_outflow_; }

  /// Writes the state (not the scene) under the section prefix p (checkpoint.hpp).
  void save(io::checkpoint_writer& w, const std::string& p) const;
  /// Restores a state written by save() into a solver built with the same scene; checks
  /// everything before any member changes (on error the solver is untouched).
  void load(const io::checkpoint_reader& r, const std::string& p);

 private:
  friend struct SymplecticStepper;
  friend struct PredictorCorrectorStepper;

  struct Inlet {
    CircularInlet<Dim> spec;
    point dir;
    real rho = 0, mass = 0, mass_flow = 0;
    int layers = 0;
    std::vector<point> points;
    std::vector<real> speed, phase;
  };
  real cell_volume() const noexcept { return Dim == 2 ? s_.dx_m * s_.dx_m : s_.dx_m * s_.dx_m * s_.dx_m; }
  std::size_t count_kind(kind k) const {
    std::size_t c = 0;
    for (auto v : kinds()) c += v == static_cast<std::uint8_t>(k);
    return c;
  }
  std::size_t push(const point& x, const point& v, real m, real rho, kind k) {
    const std::size_t i = P_.push_back();
    lists_valid_ = false;
    P_.template span<awj::field::position<Dim>>()[i] = x;
    P_.template span<awj::field::velocity<Dim>>()[i] = v;
    P_.template span<awj::field::mass>()[i] = m;
    P_.template span<awj::field::density>()[i] = rho;
    P_.template span<awj::field::pressure>()[i] = eos_.pressure_Pa(rho);
    P_.template span<field::sound_speed>()[i] = eos_.sound_speed_m_s(rho);
    P_.template span<awj::field::id>()[i] = next_id_++;
    P_.template span<field::kind>()[i] = static_cast<std::uint8_t>(k);
    P_.template span<field::acceleration<Dim>>()[i] = point::Zero();
    P_.template span<field::external_acceleration<Dim>>()[i] = point::Zero();
    P_.template span<field::xsph<Dim>>()[i] = point::Zero();
    return i;
  }
  void build_search() {
    const auto x = P_.template span<awj::field::position<Dim>>();
    // cells of the list radius (the support, times 1 + skin with a Verlet skin)
    const real cell = K_.support(s_.h_m) * (s_.periodic_axis < 0 ? 1 + s_.neighbour_skin : 1);
    if constexpr (requires(Search& s) { s.build(x, real(1)); }) search_.build(std::span<const point>(x.data(), x.size()), cell);
    else search_.build(std::span<const point>(x.data(), x.size()));
  }

  // inlet, outflow, periodic images (sources.hpp)
  static real interpolate(const std::vector<std::pair<real, real>>& t, real x);
  void emit(Inlet& I, std::size_t k, real s);
  void inflow(real dt);
  void outflow();
  void wrap_periodic();
  void make_ghosts();
  void copy_ghost_state();
  std::uint8_t source_kind(std::span<const std::uint8_t> kd, index_t j) const noexcept;
  void finish_evaluation();

  // the neighbour lists of the pair loops (pair_lists.hpp)
  void prepare();
  bool lists_fresh() const;
  void filter_half_lists(real R);
  template <bool Distance, bool Kinds>
  void filter_lists(const neighbour::CSR32& in, neighbour::CSR32& out, real R);
  void pack_kind_factors();
  void bounding_box(std::array<real, Dim>& lo, std::array<real, Dim>& hi) const;
  static int slab_axis(const std::array<real, Dim>& lo, const std::array<real, Dim>& hi) noexcept;
  void make_half_lists(real radius, neighbour::CSR32& out);
  void build_half_lists(real radius, neighbour::CSR32& out);
  template <class Fn>
  void run_slabs(Fn&& fn);

  // the wall particles' states (wall/adami2012.hpp)
  // the sums of a wall's state: w, p w, rho w d (3), v w (3) over its fluid and inflow neighbours
  struct wall_sum {
    real w = 0, p = 0;
    point rx = point::Zero(), v = point::Zero();
  };
  AWJ_SPH_INLINE void add_to_wall(wall_sum& s, index_t wall, index_t src) const noexcept;
  void set_wall_state(index_t i, const wall_sum& s);
  void wall_states_half();
  void wall_states_full();

  // the density, pressure and force passes (pair_loops.hpp)
  using rec8 = simd::rec8;
  // B slots: nf m/rho (the diffusion volume, 0 for walls), nf, ff, c, p/rho^2, 1/rho
  enum : int { b_vol = 0, b_nf = 1, b_ff = 2, b_c = 3, b_pr2 = 4, b_irho = 5 };
  static bool use_avx512() noexcept {
#if AWJ_SPH_AVX512
    return simd::cpu_has_avx512();
#else
    return false;
#endif
  }
  void pressure_pass();
  template <bool Continuity>
  void density_pass();
  template <bool Continuity>
  void force_pass();
  template <bool Rate, bool Forces>
  void zero_rates();
  void pack_records();
  void continuity_block(index_t b, index_t e);
  void continuity_generic(index_t b, index_t e);
#if AWJ_SPH_AVX512
  AWJ_SPH_AVX512_TARGET void continuity_block_avx512(index_t b, index_t e);
#endif
  template <bool Avx>
  AWJ_SPH_INLINE void continuity_body(index_t qb, index_t qe);
  static const real* flat(const point* p) noexcept;
  static real* flat(point* p) noexcept;
  template <bool Continuity, bool Extras>
  void force_block(index_t b, index_t e);
  template <bool Continuity, bool Extras>
  void force_generic(index_t b, index_t e);
#if AWJ_SPH_AVX512
  template <bool Continuity, bool Extras>
  AWJ_SPH_AVX512_TARGET void force_block_avx512(index_t b, index_t e);
#endif
  template <bool Continuity, bool Extras, bool Avx>
  AWJ_SPH_INLINE void force_body(index_t qb, index_t qe);

  // time integration (integrators.hpp)
  void update_density(real dt);
  void kick(real h_dt, bool with_density);
  void drift(real dt);
  template <class Sync>
  void advance(real dt, Sync& sync);

  // detector and timers (diagnostics.hpp)
  static double thread_cpu_s() noexcept;
  static double wall_s() noexcept;
  void tick_start() noexcept;
  void tick(phase p) noexcept;
  void detect();
  std::string band_text() const;

  K K_;
  E eos_;
  D diff_;
  solver_options<Dim> s_;
  real rho0_ = 0, c0_ = 0, rho_cav_ = 0;
  Store P_;
  Search search_;
  neighbour::CSR32 csr_;  // full lists (the wall states, summation density; half_ is derived)
  std::vector<ContainerBox<Dim>> boxes_;
  std::vector<MeshWall> meshes_;
  std::vector<Inlet> inlets_;
  OutflowBox<Dim> outflow_{};
  bool has_outflow_ = false;
  std::vector<char> remove_;
  std::vector<index_t> ghost_src_;
  std::vector<real> nf_, ff_;               // per-particle kind factors of the pair loops
  std::vector<rec8> recA_, recB_;           // the pair loops' records (pack_records)
  std::vector<wall_sum> wsum_;              // wall-state sums (wall_states_half)
  neighbour::CSR32 raw_half_;               // the search's half lists before the walls' pairs are dropped
  bool full_lists_ = true;                  // csr_ holds the full lists of this build (else half lists from the search)
  neighbour::CSR32 half_;                   // owned half lists within R (build_half_lists)
  neighbour::CSR32 skin_half_;              // the same within (1 + skin) R (solver_options::neighbour_skin)
  std::vector<point> x_build_;              // positions at the last skinned build
  bool lists_valid_ = false;                // false after any particle was added, removed or released
  std::vector<std::int32_t> filter_tmp_;
  std::int64_t last_reorder_ = std::numeric_limits<std::int32_t>::min(), list_builds_ = 0, permutations_ = 0;
  std::vector<std::int32_t> slab_;          // slab of each particle at the last list build
  std::vector<index_t> slab_start_, slab_fill_, slab_order_;  // particles grouped by slab
  std::size_t n_real_ = 0, n_walls_ = 0;
  real t_ = 0;
  std::int64_t step_ = 0;
  id_t next_id_ = 0;
  real initial_mass_ = 0, injected_mass_ = 0, removed_mass_ = 0, removed_mass_speed_ = 0;
  point removed_momentum_ = point::Zero();
  std::int64_t injected_count_ = 0, removed_count_ = 0;
  bool timing_ = false;
  PhaseTimes times_{};
  double tw_ = 0, tc_ = 0;  // clocks at the last tick
};

}  // namespace awj::sph

#include "checkpoint.hpp"
#include "diagnostics.hpp"
#include "integrators.hpp"
#include "pair_lists.hpp"
#include "pair_loops.hpp"
#include "sources.hpp"
#include "wall/adami2012.hpp"
