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
#include <filesystem>
#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <type_traits>
#include <typeinfo>
#include <utility>
#include <variant>
#include <vector>

#include "tilth/bond/no_bonds.hpp"
#include "tilth/clump/clump_mass_properties.hpp"
#include "tilth/clump/clump_template.hpp"
#include "tilth/clump/rigid_body.hpp"
#include "tilth/concepts.hpp"
#include "tilth/contact/law_traits.hpp"
#include "tilth/contact/roles.hpp"
#include "tilth/core/chunk_schedule.hpp"
#include "tilth/core/contact_kinematics.hpp"
#include "tilth/core/errors.hpp"
#include "tilth/core/inline.hpp"
#include "tilth/core/parameter_checks.hpp"
#include "tilth/core/particle_store.hpp"
#include "tilth/engine/pair_pass.hpp"
#include "tilth/engine/plane_wall_pass.hpp"
#include "tilth/engine/settings.hpp"
#include "tilth/engine/spatial_order.hpp"
#include "tilth/engine/sphere_pass.hpp"
#include "tilth/engine/stability.hpp"
#include "tilth/engine/stiffest_mode.hpp"
#include "tilth/engine/surface_set.hpp"
#include "tilth/geometry/annulus_wall.hpp"
#include "tilth/geometry/cylinder_wall.hpp"
#include "tilth/geometry/plane.hpp"
#include "tilth/geometry/servo.hpp"
#include "tilth/geometry/surface.hpp"
#include "tilth/geometry/triangle_mesh.hpp"
#include "tilth/geometry/wall_motion.hpp"
#include "tilth/integrate/time_step.hpp"
#include "tilth/integrate/velocity_verlet.hpp"
#include "tilth/io/checkpoint.hpp"
#include "tilth/material/material_table.hpp"
#include "tilth/neighbour/history_carry.hpp"
#include "tilth/neighbour/linked_cell.hpp"
#include "tilth/neighbour/verlet_list.hpp"

namespace tilth {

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
  static_assert(
      requires { typename ContactLaw::history_type; },
      "ContactLaw: needs a history_type, value-initialised for a new contact (concepts.hpp)");
  static_assert(
      requires(const ContactLaw& law, const contact_kinematics& k, const pair_type& pp,
               typename ContactLaw::history_type& h) {
        { law(k, pp, h) } -> std::same_as<contact_response>;
      },
      "ContactLaw: needs a const operator()(contact_kinematics, pair_type, history_type&) "
      "-> contact_response");
  static_assert(
      requires(const ContactLaw& law, const pair_type& pp) {
        { law.interaction_range(pp, 1.0, 1.0) } -> std::convertible_to<double>;
      }, "ContactLaw: needs interaction_range(pair_type, r_i, r_j) -> double (0 for contact-only laws)");
  static_assert(::tilth::ContactLaw<ContactLaw>);
  static_assert(
      requires { Integrator::order; }, "Integrator: needs a static `order`");
  static_assert(
      requires(const motion_arrays& s) {
        Integrator::kick_drift(s, std::size_t{}, vec3{}, 0.0);
        Integrator::kick(s, std::size_t{}, vec3{}, 0.0);
      }, "Integrator: needs static kick_drift(motion_arrays, i, g, dt) and kick(motion_arrays, i, g, dt)");
  static_assert(::tilth::Integrator<Integrator>);
  static_assert(
      requires(NeighbourSearch& n, const particle_store& p) {
        { n.update(p, 0.0) } -> std::convertible_to<bool>;
        { n.update(p, 0.0, 0.0) } -> std::convertible_to<bool>;
      },
      "NeighbourSearch: needs update(particle_store, margin) and "
      "update(particle_store, margin, max_displacement_squared) -> bool");
  static_assert(
      requires(const NeighbourSearch& n) {
        { n.pairs() } -> std::convertible_to<const pair_list&>;
        { n.previous_pairs() } -> std::convertible_to<const pair_list&>;
      }, "NeighbourSearch: needs pairs() and previous_pairs() -> const pair_list&");
  static_assert(
      requires(const NeighbourSearch& n) {
        { n.reference_positions() } -> std::convertible_to<const vec3*>;
        { n.skin() } -> std::convertible_to<double>;
      }, "NeighbourSearch: needs reference_positions() -> const vec3* (or null) and skin() -> double");
  static_assert(::tilth::NeighbourSearch<NeighbourSearch>);

 public:
  using contact_law_type = ContactLaw;
  using history_type = typename ContactLaw::history_type;
  static constexpr bool spin_axis_needed = requires { requires ContactLaw::needs_spin_axis; };
  /// The pair loop this law gets (engine/pair_pass.hpp): lane, staged or one pass.
  static constexpr bool lane_law = engine::pair_pass<ContactLaw>::lane_law;
  static constexpr bool staged_law = engine::pair_pass<ContactLaw>::staged_law;

  simulation(material_table materials, simulation_settings settings, ContactLaw law = {}, NeighbourSearch search = {},
             BondModel bonds = {})
      : materials_(std::move(materials)),
        settings_(validated_settings(settings)),
        law_(std::move(law)),
        search_(std::move(search)),
        bonds_(std::move(bonds)) {
    // Here, where the class is complete: add_forces takes the simulation.
    static_assert(::tilth::BondModel<BondModel, simulation>,
                  "BondModel: needs add_forces(simulation&), called after the contact forces (concepts.hpp)");
    if (materials_.size() == 0) throw parameter_error("material count", 0.0, "[1, 65535]");
    surfaces_ = engine::surface_set<ContactLaw>(settings_.domain_lower, settings_.domain_upper);
    const std::size_t n = materials_.size();
    pair_table_.resize(n * n);
    for (std::size_t a = 0; a < n; ++a)
      for (std::size_t b = 0; b < n; ++b) {
        const bool both_rigid =
            materials_[static_cast<material_id>(a)].rigid() && materials_[static_cast<material_id>(b)].rigid();
        if (!both_rigid)
          pair_table_[a * n + b] =
              make_law_pair(law_, materials_.resolve(static_cast<material_id>(a), static_cast<material_id>(b)));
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
  std::size_t add_clump(const clump_template& t, const clump_mass_properties& props, material_id material,
                        const vec3& position, const Eigen::Quaterniond& orientation = Eigen::Quaterniond::Identity(),
                        const vec3& velocity = vec3::Zero(), const vec3& angular_velocity = vec3::Zero()) {
    t.validate();
    require_material(material, "clump.material");
    check::finite("clump.position", position);
    check::finite("clump.velocity", velocity);
    check::finite("clump.angular_velocity", angular_velocity);
    if (!(props.mass > 0.0))
      throw parameter_error("clump mass", props.mass, "(0, inf): compute it with mass_properties()");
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
    // The smallest principal moment: a body turns most easily about that axis, so the scalar
    // inertia of a member is the one that gives the shortest rotational periods (time step) and
    // the weakest rolling limiter.
    double smallest_moment = std::numeric_limits<double>::infinity();
    for (int a = 0; a < 3; ++a)
      if (props.principal_moments[a] > 0.0) smallest_moment = std::min(smallest_moment, props.principal_moments[a]);
    if (!std::isfinite(smallest_moment))
      throw parameter_error("clump principal_moments", props.principal_moments.maxCoeff(),
                            "(0, inf) on at least one axis: compute them with mass_properties()");
    for (const clump_member& m : t.members) {
      const vec3 offset = props.principal_axes.transpose() * (m.offset - props.centre_of_mass);
      const vec3 x = position + r * offset;
      const particle_index i =
          add_sphere({x, m.radius, material, velocity + angular_velocity.cross(vec3(r * offset)), angular_velocity});
      particle_store& p = particles_;
      p.join_body(i, static_cast<std::uint32_t>(index));
      p.mass[i] = b.mass;  // m* and contact-time estimates see the body
      p.inverse_mass[i] = b.inverse_mass;
      p.moment_of_inertia[i] = smallest_moment;  // the laws' rotational inertia is the body's too
      p.inverse_moment_of_inertia[i] = 0.0;      // never integrated alone
      p.body_arm[i] = r * offset;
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
    if (w >= walls_.size())
      throw parameter_error("wall index", static_cast<double>(w), "[0, " + std::to_string(walls_.size()) + ")");
    if (servos_.size() > w && servos_[w])
      throw parameter_error("wall " + std::to_string(w), "has a servo", "either a servo or a prescribed motion");
    plane_motion_.resize(walls_.size());
    plane_motion_[w] = std::move(velocity);
  }
  /// Moves plane w at once to pass through `point` (a set-up step, such as bringing a lid down
  /// to the top of a settled bed; the wall's contacts start afresh).
  void set_wall_point(std::size_t w, const vec3& point) {
    if (w >= walls_.size())
      throw parameter_error("wall index", static_cast<double>(w), "[0, " + std::to_string(walls_.size()) + ")");
    check::finite("wall point", point);
    walls_[w].point = point;
    wall_history_[w].clear();
    wall_candidates_[w].clear();
    wall_candidates_current_ = false;
  }
  /// A new time step (checked against the stable limit at the next step, as at construction).
  void set_time_step(double dt) {
    check::positive("time_step", dt);
    settings_.time_step = dt;
    time_step_checked_ = false;
  }
  /// A servo on plane w: it moves along the normal to hold the force the spheres put on it.
  void set_servo(std::size_t w, const servo_control& servo) {
    if (w >= walls_.size())
      throw parameter_error("wall index", static_cast<double>(w), "[0, " + std::to_string(walls_.size()) + ")");
    servo.validate();
    servos_.resize(walls_.size());
    servos_[w] = servo;
  }
  [[nodiscard]] const servo_control& servo(std::size_t w) const { return servos_.at(w).value(); }

  /// A triangle-mesh wall, optionally moving; returns its surface index.
  std::size_t add_mesh(triangle_mesh mesh, material_id material, wall_motion motion = {}) {
    require_material(material, "mesh.material");
    const std::size_t index = surfaces_.add(std::move(mesh), material, std::move(motion));
    time_step_checked_ = false;
    return index;
  }
  /// An analytic cylinder wall, optionally moving; returns its surface index.
  std::size_t add_cylinder(const cylinder_wall& c, material_id material, wall_motion motion = {}) {
    return add_analytic_surface(c, material, std::move(motion), "cylinder.material");
  }
  /// An analytic flat ring wall, optionally moving; returns its surface index.
  std::size_t add_annulus(const annulus_wall& a, material_id material, wall_motion motion = {}) {
    return add_analytic_surface(a, material, std::move(motion), "annulus.material");
  }
  [[nodiscard]] std::size_t surface_count() const noexcept { return surfaces_.size(); }
  /// Force the spheres exert on surface s, and its torque about the surface's axis point (N, N m).
  [[nodiscard]] const vec3& surface_force(std::size_t s) const { return surfaces_.at(s).force; }
  [[nodiscard]] const vec3& surface_torque(std::size_t s) const { return surfaces_.at(s).torque; }
  /// Surface s's shape if it is a Shape (triangle_mesh, cylinder_wall), else null.
  template <Surface Shape>
  [[nodiscard]] const Shape* surface_shape_of(std::size_t s) const {
    return surfaces_.template shape<Shape>(s);
  }
  [[nodiscard]] const triangle_mesh* surface_mesh(std::size_t s) const { return surface_shape_of<triangle_mesh>(s); }
  [[nodiscard]] const cylinder_wall* surface_cylinder(std::size_t s) const {
    return surface_shape_of<cylinder_wall>(s);
  }

  // ---- running ------------------------------------------------------------------------

  /// One time step.
  void step() { advance(1); }

  /// Runs up to `steps` steps; every `every` steps calls observe(sim) then stop(sim), and
  /// stops early when stop returns true. Returns the number of steps taken.
  template <class Observer = null_observer, class StopCondition = never_stop>
  std::uint64_t run(std::uint64_t steps, Observer&& observe = {}, std::uint64_t every = 1, StopCondition&& stop = {}) {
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

  // ---- checkpoints --------------------------------------------------------------------
  // The whole state between two runs (docs/checkpoints.md): spheres, clumps, bonds with their
  // state, contact histories, the neighbour list with its reference positions, walls with
  // their motion state and servo integrals, surfaces where their motion has taken them, time,
  // step count and counters. Loaded into a simulation set up as the one that saved it (same
  // materials, law, bond table, walls, surfaces and wall motions; spheres may differ: they are
  // replaced), the next run gives the same bytes as the saved one would have. What a
  // simulation cannot save is the program's: its set-up and the functions of time that move
  // walls (restored time gives them the same values). A run whose batches differ is not the
  // same bytes: between observations the engine merges half kicks (run() with an observer at
  // the checkpoint's step is the uninterrupted run to compare with).

  /// The state through a checkpoint archive: a program appends its own state after it in the
  /// same file (io/checkpoint.hpp). Writing reads the state only.
  template <class Archive>
  void checkpoint(Archive& a) {
    a.section("simulation");
    a.expect("simulation type", std::string(typeid(simulation).name()));
    a.expect("materials", materials_.size());
    a.expect("plane walls", walls_.size());
    a.section("particles");
    if constexpr (!Archive::loading) {
      if (shares_pending_) {
        // The straddling pairs' shares, added as the next pass would add them: a loading
        // simulation then needs neither the share plan nor the same thread count.
        particle_store folded = particles_;
        add_pending_shares(folded);
        a(folded);
      } else {
        a(particles_);
      }
    } else {
      a(particles_);
    }
    a(bodies_, has_bodies_);
    a.section("contacts");
    a(pair_history_, pair_touching_);
    a.section("walls");
    a(walls_, wall_candidates_, wall_history_, wall_reference_point_, wall_force_, wall_torque_, servos_,
      wall_candidates_current_);
    a.section("surfaces");
    a(surfaces_);
    a.section("neighbour search");
    if constexpr (requires { search_.checkpoint(a); })
      a(search_);
    else
      static_assert(
          requires { search_.checkpoint(a); }, "NeighbourSearch: needs checkpoint(Archive&) to save");
    a.section("bonds");
    if constexpr (requires { bonds_.checkpoint(a); })
      a(bonds_);
    else
      static_assert(
          requires { bonds_.checkpoint(a); }, "BondModel: needs checkpoint(Archive&) to save");
    a.section("counters");
    a(settings_.time_step, builds_since_sort_, drift_bound_, member_displacement_squared_, list_size_, time_,
      step_count_, pair_contacts_, wall_contacts_, smallest_radius_, largest_radius_, time_step_checked_,
      forces_current_);
    if constexpr (Archive::loading) {
      check_loaded(a);
      after_load();
    }
  }

  /// Writes the state to `path` whole (write, then rename): a killed run leaves the last
  /// complete checkpoint. The state is not changed.
  void save_checkpoint(const std::filesystem::path& path) const {
    io::checkpoint_writer w;
    write_checkpoint(w);
    w.save(path);
  }
  /// The state into a writer the caller goes on writing (a program's own state after it).
  void write_checkpoint(io::checkpoint_writer& w) const {
    const_cast<simulation&>(*this).checkpoint(w);  // the writer only reads
  }
  /// Replaces the state with the one saved at `path`; a file that does not fit this set-up,
  /// or is truncated or damaged, is refused with an io::checkpoint_error and changes nothing.
  void load_checkpoint(const std::filesystem::path& path) {
    io::checkpoint_reader r(path);
    load_from(r, true);
  }
  /// The same from a reader the caller goes on reading (a program's own state after it); a
  /// refused simulation part changes nothing, the caller's parts after it are the caller's.
  void load_checkpoint(io::checkpoint_reader& r) { load_from(r, false); }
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
    return particles_.empty() ? 0.0
                              : 2.0 * static_cast<double>(pair_contacts_) / static_cast<double>(particles_.size());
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
    double wall_speed = 0.0;
    std::vector<material_id> wall_materials;
    for (const plane& w : walls_) {
      wall_speed = std::max(wall_speed, w.velocity.norm());
      wall_materials.push_back(w.material);
    }
    for (std::size_t w = 0; w < servos_.size(); ++w)
      if (servos_[w]) wall_speed = std::max(wall_speed, servos_[w]->max_speed);
    for (const auto& s : surfaces_) {
      wall_speed =
          std::max(wall_speed, s.motion.translation_at(time_).norm() + std::abs(s.motion.rate_at(time_)) * s.extent);
      wall_materials.push_back(s.material);
    }
    // Clump members: the mass a contact meets is less than the body's, as the body turns.
    std::vector<double> contact_mass;
    if (has_bodies_) {
      contact_mass = particles_.mass;
      for (const rigid_body& b : bodies_)
        for (std::size_t k = 0; k < b.members.size(); ++k) contact_mass[b.members[k]] = b.contact_mass(b.offsets[k]);
    }
    double stable = engine::contact_time_step(
        settings_, particles_, materials_, law_,
        [this](material_id a, material_id b) -> const pair_type& { return pair(a, b); }, wall_speed, wall_materials,
        has_bodies_ ? contact_mass.data() : nullptr);
    // Bonds, once formed: their stiffest natural period over the bond model's steps per period.
    if constexpr (requires {
                    bonds_.shortest_period();
                    bonds_.settings().min_steps_per_period;
                  })
      stable = std::min(stable, bonds_.shortest_period() / bonds_.settings().min_steps_per_period);
    return stable;
  }

  /// The stiffest mode of the contacts as they stand (engine/stiffest_mode.hpp, docs/physics.md
  /// §6): each free sphere and each clump a block of six degrees of freedom, each touching contact
  /// a Hertz normal tangent stiffness 2 E* sqrt(R* delta) and a Mindlin tangential 8 G* sqrt(R* delta)
  /// at its contact point, with the dashpots the laws apply (m* of the masses the engine uses).
  /// Plane walls and surfaces are fixed partners. stable_time_step() bounds the step from one
  /// impact; a packed bed under load, each body held by many contacts at large overlaps, and a
  /// clump that turns under them, can need a step several times shorter.
  /// `warm` (optional) carries the mode's shape from one call to the next (find_stiffest_mode).
  [[nodiscard]] engine::stiffest_mode stiffest_mode(int max_iterations = 5000, double tolerance = 1e-7,
                                                    engine::mode_shape* warm = nullptr) const {
    const particle_store& p = particles_;
    // Blocks: the free spheres, then the bodies.
    std::vector<std::uint32_t> block_of(p.size());
    std::vector<engine::mode_block> blocks;
    std::vector<vec3> centre;
    for (std::size_t i = 0; i < p.size(); ++i) {
      if (p.body[i] != no_body) continue;
      block_of[i] = static_cast<std::uint32_t>(blocks.size());
      engine::mode_block b;
      b.mass = p.mass[i];
      b.inertia = Eigen::Matrix3d::Identity() * p.moment_of_inertia[i];
      b.inverse_inertia = Eigen::Matrix3d::Identity() * p.inverse_moment_of_inertia[i];
      blocks.push_back(b);
      centre.push_back(p.position[i]);
    }
    for (const rigid_body& body : bodies_) {
      const Eigen::Matrix3d r = body.orientation.toRotationMatrix();
      vec3 inverse = vec3::Zero();
      for (int k = 0; k < 3; ++k)
        if (body.principal_moments[k] > 0.0) inverse[k] = 1.0 / body.principal_moments[k];
      engine::mode_block b;
      b.mass = body.mass;
      b.inertia = r * body.principal_moments.asDiagonal() * r.transpose();
      b.inverse_inertia = r * inverse.asDiagonal() * r.transpose();
      for (const std::uint32_t i : body.members) block_of[i] = static_cast<std::uint32_t>(blocks.size());
      blocks.push_back(b);
      centre.push_back(body.position);
    }
    std::vector<engine::mode_contact> contacts;
    // n points from the partner to sphere i; the contact point lies R_i - delta/2 from i's centre.
    const auto add = [&](std::size_t i, std::uint32_t partner, const vec3& partner_point, const vec3& n,
                         const pair_parameters& pair, double effective_radius, double overlap, double effective_mass) {
      engine::mode_contact c;
      c.a = block_of[i];
      c.b = partner;
      const vec3 point = p.position[i] - (p.radius[i] - 0.5 * overlap) * n;
      c.arm_a = point - centre[c.a];
      if (partner != engine::mode_contact::wall) c.arm_b = partner_point - centre[partner];
      c.normal = n;
      const double a = std::sqrt(effective_radius * overlap), root = std::sqrt(a * effective_mass);
      c.normal_stiffness = 2.0 * pair.effective_youngs_modulus * a;
      c.tangential_stiffness = 8.0 * pair.effective_shear_modulus * a;
      c.normal_damping = pair.normal_damping_per_root * root;
      c.tangential_damping = pair.tangential_damping_per_root * root;
      contacts.push_back(c);
    };
    if (list_size_ == p.size())
      search_.pairs().for_each_pair([&](std::uint32_t i, std::uint32_t j, std::uint32_t) {
        if (p.body[i] != no_body && p.body[i] == p.body[j]) return;
        const vec3 between = p.position[i] - p.position[j];
        const double distance = between.norm();
        const double overlap = p.radius[i] + p.radius[j] - distance;
        if (!(overlap > 0.0) || !(distance > 0.0)) return;
        const vec3 n = between / distance;
        const double R = p.radius[i] * p.radius[j] / (p.radius[i] + p.radius[j]);
        const double m = p.mass[i] * p.mass[j] / (p.mass[i] + p.mass[j]);
        add(i, block_of[j], p.position[i] - (p.radius[i] - 0.5 * overlap) * n, n,
            material_pair(p.material[i], p.material[j]), R, overlap, m);
      });
    for (const plane& w : walls_)
      for (std::size_t i = 0; i < p.size(); ++i) {
        const double overlap = p.radius[i] - w.signed_distance(p.position[i]);
        if (overlap > 0.0 && overlap < p.radius[i])
          add(i, engine::mode_contact::wall, vec3::Zero(), w.normal, material_pair(p.material[i], w.material),
              p.radius[i], overlap, p.mass[i]);
      }
    std::vector<mesh_contact> touching;
    for (std::size_t k = 0; k < surfaces_.size(); ++k) {
      const auto& surface = surfaces_.at(k);
      for (std::size_t i = 0; i < p.size(); ++i) {
        touching.clear();
        std::visit([&](const Surface auto& shape) { shape.contacts(p.position[i], p.radius[i], touching); },
                   surface.shape);
        for (const mesh_contact& c : touching)
          add(i, engine::mode_contact::wall, vec3::Zero(), c.normal, material_pair(p.material[i], surface.material),
              p.radius[i], p.radius[i] - c.distance, p.mass[i]);
      }
    }
    engine::stiffest_mode mode = engine::find_stiffest_mode(blocks, contacts, max_iterations, tolerance, warm);
    if (!blocks.empty()) mode.where = centre[mode.block];
    return mode;
  }

 private:
  template <class Shape>
  std::size_t add_analytic_surface(const Shape& shape, material_id material, wall_motion motion, const char* what) {
    require_material(material, what);
    shape.validate();
    const std::size_t index = surfaces_.add(shape, material, std::move(motion));
    time_step_checked_ = false;
    return index;
  }

  // ---- checkpoint helpers --------------------------------------------------------------

  /// The pending shares added into q's forces in the order the next pass over the spheres adds
  /// them (chunk by chunk, each in plan order): the same sums, bit for bit.
  void add_pending_shares(particle_store& q) const {
    double* const rolling_moment = rolling_moments_live() ? q.rolling_moment.data() : nullptr;
    const std::size_t chunks = share_plan_start_.empty() ? 0 : share_plan_start_.size() - 1;
    for (std::size_t c = 0; c < chunks; ++c)
      engine::add_shares(q.force.data(), q.torque.data(), rolling_moment, share_plan_.data() + share_plan_start_[c],
                         share_plan_.data() + share_plan_start_[c + 1], share_values_.data() + share_plan_start_[c],
                         pair_touching_.data());
  }

  /// Loads into a simulation of this one's set-up (materials, law, bond model, walls, surfaces),
  /// so that a refused file leaves this one as it was, then takes its state; the wall motions
  /// (functions of time, not saved) stay. `whole_file`: nothing may follow the simulation.
  void load_from(io::checkpoint_reader& r, bool whole_file) {
    simulation loaded(materials_, settings_, law_, search_, bonds_);
    loaded.walls_ = walls_;        // their count is checked, their state loaded
    loaded.surfaces_ = surfaces_;  // their shapes and materials are checked, their state loaded
    loaded.checkpoint(r);
    if (whole_file) r.finish();  // before taking the state: a file with more in it is not ours
    std::vector<std::function<vec3(double)>> motions = std::move(plane_motion_);
    *this = std::move(loaded);
    plane_motion_ = std::move(motions);
  }
  /// After a load: the share plan for this thread count (the saved shares were added).
  void after_load() {
    shares_pending_ = false;
    share_values_.clear();
    row_split_.assign(2, 0);
    split_rows();
  }

  /// The loaded arrays fit one another and hold values add_sphere, add_clump and add_wall
  /// would accept (a file that passed its checksum but not these was written by other code).
  template <class Archive>
  void check_loaded(Archive& a) const {
    const particle_store& p = particles_;
    const std::size_t n = p.size();
    const auto where = [](const char* what, std::size_t i) { return std::string(what) + " " + std::to_string(i); };
    if (!(settings_.time_step > 0.0) || !std::isfinite(settings_.time_step)) a.fail("a time step that is not positive");
    if (!std::isfinite(time_)) a.fail("a time that is not finite");
    double smallest = std::numeric_limits<double>::infinity(), largest = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      smallest = std::min(smallest, p.radius[i]);
      largest = std::max(largest, p.radius[i]);
      if (!p.position[i].allFinite() || !inside_domain(p.position[i]))
        a.fail(where("sphere", i) + " outside the domain " + domain_text());
      if (!(p.radius[i] > 0.0) || !std::isfinite(p.radius[i])) a.fail(where("sphere", i) + " with a radius not > 0");
      if (!(p.mass[i] > 0.0) || !(p.inverse_mass[i] > 0.0) || !(p.moment_of_inertia[i] > 0.0) ||
          !std::isfinite(p.mass[i] + p.inverse_mass[i] + p.moment_of_inertia[i] + p.inverse_moment_of_inertia[i]) ||
          !(p.inverse_moment_of_inertia[i] >= 0.0))
        a.fail(where("sphere", i) + " with a mass or inertia not > 0");
      if (!p.velocity[i].allFinite() || !p.angular_velocity[i].allFinite() || !p.force[i].allFinite() ||
          !p.torque[i].allFinite() || !std::isfinite(p.rolling_moment[i]) || !p.spin_axis[i].allFinite() ||
          !p.body_arm[i].allFinite())
        a.fail(where("sphere", i) + " with a motion that is not finite");
      if (p.material[i] >= materials_.size() || materials_[p.material[i]].rigid())
        a.fail(where("sphere", i) + " of a material that is not a particle material here");
    }
    // The radii bounds are the spheres', and no sphere moves faster than the runaway check allows
    // (a run that saved such a state would have stopped the step before).
    if (n > 0 && (smallest != smallest_radius_ || largest != largest_radius_))
      a.fail("radius bounds that are not the spheres'");
    const double fastest = settings_.runaway_displacement_fraction * smallest / settings_.time_step;
    for (std::size_t i = 0; i < n; ++i)
      if (!(p.velocity[i].norm() <= fastest)) a.fail(where("sphere", i) + " faster than the runaway limit");
    for (std::size_t b = 0; b < bodies_.size(); ++b) {
      const rigid_body& body = bodies_[b];
      if (!(body.mass > 0.0) || !std::isfinite(body.mass) || !(body.inverse_mass > 0.0) || !body.position.allFinite() ||
          !body.velocity.allFinite() || !body.angular_momentum.allFinite() || !body.principal_moments.allFinite() ||
          !(body.principal_moments.minCoeff() >= 0.0) || !body.orientation.coeffs().allFinite() ||
          std::abs(body.orientation.norm() - 1.0) > 1e-6)
        a.fail(where("clump", b) + " with a mass, inertia, orientation or motion out of range");
    }
    for (const plane& w : walls_)
      if (!w.point.allFinite() || !w.velocity.allFinite() || !w.normal.allFinite() ||
          std::abs(w.normal.norm() - 1.0) > 1e-9 || w.material >= materials_.size())
        a.fail("a plane wall with a point, normal, velocity or material out of range");
    for (std::size_t s = 0; s < surfaces_.size(); ++s)
      for (const std::uint32_t i : surfaces_.at(s).candidates)
        if (i >= n) a.fail("a surface candidate beyond the spheres");
    if constexpr (requires { search_.reference_count(); })
      if (list_size_ == n && search_.reference_positions() != nullptr && search_.reference_count() != n)
        a.fail("neighbour-list reference positions that do not match the spheres");
    if constexpr (requires { bonds_.fits(n); })
      if (!bonds_.fits(n)) a.fail("bonds between spheres that are not there");
    const pair_list& list = search_.pairs();
    if (pair_history_.size() != list.size() || pair_touching_.size() != list.size())
      a.fail("contact histories that do not match the pair list");
    if (list.rows() > n) a.fail("a pair list with more rows than spheres");
    for (const std::uint32_t j : list.partner)
      if (j >= n) a.fail("a pair partner beyond the spheres");
    if (wall_candidates_.size() != walls_.size() || wall_history_.size() != walls_.size() ||
        wall_force_.size() != walls_.size() || wall_torque_.size() != walls_.size() || servos_.size() > walls_.size())
      a.fail("wall arrays of different counts");
    for (std::size_t w = 0; w < walls_.size(); ++w) {
      if (wall_history_[w].size() != wall_candidates_[w].size()) a.fail("wall histories that do not match");
      for (const std::uint32_t i : wall_candidates_[w])
        if (i >= n) a.fail("a wall candidate beyond the spheres");
    }
    for (const rigid_body& b : bodies_)
      for (const std::uint32_t m : b.members)
        if (m >= n || b.offsets.size() != b.members.size()) a.fail("a clump member beyond the spheres");
    for (std::size_t i = 0; i < n; ++i)
      if (p.body[i] != no_body && p.body[i] >= bodies_.size()) a.fail("a sphere of a clump that is not there");
  }

  // ---- forces -------------------------------------------------------------------------

  using pair_pass_type = engine::pair_pass<ContactLaw>;
  using sphere_arrays = engine::sphere_arrays;
  using touch = engine::touch;
  using partner_share = engine::partner_share;
  using share_target = engine::share_target;
  using pair_loop_arrays = typename pair_pass_type::pair_loop_arrays;
  using lane_batch = typename pair_pass_type::lane_batch;

  struct contact_tally {
    std::size_t pairs = 0, walls = 0;
  };
  // ---- the passes over the spheres ----------------------------------------------------

  /// What integrate_bodies reports of the clump members.
  struct pass_maxima {
    double speed_squared = 0.0, displacement_squared = 0.0;
  };
  /// The larger of two, keeping a NaN (std::max would drop it).
  TILTH_INLINE static double larger_of(double x, double y) { return (y > x || y != y) ? y : x; }

  using pass_kind = engine::pass_kind;

  /// Whether the law leaves rolling moments to the integrator (implicit type A rolling
  /// friction): the engine then sums them per sphere (particle_store::rolling_moment) and the
  /// kicks apply them.
  [[nodiscard]] bool rolling_moments_live() const noexcept {
    if constexpr (requires { law_.leaves_rolling_moments(); })
      return law_.leaves_rolling_moments();
    else
      return false;
  }
  /// Whether the integrator has the kicks that apply those moments (velocity_verlet does).
  static constexpr bool resisting_integrator =
      requires(const motion_arrays& s, std::size_t i, const vec3& g, double dt) {
        Integrator::kick_resisted(s, i, g, dt);
        Integrator::kick_drift_resisted(s, i, g, dt);
      };

  /// Whether the engine keeps particle_store::spin_axis: the law can read it, and as
  /// configured does (LIGGGHTS-form rolling does not).
  [[nodiscard]] bool spin_axis_live() const noexcept {
    if constexpr (!spin_axis_needed)
      return false;
    else if constexpr (requires { law_.reads_spin_axis(); })
      return law_.reads_spin_axis();
    else
      return true;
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
        throw parameter_error(
            "rolling friction integration", "implicit",
            "explicit_torque with this integrator (implicit needs kick_resisted, as velocity_verlet has)");
      else {
        if (bodies)
          return spin ? sphere_pass_chunks<Kind, true, true, true>() : sphere_pass_chunks<Kind, true, false, true>();
        return spin ? sphere_pass_chunks<Kind, false, true, true>() : sphere_pass_chunks<Kind, false, false, true>();
      }
    }
    if (bodies)
      return spin ? sphere_pass_chunks<Kind, true, true, false>() : sphere_pass_chunks<Kind, true, false, false>();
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
        engine::add_shares(force, torque, rolling_moment, plan + plan_start[c], plan + plan_start[c + 1],
                           values + plan_start[c], touching);
      return engine::sphere_pass<Integrator>::template range<Kind, Bodies, Spin, Resisted>(
          motion, force, torque, rolling_moment, spin_axis, body, begin, end, g, dt);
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
    surfaces_.advance(time_, dt);
  }

  /// Adds contact, wall and bond forces at the current positions to the (cleared) sphere
  /// forces; gravity is the integrator's.
  void accumulate_forces() {
    particle_store& p = particles_;
    // The engine bounds the displacement; without reference positions the search checks itself.
    const bool measured = list_size_ == p.size() && search_.reference_positions() != nullptr;
    bool rebuilt = false;
    if (measured) {
      const double moved = moved_squared();
      if (std::isnan(moved)) stop_not_finite();  // a sphere's position is NaN: no cell holds it
      rebuilt = search_.update(p, interaction_margin(), moved);
    } else {
      rebuilt = search_.update(p, interaction_margin());
    }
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
        const auto first = static_cast<std::size_t>(std::lower_bound(candidates.begin(), candidates.end(), begin) -
                                                    candidates.begin());
        const auto last =
            static_cast<std::size_t>(std::lower_bound(candidates.begin(), candidates.end(), end) - candidates.begin());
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
    if (!surfaces_.empty())
      wall_contacts_ += surfaces_.add_forces(law_, pair_table_.data(), materials_.size(), particles_, time_,
                                             settings_.time_step, search_.skin(), rebuilt, rolling_moments_live());
    bonds_.add_forces(*this);
  }

  sphere_arrays hot_arrays() {
    particle_store& p = particles_;
    // rolling_moment is null unless the law leaves moments: the loops then skip the sums.
    return {p.force.data(),    p.torque.data(), rolling_moments_live() ? p.rolling_moment.data() : nullptr,
            p.position.data(), p.radius.data(), p.material.data()};
  }

  /// The pair loop over rows [begin, end) (engine/pair_pass.hpp). Returns the touching pairs.
  std::size_t pair_rows(std::uint32_t begin, std::uint32_t end) {
    return pair_pass_type::rows(law_, pair_arrays(), spin_axis_live(), begin, end);
  }

  pair_loop_arrays pair_arrays() {
    particle_store& p = particles_;
    const pair_list& list = search_.pairs();
    return {hot_arrays(),         p.contact_view(),   pair_table_.data(),   list.row_start.data(),
            list.partner.data(),  p.body.data(),      pair_history_.data(), pair_touching_.data(),
            share_values_.data(), share_slot_.data(), materials_.size(),    settings_.time_step,
            has_bodies_};
  }
  /// Wall w against its candidates [begin, end) (engine/plane_wall_pass.hpp); returns the
  /// force the spheres put on it.
  vec3 wall_range(std::size_t w, std::size_t begin, std::size_t end, std::size_t& contact_count, vec3& wall_torque) {
    using pass = engine::plane_wall_pass<ContactLaw>;
    const typename pass::wall_arrays a{hot_arrays(),      particles_.contact_view(), pair_table_.data(),
                                       materials_.size(), settings_.time_step,       spin_axis_live()};
    return pass::range(law_, a, walls_[w], wall_candidates_[w].data(), wall_history_[w].data(), begin, end,
                       contact_count, wall_torque);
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
      return static_cast<std::size_t>(std::upper_bound(row_split_.begin(), row_split_.end(), sphere) -
                                      row_split_.begin()) -
             1;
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
    if (settings_.threads == 1)
      f(std::size_t{0});
    else
      schedule_.run(settings_.threads, chunk_count(), f);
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
    body_inverse_moments_.resize(bodies_.size());
    // Kicks and drift, clump by clump.
    for (std::size_t bi = 0; bi < bodies_.size(); ++bi) {
      rigid_body& b = bodies_[bi];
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
      if (open) b.position += dt * b.velocity;
      body_inverse_moments_[bi] = b.inverse_moments();
    }
    // The orientations, R and w in batches of clumps (clump/orientation_lanes.hpp); then the
    // members follow their clump.
    detail::orientation_batch batch;
    for (std::size_t first = 0; first < bodies_.size(); first += detail::orientation_batch_size) {
      const std::size_t n = std::min(detail::orientation_batch_size, bodies_.size() - first);
      for (std::size_t k = 0; k < n; ++k) {
        const rigid_body& b = bodies_[first + k];
        const vec3& inverse = body_inverse_moments_[first + k];
        batch.qw[k] = b.orientation.w(), batch.qx[k] = b.orientation.x();
        batch.qy[k] = b.orientation.y(), batch.qz[k] = b.orientation.z();
        batch.lx[k] = b.angular_momentum.x(), batch.ly[k] = b.angular_momentum.y(),
        batch.lz[k] = b.angular_momentum.z();
        batch.ix[k] = inverse.x(), batch.iy[k] = inverse.y(), batch.iz[k] = inverse.z();
      }
      open ? detail::advance_orientations<true>(batch, n, dt) : detail::advance_orientations<false>(batch, n, dt);
      for (std::size_t k = 0; k < n; ++k) {
        rigid_body& b = bodies_[first + k];
        if (open) b.orientation = Eigen::Quaterniond(batch.qw[k], batch.qx[k], batch.qy[k], batch.qz[k]);
        Eigen::Matrix3d r;
        r << batch.r00[k], batch.r01[k], batch.r02[k], batch.r10[k], batch.r11[k], batch.r12[k], batch.r20[k],
            batch.r21[k], batch.r22[k];
        const vec3 w(batch.wx[k], batch.wy[k], batch.wz[k]);  // angular_velocity()'s arithmetic
        for (std::size_t j = 0; j < b.members.size(); ++j) {
          const std::uint32_t m = b.members[j];
          const vec3 arm = r * b.offsets[j];
          if (open) {
            p.position[m] = b.position + arm;
            p.body_arm[m] = arm;
            p.force[m] = vec3::Zero();
            p.torque[m] = vec3::Zero();
            p.rolling_moment[m] = 0.0;
            if (reference)
              out.displacement_squared =
                  std::max(out.displacement_squared, (p.position[m] - reference[m]).squaredNorm());
          }
          p.velocity[m] = b.velocity + w.cross(arm);
          p.angular_velocity[m] = w;
          if (spin_axis_live()) p.spin_axis[m] = unit_spin(w);
          out.speed_squared = std::max(out.speed_squared, p.velocity[m].squaredNorm());
        }
      }
    }
    return out;
  }

  void require_material(material_id m, const char* what) const {
    if (m >= materials_.size()) throw parameter_error(what, m, "[0, " + std::to_string(materials_.size()) + ")");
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
      throw parameter_error(
          "time_step", settings_.time_step,
          "(0, " + detail::format_number(stable) + "] s: the stable limit (min of " +
              detail::format_number(settings_.rayleigh_fraction_limit) + " x Rayleigh time and Hertz contact time / " +
              detail::format_number(settings_.hertz_steps_per_contact) + "); set allow_unstable_time_step to override");
    }
    time_step_checked_ = true;
  }

  /// Stops the run naming the first sphere whose position or velocity is not finite.
  void stop_not_finite() const {
    if (const auto what =
            engine::runaway_diagnosis(particles_, std::numeric_limits<double>::infinity(), settings_.time_step))
      throw stability_error(*what, step_count_, stable_time_step());
  }

  void check_runaway(double max_speed_squared) {
    const double limit = settings_.runaway_displacement_fraction * smallest_radius_ / settings_.time_step;
    if (max_speed_squared <= limit * limit) return;
    if (const auto what = engine::runaway_diagnosis(particles_, limit, settings_.time_step))
      throw stability_error(*what, step_count_, stable_time_step());
  }

  // ---- spatial sorting ------------------------------------------------------------------

  /// Reorders the spheres by the Morton code of their cell (cells of 2 R_max); remaps the
  /// current pair list (into sorted_pairs_), its history and the wall candidates to the new
  /// indices. Returns false if the order did not change.
  bool sort_spatially() {
    particle_store& p = particles_;
    const std::size_t n = p.size();
    if (n < 2) return false;
    const std::vector<std::uint32_t> order = engine::morton_order(p.position, 2.0 * largest_radius_);
    bool identity = true;
    for (std::size_t k = 0; k < n && identity; ++k) identity = order[k] == k;
    if (identity) return false;
    std::vector<std::uint32_t> new_index(n);
    for (std::size_t k = 0; k < n; ++k) new_index[order[k]] = static_cast<std::uint32_t>(k);

    p.permute(order);
    if constexpr (requires { bonds_.renumber(new_index); }) bonds_.renumber(new_index);
    surfaces_.renumber(new_index);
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
      std::sort(slot.begin(), slot.end(),
                [&](std::uint32_t a, std::uint32_t b) { return new_index[candidates[a]] < new_index[candidates[b]]; });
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
        const double reach =
            p.radius[i] +
            law_.interaction_range(pair_table_[p.material[i] * materials + wall.material], p.radius[i], wall_radius);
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
        throw stability_error("sphere id " + std::to_string(p.id[i]) + " left the domain " + domain_text() + " at " +
                                  vector_text(p.position[i]),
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
  std::vector<vec3> body_inverse_moments_;  ///< I^-1 of each clump this step (integrate_bodies)
  bool has_bodies_ = false;
  std::vector<history_type> pair_history_;     ///< aligned with search_.pairs()
  std::vector<history_type> carried_history_;  ///< scratch for the carry at rebuilds
  std::vector<touch> pair_touching_;           ///< aligned with the pairs: in reach last step
  std::vector<touch> carried_touching_;
  std::vector<std::vector<std::uint32_t>> wall_candidates_;  ///< [wall] sorted sphere indices
  std::vector<std::vector<history_type>> wall_history_;      ///< [wall], aligned with the candidates
  std::vector<vec3> wall_reference_point_;                   ///< wall points when the lists were made
  std::vector<vec3> wall_force_;
  std::vector<vec3> wall_torque_;
  std::vector<std::function<vec3(double)>> plane_motion_;
  std::vector<std::optional<servo_control>> servos_;
  engine::surface_set<ContactLaw> surfaces_;
  bool wall_candidates_current_ = false;

  std::vector<std::uint32_t> row_split_{0, 0};   ///< chunk c owns rows [row_split_[c], row_split_[c+1])
  std::vector<std::uint32_t> share_slot_;        ///< per list entry that straddles chunks: its place in the plan
  std::vector<partner_share> share_values_;      ///< aligned with share_plan_
  std::vector<share_target> share_plan_;         ///< by taking chunk, then source chunk and entry
  std::vector<std::uint32_t> share_plan_start_;  ///< chunk t takes share_plan_[start[t], start[t+1])
  bool shares_pending_ = false;                  ///< the last force evaluation's shares not yet added
  chunk_schedule schedule_;
  std::vector<contact_tally> chunk_contacts_;
  std::vector<vec3> chunk_wall_force_;   ///< [chunk][wall]
  std::vector<vec3> chunk_wall_torque_;  ///< [chunk][wall]
  std::vector<double> chunk_largest_;    ///< per chunk, for largest_over_chunks
  std::vector<std::size_t> chunk_bounds_;
  pair_list sorted_pairs_;  ///< the pair list remapped by the last spatial sort
  unsigned builds_since_sort_ = 0;
  double drift_bound_ = 0.0;                  ///< m: no free sphere moved further since the list was built
  double member_displacement_squared_ = 0.0;  ///< largest squared clump-member drift since then
  std::size_t list_size_ = 0;                 ///< spheres when the list was built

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
