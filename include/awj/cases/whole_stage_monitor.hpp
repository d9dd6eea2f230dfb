// awj/cases/whole_stage_monitor.hpp: the types of the whole-stage case (examples/whole_stage) and
// its WorkpieceMonitor coupling: after every step the force of the grains (and the water) on the
// block, the impacts, the grains that leave the scene and the balances. The case itself is
// awj/cases/whole_stage.hpp.
#pragma once
#include <algorithm>
#include <array>
#include "../awj.hpp"
#include "../io/json.hpp"
#include "../coupling/dem_fem_contact.hpp"
#include "../coupling/nozzle_tracking.hpp"
#include "../coupling/sph_dem_penalty.hpp"
#include "../coupling/sph_fem_penalty.hpp"
#include "../dem.hpp"
#include "../dem/recorded_source.hpp"
#include "../fem.hpp"
#include "plate_stream.hpp"
#include "../io/checkpoint_outputs.hpp"
#include "../io/interrupt.hpp"
#include "../io/plot.hpp"
#include "../simulation.hpp"
#include "../sph.hpp"
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <type_traits>
#include <vector>


namespace awj::cases::whole_stage_detail {


inline constexpr double garnet_density_kg_m3 = 4100;  // as examples/nozzle_mixing
inline const dem::elastic_material garnet{250e9, 0.27};
inline const dem::elastic_material steel{210e9, 0.30};
using Law = dem::HertzMindlin;
using Grains = dem::Solver<Law>;
using Block = fem::Solver<fem::JohnsonCook1983, eos::MieGruneisen, fem::FlanaganBelytschkoStiffness1981, fem::JohnsonCookDamage1985>;
using Source = coupling::GrainSource<dem::RecordedGrainSource>;
using Contact = coupling::DemFemContact<Law>;
// the grains-and-water rung: Tait water at the real sound speed (as examples/nozzle_mixing's
// two-way rung), its penalty contact on the block's live surface, and on the grains
using Water = sph::Solver<3, sph::WendlandC2<3>, eos::Tait, sph::MolteniColagrossi2009>;
using WaterContact = coupling::SphFemPenalty;
using GrainWater = coupling::SphDemPenalty;
template <class Sim>
inline constexpr bool has_grain_water = false;
template <class S, class D, class F, class... C>
inline constexpr bool has_grain_water<Simulation<S, D, F, C...>> = (std::is_same_v<C, GrainWater> || ...);

struct stats {
  double mean = NAN, p10 = NAN, p50 = NAN, p90 = NAN;
  std::size_t n = 0;
};
inline stats describe(std::vector<double> v) {
  stats s;
  s.n = v.size();
  if (v.empty()) return s;
  std::sort(v.begin(), v.end());
  s.mean = coupling::mean_and_standard_error(v).mean;
  auto q = [&](double f) { return coupling::quantile_of_sorted(v, f); };
  s.p10 = q(0.1), s.p50 = q(0.5), s.p90 = q(0.9);
  return s;
}
inline io::json_object to_json(const stats& s) {
  io::json_object o;
  o.set("mean", s.mean).set("p10", s.p10).set("p50", s.p50).set("p90", s.p90).set("count", static_cast<long long>(s.n));
  return o;
}

/// After each step: the force of the grains on the block (the contact's, evaluated before the
/// step and applied as the impulse h F, h = (dt_prev + dt) / 2, to both sides), binned in time;
/// the impacts (speed |v_rel| and angle from the surface); the grains that leave the scene, with
/// their mass and momentum; the rebound of each grain's first impact. Removed: a grain moving up
/// within one largest grain diameter of the tube exit plane (it would strike the nozzle's end,
/// which the scene does not model, and it would block the plane where new grains enter), any
/// grain above the plane + 0.5 mm, or more than 1 mm beyond the block's sides, or more than 1 mm
/// below its bottom.
class WorkpieceMonitor {
 public:
  struct params {
    real z_remove_above_m, z_rising_m, half_width_m, z_bottom_m;
    real bin_s;
    real steady_from_s = INFINITY;  ///< from here on the water removed is booked apart (the steady part)
  };
  explicit WorkpieceMonitor(params p) : p_(p) {}

  template <class Sim>
  void after_step(Sim& sim, real dt) {
    auto& contact = sim.template coupling<Contact>();
    const real h = 0.5 * (dt_prev_ + dt);
    dt_prev_ = dt;
    const vec3 f_body = contact.force_on_body_N();
    impulse_ += h * f_body;
    // the water's push on the block (the SPH-FEM contact's reaction, applied as the same impulse
    // h F), and the water's push on the grains (the SPH-DEM contact's, applied as F dt by the DEM)
    vec3 f_water = vec3::Zero();
    if constexpr (Sim::has_sph) {
      f_water = sim.template coupling<WaterContact>().force_on_body_N();
      water_impulse_ += h * f_water;
      if constexpr (has_grain_water<Sim>) grain_water_impulse_ += dt * sim.template coupling<GrainWater>().force_on_grains_N();
      // the water's books when the steady part begins (after this step's outflow), so that
      // what leaves over the steady part is their difference at the end
      const auto& w = sim.sph();
      if (!(steady_water_[0] >= 0) && sim.time_s() + dt >= p_.steady_from_s) {
        steady_water_[0] = w.removed_mass_kg();
        steady_water_[1] = w.removed_mass_kg() > 0 ? w.removed_mean_speed_m_s() * w.removed_mass_kg() : 0;
        steady_water_[2] = w.removed_momentum_kg_m_s().z();
      }
    }
    const real t = sim.time_s();  // the step's start: the force was evaluated there
    const real down = -f_body.z(), down_w = -f_water.z();
    const auto b = static_cast<std::size_t>(std::floor(t / p_.bin_s));
    if (b >= bin_impulse_.size())
      bin_impulse_.resize(b + 1, 0.0), bin_water_.resize(b + 1, 0.0), bin_peak_.resize(b + 1, 0.0), bin_contacts_.resize(b + 1, 0.0);
    bin_impulse_[b] += h * down;
    bin_water_[b] += h * down_w;
    bin_peak_[b] = std::max(bin_peak_[b], down + down_w);
    bin_contacts_[b] = std::max(bin_contacts_[b], static_cast<real>(contact.contacts()));
    events_.clear();
    contact.take_impacts(events_);
    for (const auto& e : events_) {
      speed_.push_back(std::hypot(e.normal_speed_m_s, e.tangential_speed_m_s));
      angle_.push_back(units::to_deg(e.angle_rad));
      time_.push_back(e.time_s);
      auto& in = first_normal(e.grain_id);
      if (in == 0) in = e.normal_speed_m_s, state(e.grain_id) = 1;
    }
    // the rebound of a first impact: the grain's velocity at the first step after its contact
    // ended (read between steps the velocity is exact once no contact acts on it)
    for (auto& k : touching_) in_contact(k) = 0;
    touching_.clear();
    for (const auto& e : contact.contact_entries())
      if (!in_contact(e.grain)) in_contact(e.grain) = 1, touching_.push_back(e.grain);
    auto& dem = sim.dem();
    const auto x = dem.positions();
    const auto v = dem.velocities();
    const auto m = dem.masses();
    const auto id = dem.ids();
    for (std::size_t i = 0; i < x.size(); ++i)
      if (state(id[i]) == 1 && !in_contact(id[i])) {
        state(id[i]) = 2;
        rebound_out_ += m[i] * v[i].z(), rebound_in_ += m[i] * first_normal(id[i]);
        ++rebounds_;
      }
    remove_.assign(x.size(), 0);
    bool any = false;
    for (std::size_t i = 0; i < x.size(); ++i) {
      const bool out = x[i].z() > p_.z_remove_above_m || (x[i].z() > p_.z_rising_m && v[i].z() > 0) || std::abs(x[i].x()) > p_.half_width_m ||
                       std::abs(x[i].y()) > p_.half_width_m || x[i].z() < p_.z_bottom_m;
      if (!out) continue;
      removed_kg_ += m[i];
      removed_p_ += m[i] * v[i];
      ++removed_;
      remove_[i] = 1;
      any = true;
    }
    if (any) dem.remove_grains(remove_);
    const real vm = sim.fem().max_von_mises_Pa();
    peak_vm_ = std::max(peak_vm_, vm);
    if (sim.time_s() + dt >= p_.steady_from_s) peak_vm_steady_ = std::max(peak_vm_steady_, vm);
  }

  /// The largest von Mises stress of any live element at the end of any step so far (Pa).
  real peak_von_mises_Pa() const noexcept { return peak_vm_; }
  /// The same over the steady part only (after the first water's impact has passed).
  real peak_von_mises_steady_Pa() const noexcept { return peak_vm_steady_; }

  /// Impulse the grains gave the block so far, sum h F (N s).
  const vec3& impulse_N_s() const noexcept { return impulse_; }
  /// Impulse the water gave the block so far (N s; zero without water).
  const vec3& water_impulse_N_s() const noexcept { return water_impulse_; }
  /// The SPH's books of removed water (mass, sum m |v|, sum m v_z) at the start of the steady part
  /// (negative before it).
  const std::array<real, 3>& water_books_at_steady() const noexcept { return steady_water_; }
  /// Impulse the water gave the grains so far (N s; zero without the grain-water contact).
  const vec3& grain_water_impulse_N_s() const noexcept { return grain_water_impulse_; }
  real removed_mass_kg() const noexcept { return removed_kg_; }
  const vec3& removed_momentum_kg_m_s() const noexcept { return removed_p_; }
  long long removed_count() const noexcept { return removed_; }
  /// sum m v_up over sum m v_in (normal to the top face) of the grains' completed first impacts:
  /// the mass-weighted rebound ratio e (NaN before the first rebound), and their number.
  real rebound_ratio() const noexcept { return rebound_in_ > 0 ? rebound_out_ / rebound_in_ : NAN; }
  long long rebounds() const noexcept { return rebounds_; }
  const std::vector<real>& impact_speeds_m_s() const noexcept { return speed_; }
  const std::vector<real>& impact_angles_deg() const noexcept { return angle_; }
  const std::vector<real>& impact_times_s() const noexcept { return time_; }
  std::size_t bins() const noexcept { return bin_impulse_.size(); }
  real bin_s() const noexcept { return p_.bin_s; }
  /// Normal impulse of the grains and of the water on the block in bin k, the largest per-step
  /// total force in it, and the most grain contacts at one step in it.
  real bin_peak_N(std::size_t k) const { return bin_peak_[k]; }
  real bin_contacts(std::size_t k) const { return bin_contacts_[k]; }
  real bin_impulse_N_s(std::size_t k) const { return bin_impulse_[k]; }
  real bin_water_impulse_N_s(std::size_t k) const { return bin_water_[k]; }

  void save(io::checkpoint_writer& w, const std::string& p) const {
    w.value<real>(p + ".dt_prev", dt_prev_);
    w.value<vec3>(p + ".impulse", impulse_);
    w.value<vec3>(p + ".water_impulse", water_impulse_);
    w.value<vec3>(p + ".grain_water_impulse", grain_water_impulse_);
    w.vector(p + ".bin_impulse", bin_impulse_);
    w.vector(p + ".bin_water", bin_water_);
    w.vector(p + ".steady_water", std::vector<real>(steady_water_.begin(), steady_water_.end()));
    w.vector(p + ".bin_peak", bin_peak_);
    w.vector(p + ".bin_contacts", bin_contacts_);
    w.vector(p + ".speed", speed_);
    w.vector(p + ".angle", angle_);
    w.vector(p + ".time", time_);
    w.vector(p + ".first_normal", first_n_);
    w.vector(p + ".state", state_);
    w.vector(p + ".in_contact", in_contact_);
    w.vector(p + ".touching", touching_);
    w.value<long long>(p + ".rebounds", rebounds_);
    w.value<real>(p + ".removed_kg", removed_kg_);
    w.value<vec3>(p + ".removed_p", removed_p_);
    w.value<long long>(p + ".removed", removed_);
    w.value<real>(p + ".rebound_out", rebound_out_);
    w.value<real>(p + ".rebound_in", rebound_in_);
    w.value<real>(p + ".peak_von_mises_Pa", peak_vm_);
    w.value<real>(p + ".peak_von_mises_steady_Pa", peak_vm_steady_);
  }
  void load(const io::checkpoint_reader& r, const std::string& p) {
    const real dtp = r.value<real>(p + ".dt_prev");
    const vec3 imp = r.value<vec3>(p + ".impulse"), wimp = r.value<vec3>(p + ".water_impulse"), gwimp = r.value<vec3>(p + ".grain_water_impulse");
    auto bw = r.vector<real>(p + ".bin_water");
    const auto sw = r.vector<real>(p + ".steady_water");
    if (sw.size() != 3) throw io_error(r.origin(), "workpiece monitor checkpoint: the steady water books are not 3 values");
    auto bi = r.vector<real>(p + ".bin_impulse"), bp = r.vector<real>(p + ".bin_peak"), bc = r.vector<real>(p + ".bin_contacts");
    auto sp = r.vector<real>(p + ".speed"), an = r.vector<real>(p + ".angle"), ti = r.vector<real>(p + ".time");
    auto fn = r.vector<real>(p + ".first_normal");
    auto stt = r.vector<std::uint8_t>(p + ".state");
    auto inc = r.vector<char>(p + ".in_contact");
    auto tch = r.vector<awj::id_t>(p + ".touching");
    const auto nreb = r.value<long long>(p + ".rebounds");
    const real rk = r.value<real>(p + ".removed_kg");
    const vec3 rp = r.value<vec3>(p + ".removed_p");
    const auto rn = r.value<long long>(p + ".removed");
    const real ro = r.value<real>(p + ".rebound_out"), ri = r.value<real>(p + ".rebound_in");
    const real pv = r.value<real>(p + ".peak_von_mises_Pa"), pvs = r.value<real>(p + ".peak_von_mises_steady_Pa");
    if (bi.size() != bp.size() || bi.size() != bc.size() || bi.size() != bw.size() || sp.size() != an.size() || sp.size() != ti.size() || !(dtp >= 0) || rn < 0 ||
        stt.size() != fn.size() || inc.size() != fn.size() || nreb < 0)
      throw io_error(r.origin(), "workpiece monitor checkpoint: inconsistent sizes or values");
    dt_prev_ = dtp, impulse_ = imp, water_impulse_ = wimp, grain_water_impulse_ = gwimp;
    bin_water_ = std::move(bw);
    std::copy(sw.begin(), sw.end(), steady_water_.begin());
    bin_impulse_ = std::move(bi), bin_peak_ = std::move(bp), bin_contacts_ = std::move(bc);
    speed_ = std::move(sp), angle_ = std::move(an), time_ = std::move(ti), first_n_ = std::move(fn);
    state_ = std::move(stt), in_contact_ = std::move(inc), touching_ = std::move(tch), rebounds_ = nreb;
    removed_kg_ = rk, removed_p_ = rp, removed_ = rn, rebound_out_ = ro, rebound_in_ = ri, peak_vm_ = pv, peak_vm_steady_ = pvs;
  }

 private:
  // per grain id: the normal speed of its first impact, its state (0 not struck yet, 1 in its
  // first contact, 2 rebounded), whether it is in contact at this step
  real& first_normal(awj::id_t id) {
    grow(id);
    return first_n_[static_cast<std::size_t>(id)];
  }
  std::uint8_t& state(awj::id_t id) {
    grow(id);
    return state_[static_cast<std::size_t>(id)];
  }
  char& in_contact(awj::id_t id) {
    grow(id);
    return in_contact_[static_cast<std::size_t>(id)];
  }
  void grow(awj::id_t id) {
    if (id < first_n_.size()) return;
    const auto n = static_cast<std::size_t>(id) + 1024;
    first_n_.resize(n, 0.0), state_.resize(n, 0), in_contact_.resize(n, 0);
  }
  std::vector<std::uint8_t> state_;
  std::vector<char> in_contact_;
  std::vector<awj::id_t> touching_;
  long long rebounds_ = 0;
  params p_;
  real dt_prev_ = 0;
  vec3 impulse_ = vec3::Zero(), water_impulse_ = vec3::Zero(), grain_water_impulse_ = vec3::Zero();
  std::vector<real> bin_impulse_, bin_water_, bin_peak_, bin_contacts_;
  std::array<real, 3> steady_water_{-1, -1, -1};
  std::vector<real> speed_, angle_, time_, first_n_;
  std::vector<dem::wall_impact> events_;
  std::vector<char> remove_;
  real removed_kg_ = 0, rebound_out_ = 0, rebound_in_ = 0, peak_vm_ = 0, peak_vm_steady_ = 0;
  vec3 removed_p_ = vec3::Zero();
  long long removed_ = 0;
};
}  // namespace awj::cases::whole_stage_detail
