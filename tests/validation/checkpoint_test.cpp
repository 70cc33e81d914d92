// Checkpoint and restart (simulation::save_checkpoint / load_checkpoint, docs/checkpoints.md):
// run N steps, save, load into a fresh simulation set up the same way, run N more: the state
// must be the same bytes as that of the run that went on without stopping (observed at step N,
// so that both runs have the same batches). Each scene is started where the state is live:
// loaded contacts with tangential springs, a servo that has integrated, a neighbour list that
// is rebuilt in the second half, clumps turning, bonds carrying load.
#include <doctest/doctest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "scratch_path.hpp"
#include "tilth/clump/clump_template.hpp"
#include "tilth/clump/mass_properties.hpp"
#include "tilth/contact/hertz_mindlin.hpp"
#include "tilth/contact/hertz_mindlin_jkr.hpp"
#include "tilth/core/random_stream.hpp"
#include "tilth/geometry/servo.hpp"
#include "tilth/geometry/triangle_mesh.hpp"
#include "tilth/io/checkpoint.hpp"
#include "tilth/material/material_table.hpp"
#include "tilth/simulation.hpp"
#include "tilth/straw/straw_compression.hpp"

namespace {

using tilth::vec3;

/// The whole state's bytes (the checkpoint's payload): equal bytes, equal state.
template <class Sim>
std::string state_bytes(Sim& sim) {
  tilth::io::checkpoint_writer w;
  sim.checkpoint(w);
  return w.payload();
}

/// Spheres poured into a box with a servo lid pressing them and a side wall that moves in,
/// Hertz-Mindlin with rolling friction, on `threads` threads. `with_spheres` false: the set-up
/// alone (a checkpoint brings the spheres).
tilth::simulation<tilth::hertz_mindlin> servo_box(int threads, bool with_spheres = true) {
  tilth::material_table materials;
  const auto grain = materials.add(tilth::material::from_youngs_modulus("grain", 2500, 5e6, 0.3));
  const auto steel = materials.add(tilth::material::rigid_wall("steel"));
  materials.set_default_interaction(0.4, 0.5, 0.05);
  tilth::simulation_settings settings;
  settings.time_step = 5e-6;
  settings.gravity = vec3(0, 0, -9.81);
  settings.domain_lower = vec3::Constant(-0.05);
  settings.domain_upper = vec3::Constant(0.05);
  settings.threads = threads;
  settings.spatial_sort_interval = 3;
  tilth::simulation<tilth::hertz_mindlin> sim(materials, settings, {}, tilth::verlet_list<>(1e-4));
  const double r = 1e-3, side = 0.012;
  sim.add_wall(tilth::plane::through(vec3(0, 0, 0), vec3::UnitZ(), steel));
  sim.add_wall(tilth::plane::through(vec3(-side, 0, 0), vec3::UnitX(), steel));
  const std::size_t pusher = sim.add_wall(tilth::plane::through(vec3(side, 0, 0), -vec3::UnitX(), steel));
  sim.add_wall(tilth::plane::through(vec3(0, -side, 0), vec3::UnitY(), steel));
  sim.add_wall(tilth::plane::through(vec3(0, side, 0), -vec3::UnitY(), steel));
  const std::size_t lid = sim.add_wall(tilth::plane::through(vec3(0, 0, 0.022), -vec3::UnitZ(), steel));
  sim.set_wall_motion(pusher, [](double t) { return t > 0.01 ? vec3(-0.05, 0, 0) : vec3(vec3::Zero()); });
  sim.set_servo(lid, tilth::servo_control::for_stiffness(0.5, 2e3, 2e-3, 0.2));
  if (with_spheres) {
    // Eleven layers of 6 x 6, jittered, falling onto the floor.
    tilth::random_stream random(7);
    for (int k = 0; k < 396; ++k) {
      const int layer = k / 36, i = k % 6, j = (k / 6) % 6;
      const double shift = layer % 2 == 0 ? 0.0 : 1.8e-3;
      const vec3 at(-10e-3 + 3.6e-3 * i + shift * 0.5 + random.uniform(-3e-4, 3e-4),
                    -10e-3 + 3.6e-3 * j + shift * 0.5 + random.uniform(-3e-4, 3e-4), 1.1e-3 + 2.2e-3 * layer);
      sim.add_sphere({at, r * random.uniform(0.8, 1.0), grain, vec3(random.uniform(-0.1, 0.1), 0, -0.3)});
    }
  }
  return sim;
}

/// Rod clumps under JKR cohesion on a triangle-mesh floor that turns slowly about y.
using jkr_sim = tilth::simulation<tilth::hertz_mindlin_jkr>;
jkr_sim clumps_on_turning_mesh(bool with_clumps = true) {
  tilth::material_table materials;
  const auto soil = materials.add(tilth::material::from_youngs_modulus("soil", 1950, 1e7, 0.3));
  materials.set_default_interaction(0.3, 0.6, 0.1);
  materials.set_default_cohesion(0.5);
  tilth::simulation_settings settings;
  settings.time_step = 2e-6;
  settings.gravity = vec3(0, 0, -9.81);
  settings.domain_lower = vec3::Constant(-0.06);
  settings.domain_upper = vec3::Constant(0.06);
  settings.spatial_sort_interval = 2;
  jkr_sim sim(materials, settings, {}, tilth::verlet_list<>(2e-4));
  tilth::wall_motion turn;
  turn.axis = vec3::UnitY();
  turn.angular_speed = [](double) { return 0.5; };  // rad/s
  sim.add_mesh(tilth::rectangle_mesh(vec3::Zero(), vec3::UnitX(), vec3::UnitY(), 0.04, 0.04, 6), soil, turn);
  if (with_clumps) {
    const double r = 1.2e-3;
    const tilth::clump_template rod{"rod",
                                    {{vec3(-1.5 * r, 0, 0), r}, {vec3(0, 0, 0), r}, {vec3(1.5 * r, 0, 0), 0.8 * r}}};
    const auto props = tilth::mass_properties(rod, 1950.0);
    tilth::random_stream random(3);
    for (int k = 0; k < 60; ++k) {
      const vec3 at(-0.012 + 0.006 * (k % 5), -0.012 + 0.006 * ((k / 5) % 5), 1.3 * r + 2.6 * r * (k / 25));
      const Eigen::Quaterniond q(Eigen::AngleAxisd(random.uniform(0.0, 6.28), vec3::UnitZ()));
      sim.add_clump(rod, props, soil, at, q, vec3(0, 0, -0.05), vec3(0, 0, random.uniform(-5.0, 5.0)));
    }
  }
  return sim;
}

/// The bonded straw, compressed: the study's default straw model, shortened.
tilth::straw_compression_setup short_straw() {
  tilth::straw_compression_setup s;
  s.geometry.length = 0.02;
  s.plate_speed = 0.5;  // m/s: bonds load within the test's steps
  s.threads = 2;
  return s;
}

/// Checks run(N), save, load into `fresh`, run(N) against the uninterrupted `whole` run.
template <class Sim>
void check_restart(Sim& whole, Sim& first_half, Sim& fresh, std::uint64_t n, const std::string& name) {
  std::uint64_t looks = 0;
  whole.run(
      2 * n, [&looks](const auto&) { ++looks; }, n);
  REQUIRE(looks == 2);
  first_half.run(n);
  const std::string file = tilth_test::scratch(name + ".ckp");
  first_half.save_checkpoint(file);
  const std::string saved = state_bytes(first_half);
  fresh.load_checkpoint(file);
  CHECK(state_bytes(fresh) == saved);  // loaded = saved, field for field
  const std::uint64_t start = first_half.step_count() - n;
  CHECK(fresh.step_count() == start + n);
  fresh.run(n);
  CHECK(fresh.step_count() == start + 2 * n);
  const bool same = state_bytes(fresh) == state_bytes(whole);
  CHECK(same);
  if (!same) {
    double d = 0.0;
    for (std::size_t i = 0; i < whole.particles().size(); ++i)
      d = std::max(d, (whole.particles().position[i] - fresh.particles().position[i]).norm());
    MESSAGE("largest position difference after the restart: " << d << " m");
  }
  CHECK(whole.particles().position == fresh.particles().position);
  std::filesystem::remove(file);
}

}  // namespace

TEST_SUITE("validation") {
  TEST_CASE("checkpoint: spheres, a servo lid and a moving wall on two threads restart bit for bit") {
    auto settle = servo_box(2);
    settle.run(12000);  // 60 ms: fallen, the lid pressing, the pusher moving
    const std::string file = tilth_test::scratch("servo-start.ckp");
    settle.save_checkpoint(file);
    auto whole = servo_box(2, false), first_half = servo_box(2, false), fresh = servo_box(2, false);
    whole.load_checkpoint(file);
    first_half.load_checkpoint(file);
    std::filesystem::remove(file);
    // Live: contacts loaded, the servo integrating, the list rebuilt in the second half.
    MESSAGE("coordination " << whole.coordination_number() << ", lid force " << whole.wall_force(5).z() << " N");
    CHECK(whole.coordination_number() > 2.0);
    CHECK(whole.servo(5).integral != 0.0);
    const auto builds_before = whole.neighbour_search().builds();
    check_restart(whole, first_half, fresh, 1500, "servo");
    MESSAGE("list builds in the 3000 steps: " << whole.neighbour_search().builds() - builds_before);
    CHECK(whole.neighbour_search().builds() - builds_before >= 2);
    CHECK(whole.walls()[2].velocity.x() < 0.0);  // the pusher moved during the test
  }

  TEST_CASE("checkpoint: the comparison sees a one-ulp difference (the test can fail)") {
    auto a = servo_box(1), b = servo_box(1);
    a.run(4000);
    b.run(4000);
    REQUIRE(state_bytes(a) == state_bytes(b));
    auto& v = b.particles().velocity[17];
    v.x() = std::nextafter(v.x(), 1.0);
    a.run(200);
    b.run(200);
    CHECK(state_bytes(a) != state_bytes(b));
  }

  TEST_CASE("checkpoint: JKR clumps on a turning mesh, spatially sorted, restart bit for bit") {
    auto start = clumps_on_turning_mesh();
    start.run(8000);
    const std::string file = tilth_test::scratch("clumps-start.ckp");
    start.save_checkpoint(file);
    auto whole = clumps_on_turning_mesh(false), first_half = clumps_on_turning_mesh(false),
         fresh = clumps_on_turning_mesh(false);
    whole.load_checkpoint(file);
    first_half.load_checkpoint(file);
    std::filesystem::remove(file);
    CHECK(whole.bodies().size() == 60);
    CHECK(whole.wall_contact_count() > 10);  // clumps on the mesh
    check_restart(whole, first_half, fresh, 2500, "clumps");
    // The mesh turned on: its vertices come from the checkpoint, not from the set-up.
    CHECK(fresh.surface_mesh(0)->vertices()[0] == whole.surface_mesh(0)->vertices()[0]);
  }

  TEST_CASE("checkpoint: the bonded straw under compression on two threads restarts bit for bit") {
    const auto setup = short_straw();
    auto whole = tilth::make_straw_compression(setup), first_half = tilth::make_straw_compression(setup),
         fresh = tilth::make_straw_compression(setup);
    whole.sim.run(3000);
    first_half.sim.run(3000);
    MESSAGE("straw: " << whole.sim.particles().size() << " spheres, " << whole.sim.bonds().intact_count()
                      << " intact bonds, plate force " << whole.sim.wall_force(whole.top_plate).norm() << " N");
    CHECK(whole.sim.bonds().intact_count() > 1000);
    CHECK(whole.sim.wall_force(whole.top_plate).norm() > 0.0);  // the plate presses
    check_restart(whole.sim, first_half.sim, fresh.sim, 1500, "straw");
  }

  TEST_CASE("checkpoint: a random stream goes on where it was saved") {
    tilth::random_stream a(42);
    for (int k = 0; k < 1000; ++k) (void)a.uniform();
    tilth::io::checkpoint_writer w;
    w(a);
    tilth::random_stream b(1);
    tilth::io::checkpoint_reader r(w.file_bytes(), "stream");
    r(b);
    r.finish();
    for (int k = 0; k < 100; ++k) CHECK(a.uniform() == b.uniform());
  }

  TEST_CASE("checkpoint: a file that does not fit is refused by name and changes nothing") {
    auto sim = servo_box(1);
    sim.run(500);
    const std::string file = tilth_test::scratch("refuse.ckp");
    sim.save_checkpoint(file);
    tilth::io::checkpoint_writer good_writer;
    sim.checkpoint(good_writer);
    const std::string good = good_writer.file_bytes();
    const auto refused = [&](const std::string& bytes, const std::string& expected) {
      auto target = servo_box(1, false);
      const std::string bad = tilth_test::scratch("bad.ckp");
      {
        std::ofstream out(bad, std::ios::binary);
        out << bytes;
      }
      std::string message;
      try {
        target.load_checkpoint(bad);
      } catch (const tilth::io::checkpoint_error& e) {
        message = e.what();
      }
      std::filesystem::remove(bad);
      CAPTURE(message);
      CHECK(message.find(expected) != std::string::npos);
      CHECK(message.find("bad.ckp") != std::string::npos);
      CHECK(target.step_count() == 0);  // unchanged
      CHECK(target.particles().size() == 0);
    };
    refused(good.substr(0, good.size() - 9), "truncated");
    std::string flipped = good;
    flipped[flipped.size() / 2] ^= 0x10;
    refused(flipped, "checksum");
    refused("not a checkpoint at all, just text", "TILTHCKP");
    refused(std::string(), "TILTHCKP");
    // Set up otherwise: one wall fewer; another law.
    {
      tilth::material_table materials;
      materials.add(tilth::material::from_youngs_modulus("grain", 2500, 5e6, 0.3));
      materials.add(tilth::material::rigid_wall("steel"));
      tilth::simulation_settings settings;
      settings.time_step = 5e-6;
      settings.domain_lower = vec3::Constant(-0.05);
      settings.domain_upper = vec3::Constant(0.05);
      tilth::simulation<tilth::hertz_mindlin> fewer(materials, settings, {}, tilth::verlet_list<>(1e-4));
      fewer.add_wall(tilth::plane::through(vec3::Zero(), vec3::UnitZ(), 1));
      std::string message;
      try {
        fewer.load_checkpoint(file);
      } catch (const tilth::io::checkpoint_error& e) {
        message = e.what();
      }
      CHECK(message.find("plane walls 6, but this simulation has 1") != std::string::npos);
      jkr_sim other(materials, settings, {}, tilth::verlet_list<>(1e-4));
      message.clear();
      try {
        other.load_checkpoint(file);
      } catch (const tilth::io::checkpoint_error& e) {
        message = e.what();
      }
      CHECK(message.find("simulation type") != std::string::npos);
    }
    std::filesystem::remove(file);
  }
}  // TEST_SUITE
