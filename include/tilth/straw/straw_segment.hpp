#pragma once
// The study's bonded two-material corn-straw segment (Xu et al. 2024, §2.2; docs/straw-model.md):
// an outer skin of equal spheres placed in rings in the cylindrical shell, and an inner pulp of
// two sphere sizes filled inside the skin. Materials and pair values from the study's Table 1;
// bonds in three families (skin-skin, skin-pulp, pulp-pulp) between spheres whose contact radii
// (1.2 x physical) overlap, with R_B the mean of the two contact radii, formed stress-free.
//
// Geometry (the study gives the sphere sizes, not the specimen): outer diameter 15 mm (corn
// internodes measure about 15-25 mm), length 30 mm, skin radius 0.75 mm, pulp radii 1.0 mm
// and 0.5 mm. The skin spheres touch the outer surface (ring radius = outer radius - skin
// radius), as many to a ring as fit without overlapping, in aligned rings: columns along the
// axis, as the rind's vascular fibres run (staggered rings, a hexagonal shell, are an option;
// docs/straw-model.md compares the two).
//
// The pulp is filled the study's way, "radius 1.0 mm first, then radius 0.5 mm filling the
// gaps, for a more densely packed arrangement": the large spheres are placed at random, then
// the small ones into the gaps (both at reduced radii), and then all grow together to their
// radii while overlaps relax (factory/grow_packing.hpp), to `pulp_solid_fraction` (default
// 0.55; random placement alone stalls near 0.3), with `pulp_large_share` of the pulp's solid
// volume in large spheres; neighbours end at least `pulp_gap` of their radii apart. The pulp
// fills the cylinder inside the skin spheres' inner surface, up to the top of the last skin
// ring, and no sphere overlaps another at formation, so nothing is pre-stressed: the contact
// law acts wherever physical spheres overlap (as in EDEM).
//
// Skin spacing: neighbours touch axially (1.0 diameter apart) and nearly touch around the ring,
// and their contact radii overlap by up to 0.3 mm, so every neighbour is bonded and the shell is
// closed to the pulp. Overlapping skin (spacing < 1, "superimposed spheres") is allowed but
// pre-stressed: each overlapping skin contact starts with Hertz repulsion that the stress-free
// bonds must hold (about 4 N at 0.9).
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
#include "tilth/factory/grow_packing.hpp"
#include "tilth/material/material_table.hpp"

namespace tilth {

struct straw_geometry {
  double outer_diameter = 15e-3;  ///< m
  double length = 30e-3;          ///< m
  double skin_radius = 0.75e-3;   ///< m
  double skin_spacing = 1.0;  ///< centre distance of skin neighbours / skin diameter (< 1: overlapping, pre-stressed)
  bool staggered_rings = false;       ///< true: rings offset by half a sphere (hexagonal shell); false: aligned columns
  double pulp_large_radius = 1.0e-3;  ///< m
  double pulp_small_radius = 0.5e-3;  ///< m
  double pulp_solid_fraction = 0.55;  ///< pulp sphere volume / pulp cylinder volume
  double pulp_large_share = 0.6;      ///< share of the pulp's solid volume in large spheres
  double pulp_gap = 0.01;  ///< least gap between pulp neighbours at formation, x their radii (the growth margin)
  double contact_radius_multiplier = 1.2;
  std::uint64_t seed = 1;

  void validate() const {
    check::positive("outer diameter", outer_diameter);
    check::positive("length", length);
    check::positive("skin radius", skin_radius);
    check::positive("pulp large radius", pulp_large_radius);
    check::positive("pulp small radius", pulp_small_radius);
    if (!(skin_spacing > 0.5 && skin_spacing <= 1.0))
      throw parameter_error("skin spacing", skin_spacing, "(0.5, 1] skin diameters");
    if (!(4.0 * skin_radius + 2.0 * pulp_large_radius < outer_diameter))
      throw parameter_error("outer diameter", outer_diameter, "more than 4 skin radii + 2 large pulp radii");
    if (!(length > 2.0 * std::max(skin_radius, pulp_large_radius)))
      throw parameter_error("length", length, "more than a sphere diameter");
    if (!(pulp_solid_fraction > 0.0 && pulp_solid_fraction <= 0.62))
      throw parameter_error("pulp solid fraction", pulp_solid_fraction,
                            "(0, 0.62] (denser does not relax in the skin)");
    if (!(pulp_gap > 0.0 && pulp_gap <= 0.05)) throw parameter_error("pulp gap", pulp_gap, "(0, 0.05] of the radii");
    if (!(pulp_large_share >= 0.0 && pulp_large_share <= 1.0))
      throw parameter_error("pulp large share", pulp_large_share, "[0, 1]");
    if (!(contact_radius_multiplier >= 1.0))
      throw parameter_error("contact radius multiplier", contact_radius_multiplier, "[1, inf)");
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
  for (const auto& s :
       ring_fill(vec3::Zero(), g.ring_radius(), g.skin_radius, 0.0, g.length, g.skin_spacing, g.staggered_rings))
    out.spheres.push_back({s.position, s.radius, straw_sphere_kind::skin});
  out.skin = out.spheres.size();
  for (const auto& s : out.spheres) out.height = std::max(out.height, s.position.z() + s.radius);
  out.rings = out.skin / static_cast<std::size_t>(ring_count(g.ring_radius(), g.skin_radius, g.skin_spacing));
  // The pulp ends with the skin, so both plates meet skin and pulp at once.
  const auto region = fill_region::cylinder(vec3::Zero(), g.pulp_radius(), 0.0, out.height);
  auto volume = [](double r) { return 4.0 / 3.0 * std::numbers::pi * r * r * r; };
  const double solid = g.pulp_solid_fraction * region.volume();
  // Counts rounded up, so the solid fraction is at least the one asked for.
  out.pulp_large = static_cast<std::size_t>(std::ceil(g.pulp_large_share * solid / volume(g.pulp_large_radius) - 1e-9));
  out.pulp_small =
      static_cast<std::size_t>(std::ceil((1.0 - g.pulp_large_share) * solid / volume(g.pulp_small_radius) - 1e-9));
  std::vector<double> radii(out.pulp_large, g.pulp_large_radius);  // the large ones first
  radii.insert(radii.end(), out.pulp_small, g.pulp_small_radius);
  growth_settings grow;
  grow.margin = g.pulp_gap;
  const growth_result pulp = grow_packing(region, radii, g.seed, grow);
  for (std::size_t k = 0; k < pulp.spheres.size(); ++k)
    out.spheres.push_back({pulp.spheres[k].position, pulp.spheres[k].radius,
                           k < out.pulp_large ? straw_sphere_kind::pulp_large : straw_sphere_kind::pulp_small});
  out.pulp_solid_fraction = pulp.solid_fraction;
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
  struct solid {
    double density, poisson_ratio, shear_modulus;
  };
  struct pair {
    double restitution, static_friction, rolling_friction;
  };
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
  m.skin =
      m.table.add(material::from_shear_modulus("skin", p.skin.density, p.skin.shear_modulus, p.skin.poisson_ratio));
  m.pulp =
      m.table.add(material::from_shear_modulus("pulp", p.pulp.density, p.pulp.shear_modulus, p.pulp.poisson_ratio));
  m.steel =
      m.table.add(material::from_shear_modulus("steel", p.steel.density, p.steel.shear_modulus, p.steel.poisson_ratio));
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

/// Sets the three straw bond families on `t` for the materials `skin` and `pulp`, in this order
/// (their indices follow the table's earlier families): skin_skin, skin_pulp, pulp_pulp; R_B
/// from the contact radii.
inline void set_straw_bond_families(bond_table& t, material_id skin, material_id pulp, const straw_bond_parameters& b) {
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
  t.set(skin, skin, family("skin_skin", b.A1, b.B1, b.C1, b.D1));
  t.set(skin, pulp, family("skin_pulp", b.A2, b.B2, b.C2, b.D2));
  t.set(pulp, pulp, family("pulp_pulp", b.A3, b.B3, b.C3, b.D3));
}

/// The three bond families (index 0: skin_skin, 1: skin_pulp, 2: pulp_pulp), R_B from the
/// contact radii.
inline bond_table make_straw_bonds(const straw_materials& m, const straw_bond_parameters& b) {
  bond_table t(m.table.size());
  set_straw_bond_families(t, m.skin, m.pulp, b);
  return t;
}

}  // namespace tilth
