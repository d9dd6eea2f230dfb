// awj/coupling/nozzle_tracker.hpp: NozzleTracker<WearMap, InWater>, the bookkeeping of a nozzle
// run as a Simulation coupling. After each step it takes the DEM wall impacts into a
// wear::WearMap, classifies every grain by what happened to it first (class "a": it entered the
// water jet before touching a wall; class "b": it touched a wall first; as in Du et al.), removes
// grains that leave through the tube exit (recording their speed and class) or through another
// opening (booked by opening), and accumulates the mean grain speed in axial bins. The "water"
// test is a callable `bool in_water(const vec3& centre)` or `bool in_water(const vec3& centre,
// real radius_m)` (a grain whose surface touches the water is in it), so the same tracker serves
// a prescribed jet and SPH water.
#pragma once
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <span>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "../core/errors.hpp"
#include "../core/soa.hpp"
#include "../core/types.hpp"
#include "../core/units.hpp"
#include "../dem/wall_impact.hpp"
#include "../io/checkpoint.hpp"
#include "exit_statistics.hpp"

namespace awj::coupling {

namespace detail {
/// A water test called with the grain's centre and radius if it takes both, else its centre.
template <class InWater>
bool grain_in_water(const InWater& f, const vec3& x, real radius_m) {
  if constexpr (std::is_invocable_r_v<bool, const InWater&, const vec3&, real>) return f(x, radius_m);
  else return f(x);
}
}  // namespace detail

struct nozzle_tracker_options {
  real z_exit_m;              ///< tube exit plane: grains beyond it have left
  real z_top_m = 0;           ///< grains above it (z <) have left through the water inlet
  real max_radius_m = 1;      ///< grains farther from the axis than this have left (e.g. back out of the side inlet)
  real axial_bin_m = 1e-3;    ///< width of the axial speed bins
  int sample_every = 50;      ///< steps between axial samples
  bool log_impacts = false;   ///< keep every mesh impact with its wear volume (impact_log())
  /// One impact on two faces: a sphere pressed across the edge between two facets of a faceted
  /// wall that dem::MeshWall does not merge (facets more than its smooth_angle_deg apart, or a
  /// real concave corner) touches both, so the DEM reports a contact with each, a few ns apart, at points about
  /// R theta apart (theta: the angle between the facets; 12 um for a 90 um grain on the 48-gon
  /// tube), each with the grain's whole speed. A smooth wall would see one impact. A mesh impact of
  /// a grain that starts less than same_impact_s after its previous counted mesh impact and less
  /// than same_impact_m from that contact point is that impact again: it is logged, and counted in
  /// same_impacts(), but it removes no volume a second time and is not a wear-map impact.
  /// 0: every contact is an impact. Set same_impact_s to about a Hertz contact time (the contact
  /// is still on when the twin starts) and same_impact_m to less than the smallest grain radius.
  real same_impact_s = 0;
  real same_impact_m = 0;
  /// Where a lost grain left (lost_by_opening_kg()). A grain removed (above z_top_m or beyond
  /// max_radius_m) with its centre within side_inlet_radius_m of the side inlet's axis (in the
  /// inlet's tube, or past its outer opening), or whose centre crossed the plane of the outer
  /// opening (side_inlet_outer_centre_m, normal side_inlet_direction pointing into the nozzle)
  /// within that radius, left through the side inlet. (A z_top_m plane that cuts the inlet's
  /// tube removes grains still inside it: they are booked to the side inlet.) Any other grain above
  /// z_top_m left through the water orifice when its centre is within orifice_radius_m of the
  /// axis, else through the wall; any other grain beyond max_radius_m left through the wall, or
  /// through the side inlet when side_inlet_radius_m = 0 (no inlet given). A grain past z_exit_m
  /// farther than exit_radius_m from the axis left through the wall (lost, not an exit).
  real orifice_radius_m = INFINITY;
  vec3 side_inlet_outer_centre_m = vec3::Zero();
  vec3 side_inlet_direction = vec3::Zero();
  real side_inlet_radius_m = 0;
  real exit_radius_m = INFINITY;
};

/// The lost grains by the opening they left through (nozzle_tracker_options): mass (kg) and count.
struct lost_by_opening {
  real abrasive_inlet_kg = 0;  ///< back out through the side inlet's outer opening
  real orifice_kg = 0;         ///< up through the water orifice
  real through_wall_kg = 0;    ///< anywhere else: through a wall of the nozzle
  std::size_t abrasive_inlet_count = 0, orifice_count = 0, through_wall_count = 0;
  real total_kg() const noexcept { return abrasive_inlet_kg + orifice_kg + through_wall_kg; }
  std::size_t total_count() const noexcept { return abrasive_inlet_count + orifice_count + through_wall_count; }
};

/// One wall impact on the mesh as the tracker gave it to the wear map, with the volume it removed
/// (nozzle_tracker_options::log_impacts): when, which grain, where, how and how much.
struct logged_impact {
  real time_s;  ///< the DEM's time at the contact's start
  id_t grain_id;
  index_t face;
  int region;
  real x_m, y_m, z_m;  ///< contact point
  real normal_speed_m_s, tangential_speed_m_s, angle_rad;
  real grain_mass_kg, grain_diameter_m;
  real volume_m3;  ///< what the wear law removed (0 for the same impact on a second face)
  bool same_impact;  ///< the same impact as the grain's previous one, on another face (nozzle_tracker_options::same_impact_s)
};

/// InWater: callable bool(const vec3& centre) or bool(const vec3& centre, real radius_m); WearMap: a wear::WearMap<Law>.
template <class WearMap, class InWater>
class NozzleTracker {
 public:
  NozzleTracker(WearMap& wear, InWater in_water, nozzle_tracker_options p)
      : wear_(&wear), in_water_(std::move(in_water)), p_(p) {
    require_positive("z_exit_m - z_top_m", p_.z_exit_m - p_.z_top_m);
    require_positive("axial_bin_m", p_.axial_bin_m);
    require_positive("max_radius_m", p_.max_radius_m);
    if (p_.sample_every < 1) throw invalid_argument("sample_every", p_.sample_every, ">= 1");
    require_non_negative("same_impact_s", p_.same_impact_s);
    require_non_negative("same_impact_m", p_.same_impact_m);
    if (!(p_.orifice_radius_m >= 0)) throw invalid_argument("orifice_radius_m", p_.orifice_radius_m, ">= 0 (infinity: every grain above z_top_m)");
    require_non_negative("side_inlet_radius_m", p_.side_inlet_radius_m);
    if (p_.side_inlet_radius_m > 0) {
      if (!p_.side_inlet_outer_centre_m.allFinite()) throw invalid_argument("side_inlet_outer_centre_m", "non-finite", "finite coordinates");
      require_positive("side_inlet_direction length", p_.side_inlet_direction.norm());
      p_.side_inlet_direction.normalize();
    }
    if (!(p_.exit_radius_m > 0)) throw invalid_argument("exit_radius_m", p_.exit_radius_m, "> 0 (infinity: no check)");
    const auto bins = static_cast<std::size_t>(std::ceil((p_.z_exit_m - p_.z_top_m) / p_.axial_bin_m));
    speed_sum_.assign(bins, 0.0);
    speed_count_.assign(bins, 0);
  }

  template <class Sim>
  void after_step(Sim& sim, real /*dt*/) {
    auto& dem = sim.dem();
    events_.clear();
    dem.take_impacts(events_);
    for (const auto& e : events_) {
      if (e.face >= 0) {
        auto& last = last_impact(e.grain_id);
        const bool same = p_.same_impact_s > 0 && e.time_s - last.t_s < p_.same_impact_s && (e.position_m - last.x_m).norm() < p_.same_impact_m;
        real dv = 0;
        if (same) {
          ++same_impacts_;
        } else {
          dv = wear_->add(e);
          wear_volume_m3_ += dv;
          last.t_s = e.time_s, last.x_m = e.position_m;
        }
        if (p_.log_impacts)
          log_.push_back({e.time_s, e.grain_id, e.face, e.region, e.position_m.x(), e.position_m.y(), e.position_m.z(), e.normal_speed_m_s,
                          e.tangential_speed_m_s, e.angle_rad, e.grain_mass_kg, e.grain_diameter_m, dv, same});
      }
      auto& c = cls(e.grain_id);
      if (c == grain_class::unknown) c = grain_class::b_wall_first;
    }
    auto& g = dem.grains();
    const auto x = g.template span<awj::field::position<3>>();
    const auto v = g.template span<awj::field::velocity<3>>();
    const auto m = g.template span<awj::field::mass>();
    const auto id = g.template span<awj::field::id>();
    const auto rad = g.template span<awj::field::radius>();
    const std::size_t n = x.size();
    remove_.assign(n, 0);
    bool any = false;
    const bool sample = (++steps_ % p_.sample_every) == 0;
    for (std::size_t i = 0; i < n; ++i) {
      auto& c = cls(id[i]);
      if (c == grain_class::unknown && detail::grain_in_water(in_water_, x[i], rad[i])) c = grain_class::a_jet_first;
      const real z = x[i].z();
      bool in_inlet = false;  // the centre within the side inlet's radius of its axis (in the tube or past its opening)
      if (p_.side_inlet_radius_m > 0) {
        const vec3 d = x[i] - p_.side_inlet_outer_centre_m;
        const real s = d.dot(p_.side_inlet_direction);
        in_inlet = (d - s * p_.side_inlet_direction).norm() <= p_.side_inlet_radius_m;
        // the centre beyond the plane of the inlet's outer opening, within its radius
        if (s < 0 && in_inlet) passed_inlet(id[i]) = 1;
      }
      const bool out_of_bore = z > p_.z_exit_m && std::hypot(x[i].x(), x[i].y()) > p_.exit_radius_m;
      if (z > p_.z_exit_m && !out_of_bore) {
        // the DEM's clock, as the wall impacts': a run in phases (the two-way rung's spin-up,
        // window and tail, each a Simulation of its own) keeps one time axis
        exits_.push_back({dem.time_s(), id[i], v[i].norm(), v[i].z(), m[i], c, x[i], v[i], 2 * rad[i]});
        exited_kg_ += m[i];
        remove_[i] = 1;
        any = true;
      } else if (out_of_bore || z < p_.z_top_m || std::hypot(x[i].x(), x[i].y()) > p_.max_radius_m) {
        lost_kg_ += m[i];
        ++lost_;
        enum { inlet, orifice, wall } where;
        if (out_of_bore) where = wall;
        else if (p_.side_inlet_radius_m > 0 && (in_inlet || passed_inlet(id[i]))) where = inlet;
        else if (z < p_.z_top_m) where = std::hypot(x[i].x(), x[i].y()) <= p_.orifice_radius_m ? orifice : wall;
        else where = p_.side_inlet_radius_m == 0 ? inlet : wall;
        auto& b = by_opening_;
        if (where == inlet) b.abrasive_inlet_kg += m[i], ++b.abrasive_inlet_count;
        else if (where == orifice) b.orifice_kg += m[i], ++b.orifice_count;
        else b.through_wall_kg += m[i], ++b.through_wall_count;
        remove_[i] = 1;
        any = true;
      } else if (sample) {
        const auto b = static_cast<std::size_t>((z - p_.z_top_m) / p_.axial_bin_m);
        if (b < speed_sum_.size()) {
          speed_sum_[b] += v[i].norm();
          ++speed_count_[b];
        }
      }
    }
    if (any) dem.remove_grains(remove_);
  }

  const std::vector<grain_exit>& exits() const noexcept { return exits_; }
  /// Every mesh impact so far, in the order the wear map took them (empty unless log_impacts).
  const std::vector<logged_impact>& impact_log() const noexcept { return log_; }
  /// Mesh contacts taken as the same impact on a second face (nozzle_tracker_options::same_impact_s).
  long long same_impacts() const noexcept { return same_impacts_; }
  real exited_mass_kg() const noexcept { return exited_kg_; }
  real lost_mass_kg() const noexcept { return lost_kg_; }
  std::size_t lost_count() const noexcept { return lost_; }
  /// lost_mass_kg() and lost_count() by the opening the grains left through
  /// (nozzle_tracker_options::orifice_radius_m).
  const lost_by_opening& lost_by_opening_kg() const noexcept { return by_opening_; }
  real wear_volume_m3() const noexcept { return wear_volume_m3_; }
  /// Grains of class c (fragments, adopt(), not counted: the count is of the grains that entered).
  std::size_t class_count(grain_class c) const {
    std::size_t n = 0;
    for (std::size_t k = 0; k < class_.size(); ++k) n += class_[k] == c && !(k < heir_.size() && heir_[k]);
    return n;
  }
  /// Grain `child` is a fragment of grain `parent` (dem::BreakageModel, coupling::GrainBreakage's
  /// heirs callback): it takes the parent's class and its side-inlet record. A parent not yet
  /// classed broke on a wall impact that this tracker has not taken yet (the breakage coupling
  /// comes first in a step); the tracker classes a grain's impacts before its water test, so the
  /// parent would have been class b, and so is its fragment.
  void adopt(id_t child, id_t parent) {
    const grain_class pc = grain_class_of(parent);
    cls(child) = pc == grain_class::unknown ? grain_class::b_wall_first : pc;
    passed_inlet(child) = parent < inlet_.size() ? inlet_[static_cast<std::size_t>(parent)] : 0;
    if (child >= heir_.size()) heir_.resize(static_cast<std::size_t>(child) + 1024, 0);
    heir_[static_cast<std::size_t>(child)] = 1;
  }
  /// The class of grain `id` so far (unknown for an id never seen or not yet classified).
  grain_class grain_class_of(id_t id) const noexcept {
    return id < class_.size() ? class_[static_cast<std::size_t>(id)] : grain_class::unknown;
  }
  /// Mean grain speed in axial bin b (NaN where no grain was sampled), and the bin centre.
  real mean_speed_m_s(std::size_t b) const {
    return speed_count_[b] ? speed_sum_[b] / static_cast<real>(speed_count_[b]) : std::nan("");
  }
  real bin_centre_m(std::size_t b) const { return p_.z_top_m + (static_cast<real>(b) + 0.5) * p_.axial_bin_m; }
  std::size_t bins() const noexcept { return speed_sum_.size(); }
  const nozzle_tracker_options& options() const noexcept { return p_; }

 private:
  struct last_mesh_impact {
    real t_s = -INFINITY;
    vec3 x_m = vec3::Zero();
  };
  last_mesh_impact& last_impact(id_t id) {
    if (id >= last_.size()) last_.resize(static_cast<std::size_t>(id) + 1024);
    return last_[static_cast<std::size_t>(id)];
  }
  char& passed_inlet(id_t id) {
    if (id >= inlet_.size()) inlet_.resize(static_cast<std::size_t>(id) + 1024, 0);
    return inlet_[static_cast<std::size_t>(id)];
  }
  grain_class& cls(id_t id) {
    if (id >= class_.size()) class_.resize(static_cast<std::size_t>(id) + 1024, grain_class::unknown);
    return class_[static_cast<std::size_t>(id)];
  }
  WearMap* wear_;
  InWater in_water_;
  nozzle_tracker_options p_;
  std::vector<dem::wall_impact> events_;
  std::vector<grain_class> class_;
  std::vector<char> remove_;
  std::vector<grain_exit> exits_;
  std::vector<logged_impact> log_;
  std::vector<last_mesh_impact> last_;
  long long same_impacts_ = 0;
  std::vector<real> speed_sum_;
  std::vector<long long> speed_count_;
  real exited_kg_ = 0, lost_kg_ = 0, wear_volume_m3_ = 0;
  std::size_t lost_ = 0;
  lost_by_opening by_opening_{};
  std::vector<char> inlet_;  ///< by grain id: its centre crossed the side inlet's outer opening
  std::vector<char> heir_;   ///< by grain id: a fragment of another grain (adopt())
  long long steps_ = 0;

  // ---- checkpoint: the classes, exits, axial bins, totals and step counter, and
  // the wear map the tracker fills (it is the tracker's output: saved and restored with it).
 public:
  void save(io::checkpoint_writer& w, const std::string& p) const {
    w.vector(p + ".class", class_);
    w.vector(p + ".exits", exits_);
    w.vector(p + ".impact_log", log_);
    std::vector<real> last(4 * last_.size());
    for (std::size_t k = 0; k < last_.size(); ++k)
      last[4 * k] = last_[k].t_s, last[4 * k + 1] = last_[k].x_m.x(), last[4 * k + 2] = last_[k].x_m.y(), last[4 * k + 3] = last_[k].x_m.z();
    w.vector(p + ".last_impact", last);
    w.value<long long>(p + ".same_impacts", same_impacts_);
    w.vector(p + ".speed_sum", speed_sum_);
    w.vector(p + ".speed_count", speed_count_);
    w.value<real>(p + ".exited_kg", exited_kg_);
    w.value<real>(p + ".lost_kg", lost_kg_);
    w.value<real>(p + ".wear_volume_m3", wear_volume_m3_);
    w.value<std::uint64_t>(p + ".lost", lost_);
    w.vector(p + ".lost_by_opening_kg", std::vector<real>{by_opening_.abrasive_inlet_kg, by_opening_.orifice_kg, by_opening_.through_wall_kg});
    w.vector(p + ".lost_by_opening_count",
             std::vector<std::uint64_t>{by_opening_.abrasive_inlet_count, by_opening_.orifice_count, by_opening_.through_wall_count});
    w.vector(p + ".passed_side_inlet", inlet_);
    w.vector(p + ".fragment", heir_);
    w.value<long long>(p + ".steps", steps_);
    wear_->save(w, p + ".wear");
  }
  /// Strong: the wear map is restored last, after every check of the tracker's own sections.
  void load(const io::checkpoint_reader& r, const std::string& p) {
    auto cl = r.vector<grain_class>(p + ".class");
    auto ex = r.vector<grain_exit>(p + ".exits");
    auto lg = r.vector<logged_impact>(p + ".impact_log");
    const auto last = r.vector<real>(p + ".last_impact");
    if (last.size() % 4) throw io_error(r.origin(), "nozzle tracker checkpoint: last impacts are not (t, x, y, z) records");
    const auto same = r.value<long long>(p + ".same_impacts");
    auto ss = r.vector<real>(p + ".speed_sum");
    auto sc = r.vector<long long>(p + ".speed_count");
    if (ss.size() != speed_sum_.size() || sc.size() != speed_count_.size())
      throw io_error(r.origin(), "nozzle tracker checkpoint has another number of axial bins");
    for (auto c : cl)
      if (static_cast<std::uint8_t>(c) > 2) throw io_error(r.origin(), "nozzle tracker checkpoint: unknown grain class");
    const real ek = r.value<real>(p + ".exited_kg"), lk = r.value<real>(p + ".lost_kg"), wv = r.value<real>(p + ".wear_volume_m3");
    const auto lost = r.value<std::uint64_t>(p + ".lost");
    const auto by = r.vector<real>(p + ".lost_by_opening_kg");
    if (by.size() != 3) throw io_error(r.origin(), "nozzle tracker checkpoint: lost mass by opening is not (inlet, orifice, wall)");
    const auto byn = r.vector<std::uint64_t>(p + ".lost_by_opening_count");
    if (byn.size() != 3) throw io_error(r.origin(), "nozzle tracker checkpoint: lost count by opening is not (inlet, orifice, wall)");
    if (byn[0] + byn[1] + byn[2] != lost)
      throw io_error(r.origin(), "nozzle tracker checkpoint: the lost counts by opening do not sum to the lost count");
    auto inl = r.vector<char>(p + ".passed_side_inlet");
    auto heir = r.vector<char>(p + ".fragment");
    const auto steps = r.value<long long>(p + ".steps");
    WearMap wear = *wear_;
    wear.load(r, p + ".wear");
    class_ = std::move(cl);
    exits_ = std::move(ex);
    log_ = std::move(lg);
    last_.assign(last.size() / 4, {});
    for (std::size_t k = 0; k < last_.size(); ++k) last_[k].t_s = last[4 * k], last_[k].x_m = vec3(last[4 * k + 1], last[4 * k + 2], last[4 * k + 3]);
    same_impacts_ = same;
    speed_sum_ = std::move(ss);
    speed_count_ = std::move(sc);
    exited_kg_ = ek;
    lost_kg_ = lk;
    wear_volume_m3_ = wv;
    lost_ = static_cast<std::size_t>(lost);
    by_opening_ = {by[0], by[1], by[2], static_cast<std::size_t>(byn[0]), static_cast<std::size_t>(byn[1]), static_cast<std::size_t>(byn[2])};
    inlet_ = std::move(inl);
    heir_ = std::move(heir);
    steps_ = steps;
    *wear_ = std::move(wear);
  }
};

}  // namespace awj::coupling
