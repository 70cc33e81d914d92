// Same input, same seed, same thread count -> the same output, bit for bit.
#include <doctest/doctest.h>

#include <vector>

#include "tilth/core/random_stream.hpp"
#include "tilth/geometry/box_walls.hpp"
#include "tilth/neighbour/brute_force.hpp"
#include "tilth/scenario/lattice_benchmark.hpp"

namespace {

tilth::particle_store settle(int threads, std::uint64_t steps, unsigned sort_interval = 0, bool dense = false,
                             int n = 6) {
  tilth::lattice_benchmark_setup setup;
  setup.n = n;
  if (dense) setup.benchmark = tilth::lattice_benchmark_setup::kind::dense;
  setup.threads = threads;
  setup.spatial_sort_interval = sort_interval;
  auto sim = tilth::make_lattice_benchmark(setup);
  sim.run(steps);
  return sim.particles();
}

bool identical(const tilth::particle_store& a, const tilth::particle_store& b) {
  return a.position == b.position && a.velocity == b.velocity && a.angular_velocity == b.angular_velocity;
}

double largest_position_difference(const tilth::particle_store& a, const tilth::particle_store& b) {
  double d = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) d = std::max(d, (a.position[i] - b.position[i]).norm());
  return d;
}

/// hertz_mindlin through operator() only, as a user-written law would be: the engine then runs
/// its one-pass pair loop instead of the staged one.
struct one_pass_hertz_mindlin {
  using history_type = tilth::hertz_mindlin::history_type;
  static constexpr bool needs_spin_axis = true;
  tilth::hertz_mindlin law;
  [[nodiscard]] double interaction_range(const tilth::pair_parameters& p, double ri, double rj) const {
    return law.interaction_range(p, ri, rj);
  }
  tilth::contact_response operator()(const tilth::contact_kinematics& k, const tilth::pair_parameters& p,
                                     history_type& h) const {
    return law(k, p, h);
  }
};

/// hertz_mindlin in two stages (normal_stage, finish) without its lane form, as a law with
/// stages but no lanes (JKR) runs: the engine then runs its staged pair loop.
struct staged_hertz_mindlin : one_pass_hertz_mindlin {
  tilth::normal_result normal_stage(const tilth::contact_kinematics& k, const tilth::pair_parameters& p,
                                    history_type& h) const {
    return law.normal_stage(k, p, h);
  }
  tilth::contact_response finish(const tilth::contact_kinematics& k, const tilth::pair_parameters& p,
                                 const tilth::normal_result& n, history_type& h) const {
    return law.finish(k, p, n, h);
  }
};

/// A fast gas of 27 spheres in a closed box after `steps`, with the given neighbour search.
template <class Search, class Law = tilth::hertz_mindlin>
tilth::particle_store gas(Search search, std::uint64_t steps, std::uint64_t& rebuilds_or_zero) {
  tilth::material_table materials;
  const auto m = materials.add(tilth::material::from_youngs_modulus("grain", 2500, 1e7, 0.3));
  materials.set_default_interaction(0.8, 0.3, 0.0);
  const double radius = 1e-3, edge = 0.008;
  tilth::simulation_settings settings;
  settings.time_step = 2e-7;
  settings.gravity = tilth::vec3::Zero();
  settings.domain_lower = tilth::vec3::Constant(-0.001);
  settings.domain_upper = tilth::vec3::Constant(edge + 0.001);
  tilth::simulation<Law, tilth::no_bonds, tilth::velocity_verlet, Search> sim(materials, settings, {}, search);
  for (const auto& w : tilth::box_walls(tilth::vec3::Zero(), tilth::vec3::Constant(edge), m)) sim.add_wall(w);
  tilth::random_stream random(11);
  for (int z = 0; z < 3; ++z)
    for (int y = 0; y < 3; ++y)
      for (int x = 0; x < 3; ++x) {
        const tilth::vec3 v(random.uniform(-1, 1), random.uniform(-1, 1), random.uniform(-1, 1));
        sim.add_sphere({tilth::vec3(x + 0.5, y + 0.5, z + 0.5) * (edge / 3), radius, m, 2.0 * v});
      }
  sim.run(steps);
  if constexpr (requires { sim.neighbour_search().builds(); }) rebuilds_or_zero = sim.neighbour_search().builds();
  return sim.particles();
}

}  // namespace

TEST_SUITE("validation") {
  TEST_CASE("the engine's displacement bound rebuilds the Verlet list in time: a fast gas matches brute force") {
    // Spheres at up to 3.5 m/s cross the 0.2 mm skin in ~60 steps. The engine bounds their
    // drift and compares positions only when the bound reaches half the skin; a late rebuild
    // would lose or delay collisions, and the states would part by far more than rounding.
    std::uint64_t builds = 0, unused = 0;
    const tilth::particle_store listed = gas(tilth::verlet_list<tilth::linked_cell>(0.2e-3), 20000, builds);
    const tilth::particle_store brute = gas(tilth::brute_force{}, 20000, unused);
    const double d = largest_position_difference(listed, brute);
    MESSAGE("list builds: " << builds << ", largest position difference vs brute force: " << d << " m");
    CHECK(builds > 20);
    CHECK(d < 1e-12);  // radius 1 mm
  }

  TEST_CASE("a run repeated with the same thread count is identical bit for bit") {
    CHECK(identical(settle(1, 3000), settle(1, 3000)));
#ifdef _OPENMP
    CHECK(identical(settle(2, 3000), settle(2, 3000)));
    CHECK(identical(settle(3, 3000), settle(3, 3000)));  // more parts than cores still deterministic
#endif
  }

  TEST_CASE("threads change only the summation order: positions agree to 1e-9 of a radius after 1000 steps") {
#ifdef _OPENMP
    const double d = largest_position_difference(settle(1, 1000), settle(2, 1000));
    MESSAGE("largest position difference, 1 vs 2 threads: " << d << " m");
    CHECK(d < 1e-12);  // radius 1 mm
#else
    MESSAGE("built without OpenMP: one thread only");
#endif
  }

  TEST_CASE(
      "several chunks a thread, taken by whichever thread is free: repeatable, and only the summation order differs") {
    // 1728 spheres in ~6 contacts each, sorted along the Morton curve: on 2, 3 and 5 threads the
    // engine cuts them into 6 chunks whose straddling pairs go through share slots, and the
    // threads take each other's chunks as they come free (5 threads on a 2-core machine are
    // preempted, so who runs what varies from run to run). The result must not vary; and
    // against one thread (one chunk, no shares) only the order of the sums may differ. Rounding,
    // amplified by the jammed packing (contacts crossing the friction limit at slightly
    // different steps), parts the states by ~2e-8 m in 1000 steps - as much as it did with one
    // chunk a thread, before chunks - while a share lost leaves a ~3e-3 N contact force
    // (Hertz at the 1e-5 m overlap) unbalanced on a 1e-5 kg sphere: with the shares left out the
    // states parted by 9e-5 m. 1e-6 m (1e-3 of a radius) lies between the two.
#ifdef _OPENMP
    const tilth::particle_store one = settle(1, 1000, 10, true, 12);
    for (const int threads : {2, 3, 5}) {
      CAPTURE(threads);
      const tilth::particle_store first = settle(threads, 1000, 10, true, 12);
      CHECK(identical(first, settle(threads, 1000, 10, true, 12)));
      const double d = largest_position_difference(one, first);
      MESSAGE("largest position difference, 1 vs " << threads << " threads: " << d << " m");
      CHECK(d < 1e-6);
    }
#else
    MESSAGE("built without OpenMP: one thread only");
#endif
  }

  TEST_CASE("spatial sorting reorders the spheres but not the physics") {
    // A sort at every neighbour build while spheres touch: contact history must follow its
    // spheres to their new indices, or the forces - and so the states - would part.
    //  * falling lattice: sorts land on builds with ~20 live pair and wall contacts, and with
    //    at most two contacts a sphere the force sums do not depend on order: the states must
    //    agree exactly (1e-15 m);
    //  * jammed lattice (~6 contacts a sphere, tangential springs loaded): the summation order
    //    changes, so the states part as much as a different thread count makes them (~2e-8 m
    //    after 8000 steps): agreement within 1e-7 m.
    for (const bool dense : {false, true}) {
      CAPTURE(dense);
      const tilth::particle_store sorted = settle(1, 8000, 1, dense);
      const tilth::particle_store plain = settle(1, 8000, 0, dense);
      REQUIRE(sorted.size() == plain.size());
      std::vector<std::size_t> index_of_id(plain.size());
      for (std::size_t i = 0; i < plain.size(); ++i) index_of_id[plain.id[i]] = i;
      bool reordered = false;
      double largest = 0.0;
      for (std::size_t i = 0; i < sorted.size(); ++i) {
        const std::size_t j = index_of_id[sorted.id[i]];
        reordered = reordered || j != i;
        largest = std::max(largest, (sorted.position[i] - plain.position[j]).norm());
      }
      MESSAGE("largest position difference, sorted vs not: " << largest << " m");
      CHECK(reordered);
      CHECK(largest < (dense ? 1e-7 : 1e-15));
    }
  }

  TEST_CASE("threads outside the valid range are refused") {
    tilth::lattice_benchmark_setup setup;
    setup.n = 2;
    setup.threads = 0;
    CHECK_THROWS_AS(tilth::make_lattice_benchmark(setup), tilth::parameter_error);
  }

  TEST_CASE("the lane, staged and one-pass pair loops compute the same contacts") {
    // hertz_mindlin runs in SIMD lanes over batches of contacts, pairs and walls (its parts have
    // lane forms), laws with stages only in two stages, other laws in one pass (walls one contact
    // at a time); the physics is the same code (the parts' operator() calls their lane form). A
    // fast gas: collisions, sliding, walls and 20 list builds in 4000 steps (measured: leaving the
    // wall history write-back out of the lane wall loop moves the states 1.2e-4 m). The staged and
    // one-pass loops are bit-identical in a generic build; fused multiply-adds may contract the
    // code shapes differently (the vectorised loops too), so rounding is allowed (measured: 9e-19 m
    // with g++ 12, x86-64-v3; radius 1 mm).
    std::uint64_t builds_lanes = 0, builds_staged = 0, builds_one_pass = 0;
    const auto lanes = gas(tilth::verlet_list<tilth::linked_cell>(2e-4), 4000, builds_lanes);
    const auto staged = gas<tilth::verlet_list<tilth::linked_cell>, staged_hertz_mindlin>(
        tilth::verlet_list<tilth::linked_cell>(2e-4), 4000, builds_staged);
    const auto one_pass = gas<tilth::verlet_list<tilth::linked_cell>, one_pass_hertz_mindlin>(
        tilth::verlet_list<tilth::linked_cell>(2e-4), 4000, builds_one_pass);
    static_assert(tilth::simulation<tilth::hertz_mindlin>::lane_law);
    static_assert(!tilth::simulation<staged_hertz_mindlin>::lane_law &&
                  tilth::simulation<staged_hertz_mindlin>::staged_law);
    static_assert(!tilth::simulation<one_pass_hertz_mindlin>::lane_law &&
                  !tilth::simulation<one_pass_hertz_mindlin>::staged_law);
    CHECK(builds_staged == builds_one_pass);
    CHECK(builds_lanes == builds_one_pass);
    CHECK(builds_staged > 5);
    const double staged_difference = largest_position_difference(staged, one_pass);
    const double lane_difference = largest_position_difference(lanes, one_pass);
    MESSAGE("largest position difference after " << builds_staged << " list builds: staged vs one pass "
                                                 << staged_difference << " m, lanes vs one pass " << lane_difference
                                                 << " m");
    CHECK(staged_difference < 1e-13);
    CHECK(lane_difference < 1e-13);
  }

  TEST_CASE("an observed run (half kicks) and an unobserved one (leapfrog full kicks) agree to rounding") {
    // Between observations the engine merges the closing and opening half kicks into one full
    // kick: the same scheme, rounded differently. On the jammed lattice (~6 loaded contacts a
    // sphere from the first step) the states may part only by rounding: 1e-15 m after 100
    // steps, where a different scheme would be off by ~v dt = 1e-8 m at once. (Later the
    // packing amplifies any rounding, as a change of thread count shows: ~1e-10 m at 200
    // steps, ~3e-8 m at 2000 steps for both.)
    tilth::lattice_benchmark_setup setup;
    setup.n = 6;
    setup.benchmark = tilth::lattice_benchmark_setup::kind::dense;
    auto unobserved = tilth::make_lattice_benchmark(setup);
    auto observed = tilth::make_lattice_benchmark(setup);
    unobserved.run(100);
    std::uint64_t looks = 0;
    observed.run(
        100, [&looks](const auto&) { ++looks; }, 1);
    CHECK(looks == 100);
    CHECK(observed.coordination_number() > 4.0);
    const double d = largest_position_difference(unobserved.particles(), observed.particles());
    MESSAGE("largest position difference, observed every step vs not: " << d << " m");
    CHECK(d > 0.0);    // the two paths did run differently
    CHECK(d < 1e-12);  // radius 1 mm
  }

}  // TEST_SUITE
