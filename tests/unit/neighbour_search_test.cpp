// linked_cell and verlet_list return exactly the brute-force pair set on random polydisperse
// clouds (radius ratio 1:6), across many rebuilds.
#include <doctest/doctest.h>

#include <algorithm>
#include <set>
#include <utility>

#include "tilth/core/random_stream.hpp"
#include "tilth/neighbour/brute_force.hpp"
#include "tilth/neighbour/history_carry.hpp"
#include "tilth/neighbour/linked_cell.hpp"
#include "tilth/neighbour/verlet_list.hpp"

namespace {

using pair_set = std::set<std::pair<std::uint32_t, std::uint32_t>>;

// Unordered pairs (min, max) of the list whose spheres are within R_i + R_j + margin.
pair_set within(const tilth::pair_list& list, const tilth::particle_store& p, double margin) {
  pair_set s;
  list.for_each_pair([&](std::uint32_t i, std::uint32_t j, std::uint32_t) {
    const double reach = p.radius[i] + p.radius[j] + margin;
    if ((p.position[i] - p.position[j]).squaredNorm() < reach * reach) s.emplace(std::min(i, j), std::max(i, j));
  });
  return s;
}

bool each_pair_once_and_rows_sorted(const tilth::pair_list& list) {
  pair_set seen;
  bool ok = true;
  for (std::uint32_t i = 0; i < list.rows(); ++i)
    for (std::uint32_t k = list.row_start[i]; k < list.row_start[i + 1]; ++k) {
      const std::uint32_t j = list.partner[k];
      ok = ok && j != i && seen.emplace(std::min(i, j), std::max(i, j)).second;
      if (k > list.row_start[i]) ok = ok && list.partner[k - 1] < j;
    }
  return ok;
}

tilth::particle_store cloud(std::uint64_t seed, std::size_t n, double r_min, double r_max, double edge, bool bimodal) {
  tilth::random_stream random(seed);
  tilth::particle_store p;
  for (std::size_t i = 0; i < n; ++i) {
    const double r = bimodal ? (random.uniform() < 0.1 ? r_max : r_min) : random.uniform(r_min, r_max);
    p.add_sphere({tilth::vec3(random.uniform(0, edge), random.uniform(0, edge), random.uniform(0, edge)), r, 0},
                 1000.0);
  }
  return p;
}

void jiggle(tilth::particle_store& p, tilth::random_stream& random, double step) {
  for (auto& x : p.position)
    x += step * tilth::vec3(random.uniform(-1, 1), random.uniform(-1, 1), random.uniform(-1, 1));
}

}  // namespace

TEST_SUITE("unit") {
  TEST_CASE_TEMPLATE("pair finders return exactly the brute-force pairs on polydisperse clouds (1:6)", finder,
                     tilth::linked_cell, tilth::brute_force) {
    for (bool bimodal : {false, true}) {
      for (double margin : {0.0, 0.1e-3}) {
        tilth::particle_store p = cloud(11 + bimodal, 600, 0.5e-3, 3e-3, 0.03, bimodal);
        tilth::random_stream random(5);
        for (int rebuild = 0; rebuild < 25; ++rebuild) {
          tilth::pair_list oracle, found;
          tilth::brute_force::find_pairs(p, margin, oracle);
          finder::find_pairs(p, margin, found);
          CAPTURE(rebuild);
          CHECK(each_pair_once_and_rows_sorted(found));
          CHECK(found.size() == oracle.size());
          CHECK(within(found, p, margin) == within(oracle, p, margin));
          jiggle(p, random, 0.5e-3);
        }
      }
    }
  }

  TEST_CASE("verlet_list holds every brute-force pair between rebuilds and rebuilds on half-skin motion") {
    const double skin = 0.3e-3, margin = 0.05e-3;
    tilth::particle_store p = cloud(3, 500, 0.5e-3, 3e-3, 0.03, false);
    tilth::verlet_list<tilth::linked_cell> list(skin);
    tilth::random_stream random(9);
    int rebuilds = 0;
    for (int step = 0; step < 300; ++step) {
      rebuilds += list.update(p, margin) ? 1 : 0;
      tilth::pair_list oracle;
      tilth::brute_force::find_pairs(p, margin, oracle);
      CHECK(each_pair_once_and_rows_sorted(list.pairs()));
      CHECK(within(list.pairs(), p, margin) == within(oracle, p, margin));
      jiggle(p, random, 0.02e-3);
    }
    MESSAGE("verlet list rebuilds in 300 steps: " << rebuilds);
    CHECK(rebuilds > 5);    // it did rebuild ...
    CHECK(rebuilds < 150);  // ... but not every step
  }

  TEST_CASE("empty, single and coincident clouds") {
    tilth::particle_store p;
    tilth::pair_list l;
    tilth::linked_cell::find_pairs(p, 0.0, l);
    CHECK(l.size() == 0);
    p.add_sphere({tilth::vec3::Zero(), 1e-3, 0}, 1000);
    tilth::linked_cell::find_pairs(p, 0.0, l);
    CHECK(l.size() == 0);
    p.add_sphere({tilth::vec3::Zero(), 1e-3, 0}, 1000);
    tilth::linked_cell::find_pairs(p, 0.0, l);
    CHECK(l.size() == 1);
  }

  TEST_CASE("contact history follows its pair across rebuilds - new pairs start empty") {
    tilth::pair_list old_list, new_list;
    old_list.clear();
    old_list.partner = {1, 3};
    old_list.close_row();  // row 0: 1, 3
    old_list.partner.push_back(2);
    old_list.close_row();  // row 1: 2
    const std::vector<int> old_history{10, 30, 12};
    new_list.clear();
    new_list.partner = {2, 3};
    new_list.close_row();  // row 0: 2, 3
    new_list.partner.push_back(2);
    new_list.close_row();  // row 1: 2
    new_list.close_row();  // row 2: (a new sphere)
    std::vector<int> carried;
    tilth::carry_history(old_list, old_history, new_list, carried);
    CHECK(carried == std::vector<int>{0, 30, 12});
  }

}  // TEST_SUITE
