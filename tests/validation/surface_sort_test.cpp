// Spatial sorting renumbers the spheres; the contact histories kept by the surfaces (meshes,
// cylinders) must follow them, as the pair and plane histories do (engine/surface_set.hpp).
#include <doctest/doctest.h>

#include <cmath>
#include <vector>

#include "tilth/contact/hertz_mindlin.hpp"
#include "tilth/geometry/triangle_mesh.hpp"
#include "tilth/material/material_table.hpp"
#include "tilth/simulation.hpp"

namespace {

/// Spheres apart from one another (each in its own lane across the slope) rolling and sliding
/// on a meshed incline (25 degrees, mu = 0.3: the tangential springs are loaded), launched up
/// and down the slope at different speeds so that they pass one another's cells and the
/// sorts keep reordering them while they touch the mesh.
tilth::particle_store roll_down(unsigned sort_interval) {
  tilth::material_table materials;
  const auto grain = materials.add(tilth::material::from_youngs_modulus("grain", 2500, 1e7, 0.3));
  materials.set_default_interaction(0.5, 0.3, 0.0);
  tilth::simulation_settings settings;
  settings.time_step = 2e-6;
  settings.domain_lower = tilth::vec3(-0.2, -0.2, -0.2);
  settings.domain_upper = tilth::vec3(0.2, 0.2, 0.2);
  settings.spatial_sort_interval = sort_interval;
  tilth::simulation<tilth::hertz_mindlin> sim(materials, settings, {}, tilth::verlet_list<>(2e-4));
  const double angle = 25.0 * M_PI / 180.0;
  const tilth::vec3 down(std::cos(angle), 0.0, -std::sin(angle)), normal(std::sin(angle), 0.0, std::cos(angle));
  sim.add_mesh(tilth::rectangle_mesh(tilth::vec3::Zero(), down, tilth::vec3::UnitY(), 0.15, 0.05, 8), grain);
  for (int k = 0; k < 12; ++k) {
    const int slot = (k * 7) % 12;  // out of order along the slope
    const double radius = 1e-3 * (1.0 + 0.05 * (k % 3));
    const tilth::vec3 at = (0.004 * (slot - 6)) * down + (0.0025 * (k - 6)) * tilth::vec3::UnitY() +
                           (radius * 0.999) * normal;              // just touching
    const tilth::vec3 launch = (0.25 * ((k * 5) % 7 - 3)) * down;  // -0.75 to 0.75 m/s along the slope
    sim.add_sphere({at, radius, grain, launch});
  }
  sim.run(20000);
  return sim.particles();
}

}  // namespace

TEST_SUITE("validation") {
  TEST_CASE("spatial sorting with a mesh: surface contact histories follow their spheres") {
    const tilth::particle_store sorted = roll_down(1), plain = roll_down(0);
    std::vector<std::size_t> index_of_id(plain.size());
    for (std::size_t i = 0; i < plain.size(); ++i) index_of_id[plain.id[i]] = i;
    bool reordered = false;
    double largest = 0.0, travelled = 0.0;
    for (std::size_t i = 0; i < sorted.size(); ++i) {
      const std::size_t j = index_of_id[sorted.id[i]];
      reordered = reordered || j != i;
      largest = std::max(largest, (sorted.position[i] - plain.position[j]).norm());
      travelled = std::max(travelled, plain.velocity[j].norm());
    }
    MESSAGE("largest position difference, sorted vs not: " << largest << " m; fastest sphere " << travelled << " m/s");
    CHECK(reordered);
    CHECK(travelled > 0.1);  // they did move
    // Apart from one another, each sphere's force sum has one term: exact agreement.
    CHECK(largest < 1e-15);
  }

}  // TEST_SUITE
