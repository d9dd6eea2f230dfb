// The contact laws and rolling models written once over lanes: eight lanes give what eight
// scalar calls give, and a law written in a user's translation unit through the public concept
// runs the vector contact loop.
#include <doctest/doctest.h>

#include <algorithm>
#include <array>
#include <awj/dem.hpp>
#include <cmath>
#include <random>
#include <vector>

using namespace awj;
using awj::dem::contact_of;
using awj::dem::force_of;
using awj::simd::f64x8;
using awj::simd::vec3x8;

namespace {
const dem::elastic_material garnet{250e9, 0.25};
const dem::elastic_material carbide{600e9, 0.22};

vec3 lane(const vec3x8& v, int l) { return {v.x[l], v.y[l], v.z[l]}; }
void set_lane(vec3x8& v, int l, const vec3& a) { v.x.v[l] = a[0], v.y.v[l] = a[1], v.z.v[l] = a[2]; }

// Eight contacts of 0.1-mm grains on carbide: overlaps across three decades (Thornton's elastic,
// plastic-loading and unloading branches, the last through a history whose largest overlap is
// above the present one), sticking and sliding tangential springs, spins, and one lane with no
// advance (dt = 0).
struct eight_contacts {
  std::array<dem::contact_state, 8> c;
  std::array<vec3, 8> spring, rolling_spring;
  std::array<real, 8> max_overlap;
};
eight_contacts make_contacts(std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<real> u(-1, 1), e(0, 1);
  eight_contacts s;
  for (int l = 0; l < 8; ++l) {
    const vec3 n = vec3(u(rng), u(rng), u(rng)).normalized();
    const real R = 50e-6, m = 1.2e-9, d = R * std::pow(10.0, -4 + 3 * e(rng));
    s.c[static_cast<std::size_t>(l)] = {d, n, vec3(u(rng), u(rng), u(rng)) * 5.0, vec3(u(rng), u(rng), u(rng)) * 1e4, R, m, 2e-18,
                                        l == 7 ? 0.0 : 1e-9};
    const vec3 t = (vec3(u(rng), u(rng), u(rng)) - n * 0.3).eval();
    s.spring[static_cast<std::size_t>(l)] = t * (l % 2 ? 1e-9 : 1e-6);  // small: sticks; large: slides
    s.rolling_spring[static_cast<std::size_t>(l)] = t * (l % 3 ? 1e-12 : 1e-6);
    s.max_overlap[static_cast<std::size_t>(l)] = l % 4 == 3 ? 2 * d : 0.5 * d;
  }
  return s;
}
contact_of<f64x8> to_lanes(const eight_contacts& s) {
  contact_of<f64x8> c;
  for (int l = 0; l < 8; ++l) {
    const auto& a = s.c[static_cast<std::size_t>(l)];
    c.overlap_m.v[l] = a.overlap_m, c.radius_eff_m.v[l] = a.radius_eff_m, c.mass_eff_kg.v[l] = a.mass_eff_kg;
    c.rolling_inertia_kg_m2.v[l] = a.rolling_inertia_kg_m2, c.dt_s.v[l] = a.dt_s;
    set_lane(c.normal, l, a.normal), set_lane(c.velocity_m_s, l, a.velocity_m_s), set_lane(c.spin_rad_s, l, a.spin_rad_s);
  }
  return c;
}
// Round-off: the lane form does the scalar form's operations (the spring rescaling by its series
// where the normal has turned by y <= 1e-7, truncation y^3/16, and a compiler may fuse a product
// into a sum): relative 1e-13 of the largest component, far below a wrong branch (order 1).
void check_close(const vec3& a, const vec3& b) {
  const real scale = std::max({a.norm(), b.norm(), 1e-300});
  CHECK((a - b).norm() <= 1e-13 * scale);
}
void check_close(real a, real b) { CHECK(std::abs(a - b) <= 1e-13 * std::max({std::abs(a), std::abs(b), 1e-300})); }

template <class Law>
void check_law_lanes(const Law& law) {
  for (std::uint64_t seed = 1; seed <= 8; ++seed) {
    const eight_contacts s = make_contacts(seed);
    const contact_of<f64x8> c8 = to_lanes(s);
    typename Law::template history_t<f64x8> h8;
    std::array<typename Law::history, 8> h1;
    for (int l = 0; l < 8; ++l) {
      auto& h = h1[static_cast<std::size_t>(l)];
      h.spring_m = s.spring[static_cast<std::size_t>(l)];
      set_lane(h8.spring_m, l, h.spring_m);
      if constexpr (requires { h.max_overlap_m; }) {
        h.max_overlap_m = s.max_overlap[static_cast<std::size_t>(l)];
        h8.max_overlap_m.v[l] = h.max_overlap_m;
      }
    }
    const force_of<f64x8> f8 = law.force(c8, h8);
    for (int l = 0; l < 8; ++l) {
      const auto f1 = law.force(s.c[static_cast<std::size_t>(l)], h1[static_cast<std::size_t>(l)]);
      check_close(lane(f8.force_N, l), f1.force_N);
      check_close(f8.normal_N[l], f1.normal_N);
      check_close(f8.normal_stiffness_N_m[l], f1.normal_stiffness_N_m);
      check_close(lane(h8.spring_m, l), h1[static_cast<std::size_t>(l)].spring_m);
      if constexpr (requires { h1[0].max_overlap_m; }) check_close(h8.max_overlap_m[l], h1[static_cast<std::size_t>(l)].max_overlap_m);
    }
  }
}
template <class Rolling>
void check_rolling_lanes(const Rolling& model) {
  const dem::HertzMindlin law(garnet, carbide, 0.5, 0.5);
  for (std::uint64_t seed = 1; seed <= 8; ++seed) {
    const eight_contacts s = make_contacts(seed);
    const contact_of<f64x8> c8 = to_lanes(s);
    typename dem::HertzMindlin::history_t<f64x8> lh8;
    std::array<dem::HertzMindlin::history, 8> lh1;
    typename Rolling::template history_t<f64x8> h8;
    std::array<typename Rolling::history, 8> h1;
    for (int l = 0; l < 8; ++l) {
      lh1[static_cast<std::size_t>(l)].spring_m = s.spring[static_cast<std::size_t>(l)];
      set_lane(lh8.spring_m, l, s.spring[static_cast<std::size_t>(l)]);
      if constexpr (requires { h1[0].spring_torque_Nm; }) {
        h1[static_cast<std::size_t>(l)].spring_torque_Nm = s.rolling_spring[static_cast<std::size_t>(l)];
        set_lane(h8.spring_torque_Nm, l, s.rolling_spring[static_cast<std::size_t>(l)]);
      }
    }
    const force_of<f64x8> f8 = law.force(c8, lh8);
    const vec3x8 m8 = model.torque(c8, f8, h8);
    for (int l = 0; l < 8; ++l) {
      const auto& c = s.c[static_cast<std::size_t>(l)];
      const auto f1 = law.force(c, lh1[static_cast<std::size_t>(l)]);
      check_close(lane(m8, l), model.torque(c, f1, h1[static_cast<std::size_t>(l)]));
      if constexpr (requires { h1[0].spring_torque_Nm; })
        check_close(lane(h8.spring_torque_Nm, l), h1[static_cast<std::size_t>(l)].spring_torque_Nm);
    }
  }
}

// A user's law, written in this file through the public concept only: a linear normal spring
// with a Coulomb-limited tangential spring and no damping (Cundall & Strack 1979 without the
// dashpots), over any lane type.
struct user_spring_law {
  real kn = 549.0, kt = 157.0, mu = 0.5;
  template <class V>
  struct history_t {
    simd::vec3_t<V> spring_m = simd::zero3<V>();
  };
  using history = history_t<real>;
  template <class V>
  dem::force_of<V> force(const dem::contact_of<V>& c, history_t<V>& h) const noexcept {
    using V3 = simd::vec3_t<V>;
    const V fn = kn * c.overlap_m;
    const V3 vt = c.velocity_m_s - c.velocity_m_s.dot(c.normal) * c.normal;
    dem::rotate_into_tangent_plane<V>(h.spring_m, c.normal);
    h.spring_m += vt * c.dt_s;
    V3 ft = -kt * h.spring_m;
    const V ft2 = ft.squaredNorm(), lim = mu * fn;
    const simd::mask_t<V> slip = ft2 > lim * lim;
    if (simd::any(slip)) {
      ft = simd::select(slip, V3(ft * (lim / simd::sqrt(ft2))), ft);
      h.spring_m = simd::select(slip, V3(-ft / V(kt)), h.spring_m);
    }
    return {fn * c.normal + ft, fn, V(kn)};
  }
  real contact_time_s(real, real m, real) const noexcept { return 3.14159265358979323846 * std::sqrt(m / kn); }
  real rayleigh_time_s(real, real) const noexcept { return std::numeric_limits<real>::infinity(); }
};
}  // namespace

TEST_CASE("dem: every library law's eight lanes equal eight scalar calls") {
  static_assert(dem::VectorContactLaw<dem::HertzMindlin> && dem::VectorContactLaw<dem::LinearSpringDashpot> &&
                dem::VectorContactLaw<dem::ThorntonMindlin>);
  static_assert(dem::VectorRolling<dem::NoRolling> && dem::VectorRolling<dem::ConstantTorque> &&
                dem::VectorRolling<dem::ElasticPlasticSpringDashpot>);
  check_law_lanes(dem::HertzMindlin(garnet, carbide, 0.5, 0.5));
  check_law_lanes(dem::LinearSpringDashpot(1e5, 3e4, 0.4, 0.3));
  // p_y = 1 GPa: the yield overlap is 2.6e-9 m on these grains, inside the overlaps' range
  check_law_lanes(dem::ThorntonMindlin(garnet, carbide, 1e9, 1e10, 0.5));
}

TEST_CASE("dem: every library rolling model's eight lanes equal eight scalar calls") {
  check_rolling_lanes(dem::ConstantTorque(0.1));
  check_rolling_lanes(dem::ElasticPlasticSpringDashpot(0.1, 0.3));
}

TEST_CASE("dem: a law written in the user's own file runs the vector contact loop and agrees with the scalar one") {
  static_assert(dem::VectorContactLaw<user_spring_law>);
  // A periodic gas of 1-mm grains at 0.2 m/s (contacts open and close, stick and slide) with the
  // vector loop and the scalar one: round-off apart (the bound of the library laws' test: 1e-12
  // m/s after 100 steps, where a wrong force would give ~1e-4 m/s).
  auto run = [](bool simd, bool* vector_loop) {
    const real d = 1e-3, a = 1.05 * d;
    const dem::solver_options o{.box = {vec3::Zero(), vec3::Constant(10 * a), {true, true, true}}, .use_simd = simd};
    dem::Solver<user_spring_law> s(user_spring_law{}, user_spring_law{}, dem::NoRolling{}, o);
    std::mt19937_64 rng(11);
    std::normal_distribution<real> g(0, 0.2);
    for (int i = 0; i < 10; ++i)
      for (int j = 0; j < 10; ++j)
        for (int k = 0; k < 10; ++k)
          s.add_grain(vec3((i + 0.5) * a, (j + 0.5) * a, (k + 0.5) * a), vec3(g(rng), g(rng), g(rng)), 0.5 * d * (k % 2 ? 1.0 : 0.95), 4000);
    for (int q = 0; q < 100; ++q) s.step(2e-6);
    *vector_loop = s.uses_vector_loop();
    return std::vector<vec3>(s.velocities().begin(), s.velocities().end());
  };
  bool va = false, vb = true;
  const auto x = run(true, &va), y = run(false, &vb);
  CHECK(va == simd::cpu_has_avx512());
  CHECK_FALSE(vb);
  real worst = 0, fastest = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    worst = std::max(worst, (x[i] - y[i]).norm());
    fastest = std::max(fastest, y[i].norm());
  }
  CHECK(fastest > 0.1);
  CHECK(worst < 1e-12);
  MESSAGE("largest velocity difference " << worst << " m/s");
}
