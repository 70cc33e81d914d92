#pragma once
// The study's soil (Xu et al. 2024, §4; docs/soil-model.md): a sandy loam near 20 % water as
// irregular multisphere clumps of five shapes (sphere, cylinder, pie, triangular prism,
// quadrangular prism; clump/clump_template.hpp), with Hertz-Mindlin + JKR cohesion + type A
// rolling friction between them and parallel bonds between clumps (never inside one).
//
// Radial size 2.2-3.0 mm: read as the radius S of each shape's cross-section circle. "Radial"
// names a radius, and the study gives every other sphere size as a radius (straw skin 0.75 mm,
// pulp 1.0 and 0.5 mm). `radial_size_is_diameter` reads it as a diameter instead (half the size,
// about eight times the particles in a volume). Size by number: uniform over the range by
// default (the study gives a range, no distribution), any size_distribution as an option;
// shapes by number: equal shares by default, any shares as an option.
//
// Not in the study, each an option with this default:
// - member radius: member_radius_fraction x S = 0.4 S (sphere 1, cylinder 22, pie 6, triangle
//   6, square 18 members); a fidelity choice that rounds the shapes' edges by r, not a change of
//   shape (docs/soil-model.md gives the volume it costs);
// - shape height: S for the four prisms (clump/clump_template.hpp);
// - soil-steel: restitution 0.3, static friction 0.5, rolling friction 0.05, no cohesion
//   (steel: density 7800 kg/m^3, shear modulus 7.1e10 Pa, Poisson 0.3, as the straw model);
// - bond radius: the straw's rule, R_B = the mean of the two contact radii, contact radius
//   = 1.2 x the member radius (bond/bond_table.hpp, contact_radius_mean);
// - when bonds form: the scenario's choice (after consolidation in the direct shear).
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "tilth/bond/bond_table.hpp"
#include "tilth/clump/clump_template.hpp"
#include "tilth/clump/mass_properties.hpp"
#include "tilth/core/errors.hpp"
#include "tilth/core/parameter_checks.hpp"
#include "tilth/core/random_stream.hpp"
#include "tilth/factory/fill.hpp"
#include "tilth/factory/size_distribution.hpp"
#include "tilth/material/material_table.hpp"

namespace tilth {

inline constexpr std::array<soil_shape, 5> soil_shapes{soil_shape::sphere, soil_shape::cylinder, soil_shape::pie,
                                                       soil_shape::triangle_prism, soil_shape::quadrangular_prism};

inline const char* soil_shape_name(soil_shape s) {
  switch (s) {
    case soil_shape::sphere:
      return "sphere";
    case soil_shape::cylinder:
      return "cylinder";
    case soil_shape::pie:
      return "pie";
    case soil_shape::triangle_prism:
      return "triangle_prism";
    case soil_shape::quadrangular_prism:
      return "quadrangular_prism";
  }
  return "unknown";
}

/// The study's soil parameters (§4) and the soil-steel pair it does not give. SI units.
struct soil_parameters {
  double density = 1950.0;        ///< kg/m^3
  double shear_modulus = 2.73e6;  ///< Pa
  double poisson_ratio = 0.2;
  double restitution = 0.3;
  double static_friction = 0.5;
  double rolling_friction = 0.03;
  double surface_energy = 4.436;                   ///< JKR gamma, J/m^2
  double bond_normal_stiffness_per_area = 2.86e6;  ///< N/m^3
  double bond_shear_stiffness_per_area = 5.54e5;   ///< N/m^3
  double bond_critical_normal_stress = 1833.0;     ///< Pa
  double bond_critical_shear_stress = 3332.0;      ///< Pa
  double contact_radius_multiplier = 1.2;          ///< not in the study: the straw's
  double steel_restitution = 0.3;                  ///< not in the study
  double steel_static_friction = 0.5;              ///< not in the study
  double steel_rolling_friction = 0.05;            ///< not in the study
  double steel_surface_energy = 0.0;               ///< not in the study, J/m^2
  double steel_density = 7800.0, steel_shear_modulus = 7.1e10, steel_poisson_ratio = 0.3;

  void validate() const {
    check::positive("soil density", density);
    check::positive("soil shear modulus", shear_modulus);
    check::in_open("soil poisson ratio", poisson_ratio, -1.0, 0.5);
    check::in_left_open("soil restitution", restitution, 0.0, 1.0);
    check::non_negative("soil static friction", static_friction);
    check::non_negative("soil rolling friction", rolling_friction);
    check::non_negative("soil surface energy", surface_energy);
    check::positive("soil bond normal stiffness per area", bond_normal_stiffness_per_area);
    check::positive("soil bond shear stiffness per area", bond_shear_stiffness_per_area);
    check::positive("soil bond critical normal stress", bond_critical_normal_stress);
    check::positive("soil bond critical shear stress", bond_critical_shear_stress);
    if (!(contact_radius_multiplier >= 1.0))
      throw parameter_error("soil contact radius multiplier", contact_radius_multiplier, "[1, inf)");
    check::in_left_open("soil-steel restitution", steel_restitution, 0.0, 1.0);
    check::non_negative("soil-steel static friction", steel_static_friction);
    check::non_negative("soil-steel rolling friction", steel_rolling_friction);
    check::non_negative("soil-steel surface energy", steel_surface_energy);
  }
};

/// Materials of the soil model, in this order: soil, steel.
struct soil_materials {
  material_table table;
  material_id soil = 0, steel = 0;
};

inline soil_materials make_soil_materials(const soil_parameters& p = {}) {
  p.validate();
  soil_materials m;
  m.soil = m.table.add(material::from_shear_modulus("soil", p.density, p.shear_modulus, p.poisson_ratio));
  m.steel =
      m.table.add(material::from_shear_modulus("steel", p.steel_density, p.steel_shear_modulus, p.steel_poisson_ratio));
  m.table.set_default_interaction(p.restitution, p.static_friction, p.rolling_friction);
  m.table.set_default_cohesion(p.surface_energy);
  const auto pair = [&](material_id other, double e, double mu, double mu_r, double gamma) {
    interaction v;
    v.restitution = e;
    v.static_friction = mu;
    v.rolling_friction = mu_r;
    v.surface_energy = gamma;
    m.table.set_pair(m.soil, other, v);
  };
  pair(m.soil, p.restitution, p.static_friction, p.rolling_friction, p.surface_energy);
  pair(m.steel, p.steel_restitution, p.steel_static_friction, p.steel_rolling_friction, p.steel_surface_energy);
  return m;
}

/// The soil-soil bond family, R_B the mean of the two contact radii.
inline bond_parameters soil_bond_family(const soil_parameters& p = {}) {
  p.validate();
  bond_parameters f;
  f.family = "soil_soil";
  f.normal_stiffness_per_area = p.bond_normal_stiffness_per_area;
  f.shear_stiffness_per_area = p.bond_shear_stiffness_per_area;
  f.critical_normal_stress = p.bond_critical_normal_stress;
  f.critical_shear_stress = p.bond_critical_shear_stress;
  f.radius_rule = bond_radius_rule::contact_radius_mean;
  return f;
}

/// One bond family, soil-soil (index 0).
inline bond_table make_soil_bonds(const soil_materials& m, const soil_parameters& p = {}) {
  bond_table t(m.table.size());
  t.set(m.soil, m.soil, soil_bond_family(p));
  return t;
}

/// Which particles: sizes and shapes by number, the members' fineness.
struct soil_particle_parameters {
  double radial_size_min = 2.2e-3;  ///< m, the study's range
  double radial_size_max = 3.0e-3;  ///< m
  bool radial_size_is_diameter = false;
  /// true: every particle at the middle of the range; false: uniform over it by number.
  bool single_size = false;
  std::array<double, 5> shape_shares{1.0, 1.0, 1.0, 1.0, 1.0};  ///< by number, in soil_shapes order
  double member_radius_fraction = 0.4;                          ///< member radius / radial size S

  void validate() const {
    check::positive("radial size min", radial_size_min);
    if (!(radial_size_max >= radial_size_min))
      throw parameter_error("radial size max", radial_size_max, "[radial size min, inf)");
    double total = 0.0;
    for (std::size_t k = 0; k < shape_shares.size(); ++k) {
      check::non_negative(std::string("shape share ") + soil_shape_name(soil_shapes[k]), shape_shares[k]);
      total += shape_shares[k];
    }
    if (!(total > 0.0)) throw parameter_error("shape shares", total, "a positive sum");
    if (!(member_radius_fraction >= 0.15 && member_radius_fraction <= 0.4))
      throw parameter_error(
          "member radius fraction", member_radius_fraction,
          "[0.15, 0.4] of the radial size (a pie member fits below 0.414; finer ones cost members cubed)");
  }
  /// The radius S of the shape's cross-section circle for a radial size as given.
  [[nodiscard]] double shape_radius(double radial_size) const {
    return radial_size_is_diameter ? 0.5 * radial_size : radial_size;
  }
  /// The size distribution of S, by number.
  [[nodiscard]] size_distribution sizes() const {
    const double lo = shape_radius(radial_size_min), hi = shape_radius(radial_size_max);
    return single_size || hi == lo ? size_distribution::constant(0.5 * (lo + hi)) : size_distribution::uniform(lo, hi);
  }
};

/// A particle to make: its shape and S.
struct soil_particle {
  soil_shape shape = soil_shape::sphere;
  double shape_radius = 0.0;  ///< S, m
};

/// A clump template with its mass properties.
struct soil_clump_type {
  clump_template shape;
  clump_mass_properties mass;
};

/// Where a clump goes in a random loose placement: a random orientation and a point of `region`
/// (its extent inside), accepted by accept(centre, extent) and clear of every sphere the filler
/// holds; its members are then added to the filler. None after `attempts` tries, or when the
/// region has no room for the extent.
template <class Accept>
std::optional<std::pair<vec3, Eigen::Quaterniond>> place_clump(const soil_clump_type& c, const fill_region& region,
                                                               sphere_filler& filler, Accept&& accept,
                                                               int attempts = 20000) {
  std::vector<vec3> arms;  // the members from the particle's centre of mass
  double extent = 0.0;
  for (const auto& m : c.shape.members) {
    arms.push_back(m.offset - c.mass.centre_of_mass);
    extent = std::max(extent, arms.back().norm() + m.radius);
  }
  const double r = c.shape.members[0].radius;
  random_stream& random = filler.random();
  for (int attempt = 0; attempt < attempts; ++attempt) {
    const Eigen::Quaterniond q = random_orientation(random);
    vec3 x;
    if (!region.sample(random, extent, x)) break;
    if (!accept(x, extent)) continue;
    if (!std::all_of(arms.begin(), arms.end(), [&](const vec3& a) { return filler.free_at(x + q * a, r); })) continue;
    for (const vec3& a : arms) filler.add(x + q * a, r);
    return std::pair{x, q};
  }
  return std::nullopt;
}

/// The particles of a sample: `count` shapes in the shares asked for (largest remainder, so
/// equal shares give equal numbers to within one), in an order shuffled by the seed, each with
/// a size drawn from the distribution; and their templates, from the shape at unit size scaled
/// (members scale with S, so mass goes as S^3 and the moments as S^5 exactly).
class soil_particle_maker {
 public:
  explicit soil_particle_maker(soil_particle_parameters p = {}, double density = soil_parameters{}.density)
      : parameters_(p), density_(density) {
    parameters_.validate();
    check::positive("soil density", density_);
    for (soil_shape s : soil_shapes) {
      const clump_template unit = soil_clump(s, 1.0, parameters_.member_radius_fraction);
      unit_.push_back({unit, mass_properties(unit, 1.0)});
    }
  }

  [[nodiscard]] const soil_particle_parameters& parameters() const noexcept { return parameters_; }

  /// `count` particles, deterministic in the seed.
  [[nodiscard]] std::vector<soil_particle> draw(std::size_t count, std::uint64_t seed) const {
    std::vector<soil_shape> shapes = apportion(count);
    random_stream random(seed);
    for (std::size_t k = shapes.size(); k > 1; --k) {  // Fisher-Yates with our own stream
      const auto j = static_cast<std::size_t>(random.uniform() * static_cast<double>(k));
      std::swap(shapes[k - 1], shapes[std::min(j, k - 1)]);
    }
    const size_distribution sizes = parameters_.sizes();
    std::vector<soil_particle> out;
    out.reserve(count);
    for (soil_shape s : shapes) out.push_back({s, sizes.sample(random)});
    return out;
  }

  /// The template and mass properties of a particle.
  [[nodiscard]] soil_clump_type make(const soil_particle& p) const {
    check::positive("soil particle shape radius", p.shape_radius);
    const soil_clump_type& unit = unit_[static_cast<std::size_t>(p.shape)];
    const double s = p.shape_radius;
    soil_clump_type out = unit;
    out.shape.name = std::string(soil_shape_name(p.shape));
    for (clump_member& m : out.shape.members) {
      m.offset *= s;
      m.radius *= s;
    }
    out.mass.volume *= s * s * s;
    out.mass.mass = density_ * out.mass.volume;
    out.mass.centre_of_mass *= s;
    const double moment_scale = density_ * std::pow(s, 5);
    out.mass.inertia *= moment_scale;
    out.mass.principal_moments *= moment_scale;
    return out;
  }

  /// Members of the shape (independent of size).
  [[nodiscard]] std::size_t members(soil_shape s) const {
    return unit_[static_cast<std::size_t>(s)].shape.members.size();
  }
  /// The largest distance from a particle's centre of mass to its surface, for the largest size.
  [[nodiscard]] double largest_reach() const {
    double reach = 0.0;
    for (const soil_clump_type& u : unit_)
      for (const clump_member& m : u.shape.members)
        reach = std::max(reach, (m.offset - u.mass.centre_of_mass).norm() + m.radius);
    return reach * parameters_.sizes().largest();
  }

 private:
  [[nodiscard]] std::vector<soil_shape> apportion(std::size_t count) const {
    const auto& w = parameters_.shape_shares;
    double total = 0.0;
    for (double x : w) total += x;
    std::array<std::size_t, 5> n{};
    std::array<double, 5> remainder{};
    std::size_t given = 0;
    for (std::size_t k = 0; k < 5; ++k) {
      const double exact = static_cast<double>(count) * w[k] / total;
      n[k] = static_cast<std::size_t>(std::floor(exact));
      remainder[k] = exact - static_cast<double>(n[k]);
      given += n[k];
    }
    while (given < count) {  // the largest remainders first, ties to the earlier shape
      std::size_t best = 0;
      for (std::size_t k = 1; k < 5; ++k)
        if (remainder[k] > remainder[best]) best = k;
      ++n[best];
      remainder[best] = -1.0;
      ++given;
    }
    std::vector<soil_shape> out;
    out.reserve(count);
    for (std::size_t k = 0; k < 5; ++k) out.insert(out.end(), n[k], soil_shapes[k]);
    return out;
  }

  soil_particle_parameters parameters_;
  double density_;
  std::vector<soil_clump_type> unit_;
};

}  // namespace tilth
