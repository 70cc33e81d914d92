// The calibration pipeline (screening -> steepest path -> Box-Behnken -> optimum) driven by an
// analytic response in place of the compression test, so every stage's answer is known: the
// significant factors are the ones the response depends on, the path crosses the target, the
// quadratic surface reproduces a quadratic response, and the verified optimum hits the target.
#include <doctest/doctest.h>

#include <cmath>
#include <set>

#include "approx.hpp"
#include "tilth/study/straw_calibration.hpp"

namespace {

double coded(const tilth::straw_bond_parameters& p, int factor) {
  const auto& f = tilth::study::straw_bond_factors()[static_cast<std::size_t>(factor)];
  return (p.*f.member - 0.5 * (f.low + f.high)) / (0.5 * (f.high - f.low));
}

// Load = 100 + 12 A1 + 8 A3 + 6 B3 - 1.5 A1^2 + 0.8 A1 A3 (screening-coded), plus a specimen
// scatter of +-0.2 N from the seed (a replicate's pure error).
double analytic_load(const tilth::study::calibration_run& r) {
  const double a1 = coded(r.bonds, 0), a3 = coded(r.bonds, 8), b3 = coded(r.bonds, 9);
  const double scatter = 0.4 * (static_cast<double>(r.seed % 1000) / 999.0 - 0.5);
  return 100.0 + 12.0 * a1 + 8.0 * a3 + 6.0 * b3 - 1.5 * a1 * a1 + 0.8 * a1 * a3 + scatter;
}

struct counting_evaluator {
  int calls = 0, runs = 0;
  std::set<std::string> stages;
  std::vector<double> operator()(const std::vector<tilth::study::calibration_run>& batch) {
    ++calls;
    std::vector<double> y;
    for (const auto& r : batch) {
      ++runs;
      stages.insert(r.stage);
      y.push_back(analytic_load(r));
    }
    return y;
  }
};

}  // namespace

TEST_SUITE("unit") {
  TEST_CASE("straw calibration: Table 2 factors, centre and specimen seeds") {
    const auto& f = tilth::study::straw_bond_factors();
    CHECK(std::string(f[0].name) == "A1");
    CHECK(std::string(f[11].name) == "D3");
    CHECK(f[8].low == 2.0e7);
    CHECK(f[8].high == 6.5e8);
    const auto c = tilth::study::screening_centre();
    CHECK(c.A1 == tilth_test::approx(6.0e9));
    CHECK(c.C2 == tilth_test::approx(3.5e7));
    // Seeds: deterministic, distinct across stages and runs.
    CHECK(tilth::study::specimen_seed(1, "surface", 3) == tilth::study::specimen_seed(1, "surface", 3));
    std::set<std::uint64_t> seeds;
    for (const char* stage : {"screening", "path", "surface"})
      for (int i = 0; i < 25; ++i) seeds.insert(tilth::study::specimen_seed(1, stage, i));
    CHECK(seeds.size() == 75);
  }

  TEST_CASE("straw calibration: ascent finds the active factors, crosses the target and hits it") {
    tilth::study::straw_calibration_settings s;  // target 115.6 N, above the centre's 100 N: ascent
    // A strict level: the active effects have p ~ 1e-10, while the A1*A3 interaction's partial
    // aliases and the scatter reach p ~ 0.01 in a 20-run screening (a 5 % level would admit them).
    s.significance = 1e-4;
    counting_evaluator counter;
    const tilth::study::calibration_evaluator evaluate = [&](const std::vector<tilth::study::calibration_run>& b) {
      return counter(b);
    };
    const auto r = tilth::study::calibrate_straw(s, evaluate);

    // Screening: 20 runs; exactly A1, A3, B3 significant, A1 first (largest |t|).
    CHECK(r.screening.runs.size() == 20);
    REQUIRE(r.screening.significant.size() == 3);
    CHECK(r.screening.significant[0] == 0);
    CHECK(std::set<int>(r.screening.significant.begin(), r.screening.significant.end()) == std::set<int>{0, 8, 9});
    // The linear coefficients are the response's (the quadratic A1^2 = 1 lands in the intercept;
    // A1*A3 aliases partly into other columns, hence the 0.5 N tolerance).
    CHECK(r.screening.anova.terms[0].coefficient.value() == tilth_test::approx(12.0).epsilon(0.05));
    CHECK(r.screening.anova.terms[8].coefficient.value() == tilth_test::approx(8.0).epsilon(0.07));

    // Path: ascent from the centre, the leading factor 0.5 coded per step, the others in proportion.
    CHECK_FALSE(r.path.descent);
    CHECK(r.path.crossed);
    CHECK(r.path.points.front().step == 0);
    const auto& step1 = r.path.points.at(1);
    CHECK(step1.coded[0] == tilth_test::approx(0.5));
    CHECK(step1.coded[1] / step1.coded[0] == tilth_test::approx(r.path.coefficients[1] / r.path.coefficients[0]));
    const double best = r.path.points[static_cast<std::size_t>(r.path.best)].response;
    for (const auto& p : r.path.points) CHECK(std::abs(best - s.target) <= std::abs(p.response - s.target));

    // Surface: 3 factors, 17 runs, quadratic fit close (the response is quadratic; only the
    // scatter remains), with lack of fit and pure error from the 5 centre replicates.
    CHECK(r.surface.factors == r.path.factors);
    CHECK(r.surface.runs.size() == 17);
    CHECK(r.surface.anova.r2 > 0.99);
    REQUIRE(r.surface.anova.pure_error.has_value());
    CHECK(r.surface.anova.pure_error->df == 4);
    CHECK(r.surface.anova.lack_of_fit.has_value());

    // Optimum: predicted on target, and the verification run within 1 % (the scatter is 0.2 N).
    CHECK(r.optimum.inside_range);
    CHECK(r.optimum.predicted == tilth_test::approx(s.target).epsilon(1e-6));
    CHECK(std::abs(r.optimum.relative_error) < 0.01);
    CHECK(counter.stages == std::set<std::string>{"screening", "path", "surface", "verification"});
    CHECK(counter.runs == 20 + static_cast<int>(r.path.points.size()) + 17 + 1);
  }

  TEST_CASE("straw calibration: descent below the centre, and padding when one factor matters") {
    tilth::study::straw_calibration_settings s;
    s.target = 85.0;  // below the centre: descent
    s.significance = 1e-4;
    const tilth::study::calibration_evaluator evaluate = [](const std::vector<tilth::study::calibration_run>& batch) {
      std::vector<double> y;
      for (const auto& r : batch)
        y.push_back(100.0 + 20.0 * coded(r.bonds, 0) + 0.3 * (static_cast<double>(r.seed % 7) / 6.0 - 0.5));
      return y;
    };
    const auto r = tilth::study::calibrate_straw(s, evaluate);
    REQUIRE(r.screening.significant == std::vector<int>{0});
    CHECK(r.path.descent);
    CHECK(r.path.crossed);
    CHECK(r.path.points.at(1).run.bonds.A1 < r.path.points.at(0).run.bonds.A1);
    // A Box-Behnken design needs three factors: two padded ones join A1.
    REQUIRE(r.surface.factors.size() == 3);
    CHECK(r.surface.factors[0] == 0);
    CHECK_FALSE(r.surface.padded[0]);
    CHECK(r.surface.padded[1]);
    CHECK(r.surface.padded[2]);
    CHECK(std::abs(r.optimum.relative_error) < 0.01);
  }

  TEST_CASE("straw calibration: five active factors, a Box-Behnken design on the three of largest |t|") {
    // Load = 100 + 12 A1 + 9 A3 + 7 B3 + 5 A2 + 4 B2 (screening-coded), a small seed scatter.
    const tilth::study::calibration_evaluator evaluate = [](const std::vector<tilth::study::calibration_run>& batch) {
      std::vector<double> y;
      for (const auto& r : batch)
        y.push_back(100.0 + 12.0 * coded(r.bonds, 0) + 9.0 * coded(r.bonds, 8) + 7.0 * coded(r.bonds, 9) +
                    5.0 * coded(r.bonds, 4) + 4.0 * coded(r.bonds, 5) +
                    0.2 * (static_cast<double>(r.seed % 11) / 10.0 - 0.5));
      return y;
    };
    tilth::study::straw_calibration_settings s;
    s.significance = 1e-4;
    const auto r = tilth::study::calibrate_straw(s, evaluate);
    REQUIRE(r.path.factors == std::vector<int>{0, 8, 9, 4, 5});
    CHECK(r.surface.factors == std::vector<int>{0, 8, 9});  // the study's three-factor design, 17 runs
    CHECK(r.surface.runs.size() == 17);
    // A2 and B2 stay where the best path step put them, in every surface run and the optimum.
    const auto& best = r.path.points[static_cast<std::size_t>(r.path.best)].run.bonds;
    CHECK(best.A2 != tilth::study::screening_centre().A2);
    for (const auto& run : r.surface.runs) {
      CHECK(run.bonds.A2 == best.A2);
      CHECK(run.bonds.B2 == best.B2);
    }
    CHECK(r.optimum.bonds.A2 == best.A2);
    CHECK(std::abs(r.optimum.relative_error) < 0.01);
    s.surface_factors = 0;  // every path factor
    const auto all = tilth::study::calibrate_straw(s, evaluate);
    CHECK(all.surface.factors == r.path.factors);
    CHECK(all.surface.runs.size() == 45);  // Box-Behnken k = 5: 40 edge runs + 5 centre runs
    s.surface_factors = 2;
    CHECK_THROWS_WITH_AS(tilth::study::calibrate_straw(s, evaluate), doctest::Contains("surface factors"),
                         tilth::parameter_error);
  }

  TEST_CASE("straw calibration: the path's centre runs beside its first step, which a contrary centre drops") {
    // The batches the path asks for: the centre never alone.
    std::vector<std::size_t> path_batches;
    auto recorder = [&](double curvature) {
      return tilth::study::calibration_evaluator([&, curvature](const std::vector<tilth::study::calibration_run>& b) {
        if (!b.empty() && b.front().stage == "path") path_batches.push_back(b.size());
        std::vector<double> y;
        for (const auto& r : b) {
          const double a1 = coded(r.bonds, 0);
          y.push_back(100.0 + 12.0 * a1 + curvature * a1 * a1 + 0.1 * static_cast<double>(r.seed % 3));
        }
        return y;
      });
    };
    tilth::study::straw_calibration_settings s;
    s.significance = 1e-4;
    s.target = 125.0;
    auto r = tilth::study::calibrate_straw(s, recorder(0.0));
    CHECK_FALSE(r.path.descent);
    CHECK(path_batches.front() == 2);
    CHECK(r.path.points.at(1).step == 1);
    CHECK(r.path.points.at(1).coded[0] > 0.0);
    // A1^2 = 1 at every screening run lifts the screening's mean to ~130 N (predicting descent)
    // while the centre reads 100 N: the speculative descent step is dropped and the path ascends.
    path_batches.clear();
    s.target = 115.0;
    r = tilth::study::calibrate_straw(s, recorder(30.0));
    CHECK(r.screening.anova.intercept > s.target);
    CHECK(path_batches.front() == 2);
    CHECK_FALSE(r.path.descent);
    REQUIRE(r.path.points.size() >= 2);
    CHECK(r.path.points.at(1).step == 1);
    CHECK(r.path.points.at(1).coded[0] > 0.0);
    CHECK(r.path.crossed);
  }

  TEST_CASE("straw calibration: bad settings and an unphysical path are errors naming the parameter") {
    tilth::study::straw_calibration_settings s;
    s.centre_points = 1;
    const tilth::study::calibration_evaluator flat = [](const std::vector<tilth::study::calibration_run>& b) {
      return std::vector<double>(b.size(), 50.0);
    };
    CHECK_THROWS_WITH_AS(tilth::study::calibrate_straw(s, flat), doctest::Contains("centre points"),
                         tilth::parameter_error);
    s = {};
    // A load that never responds cannot be calibrated.
    CHECK_THROWS_WITH_AS(tilth::study::calibrate_straw(s, flat), doctest::Contains("screening coefficients"),
                         tilth::parameter_error);
    // A target far below anything reachable: the descent drives A1 below zero and says so.
    s.target = 1.0;
    const tilth::study::calibration_evaluator linear = [](const std::vector<tilth::study::calibration_run>& batch) {
      std::vector<double> y;
      for (const auto& r : batch)
        y.push_back(100.0 + 20.0 * coded(r.bonds, 0) + 1e-3 * static_cast<double>(r.seed % 5));
      return y;
    };
    CHECK_THROWS_WITH_AS(tilth::study::calibrate_straw(s, linear), doctest::Contains("A1"), tilth::parameter_error);
  }

}  // TEST_SUITE
