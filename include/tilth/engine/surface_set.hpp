#pragma once
// The engine's non-plane walls (geometry/surface.hpp: meshes, cylinders), each with its
// material, its prescribed motion, the spheres near it and their contact histories.
// Serial (surfaces are few and their contacts fewer). Candidates are the spheres near the
// surface's bounding box (and, for a shape with near(x, reach), within reach of the shape itself),
// refreshed at every neighbour rebuild and when the surface has moved
// half the skin. Each candidate keeps up to four contact histories keyed by feature; a contact
// that moves to a neighbouring feature with the same normal keeps its history.
// Renumbering (the engine's spatial sort) follows the protocol of every per-sphere array:
// renumber(new_index), new_index[old] the sphere's new index.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <utility>
#include <variant>
#include <vector>

#include <Eigen/Geometry>

#include "tilth/contact/law_traits.hpp"
#include "tilth/contact/roles.hpp"
#include "tilth/core/contact_kinematics.hpp"
#include "tilth/core/errors.hpp"
#include "tilth/core/particle_store.hpp"
#include "tilth/geometry/surface.hpp"
#include "tilth/geometry/wall_motion.hpp"

namespace tilth::engine {

template <class ContactLaw>
class surface_set {
 public:
  using pair_type = law_pair_t<ContactLaw>;
  using history_type = typename ContactLaw::history_type;

  struct slot {
    std::uint32_t feature = std::numeric_limits<std::uint32_t>::max();  ///< none
    vec3 normal = vec3::Zero();
    history_type history{};
    bool used = false;

    template <class Archive>
    void checkpoint(Archive& a) {
      a(feature, normal, history, used);
    }
  };
  struct surface {
    surface_shape shape;
    material_id material = 0;
    wall_motion motion;
    vec3 force = vec3::Zero(), torque = vec3::Zero();
    double extent = 0.0;                                     ///< largest distance of the surface from the axis point
    double moved = std::numeric_limits<double>::infinity();  ///< since the candidates were made
    std::vector<std::uint32_t> candidates;
    std::vector<double> reaches;  ///< each candidate's contact reach: radius + the law's range
    std::vector<std::array<slot, 4>> slots;
  };

  surface_set() = default;
  /// The domain clips infinite bounding boxes (an endless cylinder).
  surface_set(const vec3& domain_lower, const vec3& domain_upper) : lower_(domain_lower), upper_(domain_upper) {}

  template <Surface Shape>
  std::size_t add(Shape shape, material_id material, wall_motion motion) {
    surface s;
    s.shape = std::move(shape);
    s.material = material;
    s.motion = std::move(motion);
    if (s.motion.moves() && std::abs(s.motion.axis.norm() - 1.0) > 1e-9)
      throw parameter_error("wall motion axis length", s.motion.axis.norm(), "1 (a unit vector)");
    const auto [lo, hi] = bounds(s);
    s.extent = std::max((lo - s.motion.axis_point).norm(), (hi - s.motion.axis_point).norm());
    if (!std::isfinite(s.extent)) s.extent = (upper_ - lower_).norm();
    surfaces_.push_back(std::move(s));
    return surfaces_.size() - 1;
  }

  [[nodiscard]] std::size_t size() const noexcept { return surfaces_.size(); }
  [[nodiscard]] bool empty() const noexcept { return surfaces_.empty(); }
  [[nodiscard]] const surface& at(std::size_t s) const { return surfaces_.at(s); }
  [[nodiscard]] auto begin() const noexcept { return surfaces_.begin(); }
  [[nodiscard]] auto end() const noexcept { return surfaces_.end(); }
  /// Surface s's shape if it is a Shape, else null.
  template <Surface Shape>
  [[nodiscard]] const Shape* shape(std::size_t s) const {
    return std::get_if<Shape>(&surfaces_.at(s).shape);
  }

  /// Moves every moving surface over the step [time, time + dt] (velocities at mid-step).
  void advance(double time, double dt) {
    const double mid = time + 0.5 * dt;
    for (surface& s : surfaces_) {
      if (!s.motion.moves()) continue;
      const vec3 v = s.motion.translation_at(mid);
      const double angle = s.motion.rate_at(mid) * dt;
      const Eigen::Matrix3d turn = Eigen::AngleAxisd(angle, s.motion.axis).toRotationMatrix();
      std::visit([&](Surface auto& shape) { shape.transform(turn, s.motion.axis_point, dt * v); }, s.shape);
      s.motion.axis_point += dt * v;
      s.moved += dt * v.norm() + std::abs(angle) * s.extent;
    }
  }

  /// The surfaces' forces on the spheres (added to p.force, p.torque and, when
  /// rolling_moments, p.rolling_moment) and the spheres' on each surface, at time + dt/2.
  /// Returns the touching contacts.
  std::size_t add_forces(const ContactLaw& law, const pair_type* table, std::size_t materials, particle_store& p,
                         double time, double dt, double skin, bool rebuilt, bool rolling_moments) {
    const double mid = time + 0.5 * dt;
    std::size_t touching = 0;
    for (surface& s : surfaces_) {
      if (rebuilt || s.moved > 0.5 * skin || s.candidates.empty() != p.empty())
        refresh_candidates(s, law, table, materials, p, skin);
      const vec3 v = s.motion.translation_at(mid);
      const vec3 w = s.motion.rate_at(mid) * s.motion.axis;
      s.force = vec3::Zero();
      s.torque = vec3::Zero();
      for (std::size_t k = 0; k < s.candidates.size(); ++k) {
        const std::uint32_t i = s.candidates[k];
        const pair_type& pp = table[p.material[i] * materials + s.material];
        const double reach = s.reaches[k];
        scratch_.clear();
        std::visit([&](const Surface auto& shape) { shape.contacts(p.position[i], reach, scratch_); }, s.shape);
        auto& slots = s.slots[k];
        for (auto& sl : slots) sl.used = false;
        for (const mesh_contact& c : scratch_) {
          slot* chosen = nullptr;
          for (auto& candidate : slots)
            if (!candidate.used && candidate.feature == c.feature) chosen = &candidate;
          for (auto& candidate : slots)
            if (!chosen && !candidate.used && candidate.feature != std::numeric_limits<std::uint32_t>::max() &&
                candidate.normal.dot(c.normal) > 0.9999)
              chosen = &candidate;
          for (auto& candidate : slots)
            if (!chosen && !candidate.used) {
              chosen = &candidate;
              chosen->history = history_type{};
            }
          if (!chosen) continue;  // more than four contacts with one surface: ignored
          chosen->used = true;
          chosen->feature = c.feature;
          chosen->normal = c.normal;
          const vec3 surface_velocity = v + w.cross(vec3(c.point - s.motion.axis_point));
          const contact_kinematics kin =
              make_wall_kinematics(p, i, c.normal, p.radius[i] - c.distance, surface_velocity, dt);
          const contact_response r = law(kin, pp, chosen->history);
          p.force[i] += r.force_on_i;
          p.torque[i] += r.torque_on_i;
          if (rolling_moments) p.rolling_moment[i] += r.rolling_moment_i;
          s.force -= r.force_on_i;
          s.torque -= (c.point - s.motion.axis_point).cross(r.force_on_i);
          touching += kin.overlap > 0.0 ? 1 : 0;
        }
        for (auto& sl : slots)
          if (!sl.used) {
            sl.feature = std::numeric_limits<std::uint32_t>::max();
            sl.history = history_type{};
          }
      }
    }
    return touching;
  }

  /// Every surface's state through a checkpoint archive (io/checkpoint.hpp): its shape where
  /// the motion has taken it, the axis point, forces, candidates and contact histories. The
  /// shapes, materials and motion laws are the program's: the loading set has the same surfaces.
  template <class Archive>
  void checkpoint(Archive& a) {
    a.expect("surfaces", surfaces_.size());
    for (surface& s : surfaces_) {
      a.expect("surface shape kind", s.shape.index());
      a.expect("surface material", s.material);
      std::visit([&](auto& shape) { a(shape); }, s.shape);
      a(s.motion.axis_point, s.force, s.torque, s.extent, s.moved, s.candidates, s.reaches, s.slots);
      if constexpr (Archive::loading)
        if (s.reaches.size() != s.candidates.size() || s.slots.size() != s.candidates.size())
          a.fail("surface candidates, reaches and contact slots of different counts");
    }
  }

  /// The spheres were renumbered (new_index[old] = new): candidates and their slots follow,
  /// kept sorted by index.
  void renumber(const std::vector<std::uint32_t>& new_index) {
    for (surface& s : surfaces_) {
      std::vector<std::uint32_t> order(s.candidates.size());
      for (std::size_t c = 0; c < order.size(); ++c) order[c] = static_cast<std::uint32_t>(c);
      std::sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) {
        return new_index[s.candidates[a]] < new_index[s.candidates[b]];
      });
      std::vector<std::uint32_t> candidates(order.size());
      std::vector<double> reaches(order.size());
      std::vector<std::array<slot, 4>> slots(order.size());
      for (std::size_t c = 0; c < order.size(); ++c) {
        candidates[c] = new_index[s.candidates[order[c]]];
        reaches[c] = s.reaches[order[c]];
        slots[c] = s.slots[order[c]];
      }
      s.candidates.swap(candidates);
      s.reaches.swap(reaches);
      s.slots.swap(slots);
    }
  }

 private:
  /// The shape's box, infinite components clipped to the domain.
  [[nodiscard]] std::pair<vec3, vec3> bounds(const surface& s) const {
    auto [lo, hi] =
        std::visit([](const Surface auto& shape) { return std::pair<vec3, vec3>(shape.bounds()); }, s.shape);
    if (!lo.allFinite() || !hi.allFinite()) return {lo.cwiseMax(lower_), hi.cwiseMin(upper_)};
    return {lo, hi};
  }

  void refresh_candidates(surface& s, const ContactLaw& law, const pair_type* table, std::size_t materials,
                          const particle_store& p, double skin) {
    const auto [lo, hi] = bounds(s);
    std::vector<std::uint32_t> fresh;
    std::vector<double> reaches;
    for (std::size_t i = 0; i < p.size(); ++i) {
      const double contact_reach =
          p.radius[i] + law.interaction_range(table[p.material[i] * materials + s.material], p.radius[i], wall_radius);
      const double reach = contact_reach + skin;
      if ((p.position[i].array() < lo.array() - reach).any() || (p.position[i].array() > hi.array() + reach).any())
        continue;
      // A shape that can tell (cylinders, rings) keeps only the spheres within reach of it: the box
      // of a ring wall holds every sphere inside it.
      const bool near = std::visit(
          [&](const Surface auto& shape) {
            if constexpr (requires { shape.near(p.position[i], reach); })
              return shape.near(p.position[i], reach);
            else
              return true;
          },
          s.shape);
      if (near) {
        fresh.push_back(static_cast<std::uint32_t>(i));
        reaches.push_back(contact_reach);  // a sphere's radius and material do not change
      }
    }
    // Carry the slots of spheres that stay candidates (both lists sorted by index).
    std::vector<std::array<slot, 4>> slots(fresh.size());
    std::size_t old = 0;
    for (std::size_t k = 0; k < fresh.size(); ++k) {
      while (old < s.candidates.size() && s.candidates[old] < fresh[k]) ++old;
      if (old < s.candidates.size() && s.candidates[old] == fresh[k]) slots[k] = s.slots[old];
    }
    s.candidates.swap(fresh);
    s.reaches.swap(reaches);
    s.slots.swap(slots);
    s.moved = 0.0;
  }

  std::vector<surface> surfaces_;
  std::vector<mesh_contact> scratch_;
  vec3 lower_ = vec3::Constant(-std::numeric_limits<double>::infinity());
  vec3 upper_ = vec3::Constant(std::numeric_limits<double>::infinity());
};

}  // namespace tilth::engine
