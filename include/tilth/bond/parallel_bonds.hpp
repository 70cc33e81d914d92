#pragma once
// parallel_bonds: the BondModel of EDEM's "Hertz-Mindlin with Bonding" (Potyondy & Cundall
// 2004 parallel bond), docs/physics.md §4.2, acting in parallel with the contact law on the
// physical spheres (the contact law still acts whenever they overlap).
//
// Formation: at `formation_time` (the first force evaluation at or after it) every pair whose
// contact radii overlap, distance < m (r_i + r_j) with m the contact-radius multiplier, and
// whose materials have a bond family, gets a bond, stress-free. form_now() forms them at once;
// form_now(sim, families) forms some families first and the rest later (a composite).
// Members of one clump never bond to each other (they are one rigid body already); a member
// bonds to other particles with its body's mass and smallest principal moment (docs/physics.md §5.3).
// Update, each step, with the half-step velocities of velocity Verlet (so v dt is exactly the
// step's motion), A = pi R_B^2, J = pi R_B^4 / 2, I = J / 2:
//   F_n += -S_n A v_n dt,  F_t += -S_t A v_t dt,  M_n += -S_t J w_n dt,  M_t += -S_n I w_t dt,
// with v, w relative (i minus j) at the bond's centre, which divides the centre line in the
// ratio of the radii. The stored shear force and bending moment turn with the pair: by the
// rotation that takes last step's normal to this step's, then about the normal by the mean
// spin of the two spheres about it, so a bonded pair rotating rigidly carries its forces along
// unchanged (tested) and no component leaks out of the tangent plane.
// Failure (magnitudes of the shear force and both moments):
//   sigma_max = -F_n/A + |M_t| R_B / I >= sigma_c  (tension; F_n < 0 pulls, as P&C), or
//   tau_max   = |F_t|/A + |M_n| R_B / J >= tau_c   (shear);
// `normal_stress = magnitude` uses |F_n| instead (LIGGGHTS). A broken bond is gone for good.
// Optional dashpots (damping ratio zeta per family, off by default: EDEM has none):
//   -2 zeta sqrt(m* S_n A) v_n, -2 zeta sqrt(m* S_t A) v_t, and the same on the moments with
//   I* = I_i I_j / (I_i + I_j); they are not part of the stored (breaking) state.
// Bond indices follow the engine's spatial reordering (renumber).
//
// Speed (docs/performance.md): the intact bonds are kept as structure of arrays and updated in
// lane form (bond/bond_lanes.hpp), on the simulation's threads in two passes with no atomics:
// the bonds in chunks, each writing the forces for its two ends into its own slots; then the
// spheres in chunks, each summing its bonds' slots in bond order. Every sum runs in the same
// order whatever the thread count, so the result does not depend on it. A step without a break
// costs one pass over the failure masks; a break compacts the arrays (bonds() still lists every
// bond formed, in formation order).
#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <string>
#include <unordered_map>
#include <vector>

#include "tilth/bond/bond_lanes.hpp"
#include "tilth/bond/bond_table.hpp"
#include "tilth/core/chunk_schedule.hpp"
#include "tilth/core/errors.hpp"
#include "tilth/core/parameter_checks.hpp"
#include "tilth/core/particle_store.hpp"
#include "tilth/core/vec3.hpp"

namespace tilth {

struct bond_settings {
  double formation_time = 0.0;             ///< s
  double contact_radius_multiplier = 1.2;  ///< contact radius / physical radius (the study: 1.2)
  enum class stress { tension_signed, magnitude };
  stress normal_stress = stress::tension_signed;
  /// Refuse a time step above period / this (explicit integration of the stiffest bond), and
  /// warn above period / warn_steps_per_period.
  double min_steps_per_period = 10.0;
  double warn_steps_per_period = 20.0;
};

struct bond {
  std::uint32_t i = 0, j = 0;  ///< sphere indices (renumbered with the engine's sorting)
  std::int32_t family = 0;
  double radius = 0.0, area = 0.0, polar_moment = 0.0;  ///< R_B, A, J
  double normal_force = 0.0;                            ///< F_n on i along n (n from j to i); < 0 pulls
  vec3 shear_force = vec3::Zero();                      ///< on i
  double twist_moment = 0.0;                            ///< M_n on i along n
  vec3 bending_moment = vec3::Zero();                   ///< on i
  vec3 normal = vec3::UnitZ();                          ///< at the last update

  template <class Archive>
  void checkpoint(Archive& a) {
    a(i, j, family, radius, area, polar_moment, normal_force, shear_force, twist_moment, bending_moment, normal);
  }
};

enum class bond_failure { tension, shear };

struct bond_break_event {
  double time = 0.0;
  vec3 position = vec3::Zero();  ///< the bond centre
  bond_failure mode = bond_failure::tension;
  std::int32_t family = 0;
  std::uint32_t id_i = 0, id_j = 0;                ///< stable sphere ids
  double normal_stress = 0.0, shear_stress = 0.0;  ///< sigma_max, tau_max at failure (Pa)

  template <class Archive>
  void checkpoint(Archive& a) {
    a(time, position, mode, family, id_i, id_j, normal_stress, shear_stress);
  }
};

class parallel_bonds {
 public:
  parallel_bonds() = default;
  parallel_bonds(bond_table table, bond_settings settings) : table_(std::move(table)), settings_(settings) {
    check::non_negative("bond formation_time", settings_.formation_time);
    if (!(settings_.contact_radius_multiplier >= 1.0))
      throw parameter_error("contact_radius_multiplier", settings_.contact_radius_multiplier, "[1, inf)");
    check::positive("bond min_steps_per_period", settings_.min_steps_per_period);
    check::positive("bond warn_steps_per_period", settings_.warn_steps_per_period);
  }

  // ---- BondModel concept ----------------------------------------------------------------
  template <class Simulation>
  void add_forces(Simulation& sim) {
    if (!formed_ && sim.time() >= settings_.formation_time * (1.0 - 1e-12)) form_now(sim);
    if (!formed_) return;
    const bool moved = sim.step_count() != last_step_;  // the first evaluation of a run has no motion
    last_step_ = sim.step_count();
    int threads = 1;
    if constexpr (requires { sim.settings().threads; }) threads = std::max(1, sim.settings().threads);
    detail::bond_lane_settings lanes;
    lanes.time_step = moved ? sim.time_step() : 0.0;
    lanes.signed_tension = settings_.normal_stress == bond_settings::stress::tension_signed ? 1.0 : 0.0;
    particle_store& p = sim.particles();
    const std::size_t count = live_.size();
    output_.resize(count);
    const std::size_t bond_chunks = (count + bonds_per_chunk - 1) / bonds_per_chunk;
    schedule_.run(threads, bond_chunks, [&](std::size_t c) {
      const std::size_t end = std::min(count, (c + 1) * bonds_per_chunk);
      detail::bond_motion motion;
      for (std::size_t first = c * bonds_per_chunk; first < end; first += detail::bond_batch) {
        const std::size_t n = std::min(detail::bond_batch, end - first);
        gather(p, first, n, motion);
        if (moved)
          damped_ ? detail::update_bond_lanes<true, true>(live_, motion, output_, first, n, lanes)
                  : detail::update_bond_lanes<true, false>(live_, motion, output_, first, n, lanes);
        else
          damped_ ? detail::update_bond_lanes<false, true>(live_, motion, output_, first, n, lanes)
                  : detail::update_bond_lanes<false, false>(live_, motion, output_, first, n, lanes);
      }
    });
    const std::size_t spheres = end_start_.empty() ? 0 : end_start_.size() - 1;
    schedule_.run(threads, (spheres + spheres_per_chunk - 1) / spheres_per_chunk, [&](std::size_t c) {
      apply(p, c * spheres_per_chunk, std::min(spheres, (c + 1) * spheres_per_chunk));
    });
    // An OR of the flags' bits (1.0 is not all zero bits, 0.0 is): an integer reduction that
    // vectorises, where a sum of doubles is a serial chain of additions.
    std::uint64_t any = 0;
    const double* broken = output_.broken.data();
    for (std::size_t k = 0; k < count; ++k) any |= std::bit_cast<std::uint64_t>(broken[k]);
    if (any != 0) record_breaks(p, sim.time());
  }

  /// Forms the bonds now of every family not formed before; checks the time step against the
  /// bonds' natural periods.
  template <class Simulation>
  void form_now(Simulation& sim) {
    std::vector<int> families;
    for (std::size_t f = 0; f < table_.family_count(); ++f)
      if (!family_formed(static_cast<int>(f))) families.push_back(static_cast<int>(f));
    if (formed_ && families.empty()) return;
    form_now(sim, families);
  }
  /// Forms now the bonds of the listed families only, each family once, beside the bonds formed
  /// before (which keep their forces): a composite whose parts bond at different times (a straw
  /// bonded where it is made, the soil around it once consolidated). The new bonds follow the
  /// earlier ones in formation order.
  template <class Simulation>
  void form_now(Simulation& sim, const std::vector<int>& families) {
    const particle_store& p = sim.particles();
    if (table_.materials() == 0)
      throw parameter_error("bond table", "empty", "a table with the simulation's materials");
    families_formed_.resize(table_.family_count(), 0);
    std::vector<std::uint8_t> wanted(table_.family_count(), 0);
    for (const int f : families) {
      if (f < 0 || static_cast<std::size_t>(f) >= table_.family_count())
        throw parameter_error("bond family to form", f,
                              "[0, " + std::to_string(table_.family_count()) + "): a family of the table");
      if (families_formed_[static_cast<std::size_t>(f)])
        throw parameter_error("bond family to form", table_.parameters(f).family, "a family not formed before");
      wanted[static_cast<std::size_t>(f)] = 1;
    }
    find_bonds(p, wanted);
    for (std::size_t f = 0; f < wanted.size(); ++f) families_formed_[f] = families_formed_[f] || wanted[f];
    formed_ = true;
    last_step_ = sim.step_count();
    series_.push_back({sim.time(), live_.size()});
    check_time_step(p, sim.time_step());
  }
  /// Whether the family's bonds have been formed.
  [[nodiscard]] bool family_formed(int family) const noexcept {
    return family >= 0 && static_cast<std::size_t>(family) < families_formed_.size() &&
           families_formed_[static_cast<std::size_t>(family)] != 0;
  }

  /// The bonds' state through a checkpoint archive (io/checkpoint.hpp): the intact bonds with
  /// their forces, the broken ones, the events and counts. The table and settings are the
  /// program's (given to the constructor): a loading model has the same families.
  template <class Archive>
  void checkpoint(Archive& a) {
    a.expect("bond families", table_.family_count());
    live_.for_each_array([&](auto& values) { a(values); });
    a(output_.force_x, output_.force_y, output_.force_z, output_.torque_x, output_.torque_y, output_.torque_z);
    a(output_.broken, output_.normal_stress, output_.shear_stress, output_.bonds);
    a(end_start_, end_slot_, broken_, broken_index_, formed_family_, damped_, events_, series_, warnings_, formed_);
    a(last_step_, shortest_period_, families_formed_);
    if constexpr (Archive::loading) {
      bool even = true;
      live_.for_each_array([&](const auto& values) { even = even && values.size() == live_.size(); });
      for (const std::uint32_t slot : end_slot_) even = even && slot < 2 * live_.size();
      if (!even) a.fail("bond arrays of different lengths");
    }
  }

  /// Whether every bond joins spheres below n, is of a family of the table, and every sphere's
  /// bond ends lie below n (a loaded checkpoint's bonds fit its spheres and this model).
  [[nodiscard]] bool fits(std::size_t n) const {
    const auto family = [this](std::int32_t f) {
      return f >= 0 && static_cast<std::size_t>(f) < table_.family_count();
    };
    for (std::size_t k = 0; k < live_.size(); ++k)
      if (live_.i[k] >= n || live_.j[k] >= n || !family(live_.family[k])) return false;
    for (const bond& b : broken_)
      if (b.i >= n || b.j >= n || !family(-1 - b.family)) return false;
    for (const std::int32_t f : formed_family_)
      if (!family(f)) return false;
    for (const bond_break_event& e : events_)
      if (!family(e.family)) return false;
    if (end_start_.empty()) return live_.size() == 0;
    if (end_start_.size() > n + 1 || end_start_.front() != 0 || end_start_.back() != end_slot_.size()) return false;
    for (std::size_t s = 1; s < end_start_.size(); ++s)
      if (end_start_[s] < end_start_[s - 1]) return false;
    return true;
  }

  /// The sphere with old index k is now new_index[k].
  void renumber(const std::vector<std::uint32_t>& new_index) {
    for (std::size_t k = 0; k < live_.size(); ++k) {
      live_.i[k] = new_index[live_.i[k]];
      live_.j[k] = new_index[live_.j[k]];
    }
    for (bond& b : broken_) {
      b.i = new_index[b.i];
      b.j = new_index[b.j];
    }
    index_ends(new_index.size());
  }

  // ---- observing ------------------------------------------------------------------------
  [[nodiscard]] bool formed() const noexcept { return formed_; }
  /// Every bond formed, in formation order, as it is now (family < 0: broken, with its state at
  /// the break). A copy: the model keeps its bonds in another layout.
  [[nodiscard]] std::vector<bond> bonds() const {
    std::vector<bond> all(formed_family_.size());
    for (std::size_t k = 0; k < live_.size(); ++k) all[live_.formed_index[k]] = bond_at(k);
    for (std::size_t k = 0; k < broken_.size(); ++k) all[broken_index_[k]] = broken_[k];
    return all;
  }
  [[nodiscard]] std::size_t intact_count() const noexcept { return live_.size(); }
  [[nodiscard]] std::size_t intact_count(int family) const {
    return static_cast<std::size_t>(std::count(live_.family.begin(), live_.family.end(), family));
  }
  /// The largest share of its strength an intact bond of `family` carried at the last update,
  /// max(sigma_max / sigma_c, tau_max / tau_c) (1 breaks it); 0 without such bonds or before
  /// the first update since a break.
  [[nodiscard]] double strength_used(int family) const {
    if (output_.normal_stress.size() != live_.size() || family < 0 ||
        static_cast<std::size_t>(family) >= table_.family_count())
      return 0.0;
    const bond_parameters& f = table_.parameters(family);
    double used = 0.0;
    for (std::size_t k = 0; k < live_.size(); ++k)
      if (live_.family[k] == family)
        used = std::max({used, output_.normal_stress[k] / f.critical_normal_stress,
                         output_.shear_stress[k] / f.critical_shear_stress});
    return used;
  }
  [[nodiscard]] std::size_t formed_count(int family) const {
    return static_cast<std::size_t>(std::count(formed_family_.begin(), formed_family_.end(), family));
  }
  [[nodiscard]] const std::vector<bond_break_event>& break_events() const noexcept { return events_; }
  /// (time, intact bonds) at formation and after every step with a break.
  [[nodiscard]] const std::vector<std::pair<double, std::size_t>>& intact_series() const noexcept { return series_; }
  [[nodiscard]] const bond_table& table() const noexcept { return table_; }
  [[nodiscard]] const bond_settings& settings() const noexcept { return settings_; }
  /// Shortest natural period over the bonds (axial, shear, twist, bending), s; +inf without bonds.
  [[nodiscard]] double shortest_period() const noexcept { return shortest_period_; }
  [[nodiscard]] const std::vector<std::string>& warnings() const noexcept { return warnings_; }

  /// Natural periods of one bond between spheres i and j of the store, s (docs/physics.md §4.4):
  /// axial 2 pi sqrt(m*/(S_n A)); shear with the spheres free to turn, 2 pi sqrt(m*/(S_t A (1 + m* c^2/I*)));
  /// twist 2 pi sqrt(I*/(S_t J)); bending 2 pi sqrt(I*/(S_n I)). m and I are the bodies' for
  /// clump members (their smallest principal moment); the lever c is the mean radius for free
  /// spheres and, with a member at either end, the larger distance from a centre of mass to the
  /// bond's centre (the shortest period).
  [[nodiscard]] double bond_period(const particle_store& p, const bond& b) const {
    const bond_parameters& f = table_.parameters(b.family);
    const double m = 1.0 / (p.inverse_mass[b.i] + p.inverse_mass[b.j]);
    const double inertia = pair_inertia(p, b.i, b.j);
    double lever = 0.5 * (p.radius[b.i] + p.radius[b.j]);
    if (p.body[b.i] != no_body || p.body[b.j] != no_body) {
      const vec3 d = p.position[b.i] - p.position[b.j];
      const double fraction = p.radius[b.i] / (p.radius[b.i] + p.radius[b.j]);
      const vec3 centre = p.position[b.i] - fraction * d;  // divides the centre line in the ratio of the radii
      lever = std::max((centre - (p.position[b.i] - p.body_arm[b.i])).norm(),
                       (centre - (p.position[b.j] - p.body_arm[b.j])).norm());
    }
    const double two_pi = 2.0 * std::numbers::pi;
    const double axial = two_pi * std::sqrt(m / (f.normal_stiffness_per_area * b.area));
    const double shear =
        two_pi * std::sqrt(m / (f.shear_stiffness_per_area * b.area * (1.0 + m * lever * lever / inertia)));
    const double twist = two_pi * std::sqrt(inertia / (f.shear_stiffness_per_area * b.polar_moment));
    const double bending = two_pi * std::sqrt(inertia / (f.normal_stiffness_per_area * 0.5 * b.polar_moment));
    return std::min({axial, shear, twist, bending});
  }

 private:
  /// Finds the bonds of the families marked in `wanted` and appends them to the intact ones.
  void find_bonds(const particle_store& p, const std::vector<std::uint8_t>& wanted) {
    const std::size_t n = p.size();
    const double m = settings_.contact_radius_multiplier;
    double largest = 0.0;
    for (std::size_t k = 0; k < n; ++k) {
      largest = std::max(largest, p.radius[k]);
      if (!p.position[k].allFinite())
        throw parameter_error("sphere positions at bond formation", "not finite", "finite numbers (the run blew up)");
    }
    std::vector<bond> formed;
    if (n < 2 || !(largest > 0.0)) {
      index_ends(n);
      return;
    }
    // Uniform grid, cell = the longest bond reach: each pair is in the same or a neighbouring cell.
    const double cell = 2.0 * m * largest;
    auto key_of = [&](const vec3& x) {
      const auto c = [&](int d) { return static_cast<std::int64_t>(std::floor(x[d] / cell)); };
      return std::array<std::int64_t, 3>{c(0), c(1), c(2)};
    };
    auto hash = [](const std::array<std::int64_t, 3>& k) {
      return static_cast<std::uint64_t>(k[0] * 73856093LL ^ k[1] * 19349663LL ^ k[2] * 83492791LL);
    };
    std::unordered_map<std::uint64_t, std::vector<std::uint32_t>> grid;
    for (std::size_t k = 0; k < n; ++k) grid[hash(key_of(p.position[k]))].push_back(static_cast<std::uint32_t>(k));
    for (std::uint32_t i = 0; i < n; ++i) {
      const auto ki = key_of(p.position[i]);
      for (std::int64_t dx = -1; dx <= 1; ++dx)
        for (std::int64_t dy = -1; dy <= 1; ++dy)
          for (std::int64_t dz = -1; dz <= 1; ++dz) {
            const std::array<std::int64_t, 3> cell_key{ki[0] + dx, ki[1] + dy, ki[2] + dz};
            const auto it = grid.find(hash(cell_key));
            if (it == grid.end()) continue;
            for (std::uint32_t j : it->second) {
              if (j <= i) continue;
              // Only the spheres of this very cell: a bucket shared by two cells of the
              // neighbourhood (a hash clash) is visited twice, and gave some pairs two bonds.
              if (key_of(p.position[j]) != cell_key) continue;
              const int family = table_.family(p.material[i], p.material[j]);
              if (family < 0 || !wanted[static_cast<std::size_t>(family)]) continue;
              if (p.body[i] != no_body && p.body[i] == p.body[j]) continue;  // one rigid body already
              const vec3 d = p.position[i] - p.position[j];
              const double distance = d.norm();
              if (!(distance < m * (p.radius[i] + p.radius[j])) || !(distance > 0.0)) continue;
              bond b;
              b.i = i;
              b.j = j;
              b.family = family;
              b.radius = table_.bond_radius(family, p.radius[i], p.radius[j], m);
              b.area = std::numbers::pi * b.radius * b.radius;
              b.polar_moment = 0.5 * std::numbers::pi * std::pow(b.radius, 4);
              b.normal = d / distance;
              formed.push_back(b);
            }
          }
    }
    // Deterministic order whatever the hash map did: by (i, j).
    std::sort(formed.begin(), formed.end(),
              [](const bond& a, const bond& b) { return a.i != b.i ? a.i < b.i : a.j < b.j; });
    const std::size_t before = live_.size(), formed_before = formed_family_.size();
    if (formed_before + formed.size() > std::numeric_limits<std::uint32_t>::max() / 2)
      throw parameter_error("bonds formed", formed_before + formed.size(), "[0, 2^31): bond ends are 32-bit slots");
    for (const bond& b : formed) formed_family_.push_back(b.family);
    live_.for_each_array([&](auto& v) { v.resize(before + formed.size()); });
    for (std::size_t added = 0; added < formed.size(); ++added) {
      const bond& b = formed[added];
      const std::size_t k = before + added;
      const bond_parameters& f = table_.parameters(b.family);
      const double inertia_area = 0.5 * b.polar_moment;
      const double m = 1.0 / (p.inverse_mass[b.i] + p.inverse_mass[b.j]);
      const double inertia = pair_inertia(p, b.i, b.j);
      const double z = 2.0 * f.damping_ratio;
      damped_ = damped_ || f.damping_ratio > 0.0;
      live_.i[k] = b.i;
      live_.j[k] = b.j;
      live_.formed_index[k] = static_cast<std::uint32_t>(formed_before + added);
      live_.family[k] = b.family;
      live_.radius[k] = b.radius;
      live_.lever_fraction[k] = p.radius[b.i] / (p.radius[b.i] + p.radius[b.j]);
      live_.axial_stiffness[k] = f.normal_stiffness_per_area * b.area;
      live_.shear_stiffness[k] = f.shear_stiffness_per_area * b.area;
      live_.twist_stiffness[k] = f.shear_stiffness_per_area * b.polar_moment;
      live_.bending_stiffness[k] = f.normal_stiffness_per_area * inertia_area;
      live_.inverse_area[k] = 1.0 / b.area;
      live_.radius_over_inertia[k] = b.radius / inertia_area;
      live_.radius_over_polar[k] = b.radius / b.polar_moment;
      live_.normal_strength[k] = f.critical_normal_stress;
      live_.shear_strength[k] = f.critical_shear_stress;
      live_.axial_damping[k] = z * std::sqrt(m * live_.axial_stiffness[k]);
      live_.shear_damping[k] = z * std::sqrt(m * live_.shear_stiffness[k]);
      live_.twist_damping[k] = z * std::sqrt(inertia * live_.twist_stiffness[k]);
      live_.bending_damping[k] = z * std::sqrt(inertia * live_.bending_stiffness[k]);
      live_.normal_force[k] = live_.twist_moment[k] = 0.0;
      live_.shear_x[k] = live_.shear_y[k] = live_.shear_z[k] = 0.0;
      live_.bending_x[k] = live_.bending_y[k] = live_.bending_z[k] = 0.0;
      live_.normal_x[k] = b.normal[0];
      live_.normal_y[k] = b.normal[1];
      live_.normal_z[k] = b.normal[2];
    }
    index_ends(n);
  }

  /// I* = I_i I_j / (I_i + I_j) of the two spheres (bodies, for clump members).
  [[nodiscard]] static double pair_inertia(const particle_store& p, std::uint32_t i, std::uint32_t j) {
    return 1.0 / (1.0 / p.moment_of_inertia[i] + 1.0 / p.moment_of_inertia[j]);
  }

  /// The intact bond in slot k, in the public layout.
  [[nodiscard]] bond bond_at(std::size_t k) const {
    bond b;
    b.i = live_.i[k];
    b.j = live_.j[k];
    b.family = live_.family[k];
    b.radius = live_.radius[k];
    b.area = std::numbers::pi * b.radius * b.radius;
    b.polar_moment = 0.5 * std::numbers::pi * std::pow(b.radius, 4);
    b.normal_force = live_.normal_force[k];
    b.shear_force = vec3(live_.shear_x[k], live_.shear_y[k], live_.shear_z[k]);
    b.twist_moment = live_.twist_moment[k];
    b.bending_moment = vec3(live_.bending_x[k], live_.bending_y[k], live_.bending_z[k]);
    b.normal = vec3(live_.normal_x[k], live_.normal_y[k], live_.normal_z[k]);
    return b;
  }

  /// Each sphere's bond ends, in bond order (the order of the sums in apply).
  void index_ends(std::size_t spheres) {
    end_start_.assign(spheres + 1, 0);
    for (std::size_t k = 0; k < live_.size(); ++k) {
      ++end_start_[live_.i[k] + 1];
      ++end_start_[live_.j[k] + 1];
    }
    for (std::size_t s = 0; s < spheres; ++s) end_start_[s + 1] += end_start_[s];
    end_slot_.resize(2 * live_.size());
    std::vector<std::uint32_t> fill(end_start_.begin(), end_start_.end() - 1);
    for (std::size_t k = 0; k < live_.size(); ++k) {
      end_slot_[fill[live_.i[k]]++] = static_cast<std::uint32_t>(k);
      end_slot_[fill[live_.j[k]]++] = static_cast<std::uint32_t>(live_.size() + k);
    }
  }

  /// The batch's relative motion, lane k from bond first + k.
  void gather(const particle_store& p, std::size_t first, std::size_t n, detail::bond_motion& m) const {
    const vec3* x = p.position.data();
    const vec3* v = p.velocity.data();
    const vec3* w = p.angular_velocity.data();
    for (std::size_t k = 0; k < n; ++k) {
      const std::uint32_t i = live_.i[first + k], j = live_.j[first + k];
      m.dx[k] = x[i][0] - x[j][0];
      m.dy[k] = x[i][1] - x[j][1];
      m.dz[k] = x[i][2] - x[j][2];
      m.vx[k] = v[i][0] - v[j][0];
      m.vy[k] = v[i][1] - v[j][1];
      m.vz[k] = v[i][2] - v[j][2];
      m.wix[k] = w[i][0];
      m.wiy[k] = w[i][1];
      m.wiz[k] = w[i][2];
      m.wjx[k] = w[j][0];
      m.wjy[k] = w[j][1];
      m.wjz[k] = w[j][2];
    }
  }

  /// Adds the bonds' forces and torques to spheres [begin, end), each in bond order.
  void apply(particle_store& p, std::size_t begin, std::size_t end) const {
    const detail::bond_output& o = output_;
    const double *fx = o.force_x.data(), *fy = o.force_y.data(), *fz = o.force_z.data();
    const double *tx = o.torque_x.data(), *ty = o.torque_y.data(), *tz = o.torque_z.data();
    for (std::size_t s = begin; s < end; ++s) {
      // Summed in registers from the sphere's current values, in the same order as adding to the
      // store (the same bytes), without a store and reload per end.
      vec3 force = p.force[s], torque = p.torque[s];
      for (std::uint32_t e = end_start_[s]; e < end_start_[s + 1]; ++e) {
        const std::uint32_t slot = end_slot_[e];
        force += vec3(fx[slot], fy[slot], fz[slot]);
        torque += vec3(tx[slot], ty[slot], tz[slot]);
      }
      p.force[s] = force;
      p.torque[s] = torque;
    }
  }

  /// Logs this step's breaks and removes the broken bonds from the live arrays.
  void record_breaks(const particle_store& p, double time) {
    std::size_t kept = 0;
    for (std::size_t k = 0; k < live_.size(); ++k) {
      if (output_.broken[k] == 0.0) {
        if (kept != k) live_.for_each_array([&](auto& v) { v[kept] = v[k]; });
        ++kept;
        continue;
      }
      const bond_parameters& f = table_.parameters(live_.family[k]);
      bond b = bond_at(k);
      const double sigma = output_.normal_stress[k], tau = output_.shear_stress[k];
      bond_break_event e;
      e.time = time;
      const vec3 d = p.position[b.i] - p.position[b.j];
      e.position = p.position[b.j] + (1.0 - live_.lever_fraction[k]) * d;
      // Both at once: the criterion exceeded by the larger fraction names the mode.
      const bool tension_fails = sigma >= f.critical_normal_stress, shear_fails = tau >= f.critical_shear_stress;
      e.mode = tension_fails && (!shear_fails || sigma / f.critical_normal_stress >= tau / f.critical_shear_stress)
                   ? bond_failure::tension
                   : bond_failure::shear;
      e.family = b.family;
      e.id_i = p.id[b.i];
      e.id_j = p.id[b.j];
      e.normal_stress = sigma;
      e.shear_stress = tau;
      events_.push_back(e);
      b.family = -1 - b.family;  // broken, the family still recoverable
      broken_.push_back(b);
      broken_index_.push_back(live_.formed_index[k]);
    }
    live_.for_each_array([&](auto& v) { v.resize(kept); });
    index_ends(end_start_.size() - 1);
    series_.push_back({time, live_.size()});
  }

  void check_time_step(const particle_store& p, double dt) {
    shortest_period_ = std::numeric_limits<double>::infinity();
    for (std::size_t k = 0; k < live_.size(); ++k)
      shortest_period_ = std::min(shortest_period_, bond_period(p, bond_at(k)));
    if (live_.size() == 0) return;
    if (dt > shortest_period_ / settings_.min_steps_per_period)
      throw parameter_error("time_step", dt,
                            "(0, " + detail::format_number(shortest_period_ / settings_.min_steps_per_period) +
                                "] s: the stiffest bond's natural period " + detail::format_number(shortest_period_) +
                                " s / " + detail::format_number(settings_.min_steps_per_period));
    if (dt > shortest_period_ / settings_.warn_steps_per_period)
      warnings_.push_back("time step " + detail::format_number(dt) +
                          " s resolves the stiffest bond's natural period (" + detail::format_number(shortest_period_) +
                          " s) by only " + detail::format_number(shortest_period_ / dt) + " steps (fewer than " +
                          detail::format_number(settings_.warn_steps_per_period) + ")");
  }

  static constexpr std::size_t bonds_per_chunk = 16 * detail::bond_batch;
  static constexpr std::size_t spheres_per_chunk = 1024;

  bond_table table_;
  bond_settings settings_;
  detail::bond_arrays live_;                         ///< the intact bonds
  detail::bond_output output_;                       ///< their forces of the last evaluation
  std::vector<std::uint32_t> end_start_, end_slot_;  ///< per sphere, its bond-end slots (bond_output)
  std::vector<bond> broken_;                         ///< the broken bonds, as they were at the break
  std::vector<std::uint32_t> broken_index_;          ///< their formation indices
  std::vector<std::int32_t> formed_family_;
  chunk_schedule schedule_;
  bool damped_ = false;
  std::vector<bond_break_event> events_;
  std::vector<std::pair<double, std::size_t>> series_;
  std::vector<std::string> warnings_;
  bool formed_ = false;
  std::vector<std::uint8_t> families_formed_;  ///< by family: formed (form_now)
  std::uint64_t last_step_ = std::numeric_limits<std::uint64_t>::max();
  double shortest_period_ = std::numeric_limits<double>::infinity();
};

}  // namespace tilth
