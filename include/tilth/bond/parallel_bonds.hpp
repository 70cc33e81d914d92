#pragma once
// parallel_bonds: the BondModel of EDEM's "Hertz-Mindlin with Bonding" (Potyondy & Cundall
// 2004 parallel bond), docs/physics.md §4.2, acting in parallel with the contact law on the
// physical spheres (the contact law still acts whenever they overlap).
//
// Formation: at `formation_time` (the first force evaluation at or after it) every pair whose
// contact radii overlap, distance < m (r_i + r_j) with m the contact-radius multiplier, and
// whose materials have a bond family, gets a bond, stress-free. form_now() forms them at once.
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
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <string>
#include <unordered_map>
#include <vector>

#include "tilth/bond/bond_table.hpp"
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
};

enum class bond_failure { tension, shear };

struct bond_break_event {
  double time = 0.0;
  vec3 position = vec3::Zero();  ///< the bond centre
  bond_failure mode = bond_failure::tension;
  std::int32_t family = 0;
  std::uint32_t id_i = 0, id_j = 0;                ///< stable sphere ids
  double normal_stress = 0.0, shear_stress = 0.0;  ///< sigma_max, tau_max at failure (Pa)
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
    particle_store& p = sim.particles();
    if (!formed_ && sim.time() >= settings_.formation_time * (1.0 - 1e-12)) form_now(sim);
    if (!formed_) return;
    const bool moved = sim.step_count() != last_step_;  // the first evaluation of a run has no motion
    last_step_ = sim.step_count();
    const double dt = moved ? sim.time_step() : 0.0;
    std::size_t broken = 0;
    for (bond& b : bonds_) {
      if (b.family < 0) continue;
      if (update(b, p, dt, sim.time())) ++broken;
    }
    if (broken) {
      intact_ -= broken;
      series_.push_back({sim.time(), intact_});
    }
  }

  /// Forms the bonds now (once); checks the time step against the bonds' natural periods.
  template <class Simulation>
  void form_now(Simulation& sim) {
    if (formed_) return;
    const particle_store& p = sim.particles();
    if (table_.materials() == 0)
      throw parameter_error("bond table", "empty", "a table with the simulation's materials");
    find_bonds(p);
    formed_ = true;
    last_step_ = sim.step_count();
    intact_ = bonds_.size();
    series_.push_back({sim.time(), intact_});
    check_time_step(p, sim.time_step());
  }

  /// The sphere with old index k is now new_index[k].
  void renumber(const std::vector<std::uint32_t>& new_index) {
    for (bond& b : bonds_) {
      b.i = new_index[b.i];
      b.j = new_index[b.j];
    }
  }

  // ---- observing ------------------------------------------------------------------------
  [[nodiscard]] bool formed() const noexcept { return formed_; }
  [[nodiscard]] const std::vector<bond>& bonds() const noexcept { return bonds_; }  ///< family < 0: broken
  [[nodiscard]] std::size_t intact_count() const noexcept { return intact_; }
  [[nodiscard]] std::size_t intact_count(int family) const {
    std::size_t n = 0;
    for (const bond& b : bonds_) n += b.family == family ? 1 : 0;
    return n;
  }
  [[nodiscard]] std::size_t formed_count(int family) const {
    std::size_t n = 0;
    for (std::size_t k = 0; k < bonds_.size(); ++k) n += formed_family_[k] == family ? 1 : 0;
    return n;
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
  /// twist 2 pi sqrt(I*/(S_t J)); bending 2 pi sqrt(I*/(S_n I)).
  [[nodiscard]] double bond_period(const particle_store& p, const bond& b) const {
    const bond_parameters& f = table_.parameters(b.family);
    const double m = 1.0 / (p.inverse_mass[b.i] + p.inverse_mass[b.j]);
    const double inertia = 1.0 / (p.inverse_moment_of_inertia[b.i] + p.inverse_moment_of_inertia[b.j]);
    const double lever = 0.5 * (p.radius[b.i] + p.radius[b.j]);
    const double two_pi = 2.0 * std::numbers::pi;
    const double axial = two_pi * std::sqrt(m / (f.normal_stiffness_per_area * b.area));
    const double shear =
        two_pi * std::sqrt(m / (f.shear_stiffness_per_area * b.area * (1.0 + m * lever * lever / inertia)));
    const double twist = two_pi * std::sqrt(inertia / (f.shear_stiffness_per_area * b.polar_moment));
    const double bending = two_pi * std::sqrt(inertia / (f.normal_stiffness_per_area * 0.5 * b.polar_moment));
    return std::min({axial, shear, twist, bending});
  }

 private:
  void find_bonds(const particle_store& p) {
    const std::size_t n = p.size();
    const double m = settings_.contact_radius_multiplier;
    double largest = 0.0;
    for (std::size_t k = 0; k < n; ++k) largest = std::max(largest, p.radius[k]);
    if (n < 2 || !(largest > 0.0)) return;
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
            const auto it = grid.find(hash({ki[0] + dx, ki[1] + dy, ki[2] + dz}));
            if (it == grid.end()) continue;
            for (std::uint32_t j : it->second) {
              if (j <= i) continue;
              const auto kj = key_of(p.position[j]);
              if (std::abs(kj[0] - ki[0]) > 1 || std::abs(kj[1] - ki[1]) > 1 || std::abs(kj[2] - ki[2]) > 1)
                continue;  // hash clash
              const int family = table_.family(p.material[i], p.material[j]);
              if (family < 0) continue;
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
              bonds_.push_back(b);
            }
          }
    }
    // Deterministic order whatever the hash map did: by (i, j).
    std::sort(bonds_.begin(), bonds_.end(),
              [](const bond& a, const bond& b) { return a.i != b.i ? a.i < b.i : a.j < b.j; });
    formed_family_.clear();
    for (const bond& b : bonds_) formed_family_.push_back(b.family);
  }

  void check_time_step(const particle_store& p, double dt) {
    shortest_period_ = std::numeric_limits<double>::infinity();
    for (const bond& b : bonds_) shortest_period_ = std::min(shortest_period_, bond_period(p, b));
    if (bonds_.empty()) return;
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

  /// Rotates v by the rotation that takes unit a to unit b (Rodrigues; identity if a = b).
  static vec3 rotate_between(const vec3& v, const vec3& a, const vec3& b) {
    const vec3 axis = a.cross(b);
    const double s = axis.norm(), c = a.dot(b);
    if (!(s > 1e-300)) return v;
    const vec3 k = axis / s;
    return v * c + k.cross(v) * s + k * (k.dot(v) * (1.0 - c));
  }
  static vec3 rotate_about(const vec3& v, const vec3& unit_axis, double angle) {
    if (angle == 0.0) return v;
    const double c = std::cos(angle), s = std::sin(angle);
    return v * c + unit_axis.cross(v) * s + unit_axis * (unit_axis.dot(v) * (1.0 - c));
  }

  /// Updates one bond and applies its forces; returns true when it breaks.
  bool update(bond& b, particle_store& p, double dt, double time) {
    const bond_parameters& f = table_.parameters(b.family);
    const std::uint32_t i = b.i, j = b.j;
    const vec3 d = p.position[i] - p.position[j];
    const double distance = d.norm();
    const vec3 n = d / distance;
    // The step's motion is resolved in the mid-step frame (second order: a pair that only turns
    // is not stretched); the stored vectors live in the current tangent plane.
    const vec3 mid = dt > 0.0 ? vec3((b.normal + n).normalized()) : n;
    const double lever_i = distance * p.radius[i] / (p.radius[i] + p.radius[j]);
    const double lever_j = distance - lever_i;
    const vec3 wi = p.angular_velocity[i], wj = p.angular_velocity[j];
    const vec3 v_rel = p.velocity[i] - p.velocity[j];
    const double v_n = v_rel.dot(mid);
    const vec3 v_t = v_rel - v_n * mid + mid.cross(lever_i * wi + lever_j * wj);
    const vec3 w_rel = wi - wj;
    const double w_n = w_rel.dot(mid);
    const vec3 w_t = w_rel - w_n * mid;
    if (dt > 0.0) {
      // Turn the stored tangential vectors with the pair, then increment.
      const double spin = 0.5 * (wi + wj).dot(mid) * dt;
      b.shear_force = rotate_about(rotate_between(b.shear_force, b.normal, n), n, spin);
      b.bending_moment = rotate_about(rotate_between(b.bending_moment, b.normal, n), n, spin);
      b.shear_force -= b.shear_force.dot(n) * n;
      b.bending_moment -= b.bending_moment.dot(n) * n;
      const double inertia_area = 0.5 * b.polar_moment;
      b.normal_force -= f.normal_stiffness_per_area * b.area * v_n * dt;
      b.shear_force -= (f.shear_stiffness_per_area * b.area * dt) * v_t;
      b.twist_moment -= f.shear_stiffness_per_area * b.polar_moment * w_n * dt;
      b.bending_moment -= (f.normal_stiffness_per_area * inertia_area * dt) * w_t;
      b.shear_force -= b.shear_force.dot(n) * n;
      b.bending_moment -= b.bending_moment.dot(n) * n;
      b.normal = n;
    }
    // Failure.
    const double inertia_area = 0.5 * b.polar_moment;
    const double axial =
        settings_.normal_stress == bond_settings::stress::magnitude ? std::abs(b.normal_force) : -b.normal_force;
    const double sigma = axial / b.area + b.bending_moment.norm() * b.radius / inertia_area;
    const double tau = b.shear_force.norm() / b.area + std::abs(b.twist_moment) * b.radius / b.polar_moment;
    const bool tension_fails = sigma >= f.critical_normal_stress, shear_fails = tau >= f.critical_shear_stress;
    if (tension_fails || shear_fails) {
      bond_break_event e;
      e.time = time;
      e.position = p.position[j] + lever_j * n;
      // Both at once: the criterion exceeded by the larger fraction names the mode.
      e.mode = tension_fails && (!shear_fails || sigma / f.critical_normal_stress >= tau / f.critical_shear_stress)
                   ? bond_failure::tension
                   : bond_failure::shear;
      e.family = b.family;
      e.id_i = p.id[i];
      e.id_j = p.id[j];
      e.normal_stress = sigma;
      e.shear_stress = tau;
      events_.push_back(e);
      b.family = -1 - b.family;  // broken, the family still recoverable
      return true;
    }
    vec3 force = b.normal_force * n + b.shear_force;
    vec3 twist = b.twist_moment * n;
    vec3 bending = b.bending_moment;
    if (f.damping_ratio > 0.0) {
      const double m = 1.0 / (p.inverse_mass[i] + p.inverse_mass[j]);
      const double inertia = 1.0 / (p.inverse_moment_of_inertia[i] + p.inverse_moment_of_inertia[j]);
      const double z = 2.0 * f.damping_ratio;
      force -= z * std::sqrt(m * f.normal_stiffness_per_area * b.area) * v_n * n +
               z * std::sqrt(m * f.shear_stiffness_per_area * b.area) * v_t;
      twist -= z * std::sqrt(inertia * f.shear_stiffness_per_area * b.polar_moment) * w_n * n;
      bending -= z * std::sqrt(inertia * f.normal_stiffness_per_area * inertia_area) * w_t;
    }
    const vec3 shear = force - force.dot(n) * n;
    p.force[i] += force;
    p.force[j] -= force;
    p.torque[i] += -lever_i * n.cross(shear) + twist + bending;
    p.torque[j] += -lever_j * n.cross(shear) - twist - bending;
    return false;
  }

  bond_table table_;
  bond_settings settings_;
  std::vector<bond> bonds_;
  std::vector<std::int32_t> formed_family_;
  std::vector<bond_break_event> events_;
  std::vector<std::pair<double, std::size_t>> series_;
  std::vector<std::string> warnings_;
  std::size_t intact_ = 0;
  bool formed_ = false;
  std::uint64_t last_step_ = std::numeric_limits<std::uint64_t>::max();
  double shortest_period_ = std::numeric_limits<double>::infinity();
};

}  // namespace tilth
