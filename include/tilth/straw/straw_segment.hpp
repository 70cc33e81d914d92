#pragma once
// The study's bonded two-material corn-straw segment (straw-soil-study.md §2): an outer skin of
// equal spheres placed in rings in the cylindrical shell (closed: neighbours overlap), and an
// inner pulp filled large-then-small by random placement inside the skin. Materials and pair
// values from Table 1; bonds in three families (skin-skin, skin-pulp, pulp-pulp) between
// spheres whose contact radii (1.2 x physical) overlap, with R_B the mean of the two contact
// radii (the contact radius for equal spheres), formed stress-free.
//
// Geometry defaults (the study's assumption note): outer diameter 20 mm, length 30 mm, skin
// radius 0.75 mm, pulp radii 1.0 mm then 0.5 mm. The skin spheres touch the outer surface
// (ring radius = outer radius - skin radius), in staggered rings (or aligned ones, for the
// hand calculation of the axial stiffness); the pulp fills the cylinder inside the skin
// spheres' inner surface and up to the top of the last skin ring, the large spheres to
// `pulp_large_fraction`, then the small ones to `pulp_fraction` in total (random placement
// slows above ~0.25, so the defaults are 0.18 and 0.28).
//
// Skin spacing: neighbours touch by default (1.0 diameter apart). Their contact radii overlap
// by 0.3 mm, so every neighbour is bonded and the shell is closed to pulp (the gap between
// three touching 0.75 mm spheres admits 0.12 mm). Physically overlapping skin (spacing < 1)
// is allowed but pre-stressed: the contact law acts wherever physical spheres overlap (as in
// EDEM), so at 0.9 each skin contact starts with ~4 N of Hertz repulsion that the stress-free
// bonds must hold, and the plates feel ~130 N before they move.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <string>
#include <vector>

#include "tilth/bond/bond_table.hpp"
#include "tilth/core/errors.hpp"
#include "tilth/core/parameter_checks.hpp"
#include "tilth/factory/fill.hpp"
#include "tilth/material/material_table.hpp"

namespace tilth {

struct straw_geometry {
  double outer_diameter = 20e-3;     ///< m
  double length = 30e-3;             ///< m
  double skin_radius = 0.75e-3;      ///< m
  double skin_spacing = 1.0;         ///< centre distance of skin neighbours / skin diameter (< 1: overlapping, pre-stressed)
  bool staggered_rings = true;       ///< rings offset by half a sphere (hexagonal shell); false: aligned columns
  double pulp_large_radius = 1.0e-3; ///< m
  double pulp_small_radius = 0.5e-3; ///< m
  double pulp_large_fraction = 0.18; ///< solid fraction of the pulp cylinder after the large spheres
  double pulp_fraction = 0.28;       ///< after the small ones
  double contact_radius_multiplier = 1.2;
  std::uint64_t seed = 1;

  void validate() const {
    check::positive("outer diameter", outer_diameter);
    check::positive("length", length);
    check::positive("skin radius", skin_radius);
    check::positive("pulp large radius", pulp_large_radius);
    check::positive("pulp small radius", pulp_small_radius);
    if (!(skin_spacing > 0.5 && skin_spacing <= 1.0)) throw parameter_error("skin spacing", skin_spacing, "(0.5, 1] skin diameters");
    if (!(4.0 * skin_radius + 2.0 * pulp_large_radius < outer_diameter))
      throw parameter_error("outer diameter", outer_diameter, "more than 4 skin radii + 2 large pulp radii");
    if (!(length > 2.0 * std::max(skin_radius, pulp_large_radius))) throw parameter_error("length", length, "more than a sphere diameter");
    if (!(pulp_large_fraction > 0.0 && pulp_large_fraction < pulp_fraction && pulp_fraction < 0.4))
      throw parameter_error("pulp fractions", pulp_fraction, "0 < large fraction < total fraction < 0.4");
    if (!(contact_radius_multiplier >= 1.0)) throw parameter_error("contact radius multiplier", contact_radius_multiplier, "[1, inf)");
  }
  [[nodiscard]] double ring_radius() const { return 0.5 * outer_diameter - skin_radius; }
  [[nodiscard]] double pulp_radius() const { return ring_radius() - skin_radius; }
};

enum class straw_sphere_kind : std::uint8_t { skin, pulp_large, pulp_small };

struct straw_sphere {
  vec3 position;
  double radius;
  straw_sphere_kind kind;
};

struct straw_layout {
  std::vector<straw_sphere> spheres;
  std::size_t skin = 0, pulp_large = 0, pulp_small = 0;
  std::size_t rings = 0;             ///< skin rings
  double height = 0.0;               ///< m; from z = 0 to the top of the highest sphere (<= length)
  double pulp_solid_fraction = 0.0;  ///< pulp sphere volume / pulp cylinder volume
};

/// The segment along z from 0 to length, axis through the origin.
inline straw_layout build_straw_layout(const straw_geometry& g) {
  g.validate();
  straw_layout out;
  for (const auto& s : ring_fill(vec3::Zero(), g.ring_radius(), g.skin_radius, 0.0, g.length, g.skin_spacing, g.staggered_rings))
    out.spheres.push_back({s.position, s.radius, straw_sphere_kind::skin});
  out.skin = out.spheres.size();
  for (const auto& s : out.spheres) out.height = std::max(out.height, s.position.z() + s.radius);
  out.rings = out.skin / static_cast<std::size_t>(ring_count(g.ring_radius(), g.skin_radius, g.skin_spacing));
  // The pulp ends with the skin, so both plates meet skin and pulp at once.
  const auto region = fill_region::cylinder(vec3::Zero(), g.pulp_radius(), 0.0, out.height);
  sphere_filler pulp(region, std::max(g.pulp_large_radius, g.pulp_small_radius), g.seed);
  pulp.fill(size_distribution::constant(g.pulp_large_radius), {0, g.pulp_large_fraction});
  out.pulp_large = pulp.spheres().size();
  pulp.fill(size_distribution::constant(g.pulp_small_radius), {0, g.pulp_fraction});
  out.pulp_small = pulp.spheres().size() - out.pulp_large;
  for (std::size_t k = 0; k < pulp.spheres().size(); ++k)
    out.spheres.push_back({pulp.spheres()[k].position, pulp.spheres()[k].radius,
                           k < out.pulp_large ? straw_sphere_kind::pulp_large : straw_sphere_kind::pulp_small});
  out.pulp_solid_fraction = pulp.solid_fraction();
  return out;
}

/// The study's 12 bond parameters (SI); defaults: the study's optimum (A1, A3, B3) and its
/// held values of the others (§2, Table 2 note).
struct straw_bond_parameters {
  double A1 = 8.20e9, B1 = 6.00e8, C1 = 3.20e8, D1 = 3.00e7;  ///< skin-skin: S_n, S_t (N/m^3), sigma_c, tau_c (Pa)
  double A2 = 6.00e8, B2 = 4.00e8, C2 = 3.00e7, D2 = 4.50e5;  ///< skin-pulp
  double A3 = 6.81e8, B3 = 6.34e7, C3 = 5.50e5, D3 = 3.50e5;  ///< pulp-pulp
};

/// Table 1: solids (density kg/m^3, Poisson, shear modulus Pa) and pair coefficients
/// (restitution, static friction, rolling friction). The defaults are the study's values.
struct straw_material_parameters {
  struct solid { double density, poisson_ratio, shear_modulus; };
  struct pair { double restitution, static_friction, rolling_friction; };
  solid skin{614.0, 0.10, 7.43e7}, pulp{185.0, 0.26, 1.92e7}, steel{7800.0, 0.30, 7.10e10};
  pair skin_steel{0.608, 0.328, 0.112}, pulp_steel{0.358, 0.378, 0.128}, skin_skin{0.481, 0.211, 0.096},
      pulp_pulp{0.301, 0.487, 0.142}, skin_pulp{0.385, 0.432, 0.118};
};

/// Materials of the straw model, in this order: skin, pulp, steel.
struct straw_materials {
  material_table table;
  material_id skin = 0, pulp = 0, steel = 0;
};

inline straw_materials make_straw_materials(const straw_material_parameters& p = {}) {
  straw_materials m;
  m.skin = m.table.add(material::from_shear_modulus("skin", p.skin.density, p.skin.shear_modulus, p.skin.poisson_ratio));
  m.pulp = m.table.add(material::from_shear_modulus("pulp", p.pulp.density, p.pulp.shear_modulus, p.pulp.poisson_ratio));
  m.steel = m.table.add(material::from_shear_modulus("steel", p.steel.density, p.steel.shear_modulus, p.steel.poisson_ratio));
  m.table.set_default_interaction(0.5, 0.5, 0.0);
  auto pair = [&](material_id a, material_id b, const straw_material_parameters::pair& v) {
    interaction i;
    i.restitution = v.restitution;
    i.static_friction = v.static_friction;
    i.rolling_friction = v.rolling_friction;
    m.table.set_pair(a, b, i);
  };
  pair(m.skin, m.steel, p.skin_steel);
  pair(m.pulp, m.steel, p.pulp_steel);
  pair(m.skin, m.skin, p.skin_skin);
  pair(m.pulp, m.pulp, p.pulp_pulp);
  pair(m.skin, m.pulp, p.skin_pulp);
  return m;
}

/// The three bond families (index 0: skin_skin, 1: skin_pulp, 2: pulp_pulp), R_B from the
/// contact radii.
inline bond_table make_straw_bonds(const straw_materials& m, const straw_bond_parameters& b) {
  bond_table t(m.table.size());
  auto family = [](const char* name, double sn, double st, double sc, double tc) {
    bond_parameters p;
    p.family = name;
    p.normal_stiffness_per_area = sn;
    p.shear_stiffness_per_area = st;
    p.critical_normal_stress = sc;
    p.critical_shear_stress = tc;
    p.radius_rule = bond_radius_rule::contact_radius_mean;
    return p;
  };
  t.set(m.skin, m.skin, family("skin_skin", b.A1, b.B1, b.C1, b.D1));
  t.set(m.skin, m.pulp, family("skin_pulp", b.A2, b.B2, b.C2, b.D2));
  t.set(m.pulp, m.pulp, family("pulp_pulp", b.A3, b.B3, b.C3, b.D3));
  return t;
}

}  // namespace tilth
