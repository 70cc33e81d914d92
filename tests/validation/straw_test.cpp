// The bonded straw segment (straw-soil-study.md §2): sphere counts, nothing outside the segment,
// the three bond families with the study's bond radii, every bond within the contact radii.
#include <doctest/doctest.h>

#include <cmath>
#include <map>
#include <numbers>

#include "tilth/bond/parallel_bonds.hpp"
#include "tilth/scenario/bond_rig.hpp"
#include "tilth/straw/straw_segment.hpp"

TEST_SUITE("validation") {

TEST_CASE("straw generator: counts, containment, bond families, bond radii and reach") {
  tilth::straw_geometry g;  // the study's defaults: 20 mm x 30 mm, radii 0.75 / 1.0 / 0.5 mm
  const auto layout = tilth::build_straw_layout(g);
  // Skin: rings on the circle of radius 9.25 mm, neighbours 0.9 x 1.5 mm apart: ceil(2 pi 9.25 / 1.35) = 44 per ring.
  const int per_ring = static_cast<int>(std::ceil(2 * std::numbers::pi * g.ring_radius() / (2 * g.skin_radius * g.skin_spacing)));
  CHECK(per_ring == 44);
  CHECK(layout.skin % static_cast<std::size_t>(per_ring) == 0);
  CHECK(layout.skin >= 20u * static_cast<std::size_t>(per_ring));
  CHECK(layout.pulp_large > 100);
  CHECK(layout.pulp_small > 500);
  CHECK(layout.pulp_solid_fraction >= g.pulp_fraction);
  CHECK(layout.spheres.size() == layout.skin + layout.pulp_large + layout.pulp_small);
  for (const auto& s : layout.spheres) {
    const double rho = std::hypot(s.position.x(), s.position.y());
    REQUIRE(rho + s.radius <= 0.5 * g.outer_diameter * (1 + 1e-12));
    REQUIRE(s.position.z() - s.radius >= -1e-12);
    REQUIRE(s.position.z() + s.radius <= g.length * (1 + 1e-12));
    if (s.kind != tilth::straw_sphere_kind::skin) REQUIRE(rho + s.radius <= g.pulp_radius() * (1 + 1e-12));
  }
  // Pulp spheres never overlap each other or the skin.
  for (std::size_t a = layout.skin; a < layout.spheres.size(); ++a)
    for (std::size_t b = 0; b < a; ++b) {
      const auto& x = layout.spheres[a];
      const auto& y = layout.spheres[b];
      REQUIRE((x.position - y.position).norm() >= x.radius + y.radius - 1e-12);
    }

  // Bonds: form them and check families and radii (contact radius 1.2 r; unlike pairs: the mean).
  const auto materials = tilth::make_straw_materials();
  const auto table = tilth::make_straw_bonds(materials, {});
  tilth::bond_settings settings;
  settings.min_steps_per_period = settings.warn_steps_per_period = 1e-300;
  tilth::parallel_bonds bonds(table, settings);
  tilth::bond_rig rig(1e-6);
  for (const auto& s : layout.spheres)
    rig.particles().add_sphere({s.position, s.radius, s.kind == tilth::straw_sphere_kind::skin ? materials.skin : materials.pulp},
                               s.kind == tilth::straw_sphere_kind::skin ? 614.0 : 185.0);
  bonds.form_now(rig);
  const auto& p = rig.particles();
  std::map<std::pair<int, long>, int> seen;  // (family, bond radius in um) -> count
  for (const auto& b : bonds.bonds()) {
    const double d = (p.position[b.i] - p.position[b.j]).norm();
    REQUIRE(d < 1.2 * (p.radius[b.i] + p.radius[b.j]));
    CHECK(b.radius == doctest::Approx(1.2 * 0.5 * (p.radius[b.i] + p.radius[b.j])));
    ++seen[{b.family, std::lround(b.radius * 1e6)}];
    const bool skin_i = p.material[b.i] == materials.skin, skin_j = p.material[b.j] == materials.skin;
    CHECK(table.parameters(b.family).family == (skin_i && skin_j ? "skin_skin" : (skin_i || skin_j) ? "skin_pulp" : "pulp_pulp"));
  }
  // The study's radii: skin-skin 0.9, skin-pulp 1.05 / 0.75, pulp-pulp 1.2 / 0.9 / 0.6 mm.
  CHECK(seen[{0, 900}] > 0);
  CHECK(seen[{1, 1050}] + seen[{1, 750}] > 0);
  CHECK(seen[{2, 1200}] + seen[{2, 900}] + seen[{2, 600}] > 0);
  for (const auto& entry : seen) {  // no structured binding: clang 14 cannot capture one
    const auto& key = entry.first;
    CAPTURE(key.first);
    CAPTURE(key.second);
    const std::vector<long> allowed = key.first == 0 ? std::vector<long>{900} : key.first == 1 ? std::vector<long>{1050, 750} : std::vector<long>{1200, 900, 600};
    CHECK(std::find(allowed.begin(), allowed.end(), key.second) != allowed.end());
  }
  // Every skin sphere is bonded to its ring neighbours (the shell is closed): at least 2 skin-skin bonds each.
  std::vector<int> skin_bonds(p.size(), 0);
  for (const auto& b : bonds.bonds())
    if (b.family == 0) { ++skin_bonds[b.i]; ++skin_bonds[b.j]; }
  for (std::size_t i = 0; i < layout.skin; ++i) CHECK(skin_bonds[i] >= 2);
  CHECK_THROWS_AS(tilth::build_straw_layout([] { tilth::straw_geometry bad; bad.outer_diameter = 3e-3; return bad; }()), tilth::parameter_error);
}

}  // TEST_SUITE
