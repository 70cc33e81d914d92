#pragma once
// The scene the checkpoint harness loads into, and its seed writer's: a bonded JKR bed (a row
// of spheres and one clump) on a plane wall with a servo lid and a mesh that moves.
#include <Eigen/Geometry>
#include <cstdio>
#include <cstdlib>
#include <exception>

#include "fuzz_target.hpp"
#include "tilth/bond/parallel_bonds.hpp"
#include "tilth/clump/clump_template.hpp"
#include "tilth/clump/mass_properties.hpp"
#include "tilth/contact/hertz_mindlin_jkr.hpp"
#include "tilth/geometry/servo.hpp"
#include "tilth/geometry/triangle_mesh.hpp"
#include "tilth/io/checkpoint.hpp"
#include "tilth/material/material_table.hpp"
#include "tilth/simulation.hpp"

namespace tilth_fuzz {

using checkpoint_simulation =
    tilth::simulation<tilth::hertz_mindlin_jkr, tilth::parallel_bonds, tilth::velocity_verlet, tilth::verlet_list<>>;

inline checkpoint_simulation checkpoint_scene() {
  using tilth::vec3;
  tilth::material_table materials;
  const auto soil = materials.add(tilth::material::from_youngs_modulus("soil", 1950, 1e7, 0.3));
  const auto steel = materials.add(tilth::material::rigid_wall("steel"));
  materials.set_default_interaction(0.3, 0.5, 0.1);
  materials.set_default_cohesion(0.5);
  tilth::simulation_settings settings;
  settings.time_step = 1e-6;
  settings.gravity = vec3(0, 0, -9.81);
  settings.domain_lower = vec3::Constant(-0.02);
  settings.domain_upper = vec3::Constant(0.02);
  tilth::bond_table table(materials.size());
  tilth::bond_parameters family;
  family.normal_stiffness_per_area = 1e9;
  family.shear_stiffness_per_area = 5e8;
  family.critical_normal_stress = 1e5;
  family.critical_shear_stress = 1e5;
  table.set(soil, soil, family);
  checkpoint_simulation sim(materials, settings, {}, tilth::verlet_list<>(1e-4),
                            tilth::parallel_bonds(table, tilth::bond_settings{}));
  const double r = 1e-3;
  for (int k = 0; k < 6; ++k) sim.add_sphere({vec3(2.0 * r * k - 5e-3, 0, r), r, soil});
  const tilth::clump_template pair{"pair", {{vec3(-0.8 * r, 0, 0), r}, {vec3(0.8 * r, 0, 0), r}}};
  sim.add_clump(pair, tilth::mass_properties(pair, 1950.0), soil, vec3(0, 5e-3, r));
  sim.add_wall(tilth::plane::through(vec3::Zero(), vec3::UnitZ(), steel));
  const std::size_t lid = sim.add_wall(tilth::plane::through(vec3(0, 0, 2.5 * r), -vec3::UnitZ(), steel));
  sim.set_servo(lid, tilth::servo_control::for_stiffness(0.1, 1e3, 1e-3, 0.1));
  tilth::wall_motion slide;
  slide.velocity = [](double) { return vec3(0.01, 0, 0); };
  sim.add_mesh(tilth::rectangle_mesh(vec3(0, 0, -1e-3), vec3::UnitX(), vec3::UnitY(), 0.01, 0.01, 2), steel, slide);
  return sim;
}

}  // namespace tilth_fuzz
