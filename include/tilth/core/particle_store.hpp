#pragma once
// Particle state in structure-of-arrays form: one contiguous array per quantity.
//
// Every entry is a sphere. A sphere that belongs to a rigid clump will carry the clump's
// index in `body` (no_body for a free sphere); the clump issue adds the body store and its
// integrator without changing this layout.
#include <cstdint>
#include <limits>
#include <numbers>
#include <type_traits>
#include <vector>

#include "tilth/core/parameter_checks.hpp"
#include "tilth/core/vec3.hpp"

namespace tilth {

using material_id = std::uint16_t;
using particle_index = std::uint32_t;
inline constexpr std::uint32_t no_body = std::numeric_limits<std::uint32_t>::max();

/// What a user gives to create a sphere; mass and inertia follow from radius and density.
struct sphere_spec {
  vec3 position = vec3::Zero();
  double radius = 0.0;
  material_id material = 0;
  vec3 velocity = vec3::Zero();
  vec3 angular_velocity = vec3::Zero();
};

/// The arrays one integration half-step reads and writes, as plain pointers. The engine takes
/// this view once per pass, so its loop keeps the pointers in registers (a store through the
/// store's vectors would make the compiler reload them after every write).
struct motion_arrays {
  vec3* position;
  vec3* velocity;
  vec3* angular_velocity;
  const vec3* force;
  const vec3* torque;
  const double* inverse_mass;
  const double* inverse_moment_of_inertia;
  /// Rolling moments the kick applies implicitly (particle_store::rolling_moment), or null
  /// when the contact law applies its rolling resistance as a torque.
  const double* rolling_moment = nullptr;
};

/// What the contact kinematics read of each sphere, as plain pointers (same reason).
struct contact_arrays {
  const vec3* velocity;
  const vec3* angular_velocity;
  const vec3* spin_axis;
  const double* radius;
  const double* mass;
  const double* inverse_mass;
  const double* moment_of_inertia;
  /// Clump members' centres from their bodies' centres of mass (particle_store::body_arm), or
  /// null when no sphere belongs to a clump: the loops then skip the rolling-lever correction.
  const vec3* body_arm = nullptr;
};

class particle_store {
 public:
  std::vector<vec3> position;
  std::vector<vec3> velocity;
  std::vector<vec3> angular_velocity;
  std::vector<vec3> force;   ///< contact and wall forces of the last evaluation (gravity excluded)
  std::vector<vec3> torque;  ///< about the sphere centre
  /// The sum over the sphere's contacts of their rolling-resistance moments (N m) when the law
  /// leaves them to the integrator (type A rolling friction integrated implicitly,
  /// contact/rolling/constant_torque.hpp): the kick stops a spin these moments can stop within
  /// the step and slows any other by them. Zero otherwise.
  std::vector<double> rolling_moment;
  std::vector<double> radius;
  std::vector<double> mass;
  /// Solid sphere: 2/5 m r^2. A clump member carries its body's smallest principal moment: the
  /// rotational inertia the contact and bond laws see (rolling limiter, EPSD, bond dashpots and
  /// periods) is the body's, as its mass is (docs/physics.md §5.3).
  std::vector<double> moment_of_inertia;
  std::vector<double> inverse_mass;  ///< 1/m: the integrator multiplies, never divides
  std::vector<double> inverse_moment_of_inertia;
  /// w/|w| at the half step the forces see (zero without spin). Maintained by the engine,
  /// only for contact laws that declare `needs_spin_axis` (type A rolling friction): one
  /// square root per sphere per step instead of two per contact.
  std::vector<vec3> spin_axis;
  std::vector<material_id> material;
  std::vector<std::uint32_t> id;    ///< stable identity, survives reordering
  std::vector<std::uint32_t> body;  ///< owning clump, or no_body (set with join_body)
  /// x_i - x_cm of the owning body (zero for a free sphere): the lever of rolling friction is
  /// measured from the body's centre of mass. Maintained by the clump integrator.
  std::vector<vec3> body_arm;

  [[nodiscard]] std::size_t size() const noexcept { return position.size(); }
  [[nodiscard]] contact_arrays contact_view() const noexcept {
    return {
        velocity.data(), angular_velocity.data(), spin_axis.data(),         radius.data(),
        mass.data(),     inverse_mass.data(),     moment_of_inertia.data(), members_ > 0 ? body_arm.data() : nullptr};
  }
  [[nodiscard]] motion_arrays motion() noexcept {
    return {position.data(), velocity.data(),     angular_velocity.data(),         force.data(),
            torque.data(),   inverse_mass.data(), inverse_moment_of_inertia.data()};
  }
  [[nodiscard]] bool empty() const noexcept { return position.empty(); }
  /// Spheres that belong to a clump.
  [[nodiscard]] std::size_t member_count() const noexcept { return members_; }

  /// Makes sphere i a member of body b (once): it moves with the body and is integrated with it.
  void join_body(particle_index i, std::uint32_t b) {
    if (body[i] == no_body && b != no_body) ++members_;
    body[i] = b;
  }

  /// f(array) for every per-sphere array of this store. Every array is listed here, so the
  /// reordering and the checkpoint cannot leave one out.
  template <class F>
  void for_each_array(F&& f) {
    f(position), f(velocity), f(angular_velocity), f(force), f(torque), f(rolling_moment), f(radius), f(mass);
    f(moment_of_inertia), f(inverse_mass), f(inverse_moment_of_inertia), f(spin_axis), f(material), f(id), f(body);
    f(body_arm);
  }

  /// Reorders every per-sphere array: sphere order[k] becomes sphere k (the engine's spatial
  /// sort; the other per-sphere state follows with renumber(new_index), new_index[order[k]] = k).
  void permute(const std::vector<std::uint32_t>& order) {
    for_each_array([&](auto& values) {
      std::remove_reference_t<decltype(values)> sorted(values.size());
      for (std::size_t k = 0; k < order.size(); ++k) sorted[k] = values[order[k]];
      values.swap(sorted);
    });
  }

  /// The whole store through a checkpoint archive (io/checkpoint.hpp); a loaded store is
  /// checked for arrays of one length.
  template <class Archive>
  void checkpoint(Archive& a) {
    for_each_array([&](auto& values) { a(values); });
    a(next_id_, members_);
    if constexpr (Archive::loading) {
      bool even = true;
      for_each_array([&](const auto& values) { even = even && values.size() == position.size(); });
      if (!even) a.fail("particle arrays of different lengths");
    }
  }

  /// Appends a solid sphere of the given density; returns its index.
  particle_index add_sphere(const sphere_spec& s, double density) {
    check::positive("radius", s.radius);
    check::positive("density", density);
    check::finite("position", s.position);
    check::finite("velocity", s.velocity);
    check::finite("angular_velocity", s.angular_velocity);
    const double m = density * 4.0 / 3.0 * std::numbers::pi * s.radius * s.radius * s.radius;
    const auto index = static_cast<particle_index>(size());
    position.push_back(s.position);
    velocity.push_back(s.velocity);
    angular_velocity.push_back(s.angular_velocity);
    spin_axis.push_back(vec3::Zero());
    force.push_back(vec3::Zero());
    torque.push_back(vec3::Zero());
    rolling_moment.push_back(0.0);
    radius.push_back(s.radius);
    mass.push_back(m);
    moment_of_inertia.push_back(0.4 * m * s.radius * s.radius);
    inverse_mass.push_back(1.0 / m);
    inverse_moment_of_inertia.push_back(1.0 / moment_of_inertia.back());
    material.push_back(s.material);
    id.push_back(next_id_++);
    body.push_back(no_body);
    body_arm.push_back(vec3::Zero());
    return index;
  }

 private:
  std::uint32_t next_id_ = 0;
  std::size_t members_ = 0;
};

}  // namespace tilth
