// The composite direct shear sample (soil/soil_shear.hpp with straw; docs/direct-shear.md): the
// straw is bonded where it is placed, as its layout alone predicts, one piece never to another;
// the soil bonds only once consolidated; no bond ever joins straw and soil; the step resolves the
// straw's stiffest bond; the straw survives the raining in whole.
#include <doctest/doctest.h>

#include <cmath>
#include <cstdint>
#include <numbers>
#include <vector>

#include "tilth/soil/soil_shear.hpp"

namespace {

/// A reduced ring (as tilth-soil-shear's reduced case) with two straw pieces.
tilth::soil_shear_setup reduced() {
  tilth::soil_shear_setup s;
  s.ring_diameter = 0.03;
  s.ring_height = 0.014;
  s.normal_stress = 50e3;
  s.shear_displacement = 3e-3;
  s.strength_displacement = 2e-3;
  s.straw = tilth::shear_box_straw{};
  s.straw->pieces = 2;
  return s;
}

/// The pieces' layout (each piece the same, turned), from the seed the rig used.
std::vector<tilth::straw_sphere> piece_layout(const tilth::soil_shear_rig& rig, const tilth::shear_box_straw& w) {
  tilth::straw_geometry g = w.piece;
  g.seed = rig.straw_layout_seed();
  return tilth::build_straw_layout(g).spheres;
}

/// Bonds the layout alone predicts: pairs whose contact radii overlap, times the pieces.
std::size_t layout_bonds(const tilth::soil_shear_rig& rig, const tilth::shear_box_straw& w, double multiplier) {
  const auto spheres = piece_layout(rig, w);
  std::size_t n = 0;
  for (std::size_t i = 0; i < spheres.size(); ++i)
    for (std::size_t j = i + 1; j < spheres.size(); ++j)
      if ((spheres[i].position - spheres[j].position).norm() < multiplier * (spheres[i].radius + spheres[j].radius))
        ++n;
  return n * static_cast<std::size_t>(w.pieces);
}

/// No bond joins straw and soil; every straw bond lies within one piece.
void check_bond_ends(tilth::soil_shear_rig& rig) {
  // Pieces are added one after another, after the soil: a sphere's piece is its stable id, from
  // the first straw id, over the layout's size.
  const auto& p = rig.sim().particles();
  const std::size_t per_piece = piece_layout(rig, *reduced().straw).size();
  std::size_t mixed = 0, across = 0;
  for (const tilth::bond& b : rig.sim().bonds().bonds()) {
    const bool si = rig.is_straw(p.material[b.i]), sj = rig.is_straw(p.material[b.j]);
    if (si != sj) ++mixed;
    const std::size_t first = rig.first_straw_id();
    if (si && sj && (p.id[b.i] - first) / per_piece != (p.id[b.j] - first) / per_piece) ++across;
  }
  CHECK(mixed == 0);
  CHECK(across == 0);
}

}  // namespace

TEST_SUITE("validation") {
  TEST_CASE("a composite sample: the straw bonded as its layout predicts, the soil not yet, nothing between them") {
    const tilth::soil_shear_setup s = reduced();
    tilth::soil_shear_rig rig(s);
    const std::size_t expected = layout_bonds(rig, *s.straw, s.soil.contact_radius_multiplier);
    REQUIRE(expected > 1000);  // two pieces of about 710
    CHECK(rig.straw_bonds_formed() == expected);
    CHECK(rig.straw_bonds_intact() == expected);
    CHECK(rig.sim().bonds().formed_count(tilth::soil_shear_rig::soil_family) == 0);
    CHECK_FALSE(rig.sim().bonds().family_formed(tilth::soil_shear_rig::soil_family));
    check_bond_ends(rig);
    // The step resolves the stiffest straw bond by the straw compression's 40 steps a period.
    CHECK(rig.time_step() <= rig.sim().bonds().shortest_period() / s.straw->steps_per_bond_period * (1 + 1e-12));
    // The particle count makes the solid fraction asked for with the straw's volume in it: within
    // one (the largest) soil particle's volume.
    const double ring = std::numbers::pi * 0.25 * s.ring_diameter * s.ring_diameter * s.ring_height;
    double largest = 0.0;
    for (const auto& b : rig.sim().bodies()) largest = std::max(largest, b.mass / s.soil.density);
    double solid = rig.straw_volume();
    for (const auto& b : rig.sim().bodies()) solid += b.mass / s.soil.density;
    CHECK(solid >= s.solid_fraction * ring * (1 - 1e-9));
    CHECK(solid <= s.solid_fraction * ring + largest);
  }

  TEST_CASE("bad straw settings are refused, naming the parameter") {
    tilth::soil_shear_setup s = reduced();
    s.straw->pieces = 0;
    CHECK_THROWS_WITH_AS(s.validate(), doctest::Contains("straw pieces"), tilth::parameter_error);
    s = reduced();
    s.straw->piece.length = 0.02;  // 23 mm across in a 15 mm radius ring
    CHECK_THROWS_WITH_AS(s.validate(), doctest::Contains("straw piece size"), tilth::parameter_error);
    s = reduced();
    s.straw->piece.contact_radius_multiplier = 1.5;
    CHECK_THROWS_WITH_AS(s.validate(), doctest::Contains("straw contact radius multiplier"), tilth::parameter_error);
    s = reduced();
    s.straw->skin_soil.restitution = 1.5;
    CHECK_THROWS_WITH_AS(s.validate(), doctest::Contains("skin-soil restitution"), tilth::parameter_error);
  }
}

TEST_SUITE("long") {
  TEST_CASE("a composite sample rains in with its straw whole; the soil bonds once consolidated, never to straw") {
    const tilth::soil_shear_setup s = reduced();
    tilth::soil_shear_rig rig(s);
    const std::size_t formed = rig.straw_bonds_formed();
    rig.settle();
    // The pieces fall a few centimetres onto soil: far below what breaks a straw bond.
    CHECK(rig.straw_bonds_intact() == formed);
    CHECK(rig.sim().bonds().formed_count(tilth::soil_shear_rig::soil_family) == 0);
    rig.consolidate();
    CHECK(rig.sim().bonds().formed_count(tilth::soil_shear_rig::soil_family) > 0);
    CHECK(rig.straw_bonds_formed() == formed);
    check_bond_ends(rig);
  }
}
