// A host project: one sphere dropped on a plane through the installed headers, the whole
// public API of tilth::tilth included (the umbrella header).
#include <cstdio>
#include <tilth/tilth.hpp>

// tilth::tilth is physics: nothing in it starts a process or writes reports.
#if defined(_SPAWN_H)
#error "tilth::tilth pulled in process control (spawn.h)"
#endif

// tilth::tilth carries the lane loops' flags (GCC and clang define __NO_MATH_ERRNO__ under
// -fno-math-errno); strict_math.cpp checks that a target with TILTH_STRICT_MATH does not.
#if defined(__GNUC__) && !defined(__NO_MATH_ERRNO__)
#error "tilth::tilth did not carry -fno-math-errno to its host"
#endif

int main() {
  tilth::material_table materials;
  const auto grain = materials.add(tilth::material::from_youngs_modulus("grain", 2500, 1e7, 0.3));
  tilth::simulation_settings settings;
  settings.time_step = 1e-6;
  tilth::simulation<tilth::hertz_mindlin> sim(materials, settings, {}, tilth::verlet_list<>(1e-4));
  sim.add_wall(tilth::plane::through(tilth::vec3::Zero(), tilth::vec3::UnitZ(), grain));
  sim.add_sphere({tilth::vec3(0, 0, 0.0011), 1e-3, grain});
  sim.run(2000);
  std::printf("height after 2 ms: %.6f m, wall contacts %zu\n", sim.particles().position[0].z(),
              sim.wall_contact_count());
  return sim.particles().position[0].z() < 0.0011 ? 0 : 1;
}
