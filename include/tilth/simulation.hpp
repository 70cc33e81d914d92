#pragma once
// simulation<ContactLaw, BondModel, Integrator, NeighbourSearch>: the step loop.
//
// Each step: the integrator's first half (kick and drift), the walls move, the neighbour
// search updates its pair list (contact history follows the pairs across rebuilds), the
// pair loop and the wall loop evaluate the contact law, the bond model adds its forces, and
// the integrator's second half (kick). The engine computes contact geometry once
// (core/contact_kinematics.hpp); the law only turns it into forces. Time step: refused above
// the stable limit unless overridden, and a run that diverges stops with a stability_error.
//
// Memory traffic, not arithmetic, bounds large runs, so between observations the closing
// kick of a step, the opening kick-drift of the next and the clearing of the forces are one
// pass over the spheres. Threads (OpenMP, `simulation_settings::threads`): the spheres are
// cut into index ranges ("chunks", several per thread, balanced by pair count), run by
// core/chunk_schedule.hpp: two threads share a range of chunks from its two ends, then take
// what other pairs left, so a slower core or a denser region does not hold the others up. A
// chunk evaluates the pairs of its rows and the wall contacts of its spheres and adds into
// the sphere forces inside its own range; the force on a partner outside it (a pair
// straddling a boundary) goes to a slot of its own, and the pass over the spheres that
// follows adds each chunk's incoming slots, in a fixed order, before it integrates. The
// chunks depend on the thread count and the number of spheres alone, never on which thread
// ran which: no atomics on the contacts, and the same result for the same thread count. One
// thread: one chunk, no slots.
#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <concepts>
#include <cstdint>
#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <type_traits>
#include <utility>
#include <variant>
#include <vector>

#include "tilth/bond/no_bonds.hpp"
#include "tilth/clump/mass_properties.hpp"
#include "tilth/clump/rigid_body.hpp"
#include "tilth/concepts.hpp"
#include "tilth/contact/roles.hpp"
#include "tilth/core/chunk_schedule.hpp"
#include "tilth/core/contact_kinematics.hpp"
#include "tilth/core/errors.hpp"
#include "tilth/core/inline.hpp"
#include "tilth/core/parameter_checks.hpp"
#include "tilth/core/particle_store.hpp"
#include "tilth/geometry/cylinder_wall.hpp"
#include "tilth/geometry/plane.hpp"
#include "tilth/geometry/servo.hpp"
#include "tilth/geometry/triangle_mesh.hpp"
#include "tilth/geometry/wall_motion.hpp"
#include "tilth/contact/law_traits.hpp"
#include "tilth/integrate/time_step.hpp"
#include "tilth/integrate/velocity_verlet.hpp"
#include "tilth/material/material_table.hpp"
#include "tilth/neighbour/history_carry.hpp"
#include "tilth/neighbour/linked_cell.hpp"
#include "tilth/neighbour/verlet_list.hpp"

namespace tilth {

struct simulation_settings {
  double time_step = 0.0;                     ///< s, fixed
  vec3 gravity = vec3(0.0, 0.0, -9.81);       ///< m/s^2
  vec3 domain_lower = vec3::Constant(-1.0);   ///< spheres must stay inside this box (m)
  vec3 domain_upper = vec3::Constant(1.0);
  /// Stable limit = min(rayleigh_fraction_limit * T_R, t_contact / hertz_steps_per_contact), t_contact
  /// the law's contact duration (Hertz: at the impact speed; contact/law_traits.hpp).
  double rayleigh_fraction_limit = 0.4;       ///< EDEM's upper guideline (docs/physics.md §6)
  double hertz_steps_per_contact = 10.0;      ///< EDEM advises >= 6, better 10
  bool allow_unstable_time_step = false;      ///< run even above the stable limit
  /// Runaway check: a sphere moving more than this fraction of the smallest radius in one
  /// step means the integration has lost the contact dynamics.
  double runaway_displacement_fraction = 0.5;
  /// Threads for the force and integration loops (OpenMP builds; 1 otherwise). Results are
  /// reproducible for a given thread count.
  int threads = 1;
  /// Reorder the spheres along a space-filling (Morton) curve of cells every this many
  /// neighbour-list builds, so that neighbours are near in memory (0 = never). Reordering
  /// changes sphere indices; `particle_store::id` stays. History follows the spheres.
  unsigned spatial_sort_interval = 0;
};

/// Observer that does nothing; stop condition that never stops.
struct null_observer {
  template <class S>
  void operator()(const S&) const noexcept {}
};
struct never_stop {
  template <class S>
  bool operator()(const S&) const noexcept { return false; }
};

template <class ContactLaw, class BondModel = no_bonds, class Integrator = velocity_verlet,
          class NeighbourSearch = verlet_list<linked_cell>>
class simulation {
 public:
  /// The per-pair constants the law reads (contact/law_traits.hpp): pair_parameters unless the
  /// law declares its own pair_type.
  using pair_type = law_pair_t<ContactLaw>;

 private:
  // The policies' concepts (concepts.hpp lists their valid expressions); one assert per part,
  // so the message names what is missing.
  static_assert(requires { typename ContactLaw::history_type; },
                "ContactLaw: needs a history_type, value-initialised for a new contact (concepts.hpp)");
  static_assert(requires(const ContactLaw& law, const contact_kinematics& k, const pair_type& pp,
                         typename ContactLaw::history_type& h) {
    { law(k, pp, h) } -> std::same_as<contact_response>;
  }, "ContactLaw: needs a const operator()(contact_kinematics, pair_type, history_type&) "
     "-> contact_response");
  static_assert(requires(const ContactLaw& law, const pair_type& pp) {
    { law.interaction_range(pp, 1.0, 1.0) } -> std::convertible_to<double>;
  }, "ContactLaw: needs interaction_range(pair_type, r_i, r_j) -> double (0 for contact-only laws)");
  static_assert(::tilth::ContactLaw<ContactLaw>);
  static_assert(requires { Integrator::order; }, "Integrator: needs a static `order`");
  static_assert(requires(const motion_arrays& s) {
    Integrator::kick_drift(s, std::size_t{}, vec3{}, 0.0);
    Integrator::kick(s, std::size_t{}, vec3{}, 0.0);
  }, "Integrator: needs static kick_drift(motion_arrays, i, g, dt) and kick(motion_arrays, i, g, dt)");
  static_assert(::tilth::Integrator<Integrator>);
  static_assert(requires(NeighbourSearch& n, const particle_store& p) {
    { n.update(p, 0.0) } -> std::convertible_to<bool>;
    { n.update(p, 0.0, 0.0) } -> std::convertible_to<bool>;
  }, "NeighbourSearch: needs update(particle_store, margin) and "
     "update(particle_store, margin, max_displacement_squared) -> bool");
  static_assert(requires(const NeighbourSearch& n) {
    { n.pairs() } -> std::convertible_to<const pair_list&>;
    { n.previous_pairs() } -> std::convertible_to<const pair_list&>;
  }, "NeighbourSearch: needs pairs() and previous_pairs() -> const pair_list&");
  static_assert(requires(const NeighbourSearch& n) {
    { n.reference_positions() } -> std::convertible_to<const vec3*>;
    { n.skin() } -> std::convertible_to<double>;
  }, "NeighbourSearch: needs reference_positions() -> const vec3* (or null) and skin() -> double");
  static_assert(::tilth::NeighbourSearch<NeighbourSearch>);

 public:
  using contact_law_type = ContactLaw;
  using history_type = typename ContactLaw::history_type;
  static constexpr bool spin_axis_needed = requires { requires ContactLaw::needs_spin_axis; };
  /// Laws with a lane form (contact_model of parts that all have one) get the vectorised pair
  /// loop; other laws in two stages (contact_model does) the staged pair loop; others (only
  /// operator()) the one-pass loop.
  static constexpr bool lane_law = requires { requires ContactLaw::has_lanes; };
  static constexpr bool staged_law =
      requires(const ContactLaw& law, const contact_kinematics& k, const pair_type& pp, history_type& h,
               const normal_result& n) {
        { law.normal_stage(k, pp, h) } -> std::same_as<normal_result>;
        { law.finish(k, pp, n, h) } -> std::same_as<contact_response>;
      };

  simulation(material_table materials, simulation_settings settings, ContactLaw law = {},
             NeighbourSearch search = {}, BondModel bonds = {})
      : materials_(std::move(materials)),
        settings_(validated(settings)),
        law_(std::move(law)),
        search_(std::move(search)),
        bonds_(std::move(bonds)) {
    // Here, where the class is complete: add_forces takes the simulation.
    static_assert(::tilth::BondModel<BondModel, simulation>,
                  "BondModel: needs add_forces(simulation&), called after the contact forces (concepts.hpp)");
    if (materials_.size() == 0) throw parameter_error("material count", 0.0, "[1, 65535]");
    const std::size_t n = materials_.size();
    pair_table_.resize(n * n);
    for (std::size_t a = 0; a < n; ++a)
      for (std::size_t b = 0; b < n; ++b) {
        const bool both_rigid = materials_[static_cast<material_id>(a)].rigid() &&
                                materials_[static_cast<material_id>(b)].rigid();
        if (!both_rigid)
          pair_table_[a * n + b] = make_law_pair(law_, materials_.resolve(static_cast<material_id>(a), static_cast<material_id>(b)));
      }
  }

  // ---- building the scene -------------------------------------------------------------

  particle_index add_sphere(const sphere_spec& s) {
    require_material(s.material, "sphere.material");
    const material& m = materials_[s.material];
    if (m.rigid()) throw parameter_error("sphere.material", m.name, "a material with a density and modulus");
    check::finite("sphere.position", s.position);
    if (!inside_domain(s.position))
      throw parameter_error("sphere.position", vector_text(s.position), "inside the domain " + domain_text());
    const particle_index i = particles_.add_sphere(s, m.density);
    wall_candidates_current_ = false;
    smallest_radius_ = std::min(smallest_radius_, s.radius);
    largest_radius_ = std::max(largest_radius_, s.radius);
    time_step_checked_ = false;
    return i;
  }

  /// A rigid clump of the template's members, its centre of mass at `position`, the template
  /// frame turned by `orientation` into space. Members are spheres of `material` that move
  /// with the body; their contacts sum to it, and contacts use the body mass in m* (LIGGGHTS).
  /// Returns the body index.
  std::size_t add_clump(const clump_template& t, const clump_mass_properties& props, material_id material, const vec3& position,
                        const Eigen::Quaterniond& orientation = Eigen::Quaterniond::Identity(),
                        const vec3& velocity = vec3::Zero(), const vec3& angular_velocity = vec3::Zero()) {
    t.validate();
    require_material(material, "clump.material");
    check::finite("clump.position", position);
    check::finite("clump.velocity", velocity);
    check::finite("clump.angular_velocity", angular_velocity);
    if (!(props.mass > 0.0)) throw parameter_error("clump mass", props.mass, "(0, inf): compute it with mass_properties()");
    rigid_body b;
    b.mass = props.mass;
    b.inverse_mass = 1.0 / props.mass;
    b.principal_moments = props.principal_moments;
    b.position = position;
    b.velocity = velocity;
    const Eigen::Quaterniond q = orientation.normalized();
    b.orientation = (q * Eigen::Quaterniond(props.principal_axes)).normalized();
    const Eigen::Matrix3d r = b.orientation.toRotationMatrix();
    vec3 body_w = r.transpose() * angular_velocity;
    b.angular_momentum = r * props.principal_moments.cwiseProduct(body_w);
    const std::size_t index = bodies_.size();
    for (const clump_member& m : t.members) {
      const vec3 offset = props.principal_axes.transpose() * (m.offset - props.centre_of_mass);
      const vec3 x = position + r * offset;
      const particle_index i = add_sphere({x, m.radius, material, velocity + angular_velocity.cross(vec3(r * offset)), angular_velocity});
      particle_store& p = particles_;
      p.body[i] = static_cast<std::uint32_t>(index);
      p.mass[i] = b.mass;  // m* and contact-time estimates see the body
      p.inverse_mass[i] = b.inverse_mass;
      p.inverse_moment_of_inertia[i] = 0.0;  // never integrated alone
      b.members.push_back(i);
      b.offsets.push_back(offset);
    }
    bodies_.push_back(std::move(b));
    has_bodies_ = true;
    return index;
  }

  [[nodiscard]] const std::vector<rigid_body>& bodies() const noexcept { return bodies_; }

  std::size_t add_wall(const plane& w) {
    require_material(w.material, "wall.material");
    walls_.push_back(w);
    wall_candidates_.emplace_back();
    wall_history_.emplace_back();
    wall_force_.push_back(vec3::Zero());
    wall_torque_.push_back(vec3::Zero());
    wall_candidates_current_ = false;
    time_step_checked_ = false;
    return walls_.size() - 1;
  }

  /// Prescribed translation of plane w (its velocity becomes v(t), sampled at mid-step).
  void set_wall_motion(std::size_t w, std::function<vec3(double)> velocity) {
    if (w >= walls_.size()) throw parameter_error("wall index", static_cast<double>(w), "[0, " + std::to_string(walls_.size()) + ")");
    if (servos_.size() > w && servos_[w]) throw parameter_error("wall " + std::to_string(w), "has a servo", "either a servo or a prescribed motion");
    plane_motion_.resize(walls_.size());
    plane_motion_[w] = std::move(velocity);
  }
  /// A servo on plane w: it moves along the normal to hold the force the spheres put on it.
  void set_servo(std::size_t w, const servo_control& servo) {
    if (w >= walls_.size()) throw parameter_error("wall index", static_cast<double>(w), "[0, " + std::to_string(walls_.size()) + ")");
    servo.validate();
    servos_.resize(walls_.size());
    servos_[w] = servo;
  }
  [[nodiscard]] const servo_control& servo(std::size_t w) const { return servos_.at(w).value(); }

  /// A triangle-mesh wall, optionally moving; returns its surface index.
  std::size_t add_mesh(triangle_mesh mesh, material_id material, wall_motion motion = {}) {
    require_material(material, "mesh.material");
    return add_surface(std::move(mesh), material, std::move(motion));
  }
  /// An analytic cylinder wall, optionally moving; returns its surface index.
  std::size_t add_cylinder(const cylinder_wall& c, material_id material, wall_motion motion = {}) {
    require_material(material, "cylinder.material");
    c.validate();
    return add_surface(c, material, std::move(motion));
  }
  [[nodiscard]] std::size_t surface_count() const noexcept { return surfaces_.size(); }
  /// Force the spheres exert on surface s, and its torque about the surface's axis point (N, N m).
  [[nodiscard]] const vec3& surface_force(std::size_t s) const { return surfaces_.at(s).force; }
  [[nodiscard]] const vec3& surface_torque(std::size_t s) const { return surfaces_.at(s).torque; }
  [[nodiscard]] const triangle_mesh* surface_mesh(std::size_t s) const { return std::get_if<triangle_mesh>(&surfaces_.at(s).shape); }
  [[nodiscard]] const cylinder_wall* surface_cylinder(std::size_t s) const { return std::get_if<cylinder_wall>(&surfaces_.at(s).shape); }

  // ---- running ------------------------------------------------------------------------

  /// One time step.
  void step() { advance(1); }

  /// Runs up to `steps` steps; every `every` steps calls observe(sim) then stop(sim), and
  /// stops early when stop returns true. Returns the number of steps taken.
  template <class Observer = null_observer, class StopCondition = never_stop>
  std::uint64_t run(std::uint64_t steps, Observer&& observe = {}, std::uint64_t every = 1,
                    StopCondition&& stop = {}) {
    if (every == 0) throw parameter_error("observe every", 0.0, "[1, inf) steps");
    // Nobody to call: one batch, so the passes over the spheres fuse across all steps.
    if constexpr (std::is_same_v<std::decay_t<Observer>, null_observer> &&
                  std::is_same_v<std::decay_t<StopCondition>, never_stop>) {
      advance(steps);
      return steps;
    }
    std::uint64_t done = 0;
    while (done < steps) {
      const std::uint64_t batch = std::min(every - done % every, steps - done);
      advance(batch);
      done += batch;
      if (done % every == 0) {
        observe(std::as_const(*this));
        if (stop(std::as_const(*this))) return done;
      }
    }
    return steps;
  }

  /// `count` steps with nobody looking in between (the passes over the spheres are fused).
  void advance(std::uint64_t count) {
    if (count == 0) return;
    if (!time_step_checked_) check_time_step();
    particle_store& p = particles_;
    const double dt = settings_.time_step;
    if (!forces_current_) {
      for_each_sphere([this](std::size_t i) {
        clear_force(i);
        if (spin_axis_live()) particles_.spin_axis[i] = unit_spin(particles_.angular_velocity[i]);
      });
      accumulate_forces();
      forces_current_ = true;
    }
    // Each drift adds dt times the fastest free sphere's drift speed to a bound on how far
    // any sphere has moved since the neighbour list was built (clump members are measured
    // exactly); only when the bound reaches half the skin are positions compared (moved_squared).
    const vec3* reference = list_size_ == p.size() ? search_.reference_positions() : nullptr;
    note_drift(sphere_pass<pass_kind::open>());
    if (has_bodies_) member_displacement_squared_ = integrate_bodies(false, true, reference).displacement_squared;
    for (std::uint64_t s = 0; s < count; ++s) {
      advance_geometry(dt);
      accumulate_forces();
      reference = list_size_ == p.size() ? search_.reference_positions() : nullptr;
      const bool last = s + 1 == count;
      double speed_squared = last ? sphere_pass<pass_kind::close>() : sphere_pass<pass_kind::close_open>();
      if (!last) note_drift(speed_squared);
      if (has_bodies_) {
        const pass_maxima members = integrate_bodies(true, !last, reference);
        speed_squared = larger_of(speed_squared, members.speed_squared);
        if (!last) member_displacement_squared_ = members.displacement_squared;
      }
      time_ += dt;
      ++step_count_;
      check_runaway(speed_squared);
    }
  }

  particle_store& particles() noexcept { return particles_; }
  [[nodiscard]] const particle_store& particles() const noexcept { return particles_; }
  [[nodiscard]] vec3 gravity() const noexcept { return settings_.gravity; }

  // ---- observing ----------------------------------------------------------------------

  [[nodiscard]] double time() const noexcept { return time_; }
  [[nodiscard]] std::uint64_t step_count() const noexcept { return step_count_; }
  [[nodiscard]] double time_step() const noexcept { return settings_.time_step; }
  [[nodiscard]] const simulation_settings& settings() const noexcept { return settings_; }
  [[nodiscard]] const material_table& materials() const noexcept { return materials_; }
  [[nodiscard]] const std::vector<plane>& walls() const noexcept { return walls_; }
  [[nodiscard]] const ContactLaw& contact_law() const noexcept { return law_; }
  [[nodiscard]] const NeighbourSearch& neighbour_search() const noexcept { return search_; }
  [[nodiscard]] const BondModel& bonds() const noexcept { return bonds_; }
  BondModel& bonds() noexcept { return bonds_; }
  /// The law's constants for the material pair (a, b).
  [[nodiscard]] const pair_type& pair(material_id a, material_id b) const {
    return pair_table_.at(static_cast<std::size_t>(a) * materials_.size() + b);
  }
  /// The material pair (a, b) as the material table resolves it (E*, G*, e, mu, ...).
  [[nodiscard]] pair_parameters material_pair(material_id a, material_id b) const { return materials_.resolve(a, b); }
  /// Force the spheres exert on wall w in the last force evaluation (N).
  [[nodiscard]] const vec3& wall_force(std::size_t w) const { return wall_force_.at(w); }
  /// Its torque about the plane's point (N m).
  [[nodiscard]] const vec3& wall_torque(std::size_t w) const { return wall_torque_.at(w); }
  /// Sphere-sphere contacts (overlap > 0) in the last force evaluation.
  [[nodiscard]] std::size_t contact_count() const noexcept { return pair_contacts_; }
  [[nodiscard]] std::size_t wall_contact_count() const noexcept { return wall_contacts_; }
  /// Mean sphere-sphere contacts per sphere, 2 C / N (walls excluded, as LIGGGHTS contact/atom).
  [[nodiscard]] double coordination_number() const noexcept {
    return particles_.empty() ? 0.0 : 2.0 * static_cast<double>(pair_contacts_) / static_cast<double>(particles_.size());
  }

  [[nodiscard]] double kinetic_energy() const {
    double e = 0.0;
    for (const rigid_body& b : bodies_) e += b.kinetic_energy();
    for (std::size_t i = 0; i < particles_.size(); ++i)
      if (particles_.body[i] == no_body)
        e += 0.5 * particles_.mass[i] * particles_.velocity[i].squaredNorm() +
           0.5 * particles_.moment_of_inertia[i] * particles_.angular_velocity[i].squaredNorm();
    return e;
  }

  /// The stable time step for the current state: min(fraction T_R, t_H(v) / steps), with T_R
  /// of the smallest sphere and t_H at twice the largest sphere speed plus the fastest wall.
  [[nodiscard]] double stable_time_step() const {
    const particle_store& p = particles_;
    double rayleigh = std::numeric_limits<double>::infinity();
    double max_speed = 0.0;
    for (std::size_t i = 0; i < p.size(); ++i) {
      const material& m = materials_[p.material[i]];
      rayleigh = std::min(rayleigh, rayleigh_time_step(p.radius[i], m.density, m.shear_modulus(), m.poisson_ratio));
      const double s = p.velocity[i].norm();
      if (std::isfinite(s)) max_speed = std::max(max_speed, s);
    }
    double wall_speed = 0.0;
    for (const plane& w : walls_) wall_speed = std::max(wall_speed, w.velocity.norm());
    for (std::size_t w = 0; w < servos_.size(); ++w)
      if (servos_[w]) wall_speed = std::max(wall_speed, servos_[w]->max_speed);
    for (const surface& s : surfaces_)
      wall_speed = std::max(wall_speed, s.motion.translation_at(time_).norm() + std::abs(s.motion.rate_at(time_)) * s.extent);
    double stable = settings_.rayleigh_fraction_limit * rayleigh;
    const double impact_speed = std::max(2.0 * max_speed, max_speed + wall_speed);
    // The law's own contact duration (contact/law_traits.hpp): Hertz's depends on the speed,
    // a cohesive law adds the speed its pull gives, a linear spring's does not depend on it.
    for (std::size_t i = 0; i < p.size(); ++i) {
      const material_id mi = p.material[i];
      // A pair of this sphere with its twin, and this sphere against each wall.
      double contact = contact_duration_of(law_, pair(mi, mi), 0.5 * p.radius[i], 0.5 * p.mass[i], impact_speed);
      const auto against_wall = [&](material_id wall_material) {
        contact = std::min(contact, contact_duration_of(law_, pair(mi, wall_material), p.radius[i], p.mass[i], impact_speed));
      };
      for (const plane& w : walls_) against_wall(w.material);
      for (const surface& s : surfaces_) against_wall(s.material);
      stable = std::min(stable, contact / settings_.hertz_steps_per_contact);
    }
    // Bonds, once formed: their stiffest natural period over the bond model's steps per period.
    if constexpr (requires { bonds_.shortest_period(); bonds_.settings().min_steps_per_period; })
      stable = std::min(stable, bonds_.shortest_period() / bonds_.settings().min_steps_per_period);
    return stable;
  }

 private:
  // ---- forces -------------------------------------------------------------------------

  struct contact_tally {
    std::size_t pairs = 0, walls = 0;
  };
  // An enum, not uint8_t: a store through a character type may alias anything and would
  // force every pointer of the pair loop to be reloaded.
  enum class touch : std::uint8_t { no, yes };
  /// What a pair puts on its partner when the partner lies outside the chunk of the pair's
  /// row (force subtracted, torque added): kept until the partner's chunk adds it.
  struct partner_share {
    vec3 force, torque;
    double rolling_moment;
  };
  /// A list entry that straddles chunks: the partner, and the entry (its touching flag says
  /// whether the pair loop wrote the entry's slot this step). Its slot has the same index in
  /// share_values_ as it has in the plan.
  struct share_target {
    std::uint32_t sphere, entry;
  };

  // ---- the passes over the spheres ----------------------------------------------------

  /// What integrate_bodies reports of the clump members.
  struct pass_maxima {
    double speed_squared = 0.0, displacement_squared = 0.0;
  };
  /// The larger of two, keeping a NaN (std::max would drop it).
  TILTH_INLINE static double larger_of(double x, double y) { return (y > x || y != y) ? y : x; }

  /// What one pass does: open a step (kick, drift, spin axes, cleared forces), close one
  /// (kick), or close one and open the next.
  enum class pass_kind { open, close, close_open };

  /// Whether the law leaves rolling moments to the integrator (implicit type A rolling
  /// friction): the engine then sums them per sphere (particle_store::rolling_moment) and the
  /// kicks apply them.
  [[nodiscard]] bool rolling_moments_live() const noexcept {
    if constexpr (requires { law_.leaves_rolling_moments(); }) return law_.leaves_rolling_moments();
    else return false;
  }
  /// Whether the integrator has the kicks that apply those moments (velocity_verlet does).
  static constexpr bool resisting_integrator = requires(const motion_arrays& s, std::size_t i, const vec3& g, double dt) {
    Integrator::kick_resisted(s, i, g, dt);
    Integrator::kick_drift_resisted(s, i, g, dt);
  };

  /// Whether the engine keeps particle_store::spin_axis: the law can read it, and as
  /// configured does (LIGGGHTS-form rolling does not).
  [[nodiscard]] bool spin_axis_live() const noexcept {
    if constexpr (!spin_axis_needed) return false;
    else if constexpr (requires { law_.reads_spin_axis(); }) return law_.reads_spin_axis();
    else return true;
  }

  /// One pass over the spheres in chunks; returns the largest squared speed of the free
  /// spheres after the pass (after the drift for the kinds that drift: the drift speed). The
  /// loop-invariant choices become template arguments, so each loop is straight code the
  /// compiler schedules freely.
  template <pass_kind Kind>
  double sphere_pass() {
    const bool bodies = has_bodies_, spin = spin_axis_live() && Kind != pass_kind::close;
    if (rolling_moments_live()) {
      if constexpr (!resisting_integrator)
        throw parameter_error("rolling friction integration", "implicit",
                              "explicit_torque with this integrator (implicit needs kick_resisted, as velocity_verlet has)");
      else {
        if (bodies) return spin ? sphere_pass_chunks<Kind, true, true, true>() : sphere_pass_chunks<Kind, true, false, true>();
        return spin ? sphere_pass_chunks<Kind, false, true, true>() : sphere_pass_chunks<Kind, false, false, true>();
      }
    }
    if (bodies) return spin ? sphere_pass_chunks<Kind, true, true, false>() : sphere_pass_chunks<Kind, true, false, false>();
    return spin ? sphere_pass_chunks<Kind, false, true, false>() : sphere_pass_chunks<Kind, false, false, false>();
  }

  template <pass_kind Kind, bool Bodies, bool Spin, bool Resisted>
  double sphere_pass_chunks() {
    particle_store& p = particles_;
    motion_arrays motion = p.motion();
    if constexpr (Resisted) motion.rolling_moment = p.rolling_moment.data();
    vec3* const force = p.force.data();
    vec3* const torque = p.torque.data();
    double* const rolling_moment = Resisted ? p.rolling_moment.data() : nullptr;
    vec3* const spin_axis = p.spin_axis.data();
    const std::uint32_t* const body = p.body.data();
    const vec3 g = settings_.gravity;
    const double dt = settings_.time_step;
    // The shares of the last force evaluation, into their chunks first (the chunks are then
    // the pair loop's: accumulate_forces has split the rows for the current spheres).
    const bool shares = shares_pending_;
    shares_pending_ = false;
    const share_target* const plan = share_plan_.data();
    const std::uint32_t* const plan_start = share_plan_start_.data();
    const partner_share* const values = share_values_.data();
    const touch* const touching = pair_touching_.data();
    return largest_over_chunks([=](std::size_t c, std::size_t begin, std::size_t end) {
      if (shares)
        add_shares(force, torque, rolling_moment, plan + plan_start[c], plan + plan_start[c + 1], values + plan_start[c], touching);
      return sphere_range<Kind, Bodies, Spin, Resisted>(motion, force, torque, rolling_moment, spin_axis, body, begin, end, g, dt);
    });
  }

  /// The largest of f(c, begin, end) over the chunks c and their sphere ranges, run in
  /// parallel and combined in chunk order (a NaN is kept).
  template <class F>
  double largest_over_chunks(F f) {
    const std::size_t* bounds = chunk_bounds();
    chunk_largest_.assign(chunk_count(), 0.0);
    double* const chunk_largest = chunk_largest_.data();
    for_each_chunk([=](std::size_t c) { chunk_largest[c] = f(c, bounds[c], bounds[c + 1]); });
    double m = 0.0;
    for (const double v : chunk_largest_) m = larger_of(m, v);
    return m;
  }

  /// The pass over spheres [begin, end). Clump members are skipped (integrate_bodies moves
  /// them). The maximum keeps a NaN, so a diverging sphere cannot hide.
  template <pass_kind Kind, bool Bodies, bool Spin, bool Resisted>
  static double sphere_range(const motion_arrays s, vec3* const force, vec3* const torque, double* const rolling_moment,
                             vec3* const spin_axis,
                                  const std::uint32_t* const body, const std::size_t begin, const std::size_t end,
                                  const vec3 g, const double dt) {
    constexpr bool leapfrog = requires { Integrator::kick_drift_after_kick(s, std::size_t{}, g, dt); };
    // The largest squared speed, kept as bits: for non-negative doubles the bit patterns order
    // as the values do and every NaN lies above +inf, so an integer max keeps a NaN without a
    // compare-and-branch chain from one sphere to the next.
    std::uint64_t largest_bits = 0;
    for (std::size_t i = begin; i < end; ++i) {
      if (Bodies && body[i] != no_body) continue;
      if constexpr (Resisted) {
        if constexpr (Kind == pass_kind::close_open && leapfrog) {
          Integrator::kick_drift_after_kick_resisted(s, i, g, dt);
        } else {
          if constexpr (Kind != pass_kind::open) Integrator::kick_resisted(s, i, g, dt);
          if constexpr (Kind != pass_kind::close) Integrator::kick_drift_resisted(s, i, g, dt);
        }
      } else if constexpr (Kind == pass_kind::close_open && leapfrog) {
        Integrator::kick_drift_after_kick(s, i, g, dt);  // both half kicks at once
      } else {
        if constexpr (Kind != pass_kind::open) Integrator::kick(s, i, g, dt);
        if constexpr (Kind != pass_kind::close) Integrator::kick_drift(s, i, g, dt);
      }
      const vec3& v = s.velocity[i];
      largest_bits = std::max(largest_bits, std::bit_cast<std::uint64_t>(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]));
      if constexpr (Kind != pass_kind::close) {
        if constexpr (Spin) {
          const vec3& w = s.angular_velocity[i];
          const double spin_squared = w[0] * w[0] + w[1] * w[1] + w[2] * w[2];
          const double inverse = spin_squared > 0.0 ? 1.0 / std::sqrt(spin_squared) : 0.0;
          for (int c = 0; c < 3; ++c) spin_axis[i][c] = w[c] * inverse;
        }
        for (int c = 0; c < 3; ++c) {
          force[i][c] = 0.0;
          torque[i][c] = 0.0;
        }
        if constexpr (Resisted) rolling_moment[i] = 0.0;
      }
    }
    return std::bit_cast<double>(largest_bits);
  }

  /// Adds one drift of the fastest free sphere to the displacement bound (a NaN stays).
  void note_drift(double drift_speed_squared) { drift_bound_ += settings_.time_step * std::sqrt(drift_speed_squared); }

  /// A bound on the largest squared displacement since the list was built: the drift bound
  /// and the members' exact displacement. When it passes half the skin (or is NaN) the
  /// positions are compared with the reference (one parallel pass) and the exact value - a
  /// tighter bound - replaces it, so the list is rebuilt exactly when a sphere has moved half
  /// the skin, as with a comparison every step.
  double moved_squared() {
    const double half_skin = 0.5 * search_.skin();
    const double bound = larger_of(drift_bound_ * drift_bound_, member_displacement_squared_);
    if (bound <= half_skin * half_skin) return bound;
    const vec3* const reference = search_.reference_positions();
    const vec3* const position = particles_.position.data();
    const double exact = largest_over_chunks([=](std::size_t, std::size_t begin, std::size_t end) {
      double m = 0.0;
      for (std::size_t i = begin; i < end; ++i) m = larger_of(m, (position[i] - reference[i]).squaredNorm());
      return m;
    });
    drift_bound_ = std::sqrt(exact);
    return exact;
  }

  // ---- surfaces: meshes and cylinders ------------------------------------------------------
  // Serial (they are few and their contacts fewer); candidates are the spheres near the
  // surface's bounding box, refreshed at every neighbour rebuild and when the surface has moved
  // half the skin. Each candidate keeps up to four contact histories keyed by mesh feature; a
  // contact that moves to a neighbouring feature with the same normal keeps its history.
  template <class Shape>
  std::size_t add_surface(Shape shape, material_id material, wall_motion motion) {
    surface s;
    s.shape = std::move(shape);
    s.material = material;
    s.motion = std::move(motion);
    if (s.motion.moves() && std::abs(s.motion.axis.norm() - 1.0) > 1e-9)
      throw parameter_error("wall motion axis length", s.motion.axis.norm(), "1 (a unit vector)");
    const auto [lo, hi] = surface_bounds(s);
    s.extent = std::max((lo - s.motion.axis_point).norm(), (hi - s.motion.axis_point).norm());
    if (!std::isfinite(s.extent)) s.extent = (settings_.domain_upper - settings_.domain_lower).norm();
    surfaces_.push_back(std::move(s));
    time_step_checked_ = false;
    return surfaces_.size() - 1;
  }

  struct surface_slot {
    std::uint32_t feature = std::numeric_limits<std::uint32_t>::max();  ///< none
    vec3 normal = vec3::Zero();
    history_type history{};
    bool used = false;
  };
  struct surface {
    std::variant<triangle_mesh, cylinder_wall> shape;
    material_id material = 0;
    wall_motion motion;
    vec3 force = vec3::Zero(), torque = vec3::Zero();
    double extent = 0.0;  ///< largest distance of the surface from the axis point
    double moved = std::numeric_limits<double>::infinity();  ///< since the candidates were made
    std::vector<std::uint32_t> candidates;
    std::vector<std::array<surface_slot, 4>> slots;
  };

  [[nodiscard]] std::pair<vec3, vec3> surface_bounds(const surface& s) const {
    if (const auto* mesh = std::get_if<triangle_mesh>(&s.shape)) return mesh->bounds();
    const auto& c = std::get<cylinder_wall>(s.shape);
    if (std::isinf(c.length)) return {settings_.domain_lower, settings_.domain_upper};
    const vec3 end = c.base + c.length * c.axis, r = vec3::Constant(c.radius);
    return {c.base.cwiseMin(end) - r, c.base.cwiseMax(end) + r};
  }

  void refresh_surface_candidates(surface& s) {
    const particle_store& p = particles_;
    const double skin = search_.skin();
    const auto [lo, hi] = surface_bounds(s);
    std::vector<std::uint32_t> fresh;
    for (std::size_t i = 0; i < p.size(); ++i) {
      const double reach = p.radius[i] + law_.interaction_range(pair_table_[p.material[i] * materials_.size() + s.material], p.radius[i], wall_radius) + skin;
      if ((p.position[i].array() >= lo.array() - reach).all() && (p.position[i].array() <= hi.array() + reach).all())
        fresh.push_back(static_cast<std::uint32_t>(i));
    }
    // Carry the slots of spheres that stay candidates (both lists sorted by index).
    std::vector<std::array<surface_slot, 4>> slots(fresh.size());
    std::size_t old = 0;
    for (std::size_t k = 0; k < fresh.size(); ++k) {
      while (old < s.candidates.size() && s.candidates[old] < fresh[k]) ++old;
      if (old < s.candidates.size() && s.candidates[old] == fresh[k]) slots[k] = s.slots[old];
    }
    s.candidates.swap(fresh);
    s.slots.swap(slots);
    s.moved = 0.0;
  }

  void surface_forces(bool rebuilt) {
    particle_store& p = particles_;
    const double dt = settings_.time_step;
    const double mid = time_ + 0.5 * dt;
    for (surface& s : surfaces_) {
      if (rebuilt || s.moved > 0.5 * search_.skin() || s.candidates.empty() != p.empty()) refresh_surface_candidates(s);
      const vec3 v = s.motion.translation_at(mid);
      const vec3 w = s.motion.rate_at(mid) * s.motion.axis;
      s.force = vec3::Zero();
      s.torque = vec3::Zero();
      for (std::size_t k = 0; k < s.candidates.size(); ++k) {
        const std::uint32_t i = s.candidates[k];
        const pair_type& pp = pair_table_[p.material[i] * materials_.size() + s.material];
        const double reach = p.radius[i] + law_.interaction_range(pp, p.radius[i], wall_radius);
        contacts_scratch_.clear();
        if (const auto* mesh = std::get_if<triangle_mesh>(&s.shape)) {
          mesh->contacts(p.position[i], reach, contacts_scratch_);
        } else {
          double gap = 0.0;
          vec3 n;
          if (std::get<cylinder_wall>(s.shape).distance(p.position[i], gap, n) && gap < reach && gap > 0.0)
            contacts_scratch_.push_back({p.position[i] - gap * n, n, gap, 0u, mesh_region::face});
        }
        auto& slots = s.slots[k];
        for (auto& slot : slots) slot.used = false;
        for (const mesh_contact& c : contacts_scratch_) {
          surface_slot* slot = nullptr;
          for (auto& candidate : slots)
            if (!candidate.used && candidate.feature == c.feature) slot = &candidate;
          for (auto& candidate : slots)
            if (!slot && !candidate.used && candidate.feature != std::numeric_limits<std::uint32_t>::max() && candidate.normal.dot(c.normal) > 0.9999)
              slot = &candidate;
          for (auto& candidate : slots)
            if (!slot && !candidate.used) {
              slot = &candidate;
              slot->history = history_type{};
            }
          if (!slot) continue;  // more than four contacts with one surface: ignored
          slot->used = true;
          slot->feature = c.feature;
          slot->normal = c.normal;
          const vec3 surface_velocity = v + w.cross(vec3(c.point - s.motion.axis_point));
          const contact_kinematics kin = make_wall_kinematics(p, i, c.normal, p.radius[i] - c.distance, surface_velocity, dt);
          const contact_response r = law_(kin, pp, slot->history);
          p.force[i] += r.force_on_i;
          p.torque[i] += r.torque_on_i;
          if (rolling_moments_live()) p.rolling_moment[i] += r.rolling_moment_i;
          s.force -= r.force_on_i;
          s.torque -= (c.point - s.motion.axis_point).cross(r.force_on_i);
          wall_contacts_ += kin.overlap > 0.0 ? 1 : 0;
        }
        for (auto& slot : slots)
          if (!slot.used) {
            slot.feature = std::numeric_limits<std::uint32_t>::max();
            slot.history = history_type{};
          }
      }
    }
  }

  void clear_force(std::size_t i) {
    particles_.force[i] = vec3::Zero();
    particles_.torque[i] = vec3::Zero();
    particles_.rolling_moment[i] = 0.0;
  }

  void advance_geometry(double dt) {
    const double mid = time_ + 0.5 * dt;
    for (std::size_t w = 0; w < walls_.size(); ++w) {
      plane& wall = walls_[w];
      if (w < plane_motion_.size() && plane_motion_[w]) wall.velocity = plane_motion_[w](mid);
      if (w < servos_.size() && servos_[w]) {
        const double measured = -wall_force_[w].dot(wall.normal);
        wall.velocity = servos_[w]->update(measured, dt) * wall.normal;
      }
      wall.point += dt * wall.velocity;
    }
    for (surface& s : surfaces_) {
      if (!s.motion.moves()) continue;
      const vec3 v = s.motion.translation_at(mid);
      const double angle = s.motion.rate_at(mid) * dt;
      const Eigen::Matrix3d turn = Eigen::AngleAxisd(angle, s.motion.axis).toRotationMatrix();
      if (auto* mesh = std::get_if<triangle_mesh>(&s.shape)) {
        mesh->transform(turn, s.motion.axis_point, dt * v);
      } else if (auto* c = std::get_if<cylinder_wall>(&s.shape)) {
        c->base = s.motion.axis_point + turn * (c->base - s.motion.axis_point) + dt * v;
        c->axis = (turn * c->axis).normalized();
      }
      s.motion.axis_point += dt * v;
      s.moved += dt * v.norm() + std::abs(angle) * s.extent;
    }
  }

  /// Adds contact, wall and bond forces at the current positions to the (cleared) sphere
  /// forces; gravity is the integrator's.
  void accumulate_forces() {
    particle_store& p = particles_;
    // The engine bounds the displacement; without reference positions the search checks itself.
    const bool measured = list_size_ == p.size() && search_.reference_positions() != nullptr;
    const bool rebuilt = measured ? search_.update(p, interaction_margin(), moved_squared())
                                  : search_.update(p, interaction_margin());
    if (rebuilt) {
      list_size_ = p.size();
      drift_bound_ = 0.0;
      member_displacement_squared_ = 0.0;
      check_domain();
      carry_history(search_.previous_pairs(), pair_history_, search_.pairs(), carried_history_);
      std::swap(pair_history_, carried_history_);
      carry_history(search_.previous_pairs(), pair_touching_, search_.pairs(), carried_touching_);
      std::swap(pair_touching_, carried_touching_);
      wall_candidates_current_ = false;
      if (settings_.spatial_sort_interval > 0 && ++builds_since_sort_ >= settings_.spatial_sort_interval) {
        builds_since_sort_ = 0;
        if (sort_spatially()) {
          // Rebuild in the new order; history comes from the list remapped to it.
          search_.update(p, interaction_margin(), std::numeric_limits<double>::infinity());
          carry_history(sorted_pairs_, pair_history_, search_.pairs(), carried_history_);
          std::swap(pair_history_, carried_history_);
          carry_history(sorted_pairs_, pair_touching_, search_.pairs(), carried_touching_);
          std::swap(pair_touching_, carried_touching_);
        }
      }
      split_rows();
    }
    if (!wall_candidates_current_ || walls_moved_half_skin()) update_wall_candidates();

    const std::size_t chunks = chunk_count(), walls = walls_.size();
    chunk_contacts_.assign(chunks, contact_tally{});
    chunk_wall_force_.assign(chunks * walls, vec3::Zero());
    chunk_wall_torque_.assign(chunks * walls, vec3::Zero());
    if (row_split_.size() != chunks + 1 || row_split_.back() != search_.pairs().rows()) split_rows();
    shares_pending_ = !share_plan_.empty();
    for_each_chunk([this, walls](std::size_t c) {
      contact_tally& tally = chunk_contacts_[c];
      const std::uint32_t begin = row_split_[c], end = row_split_[c + 1];
      tally.pairs = pair_rows(begin, end);
      for (std::size_t w = 0; w < walls; ++w) {
        // The wall candidates are sorted by sphere index: this chunk takes those in its range.
        const std::vector<std::uint32_t>& candidates = wall_candidates_[w];
        const auto first = static_cast<std::size_t>(std::lower_bound(candidates.begin(), candidates.end(), begin) - candidates.begin());
        const auto last = static_cast<std::size_t>(std::lower_bound(candidates.begin(), candidates.end(), end) - candidates.begin());
        chunk_wall_force_[c * walls + w] = wall_range(w, first, last, tally.walls, chunk_wall_torque_[c * walls + w]);
      }
    });
    pair_contacts_ = 0;
    wall_contacts_ = 0;
    for (const contact_tally& t : chunk_contacts_) {
      pair_contacts_ += t.pairs;
      wall_contacts_ += t.walls;
    }
    for (std::size_t w = 0; w < walls; ++w) {
      vec3 total = vec3::Zero(), torque = vec3::Zero();
      for (std::size_t c = 0; c < chunks; ++c) {
        total += chunk_wall_force_[c * walls + w];
        torque += chunk_wall_torque_[c * walls + w];
      }
      wall_force_[w] = total;
      wall_torque_[w] = torque;
    }
    if (!surfaces_.empty()) surface_forces(rebuilt);
    bonds_.add_forces(*this);
  }

  /// The arrays the contact loops read and write, as local pointers: the compiler then knows
  /// that storing a force cannot move an array, and keeps the pointers in registers.
  struct sphere_arrays {
    vec3* force;
    vec3* torque;
    double* rolling_moment;
    const vec3* position;
    const double* radius;
    const material_id* material;
  };
  sphere_arrays hot_arrays() {
    particle_store& p = particles_;
    // rolling_moment is null unless the law leaves moments: the loops then skip the sums.
    return {p.force.data(), p.torque.data(), rolling_moments_live() ? p.rolling_moment.data() : nullptr, p.position.data(),
            p.radius.data(), p.material.data()};
  }

  // Scalar stores: Eigen's packet stores are typed may-alias and would make the compiler
  // reload every pointer and sphere value of the contact loops after each force update.
  TILTH_INLINE static void add(vec3& to, const vec3& v) {
    for (int c = 0; c < 3; ++c) to[c] += v[c];
  }
  TILTH_INLINE static void subtract(vec3& to, const vec3& v) {
    for (int c = 0; c < 3; ++c) to[c] -= v[c];
  }

  /// The pair loop over rows [begin, end): forces on spheres in [begin, end) go straight to
  /// the spheres, on partners outside to their share slots. Returns the number of touching pairs.
  std::size_t pair_rows(std::uint32_t begin, std::uint32_t end) {
    if constexpr (lane_law) return lane_pair_rows(begin, end);
    else if constexpr (staged_law) return staged_pair_rows(begin, end);
    else return single_pass_pair_rows(begin, end);
  }

  /// The shares [first, last), their values alongside, into the spheres they name, in plan
  /// order; a slot whose pair was out of reach this step was not written and is skipped.
  TILTH_INLINE static void add_shares(vec3* force, vec3* torque, double* rolling_moment, const share_target* first,
                                      const share_target* last, const partner_share* value, const touch* touching) {
    for (; first != last; ++first, ++value)
      if (touching[first->entry] == touch::yes) {
        subtract(force[first->sphere], value->force);
        add(torque[first->sphere], value->torque);
        if (rolling_moment) rolling_moment[first->sphere] += value->rolling_moment;
      }
  }

  /// A contact between the two stages of the staged pair loop: what its normal stage computed.
  struct staged_contact {
    std::uint32_t i, k;  ///< row sphere, pair-list entry
    pair_geometry geometry;
    normal_result normal_part;
  };
  /// Contacts per batch (records stay in L1 between the stages; 16 to 128 ran within 2 %).
  static constexpr std::size_t staged_batch = 32;

  /// What the pair loops read and write, as plain pointers taken once per call (see add()).
  struct pair_loop_arrays {
    sphere_arrays spheres;
    contact_arrays view;
    const pair_type* table;
    const std::uint32_t* row_start;
    const std::uint32_t* partner;
    const std::uint32_t* body;
    history_type* history;
    touch* touching;
    partner_share* shares;
    const std::uint32_t* share_slot;
    std::size_t materials;
    double dt;
    bool bodies;
  };
  pair_loop_arrays pair_arrays() {
    particle_store& p = particles_;
    const pair_list& list = search_.pairs();
    return {hot_arrays(), p.contact_view(), pair_table_.data(), list.row_start.data(), list.partner.data(),
            p.body.data(), pair_history_.data(), pair_touching_.data(), share_values_.data(), share_slot_.data(), materials_.size(), settings_.time_step, has_bodies_};
  }

  /// Candidate k of row i (centre xi, radius ri): whether it is a contact to evaluate, with the
  /// centre offset and its squared length. A pair out of reach forgets its history; the flag
  /// spares a store per candidate.
  TILTH_INLINE static bool in_reach(const pair_loop_arrays& a, const ContactLaw& law, std::uint32_t i, std::uint32_t j,
                                    std::uint32_t k, const vec3& xi, double ri, std::size_t row_material, vec3& d,
                                    double& distance_squared) {
    if (a.bodies && a.body[i] == a.body[j] && a.body[i] != no_body) return false;  // members of one clump
    d = xi - a.spheres.position[j];
    distance_squared = d.squaredNorm();
    const double rj = a.spheres.radius[j];
    const double reach = ri + rj + law.interaction_range(a.table[row_material + a.spheres.material[j]], ri, rj);
    if (distance_squared >= reach * reach) {
      if (a.touching[k] == touch::yes) {
        a.history[k] = history_type{};
        a.touching[k] = touch::no;
      }
      return false;
    }
    if (a.touching[k] != touch::yes) a.touching[k] = touch::yes;  // a load, not a store, per step of a lasting contact
    return true;
  }

  /// The forces of pair entry k: on i, and on j when j is in [begin, end), else into k's share slot.
  TILTH_INLINE static void apply_pair(const pair_loop_arrays& a, std::uint32_t i, std::uint32_t j, std::uint32_t k,
                                      const contact_response& r, std::uint32_t begin, std::uint32_t end) {
    add(a.spheres.force[i], r.force_on_i);
    add(a.spheres.torque[i], r.torque_on_i);
    if (a.spheres.rolling_moment) a.spheres.rolling_moment[i] += r.rolling_moment_i;
    if (j >= begin && j < end) [[likely]] {
      subtract(a.spheres.force[j], r.force_on_i);
      add(a.spheres.torque[j], r.torque_on_j);
      if (a.spheres.rolling_moment) a.spheres.rolling_moment[j] += r.rolling_moment_j;
    } else {
      a.shares[a.share_slot[k]] = {r.force_on_i, r.torque_on_j, r.rolling_moment_j};
    }
  }

  /// Up to `capacity` touching pairs of rows [i, end), resuming at row i, entry k (both
  /// advanced past what was taken): add(slot, i, j, k, offset, distance squared, r_i, row
  /// material index) for each in reach, slots from 0. Returns the number taken.
  template <class Add>
  TILTH_INLINE static std::size_t gather_touching(const pair_loop_arrays& a, const ContactLaw& law, std::uint32_t& i,
                                                  std::uint32_t& k, std::uint32_t end, std::size_t capacity, Add&& add) {
    std::size_t count = 0;
    for (; i < end; ++i, k = a.row_start[i]) {
      const vec3 xi = a.spheres.position[i];
      const double ri = a.spheres.radius[i];
      const std::size_t row_material = static_cast<std::size_t>(a.spheres.material[i]) * a.materials;
      const std::uint32_t row_end = a.row_start[i + 1];
      for (; k < row_end && count < capacity; ++k) {
        const std::uint32_t j = a.partner[k];
        vec3 d;
        double distance_squared;
        if (!in_reach(a, law, i, j, k, xi, ri, row_material, d, distance_squared)) continue;
        add(count++, i, j, k, d, distance_squared, ri, row_material);
      }
      if (k < row_end) break;  // the batch is full inside this row
    }
    return count;
  }

  /// Contacts per batch of the vectorised pair loop (its arrays stay in L1).
  static constexpr std::size_t lane_batch_size = 32;
  /// A batch of touching pairs as structure of arrays: what the gather stage read of each pair,
  /// what the law returned, and the pair's row sphere, list entry and pair-table index.
  struct lane_batch {
    using lane_history = typename ContactLaw::lane_history_type;
    static constexpr std::size_t history_vectors = std::tuple_size_v<lane_history>;
    struct components {
      alignas(64) double x[lane_batch_size];
      alignas(64) double y[lane_batch_size];
      alignas(64) double z[lane_batch_size];
      TILTH_INLINE lane_vec3 get(std::size_t c) const { return {x[c], y[c], z[c]}; }
      TILTH_INLINE void set(std::size_t c, const lane_vec3& v) {
        x[c] = v.x;
        y[c] = v.y;
        z[c] = v.z;
      }
      TILTH_INLINE void set(std::size_t c, const vec3& v) {
        x[c] = v[0];
        y[c] = v[1];
        z[c] = v[2];
      }
    };
    components offset, relative_velocity, angular_velocity_i, angular_velocity_j;
    components spin_axis_i{}, spin_axis_j{};  ///< zeros, unless the law reads them (the gather then sets them)
    alignas(64) double distance[lane_batch_size];
    alignas(64) double radius_i[lane_batch_size];
    alignas(64) double radius_j[lane_batch_size];
    alignas(64) double inverse_mass_i[lane_batch_size];
    alignas(64) double inverse_mass_j[lane_batch_size];
    alignas(64) double moment_of_inertia_i[lane_batch_size];
    alignas(64) double moment_of_inertia_j[lane_batch_size];
    std::array<components, history_vectors> history;  ///< the law's history vectors
    components force, torque_i, torque_j;
    alignas(64) double rolling_moment_i[lane_batch_size];
    alignas(64) double rolling_moment_j[lane_batch_size];
    alignas(64) double overlap[lane_batch_size];
    std::uint32_t pair_index[lane_batch_size];
    std::uint32_t row[lane_batch_size];
    std::uint32_t entry[lane_batch_size];
  };

  /// The law on lane c of a batch: its history vectors read from and written back to the
  /// batch's arrays, through a local (a reference into the batch hides the access pattern from
  /// the vectoriser).
  template <class Components, std::size_t N, class Settings>
  TILTH_INLINE static lane_response law_in_lane(const ContactLaw& law, lane_kinematics& k, const pair_type& pp,
                                                std::array<Components, N>& history_arrays, std::size_t c,
                                                const Settings& settings) {
    typename ContactLaw::lane_history_type history;
    for (std::size_t h = 0; h < N; ++h) history[h] = history_arrays[h].get(c);
    const lane_response r = law.evaluate(k, pp, history, settings);
    for (std::size_t h = 0; h < N; ++h) history_arrays[h].set(c, history[h]);
    return r;
  }

  /// The law on contacts [0, count) of a batch, one contact per SIMD lane: no call, no branch
  /// that differs between contacts (the parts select), so the compiler vectorises the loop.
  TILTH_INLINE static void lane_evaluate(const ContactLaw& law, lane_batch& batch_ref, std::size_t count,
                                         const pair_type* table, double dt) {
    lane_batch* __restrict batch = &batch_ref;
    auto settings = law.settings_for_lanes();
    opaque_to_optimiser(settings);  // else GCC folds the settings back into selects (see lane_vec3.hpp)
    for (std::size_t c = 0; c < count; ++c) {
      pair_inputs in;
      in.offset = batch->offset.get(c);
      in.distance = batch->distance[c];
      in.radius_i = batch->radius_i[c];
      in.radius_j = batch->radius_j[c];
      in.inverse_mass_i = batch->inverse_mass_i[c];
      in.inverse_mass_j = batch->inverse_mass_j[c];
      in.relative_velocity = batch->relative_velocity.get(c);
      in.angular_velocity_i = batch->angular_velocity_i.get(c);
      in.angular_velocity_j = batch->angular_velocity_j.get(c);
      in.spin_axis_i = batch->spin_axis_i.get(c);
      in.spin_axis_j = batch->spin_axis_j.get(c);
      in.moment_of_inertia_i = batch->moment_of_inertia_i[c];
      in.moment_of_inertia_j = batch->moment_of_inertia_j[c];
      lane_kinematics k = pair_kinematics_of(in, dt);  // not const: GCC would then keep it in memory (no SRA)
      const lane_response r = law_in_lane(law, k, table[batch->pair_index[c]], batch->history, c, settings);
      batch->force.set(c, r.force_on_i);
      batch->torque_i.set(c, r.torque_on_i);
      batch->torque_j.set(c, r.torque_on_j);
      batch->rolling_moment_i[c] = r.rolling_moment_i;
      batch->rolling_moment_j[c] = r.rolling_moment_j;
      batch->overlap[c] = k.overlap;
    }
  }

  /// The pair loop in three stages over batches of touching pairs: gather each pair's values
  /// into the batch's arrays, evaluate the law across the batch in SIMD lanes (lane_evaluate),
  /// then add the forces in list order, as the one-pass loop would.
  std::size_t lane_pair_rows(std::uint32_t begin, std::uint32_t end) {
    const pair_loop_arrays a = pair_arrays();
    const ContactLaw law = law_;
    const contact_arrays& v = a.view;
    const bool spin_axes = spin_axis_live();
    std::size_t contacts = 0;
    lane_batch batch;
    std::uint32_t i = begin, k = begin < end ? a.row_start[begin] : 0;
    while (i < end) {
      const std::size_t count = gather_touching(
          a, law, i, k, end, lane_batch_size,
          [&](std::size_t c, std::uint32_t row, std::uint32_t j, std::uint32_t entry, const vec3& d, double distance_squared,
              double ri, std::size_t row_material) TILTH_LAMBDA_INLINE {
            batch.row[c] = row;
            batch.entry[c] = entry;
            batch.pair_index[c] = static_cast<std::uint32_t>(row_material + a.spheres.material[j]);
            batch.offset.set(c, d);
            batch.distance[c] = std::sqrt(distance_squared);
            batch.radius_i[c] = ri;
            batch.radius_j[c] = v.radius[j];
            batch.inverse_mass_i[c] = v.inverse_mass[row];
            batch.inverse_mass_j[c] = v.inverse_mass[j];
            batch.relative_velocity.set(c, vec3(v.velocity[row] - v.velocity[j]));
            batch.angular_velocity_i.set(c, v.angular_velocity[row]);
            batch.angular_velocity_j.set(c, v.angular_velocity[j]);
            if (spin_axes) {
              batch.spin_axis_i.set(c, v.spin_axis[row]);
              batch.spin_axis_j.set(c, v.spin_axis[j]);
            }
            batch.moment_of_inertia_i[c] = v.moment_of_inertia[row];
            batch.moment_of_inertia_j[c] = v.moment_of_inertia[j];
            const typename lane_batch::lane_history history = ContactLaw::to_lanes(a.history[entry]);
            for (std::size_t h = 0; h < lane_batch::history_vectors; ++h) batch.history[h].set(c, history[h]);
          });
      lane_evaluate(law, batch, count, a.table, a.dt);
      for (std::size_t c = 0; c < count; ++c) {
        const std::uint32_t si = batch.row[c], entry = batch.entry[c];
        typename lane_batch::lane_history history;
        for (std::size_t h = 0; h < lane_batch::history_vectors; ++h) history[h] = batch.history[h].get(c);
        ContactLaw::from_lanes(history, a.history[entry]);
        const contact_response r{to_vec3(batch.force.get(c)), to_vec3(batch.torque_i.get(c)), to_vec3(batch.torque_j.get(c)), 0.0,
                                 batch.rolling_moment_i[c], batch.rolling_moment_j[c]};
        apply_pair(a, si, a.partner[entry], entry, r, begin, end);
        contacts += batch.overlap[c] > 0.0 ? 1 : 0;
      }
    }
    return contacts;
  }

  /// The pair loop in two stages over batches of touching pairs: first the geometry and the
  /// normal law of each (independent of one another, so their square roots and divisions -
  /// three dependent ones for Hertz - overlap across contacts in the core), then the rest of
  /// the law and the force updates, in the same contact order as one pass, so the results are
  /// bit for bit those of single_pass_pair_rows. The latency of those chains, not the
  /// instruction count, bounded the one-pass loop (measured: removing two square roots of
  /// Hertz's chain, same instruction count, ran 18 % faster).
  std::size_t staged_pair_rows(std::uint32_t begin, std::uint32_t end) {
    const pair_loop_arrays a = pair_arrays();
    const ContactLaw law = law_;
    std::size_t contacts = 0;
    staged_contact batch[staged_batch];
    std::uint32_t i = begin, k = begin < end ? a.row_start[begin] : 0;
    while (i < end) {
      // Stage 1: up to staged_batch touching pairs, resuming where the last batch stopped.
      const std::size_t count = gather_touching(
          a, law, i, k, end, staged_batch,
          [&](std::size_t slot, std::uint32_t row, std::uint32_t j, std::uint32_t entry, const vec3& d, double distance_squared,
              double /*ri*/, std::size_t row_material) TILTH_LAMBDA_INLINE {
            staged_contact& c = batch[slot];
            c.i = row;
            c.k = entry;
            c.geometry = make_pair_geometry(a.view, row, j, d, std::sqrt(distance_squared));
            c.normal_part = law.normal_stage(complete_pair_kinematics(a.view, row, j, c.geometry, a.dt),
                                             a.table[row_material + a.spheres.material[j]], a.history[entry]);
          });
      // Stage 2: the rest of each contact's law and its force updates, in list order.
      for (std::size_t c = 0; c < count; ++c) {
        const staged_contact& s = batch[c];
        const std::uint32_t si = s.i, j = a.partner[s.k];
        const pair_type& pp = a.table[static_cast<std::size_t>(a.spheres.material[si]) * a.materials + a.spheres.material[j]];
        const contact_kinematics kin = complete_pair_kinematics(a.view, si, j, s.geometry, a.dt);
        apply_pair(a, si, j, s.k, law.finish(kin, pp, s.normal_part, a.history[s.k]), begin, end);
        contacts += s.geometry.overlap > 0.0 ? 1 : 0;
      }
    }
    return contacts;
  }

  /// The pair loop in one pass, for laws without stages.
  std::size_t single_pass_pair_rows(std::uint32_t begin, std::uint32_t end) {
    const pair_loop_arrays a = pair_arrays();
    const ContactLaw law = law_;
    std::size_t contacts = 0;
    for (std::uint32_t i = begin; i < end; ++i) {
      const vec3 xi = a.spheres.position[i];
      const double ri = a.spheres.radius[i];
      const std::size_t row_material = static_cast<std::size_t>(a.spheres.material[i]) * a.materials;
      for (std::uint32_t k = a.row_start[i]; k < a.row_start[i + 1]; ++k) {
        const std::uint32_t j = a.partner[k];
        vec3 d;
        double distance_squared;
        if (!in_reach(a, law, i, j, k, xi, ri, row_material, d, distance_squared)) continue;
        const contact_kinematics kin = make_pair_kinematics(a.view, i, j, d, std::sqrt(distance_squared), a.dt);
        const contact_response r = law(kin, a.table[row_material + a.spheres.material[j]], a.history[k]);
        apply_pair(a, i, j, k, r, begin, end);
        contacts += kin.overlap > 0.0 ? 1 : 0;
      }
    }
    return contacts;
  }

  /// Wall w against its candidates [begin, end); returns the force the spheres put on it.
  vec3 wall_range(std::size_t w, std::size_t begin, std::size_t end, std::size_t& contact_count, vec3& wall_torque) {
    if constexpr (lane_law) return lane_wall_range(w, begin, end, contact_count, wall_torque);
    else return single_wall_range(w, begin, end, contact_count, wall_torque);
  }

  /// Whether a sphere of radius ri whose centre lies `distance` in front of a wall is in
  /// reach of it (behind the wall is out: a plane pushes only from its front).
  TILTH_INLINE static bool wall_in_reach(const ContactLaw& law, const pair_type& pp, double ri, double distance) {
    return distance > 0.0 && distance < ri + law.interaction_range(pp, ri, wall_radius);
  }

  /// A batch of one wall's touching candidates as structure of arrays (the lane wall loop):
  /// what the gather read of each sphere, what the law returned, the candidate's slot.
  struct wall_lane_batch {
    using lane_history = typename ContactLaw::lane_history_type;
    static constexpr std::size_t history_vectors = std::tuple_size_v<lane_history>;
    using components = typename lane_batch::components;
    components relative_velocity, angular_velocity;
    components spin_axis{};  ///< zeros, unless the law reads them (the gather then sets them)
    alignas(64) double overlap[lane_batch_size];
    alignas(64) double distance[lane_batch_size];
    alignas(64) double radius[lane_batch_size];
    alignas(64) double mass[lane_batch_size];
    alignas(64) double moment_of_inertia[lane_batch_size];
    std::array<components, history_vectors> history;
    components force, torque;
    alignas(64) double rolling_moment[lane_batch_size];
    std::uint32_t pair_index[lane_batch_size];
    std::uint32_t slot[lane_batch_size];
  };

  /// The law on contacts [0, count) of a wall batch, one contact per SIMD lane (as lane_evaluate).
  TILTH_INLINE static void wall_lane_evaluate(const ContactLaw& law, wall_lane_batch& batch_ref, std::size_t count,
                                              const lane_vec3 normal, const pair_type* table, double dt) {
    wall_lane_batch* __restrict batch = &batch_ref;
    auto settings = law.settings_for_lanes();
    opaque_to_optimiser(settings);  // see lane_evaluate
    for (std::size_t c = 0; c < count; ++c) {
      const wall_inputs in{normal, batch->overlap[c], batch->radius[c], batch->mass[c], batch->relative_velocity.get(c),
                           batch->angular_velocity.get(c), batch->spin_axis.get(c), batch->moment_of_inertia[c]};
      lane_kinematics k = wall_kinematics_of(in, dt);  // not const (see lane_evaluate)
      const lane_response r = law_in_lane(law, k, table[batch->pair_index[c]], batch->history, c, settings);
      batch->force.set(c, r.force_on_i);
      batch->torque.set(c, r.torque_on_i);
      batch->rolling_moment[c] = r.rolling_moment_i;
    }
  }

  /// Wall w against its candidates [begin, end) in batches of touching ones, the law in SIMD
  /// lanes; forces added in candidate order, as single_wall_range does.
  vec3 lane_wall_range(std::size_t w, std::size_t begin, std::size_t end, std::size_t& contact_count, vec3& wall_torque) {
    particle_store& p = particles_;
    const auto [force, torque, rolling_moment, position, radius, material] = hot_arrays();
    const contact_arrays view = p.contact_view();
    const double dt = settings_.time_step;
    const std::size_t materials = materials_.size();
    const plane wall = walls_[w];
    const lane_vec3 normal = to_lane(wall.normal);
    const std::uint32_t* const candidates = wall_candidates_[w].data();
    history_type* const history = wall_history_[w].data();
    const pair_type* const table = pair_table_.data();
    const ContactLaw law = law_;
    const bool spin_axes = spin_axis_live();
    std::size_t contacts = 0;
    vec3 wall_force = vec3::Zero(), torque_sum = vec3::Zero();
    wall_lane_batch batch;
    for (std::size_t c = begin; c < end;) {
      std::size_t count = 0;
      for (; c < end && count < lane_batch_size; ++c) {
        const std::uint32_t i = candidates[c];
        const double distance = wall.signed_distance(position[i]);
        const std::size_t pair_index = material[i] * materials + wall.material;
        const double ri = radius[i];
        if (!wall_in_reach(law, table[pair_index], ri, distance)) {
          history[c] = history_type{};  // out of reach: the contact is over
          continue;
        }
        batch.slot[count] = static_cast<std::uint32_t>(c);
        batch.pair_index[count] = static_cast<std::uint32_t>(pair_index);
        batch.overlap[count] = ri - distance;
        batch.distance[count] = distance;
        batch.radius[count] = ri;
        batch.mass[count] = view.mass[i];
        batch.relative_velocity.set(count, vec3(view.velocity[i] - wall.velocity));
        batch.angular_velocity.set(count, view.angular_velocity[i]);
        if (spin_axes) batch.spin_axis.set(count, view.spin_axis[i]);
        batch.moment_of_inertia[count] = view.moment_of_inertia[i];
        const typename wall_lane_batch::lane_history h = ContactLaw::to_lanes(history[c]);
        for (std::size_t v = 0; v < wall_lane_batch::history_vectors; ++v) batch.history[v].set(count, h[v]);
        ++count;
      }
      wall_lane_evaluate(law, batch, count, normal, table, dt);
      for (std::size_t k = 0; k < count; ++k) {
        const std::size_t slot = batch.slot[k];
        const std::uint32_t i = candidates[slot];
        typename wall_lane_batch::lane_history h;
        for (std::size_t v = 0; v < wall_lane_batch::history_vectors; ++v) h[v] = batch.history[v].get(k);
        ContactLaw::from_lanes(h, history[slot]);
        const vec3 f = to_vec3(batch.force.get(k));
        add(force[i], f);
        add(torque[i], to_vec3(batch.torque.get(k)));
        if (rolling_moment) rolling_moment[i] += batch.rolling_moment[k];
        wall_force -= f;
        torque_sum -= (position[i] - batch.distance[k] * wall.normal - wall.point).cross(f);  // at the contact point
        contacts += batch.overlap[k] > 0.0 ? 1 : 0;
      }
    }
    contact_count += contacts;
    wall_torque = torque_sum;
    return wall_force;
  }

  /// Wall w against its candidates [begin, end), one contact at a time (laws without a lane form).
  vec3 single_wall_range(std::size_t w, std::size_t begin, std::size_t end, std::size_t& contact_count, vec3& wall_torque) {
    particle_store& p = particles_;
    const auto [force, torque, rolling_moment, position, radius, material] = hot_arrays();
    std::size_t contacts = 0;
    const double dt = settings_.time_step;
    const std::size_t materials = materials_.size();
    const plane wall = walls_[w];
    const std::uint32_t* const candidates = wall_candidates_[w].data();
    history_type* const history = wall_history_[w].data();
    const ContactLaw law = law_;
    const contact_arrays view = p.contact_view();
    vec3 wall_force = vec3::Zero(), torque_sum = vec3::Zero();
    for (std::size_t c = begin; c < end; ++c) {
      const std::uint32_t i = candidates[c];
      const double distance = wall.signed_distance(position[i]);
      const pair_type& pp = pair_table_[material[i] * materials + wall.material];
      const double ri = radius[i];
      if (!wall_in_reach(law, pp, ri, distance)) {
        history[c] = history_type{};
        continue;
      }
      const contact_kinematics kin = make_wall_kinematics(view, i, wall.normal, ri - distance, wall.velocity, dt);
      const contact_response r = law(kin, pp, history[c]);
      add(force[i], r.force_on_i);
      add(torque[i], r.torque_on_i);
      if (rolling_moment) rolling_moment[i] += r.rolling_moment_i;
      wall_force -= r.force_on_i;
      torque_sum -= (position[i] - distance * wall.normal - wall.point).cross(r.force_on_i);  // at the contact point
      contacts += kin.overlap > 0.0 ? 1 : 0;
    }
    contact_count += contacts;
    wall_torque = torque_sum;
    return wall_force;
  }

  /// Row boundaries of the chunks, balanced by pair count, and the share plan: for each chunk
  /// the list entries whose partner lies in it but whose row does not, ordered by source chunk
  /// and entry (so the sums do not depend on which thread ran what); each such entry's slot is
  /// its place in the plan.
  void split_rows() {
    const pair_list& list = search_.pairs();
    const std::size_t chunks = chunk_count();
    row_split_.assign(chunks + 1, 0);
    row_split_[chunks] = static_cast<std::uint32_t>(list.rows());
    for (std::size_t c = 1; c < chunks; ++c) {
      const std::size_t target = list.size() * c / chunks;
      const auto row = std::lower_bound(list.row_start.begin(), list.row_start.end() - 1, target);
      row_split_[c] = std::max(row_split_[c - 1], static_cast<std::uint32_t>(row - list.row_start.begin()));
    }
    // Vectors shrink without freeing: no allocation once the run has found its size.
    share_plan_.clear();
    share_plan_start_.assign(chunks + 2, 0);
    if (chunks == 1) return;
    share_slot_.resize(list.size());
    const auto chunk_of = [this](std::uint32_t sphere) {
      return static_cast<std::size_t>(std::upper_bound(row_split_.begin(), row_split_.end(), sphere) - row_split_.begin()) - 1;
    };
    const auto for_each_straddling = [&](auto f) {  // in source-chunk, entry order
      for (std::size_t c = 0; c < chunks; ++c) {
        const std::uint32_t begin = row_split_[c], end = row_split_[c + 1];
        for (std::uint32_t k = list.row_start[begin]; k < list.row_start[end]; ++k)
          if (const std::uint32_t j = list.partner[k]; j < begin || j >= end) f(k, j);
      }
    };
    // A counting sort by taking chunk: count, sum, place.
    for_each_straddling([&](std::uint32_t, std::uint32_t j) { ++share_plan_start_[chunk_of(j) + 2]; });
    for (std::size_t t = 2; t < share_plan_start_.size(); ++t) share_plan_start_[t] += share_plan_start_[t - 1];
    share_values_.resize(share_plan_start_.back());
    share_plan_.resize(share_plan_start_.back());
    for_each_straddling([&](std::uint32_t k, std::uint32_t j) {
      const std::uint32_t slot = share_plan_start_[chunk_of(j) + 1]++;
      share_slot_[k] = slot;
      share_plan_[slot] = {j, k};
    });
    share_plan_start_.pop_back();  // now [t] is where chunk t's shares start
  }

  // ---- threads ------------------------------------------------------------------------
  // Work is cut into chunks by index, their number set by the thread count and the number of
  // spheres alone, and the threads OpenMP grants take the chunks as they come free. Results
  // depend on the chunks, not on which thread ran which.

  /// Chunks per thread: enough that a core running slower leaves some of its share to the
  /// other threads, few enough that the straddling entries (shares) stay a small part of the
  /// pairs.
  /// Measured, dense n = 40 on two threads: 4 ran as fast as one chunk a thread on an even
  /// machine, 8 about 3 % slower; both faster than one a thread when a core was slowed.
  static constexpr std::size_t chunks_per_thread = 4, min_chunk_spheres = 256;
  [[nodiscard]] std::size_t chunk_count() const noexcept {
    const auto threads = static_cast<std::size_t>(settings_.threads);
    if (threads == 1) return 1;
    return std::clamp(particles_.size() / min_chunk_spheres, threads, threads * chunks_per_thread);
  }

  // Closures travel by value and capture scalars by value: a parallel region takes the
  // address of what it shares, and a shared closure would make every store in the
  // one-thread path look as if it might change the closure's doubles.
  template <class F>
  TILTH_INLINE void for_each_chunk(F f) {
    if (settings_.threads == 1) f(std::size_t{0});
    else schedule_.run(settings_.threads, chunk_count(), f);
  }

  /// First sphere of chunk c: the pair-row split when it covers every sphere, so a chunk
  /// integrates the spheres whose forces it computed.
  [[nodiscard]] std::size_t chunk_begin(std::size_t c) const {
    const std::size_t n = particles_.size(), chunks = chunk_count();
    if (c >= chunks) return n;
    if (row_split_.size() == chunks + 1 && row_split_.back() == n) return row_split_[c];
    return n * c / chunks;
  }

  const std::size_t* chunk_bounds() {
    const std::size_t chunks = chunk_count();
    chunk_bounds_.resize(chunks + 1);
    for (std::size_t c = 0; c <= chunks; ++c) chunk_bounds_[c] = chunk_begin(c);
    return chunk_bounds_.data();
  }

  template <class F>
  void for_each_sphere(F f) {
    const std::size_t* b = chunk_bounds();
    for_each_chunk([f, b](std::size_t c) mutable {
      for (std::size_t i = b[c]; i < b[c + 1]; ++i) f(i);
    });
  }

  /// The clumps' half of a pass: sum member forces to each body, close the last step (kick)
  /// and/or open the next (kick, drift, turn), clear member forces, and set the members'
  /// positions, velocities and spins from the body. Returns the members' largest squared speed
  /// and drift since the list was built.
  pass_maxima integrate_bodies(bool close, bool open, const vec3* reference) {
    particle_store& p = particles_;
    const double dt = settings_.time_step;
    const vec3 g = settings_.gravity;
    pass_maxima out;
    const bool rolling = rolling_moments_live();
    for (rigid_body& b : bodies_) {
      vec3 force = b.mass * g, torque = vec3::Zero();
      double rolling_moment = 0.0;
      for (const std::uint32_t m : b.members) {
        force += p.force[m];
        torque += (p.position[m] - b.position).cross(p.force[m]) + p.torque[m];
        rolling_moment += p.rolling_moment[m];
      }
      const int kicks = (close ? 1 : 0) + (open ? 1 : 0);
      b.velocity += (0.5 * dt * kicks * b.inverse_mass) * force;
      b.angular_momentum += (0.5 * dt * kicks) * torque;
      if (rolling) b.resist_rolling(0.5 * dt * kicks * rolling_moment);
      if (open) {
        b.position += dt * b.velocity;
        b.advance_orientation(dt);
      }
      const Eigen::Matrix3d r = b.orientation.toRotationMatrix();
      const vec3 w = b.angular_velocity();
      for (std::size_t k = 0; k < b.members.size(); ++k) {
        const std::uint32_t m = b.members[k];
        const vec3 arm = r * b.offsets[k];
        if (open) {
          p.position[m] = b.position + arm;
          p.force[m] = vec3::Zero();
          p.torque[m] = vec3::Zero();
          p.rolling_moment[m] = 0.0;
          if (reference) out.displacement_squared = std::max(out.displacement_squared, (p.position[m] - reference[m]).squaredNorm());
        }
        p.velocity[m] = b.velocity + w.cross(arm);
        p.angular_velocity[m] = w;
        if (spin_axis_live()) p.spin_axis[m] = unit_spin(w);
        out.speed_squared = std::max(out.speed_squared, p.velocity[m].squaredNorm());
      }
    }
    return out;
  }


  static simulation_settings validated(simulation_settings s) {
    check::positive("time_step", s.time_step);
    check::finite("gravity", s.gravity);
    check::finite("domain_lower", s.domain_lower);
    check::finite("domain_upper", s.domain_upper);
    for (int d = 0; d < 3; ++d)
      if (!(s.domain_upper[d] > s.domain_lower[d]))
        throw parameter_error("domain_upper - domain_lower", s.domain_upper[d] - s.domain_lower[d], "(0, inf) on every axis");
    check::in_left_open("rayleigh_fraction_limit", s.rayleigh_fraction_limit, 0.0, 1.0);
    check::positive("hertz_steps_per_contact", s.hertz_steps_per_contact);
    check::in_left_open("runaway_displacement_fraction", s.runaway_displacement_fraction, 0.0, 10.0);
#ifdef _OPENMP
    if (!(s.threads >= 1 && s.threads <= 1024)) throw parameter_error("threads", s.threads, "[1, 1024]");
#else
    if (s.threads != 1) throw parameter_error("threads", s.threads, "[1, 1] (this build has no OpenMP)");
#endif
    return s;
  }

  void require_material(material_id m, const char* what) const {
    if (m >= materials_.size())
      throw parameter_error(what, m, "[0, " + std::to_string(materials_.size()) + ")");
  }

  [[nodiscard]] double interaction_margin() const {
    // The widest reach of the law over the material pairs, for the neighbour search.
    double margin = 0.0;
    for (const pair_type& pp : pair_table_)
      margin = std::max(margin, law_.interaction_range(pp, largest_radius_, largest_radius_));
    return margin;
  }

  void check_time_step() {
    const double stable = stable_time_step();
    if (settings_.time_step > stable && !settings_.allow_unstable_time_step) {
      throw parameter_error("time_step", settings_.time_step,
                            "(0, " + detail::format_number(stable) +
                                "] s: the stable limit (min of " +
                                detail::format_number(settings_.rayleigh_fraction_limit) +
                                " x Rayleigh time and Hertz contact time / " +
                                detail::format_number(settings_.hertz_steps_per_contact) +
                                "); set allow_unstable_time_step to override");
    }
    time_step_checked_ = true;
  }

  void check_runaway(double max_speed_squared) {
    const double limit = settings_.runaway_displacement_fraction * smallest_radius_ / settings_.time_step;
    if (max_speed_squared <= limit * limit) return;
    const particle_store& p = particles_;
    for (std::size_t i = 0; i < p.size(); ++i) {
      const bool finite = p.position[i].allFinite() && p.velocity[i].allFinite() &&
                          p.angular_velocity[i].allFinite();
      const double speed = p.velocity[i].norm();
      if (!finite || speed > limit) {
        const std::string what = !finite
            ? "sphere id " + std::to_string(p.id[i]) + " has a non-finite position or velocity"
            : "sphere id " + std::to_string(p.id[i]) + " runs away at " + detail::format_number(speed) +
                  " m/s (" + detail::format_number(speed * settings_.time_step / p.radius[i]) +
                  " radii per step) at " + vector_text(p.position[i]);
        throw stability_error(what, step_count_, stable_time_step());
      }
    }
  }

  // ---- spatial sorting ------------------------------------------------------------------

  /// Reorders the spheres by the Morton code of their cell (cells of 2 R_max); remaps the
  /// current pair list (into sorted_pairs_), its history and the wall candidates to the new
  /// indices. Returns false if the order did not change.
  bool sort_spatially() {
    particle_store& p = particles_;
    const std::size_t n = p.size();
    if (n < 2) return false;
    vec3 lo = p.position[0];
    for (const vec3& x : p.position) lo = lo.cwiseMin(x);
    const double cell = std::max(2.0 * largest_radius_, 1e-300);
    const auto spread = [](std::uint64_t v) {  // 21 bits -> every third bit
      v &= 0x1fffff;
      v = (v | v << 32) & 0x1f00000000ffffULL;
      v = (v | v << 16) & 0x1f0000ff0000ffULL;
      v = (v | v << 8) & 0x100f00f00f00f00fULL;
      v = (v | v << 4) & 0x10c30c30c30c30c3ULL;
      v = (v | v << 2) & 0x1249249249249249ULL;
      return v;
    };
    std::vector<std::uint64_t> key(n);
    for (std::size_t i = 0; i < n; ++i) {
      const vec3 c = (p.position[i] - lo) / cell;
      const auto coordinate = [&](int d) { return static_cast<std::uint64_t>(std::min(c[d], 2097151.0)); };
      key[i] = spread(coordinate(0)) | spread(coordinate(1)) << 1 | spread(coordinate(2)) << 2;
    }
    std::vector<std::uint32_t> order(n);
    for (std::size_t i = 0; i < n; ++i) order[i] = static_cast<std::uint32_t>(i);
    std::stable_sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) { return key[a] < key[b]; });
    bool identity = true;
    for (std::size_t k = 0; k < n && identity; ++k) identity = order[k] == k;
    if (identity) return false;
    std::vector<std::uint32_t> new_index(n);
    for (std::size_t k = 0; k < n; ++k) new_index[order[k]] = static_cast<std::uint32_t>(k);

    const auto permute = [&](auto& values) {
      std::remove_reference_t<decltype(values)> sorted(values.size());
      for (std::size_t k = 0; k < n; ++k) sorted[k] = values[order[k]];
      values.swap(sorted);
    };
    permute(p.position); permute(p.velocity); permute(p.angular_velocity); permute(p.force); permute(p.torque); permute(p.rolling_moment);
    permute(p.radius); permute(p.mass); permute(p.moment_of_inertia); permute(p.inverse_mass);
    permute(p.inverse_moment_of_inertia); permute(p.spin_axis); permute(p.material); permute(p.id); permute(p.body);
    if constexpr (requires { bonds_.renumber(new_index); }) bonds_.renumber(new_index);
    for (rigid_body& b : bodies_)
      for (std::uint32_t& m : b.members) m = new_index[m];

    // The pair list in the new indices, rows sorted by partner, history alongside.
    const pair_list& list = search_.pairs();
    sorted_pairs_.clear(n);
    std::vector<history_type> history;
    std::vector<touch> touching;
    history.reserve(list.size());
    touching.reserve(list.size());
    std::vector<std::uint32_t> row;
    for (std::size_t k = 0; k < n; ++k) {
      const std::uint32_t i = order[k];
      row.clear();
      for (std::uint32_t e = list.row_start[i]; e < list.row_start[i + 1]; ++e) row.push_back(e);
      std::sort(row.begin(), row.end(), [&](std::uint32_t a, std::uint32_t b) {
        return new_index[list.partner[a]] < new_index[list.partner[b]];
      });
      for (std::uint32_t e : row) {
        sorted_pairs_.partner.push_back(new_index[list.partner[e]]);
        history.push_back(pair_history_[e]);
        touching.push_back(pair_touching_[e]);
      }
      sorted_pairs_.close_row();
    }
    pair_history_.swap(history);
    pair_touching_.swap(touching);

    for (std::size_t w = 0; w < walls_.size(); ++w) {
      std::vector<std::uint32_t>& candidates = wall_candidates_[w];
      std::vector<std::uint32_t> slot(candidates.size());
      for (std::size_t c = 0; c < slot.size(); ++c) slot[c] = static_cast<std::uint32_t>(c);
      std::sort(slot.begin(), slot.end(), [&](std::uint32_t a, std::uint32_t b) {
        return new_index[candidates[a]] < new_index[candidates[b]];
      });
      std::vector<std::uint32_t> remapped(slot.size());
      std::vector<history_type> remapped_history(slot.size());
      for (std::size_t c = 0; c < slot.size(); ++c) {
        remapped[c] = new_index[candidates[slot[c]]];
        remapped_history[c] = wall_history_[w][slot[c]];
      }
      candidates.swap(remapped);
      wall_history_[w].swap(remapped_history);
    }
    wall_candidates_current_ = false;
    return true;
  }

  // Spheres that may touch a wall before the next neighbour rebuild: within reach plus the
  // skin (a sphere moves at most half a skin before the rebuild, a wall half a skin before
  // these lists are remade), sorted by index so history carries over by merge.
  void update_wall_candidates() {
    const particle_store& p = particles_;
    const double skin = search_.skin();
    const std::size_t materials = materials_.size();
    std::vector<std::uint32_t> fresh;
    for (std::size_t w = 0; w < walls_.size(); ++w) {
      const plane& wall = walls_[w];
      fresh.clear();
      for (std::size_t i = 0; i < p.size(); ++i) {
        const double distance = wall.signed_distance(p.position[i]);
        const double reach = p.radius[i] + law_.interaction_range(pair_table_[p.material[i] * materials + wall.material], p.radius[i], wall_radius);
        if (distance > -skin && distance < reach + skin) fresh.push_back(static_cast<std::uint32_t>(i));
      }
      carry_history(wall_candidates_[w], wall_history_[w], fresh, carried_history_);
      std::swap(wall_history_[w], carried_history_);
      std::swap(wall_candidates_[w], fresh);
    }
    wall_reference_point_.resize(walls_.size());
    for (std::size_t w = 0; w < walls_.size(); ++w) wall_reference_point_[w] = walls_[w].point;
    wall_candidates_current_ = true;
  }

  [[nodiscard]] bool walls_moved_half_skin() const {
    const double limit_squared = 0.25 * search_.skin() * search_.skin();
    for (std::size_t w = 0; w < walls_.size(); ++w) {
      const vec3 moved = walls_[w].point - wall_reference_point_[w];
      // Only motion along the normal changes a plane's distance to the spheres.
      const double along = moved.dot(walls_[w].normal);
      if (along * along > limit_squared) return true;
    }
    return false;
  }

  void check_domain() const {
    const particle_store& p = particles_;
    for (std::size_t i = 0; i < p.size(); ++i)
      if (!inside_domain(p.position[i]))
        throw stability_error("sphere id " + std::to_string(p.id[i]) + " left the domain " + domain_text() +
                                  " at " + vector_text(p.position[i]),
                              step_count_, stable_time_step());
  }

  [[nodiscard]] bool inside_domain(const vec3& x) const {
    return (x.array() >= settings_.domain_lower.array()).all() && (x.array() <= settings_.domain_upper.array()).all();
  }
  static std::string vector_text(const vec3& v) { return detail::format_vector(v); }
  [[nodiscard]] std::string domain_text() const {
    std::string text = "[";
    text += vector_text(settings_.domain_lower);
    text += ", ";
    text += vector_text(settings_.domain_upper);
    text += "]";
    return text;
  }

  material_table materials_;
  simulation_settings settings_;
  ContactLaw law_;
  NeighbourSearch search_;
  BondModel bonds_;
  std::vector<pair_type> pair_table_;  ///< materials x materials, row-major

  particle_store particles_;
  std::vector<plane> walls_;
  std::vector<rigid_body> bodies_;
  bool has_bodies_ = false;
  std::vector<history_type> pair_history_;     ///< aligned with search_.pairs()
  std::vector<history_type> carried_history_;  ///< scratch for the carry at rebuilds
  std::vector<touch> pair_touching_;    ///< aligned with the pairs: in reach last step
  std::vector<touch> carried_touching_;
  static constexpr double wall_radius = std::numeric_limits<double>::infinity();
  std::vector<std::vector<std::uint32_t>> wall_candidates_;  ///< [wall] sorted sphere indices
  std::vector<std::vector<history_type>> wall_history_;      ///< [wall], aligned with the candidates
  std::vector<vec3> wall_reference_point_;                   ///< wall points when the lists were made
  std::vector<vec3> wall_force_;
  std::vector<vec3> wall_torque_;
  std::vector<std::function<vec3(double)>> plane_motion_;
  std::vector<std::optional<servo_control>> servos_;
  std::vector<surface> surfaces_;
  std::vector<mesh_contact> contacts_scratch_;
  bool wall_candidates_current_ = false;

  std::vector<std::uint32_t> row_split_{0, 0};  ///< chunk c owns rows [row_split_[c], row_split_[c+1])
  std::vector<std::uint32_t> share_slot_;       ///< per list entry that straddles chunks: its place in the plan
  std::vector<partner_share> share_values_;     ///< aligned with share_plan_
  std::vector<share_target> share_plan_;        ///< by taking chunk, then source chunk and entry
  std::vector<std::uint32_t> share_plan_start_;  ///< chunk t takes share_plan_[start[t], start[t+1])
  bool shares_pending_ = false;                  ///< the last force evaluation's shares not yet added
  chunk_schedule schedule_;
  std::vector<contact_tally> chunk_contacts_;
  std::vector<vec3> chunk_wall_force_;          ///< [chunk][wall]
  std::vector<vec3> chunk_wall_torque_;         ///< [chunk][wall]
  std::vector<double> chunk_largest_;  ///< per chunk, for largest_over_chunks
  std::vector<std::size_t> chunk_bounds_;
  pair_list sorted_pairs_;             ///< the pair list remapped by the last spatial sort
  unsigned builds_since_sort_ = 0;
  double drift_bound_ = 0.0;                  ///< m: no free sphere moved further since the list was built
  double member_displacement_squared_ = 0.0;  ///< largest squared clump-member drift since then
  std::size_t list_size_ = 0;          ///< spheres when the list was built

  double time_ = 0.0;
  std::uint64_t step_count_ = 0;
  std::size_t pair_contacts_ = 0;
  std::size_t wall_contacts_ = 0;
  double smallest_radius_ = std::numeric_limits<double>::infinity();
  double largest_radius_ = 0.0;
  bool time_step_checked_ = false;
  bool forces_current_ = false;
};

}  // namespace tilth
