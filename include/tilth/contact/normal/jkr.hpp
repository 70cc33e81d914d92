#pragma once
// JKR cohesion as EDEM's "Hertz-Mindlin with JKR Cohesion" (docs/physics.md §3.2), gamma the
// surface energy per surface (work of adhesion w = 2 gamma):
//   F_el(a) = (4 E*/(3 R*)) a^3 - 4 sqrt(pi gamma E*) a^{3/2},
//   delta(a) = a^2/R* - 2 sqrt(pi gamma a / E*).
// The contact radius comes from the overlap on the stable (large-a) branch: with s = sqrt(a),
// s^4 - 2 c R* s - R* delta = 0 (c = sqrt(pi gamma / E*)), a convex quartic in s solved by
// Newton from a bracket on the right of the root, so it converges monotonically and cannot
// leave the branch (no NaN for any overlap the law accepts); a pair in contact starts from its
// last step's root (history::root), a step or two from this one's.
// Checks the tests make: zero-load overlap a_0^2/(3 R*) with a_0^3 = 9 pi gamma R*^2 / E*;
// F(0) = -(8/3) pi gamma R*; minimum -3 pi gamma R* (note: EDEM's documented pull-out,
// (3/2) pi gamma R*, is off by 2 from its own force law, docs/physics.md §3.2).
//
// Conventions (`form`):
//   edem (default): the same curve on approach and retraction, attraction across a gap down
//     to delta_c = a_c^2/R* - 2 sqrt(pi gamma a_c/E*), a_c^3 = (9 pi gamma R*^2/(2 E*))(3/4 - 1/sqrt 2);
//     below delta_c no force;
//   lammps: a contact forms only on touching (delta >= 0) and is released at the overlap of the
//     force minimum (LAMMPS `pair granular jkr`, delta_po = cbrt(3 pi^2/16) (R gamma^2/E^2)^{1/3}).
// Friction and rolling caps (`friction_cap`): repulsive (default) uses the repulsive term
// (4 E*/(3 R*)) a^3, the literal reading of EDEM's "positive repulsive part"; thornton uses
// |F_el + 2 F_pulloff| with F_pulloff = 3 pi gamma R* (LAMMPS, Thornton 1991).
// Damping and the Mindlin stiffness use the JKR contact radius a: S_n = 2 E* a, S_t = 8 G* a.
// With gamma = 0 the law is Hertz exactly.
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "tilth/contact/roles.hpp"
#include "tilth/core/contact_kinematics.hpp"
#include "tilth/core/inline.hpp"
#include "tilth/integrate/time_step.hpp"
#include "tilth/material/pair_parameters.hpp"

namespace tilth {

struct jkr {
  using role = roles::normal;
  struct history {
    bool touched = false;  ///< lammps convention: the pair has touched since it last let go
    double root = 0.0;     ///< sqrt(a) of the pair's last evaluation (0: none), Newton's warm start

    template <class Archive>
    void checkpoint(Archive& a) {
      a(touched, root);
    }
  };
  enum class convention { edem, lammps };
  enum class friction_cap { repulsive, thornton };

  convention form = convention::edem;
  friction_cap cap = friction_cap::repulsive;

  /// delta = coefficient * (pi gamma / E*)^{2/3} R*^{1/3} at a = alpha (pi gamma R*^2 / E*)^{1/3}:
  /// coefficient = alpha^2 - 2 sqrt(alpha).
  [[nodiscard]] static double overlap_coefficient(double alpha) { return alpha * alpha - 2.0 * std::sqrt(alpha); }
  /// EDEM's release point: alpha_c^3 = (9/2)(3/4 - 1/sqrt 2).
  [[nodiscard]] static double edem_release_coefficient() {
    static const double c = overlap_coefficient(std::cbrt(4.5 * (0.75 - 1.0 / std::numbers::sqrt2)));
    return c;
  }
  /// The force minimum: alpha^3 = 9/4.
  [[nodiscard]] static double force_minimum_coefficient() {
    static const double c = overlap_coefficient(std::cbrt(2.25));
    return c;
  }

  /// The overlap below which the pair lets go (negative: a gap), per convention.
  [[nodiscard]] TILTH_INLINE double release_overlap(const pair_parameters& p, double effective_radius) const {
    if (!(p.surface_energy > 0.0)) return 0.0;
    const double scale =
        std::cbrt(std::pow(std::numbers::pi * p.surface_energy / p.effective_youngs_modulus, 2.0) * effective_radius);
    return (form == convention::edem ? edem_release_coefficient() : force_minimum_coefficient()) * scale;
  }

  /// Whether a pair at `overlap` < 0 (a gap) lies beyond the release gap, without a cube root:
  /// overlap < k s with k < 0 and s^3 = (pi gamma / E*)^2 R*, so -overlap > |k| s exactly when
  /// (-overlap)^3 > |k|^3 (pi gamma / E*)^2 R*. (The pair loop meets a gap in most of its pairs; the
  /// cube root was a fifth of a JKR soil run.)
  [[nodiscard]] TILTH_INLINE bool beyond_release(const pair_parameters& p, double effective_radius,
                                                 double overlap) const {
    const double gap = -overlap;
    return gap * gap * gap > release_gap_cubed(p, effective_radius);
  }

  /// Whether spheres r_i, r_j (r_j = +inf: a wall) whose surfaces are `gap` > 0 apart are beyond
  /// the release gap: gap >= interaction_range(), without its cube root (beyond_release()).
  [[nodiscard]] TILTH_INLINE bool beyond_reach(const pair_parameters& p, double radius_i, double radius_j,
                                               double gap) const {
    if (!(p.surface_energy > 0.0)) return true;
    const double r = std::isinf(radius_j) ? radius_i : radius_i * radius_j / (radius_i + radius_j);
    return gap * gap * gap >= release_gap_cubed(p, r);
  }

  /// Reach beyond touching: the release gap, for spheres r_i, r_j (r_j = +inf: a wall).
  [[nodiscard]] TILTH_INLINE double interaction_range(const pair_parameters& p, double radius_i,
                                                      double radius_j) const {
    if (!(p.surface_energy > 0.0)) return 0.0;
    const double r = std::isinf(radius_j) ? radius_i : radius_i * radius_j / (radius_i + radius_j);
    return -release_overlap(p, r);
  }

  /// Speed a pair of effective mass m* can gain from the adhesion alone: the work over the well,
  /// bounded by 3 pi gamma R* (the largest pull) times its width (release gap to zero-load
  /// overlap). The engine adds it to the impact speed of its time-step estimate.
  [[nodiscard]] double capture_speed(const pair_parameters& p, double effective_radius, double effective_mass) const {
    if (!(p.surface_energy > 0.0)) return 0.0;
    const double a0 = std::cbrt(9.0 * std::numbers::pi * p.surface_energy * effective_radius * effective_radius /
                                p.effective_youngs_modulus);
    const double width = a0 * a0 / (3.0 * effective_radius) - release_overlap(p, effective_radius);
    const double work = 3.0 * std::numbers::pi * p.surface_energy * effective_radius * width;
    return std::sqrt(2.0 * work / effective_mass);
  }

  /// Elastic contact duration for the stable time step: the Hertz estimate at the impact speed
  /// plus the capture speed, since the adhesion accelerates the pair by itself.
  [[nodiscard]] double contact_duration(const pair_parameters& p, double effective_radius, double effective_mass,
                                        double impact_speed) const {
    const double speed = impact_speed + capture_speed(p, effective_radius, effective_mass);
    if (!(speed > 0.0)) return std::numeric_limits<double>::infinity();
    return hertz_contact_time(effective_mass, effective_radius, p.effective_youngs_modulus, speed);
  }

  /// a(delta) on the stable branch; delta must be at or above the branch's turning point.
  /// `guess` > 0, s = sqrt(a) of the pair's last step, starts the iteration near the root: from a
  /// point right of the turning point (where f' > 0) one Newton step lands at or right of the
  /// root, f being convex, and the monotone iteration goes on from there (a contact moves little
  /// in a step: a step or two instead of five to eight, and no cube root).
  [[nodiscard]] static double contact_radius(double overlap, double effective_radius, double youngs,
                                             double surface_energy, double guess = 0.0) {
    if (!(surface_energy > 0.0)) return overlap > 0.0 ? std::sqrt(effective_radius * overlap) : 0.0;
    const double s = contact_root(overlap, effective_radius, youngs, surface_energy, guess);
    return s * s;
  }

  /// s = sqrt(a) of contact_radius().
  [[nodiscard]] static double contact_root(double overlap, double effective_radius, double youngs,
                                           double surface_energy, double guess = 0.0) {
    if (!(surface_energy > 0.0)) return overlap > 0.0 ? std::sqrt(std::sqrt(effective_radius * overlap)) : 0.0;
    const double c = std::sqrt(std::numbers::pi * surface_energy / youngs);
    const double rc2 = 2.0 * c * effective_radius;
    const double turn_cubed = 0.5 * c * effective_radius;  // s_turn^3: f'(s_turn) = 0
    const auto f = [&](double s) { return s * s * s * s - rc2 * s - effective_radius * overlap; };
    double s = std::sqrt(std::sqrt(effective_radius * std::abs(overlap)));
    if (guess > 0.0 && guess * guess * guess > turn_cubed) {
      s = guess;
      const double value = f(s);
      if (value < 0.0) s -= value / (4.0 * s * s * s - rc2);  // left of the root: one step to its right
    }
    // The turning point (a cube root) only where the start or an iterate would lie left of it.
    if (s * s * s < turn_cubed) s = std::cbrt(turn_cubed);
    for (int k = 0; k < 64 && f(s) < 0.0; ++k) s *= 2.0;  // f convex: right of the root now
    for (int k = 0; k < 60; ++k) {
      const double slope = 4.0 * s * s * s - rc2;
      if (!(slope > 0.0)) break;
      double next = s - f(s) / slope;
      if (next * next * next < turn_cubed) next = std::cbrt(turn_cubed);
      if (!(next < s)) break;  // monotone from the right: done when it no longer decreases
      s = next;
    }
    return s;
  }

  TILTH_INLINE normal_result operator()(const contact_kinematics& k, const pair_parameters& p, history& h) const {
    const double R = k.effective_radius, E = p.effective_youngs_modulus, gamma = p.surface_energy;
    const double delta = k.overlap;
    if (!(gamma > 0.0)) {  // Hertz
      h.touched = delta > 0.0;
      if (!(delta > 0.0)) return {};
      const double elastic = (4.0 / 3.0) * E * std::sqrt(R * delta) * delta;
      return finish(k, p, std::sqrt(R * delta), elastic, elastic);
    }
    if (form == convention::lammps) {
      if (!h.touched && delta < 0.0) return {};
      h.touched = true;
    }
    // An overlapping pair is always in range: the release test only for a gap.
    if (delta < 0.0 && beyond_release(p, R, delta)) {
      h.touched = false;
      h.root = 0.0;
      return {};
    }
    h.root = contact_root(delta, R, E, gamma, h.root);
    const double a = h.root * h.root;
    const double a_cubed = a * a * a;
    const double repulsive = (4.0 * E / (3.0 * R)) * a_cubed;
    const double elastic = repulsive - 4.0 * std::sqrt(std::numbers::pi * gamma * E * a_cubed);
    const double pulloff = 3.0 * std::numbers::pi * gamma * R;
    return finish(k, p, a, elastic, cap == friction_cap::repulsive ? repulsive : std::abs(elastic + 2.0 * pulloff));
  }

  /// The same in lane form (the engine's vectorised pair and wall loops), the settings as numbers.
  /// The contact radius takes a fixed number of Newton steps from the pair's last root (a contact
  /// moves little in a step, so the last of them is already at the root); a lane whose pair has
  /// no root yet (a new contact), or whose root may still be off by more than 1e-13 after the last
  /// step, declines, and the engine evaluates that contact with operator(), which iterates to
  /// convergence. The forces equal operator()'s within 1e-11 of the pull-off force
  /// (tests/validation/jkr_test.cpp).
  static constexpr bool lanes_may_decline = true;
  static constexpr int lane_newton_steps = 3;
  using lane_history = lane_vectors<1>;  ///< x: history::root, y: history::touched (1 or 0)
  static lane_history to_lanes(const history& h) { return {lane_vec3{h.root, h.touched ? 1.0 : 0.0, 0.0}}; }
  static void from_lanes(const lane_history& l, history& h) {
    h.root = l[0].x;
    h.touched = l[0].y != 0.0;
  }
  struct lane_settings {
    double lammps;         ///< 1 for convention::lammps, 0 for edem
    double thornton;       ///< 1 for friction_cap::thornton, 0 for repulsive
    double release_cubed;  ///< -k^3, k the convention's release coefficient (release_gap_cubed)
  };
  [[nodiscard]] lane_settings settings_for_lanes() const {
    const double k = form == convention::edem ? edem_release_coefficient() : force_minimum_coefficient();
    return {weight_of(form == convention::lammps), weight_of(cap == friction_cap::thornton), -(k * k * k)};
  }
  TILTH_INLINE normal_result evaluate(const lane_kinematics& k, const pair_parameters& p, lane_history& h,
                                      const lane_settings& st) const {
    const double R = k.effective_radius, E = p.effective_youngs_modulus, gamma = p.surface_energy;
    const double delta = k.overlap, root_before = h[0].x, touched_before = h[0].y;
    const bool cohesive = gamma > 0.0;
    // As operator(): a lammps pair that has not touched since it let go waits for touching; a
    // pair past the release gap lets go.
    const bool waiting = (st.lammps - touched_before > 0.5) & (delta < 0.0);
    const double ratio = std::numbers::pi * gamma / E;
    const bool beyond = (delta < 0.0) & (-delta * delta * delta > st.release_cubed * ratio * ratio * R);
    const bool acting = !waiting & !beyond;
    // Newton on f(s) = s^4 - 2 c R* s - R* delta from the last root: the first step from either
    // side of the root lands on its right (f convex right of the turning point, where the last
    // root lies), the later ones descend to it.
    const double rc2 = 2.0 * std::sqrt(ratio) * R, r_delta = R * delta;
    const auto newton = [rc2, r_delta](double x) {
      const double x2 = x * x;
      return x - (x2 * x2 - rc2 * x - r_delta) / (4.0 * x2 * x - rc2);
    };
    const bool started = (root_before > 0.0) & (4.0 * root_before * root_before * root_before > rc2);
    double s = started ? newton(root_before) : root_before;  // from either side of the root to its right
    double moved = 0.0;
    for (int step = 1; step < lane_newton_steps; ++step) {  // descending to the root
      const double next = newton(s);
      moved = next < s ? s - next : 0.0;
      s = next < s ? next : s;
    }
    // Newton's error after its last step is about (f''/2f') moved^2 = 6 s^2 moved^2 / f'(s): to
    // 1e-13 of s, or the lane declines.
    const double slope = 4.0 * s * s * s - rc2;
    const bool converged = started & (6.0 * s * s * moved * moved <= 1e-13 * s * slope);
    const double a_jkr = s * s;
    const double a_cubed = a_jkr * a_jkr * a_jkr;
    const double repulsive = (4.0 * E / (3.0 * R)) * a_cubed;
    const double elastic_jkr = repulsive - 4.0 * std::sqrt(std::numbers::pi * gamma * E * a_cubed);
    const double pulloff = 3.0 * std::numbers::pi * gamma * R;
    const double cap_jkr = st.thornton * std::abs(elastic_jkr + 2.0 * pulloff) + (1.0 - st.thornton) * repulsive;
    // Without surface energy, Hertz as operator() computes it.
    const double hertz_overlap = delta > 0.0 ? delta : 0.0;
    const double a_hertz = std::sqrt(R * hertz_overlap);
    const double elastic_hertz = (4.0 / 3.0) * E * a_hertz * hertz_overlap;

    // Two-way selects one after another (a nested one makes a many-way merge that GCC's
    // vectoriser does not if-convert).
    const bool on = (cohesive & acting) | (!cohesive & (delta > 0.0));  // a select of bools would not vectorise
    double a = cohesive ? a_jkr : a_hertz;
    a = on ? a : 0.0;
    double elastic = cohesive ? elastic_jkr : elastic_hertz;
    elastic = on ? elastic : 0.0;
    double friction_force = cohesive ? cap_jkr : elastic_hertz;
    friction_force = on ? friction_force : 0.0;
    const double damping_root = std::sqrt(a * k.effective_mass);
    double damping = -p.normal_damping_per_root * damping_root * k.normal_velocity;
    damping = on ? damping : 0.0;
    const double touched_after = touched_before > st.lammps ? touched_before : st.lammps;
    double root_out = waiting ? root_before : s;
    root_out = beyond ? 0.0 : root_out;
    h[0].x = cohesive ? root_out : root_before;
    double touched_out = waiting ? touched_before : touched_after;
    touched_out = beyond ? 0.0 : touched_out;
    const double touched_hertz = delta > 0.0 ? 1.0 : 0.0;
    h[0].y = cohesive ? touched_out : touched_hertz;
    normal_result n{elastic + damping, elastic, a, damping_root, friction_force > 0.0 ? friction_force : 0.0};
    n.declined = (cohesive & acting & !converged) ? 1.0 : 0.0;
    return n;
  }

 private:
  /// The cube of the release gap, |k|^3 (pi gamma / E*)^2 R* (k < 0 the convention's coefficient).
  [[nodiscard]] TILTH_INLINE double release_gap_cubed(const pair_parameters& p, double effective_radius) const {
    const double k = form == convention::edem ? edem_release_coefficient() : force_minimum_coefficient();
    const double ratio = std::numbers::pi * p.surface_energy / p.effective_youngs_modulus;
    return -(k * k * k) * ratio * ratio * effective_radius;
  }

  TILTH_INLINE static normal_result finish(const contact_kinematics& k, const pair_parameters& p, double a,
                                           double elastic, double friction_force) {
    const double damping_root = std::sqrt(a * k.effective_mass);
    const double damping = -p.normal_damping_per_root * damping_root * k.normal_velocity;
    return {elastic + damping, elastic, a, damping_root, std::max(friction_force, 0.0)};
  }
};

}  // namespace tilth
