#pragma once
// The study's calibration of the straw bond parameters against the critical load of the axial
// compression test (Xu et al. 2024, Agriculture 14:2075, §2.3-2.4; docs/straw-model.md), as four stages that call a user-supplied batch
// evaluator (so the caller decides how runs are executed, cached and shown):
//
//  1. Plackett-Burman screening of the 12 bond factors at the Table 2 levels (20 runs, 7 dummy
//     columns for the residual), linear ANOVA, factors significant at p < `significance`.
//  2. Steepest ascent (or descent) from the design centre on the significant factors, toward
//     the target load: the factor with the largest |coefficient| moves `path_step` coded
//     (screening) units per step, the others in proportion to their coefficients (Montgomery
//     §11.2); the path runs past the screened range when the target lies beyond it, until the
//     simulated load crosses the target.
//  3. Box-Behnken around the path step nearest the target, its neighbours on the path as low and
//     high levels, `centre_points` centre runs; full quadratic fit and ANOVA with lack of fit. The
//     design takes the `surface_factors` path factors of largest |t| (default 3, as the study's
//     17 runs; 0 = every path factor: 45 runs for five); the other path factors stay at the best
//     path point. Fewer than 3 are padded with the next largest |t| (levels: centre +-
//     path_step of their screening half range), since the design needs three.
//  4. The surface's point nearest the design centre that predicts the target (Derringer-Suich
//     target goal), simulated once more for the relative error.
//
// Non-significant factors stay at the centre of their Table 2 range throughout. Every run gets
// its own specimen (the pulp fill seed derives from the seed, the stage and the run number), so
// the centre replicates give a pure error, as five specimens do in the laboratory.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "tilth/core/errors.hpp"
#include "tilth/doe/anova.hpp"
#include "tilth/doe/factor_levels.hpp"
#include "tilth/doe/model_terms.hpp"
#include "tilth/doe/optimize.hpp"
#include "tilth/doe/plackett_burman.hpp"
#include "tilth/doe/response_surface_designs.hpp"
#include "tilth/straw/straw_segment.hpp"

namespace tilth::study {

struct straw_bond_factor {
  const char* name;  ///< A1 ... D3, as the study
  const char* meaning;
  double straw_bond_parameters::*member;
  double low, high;  ///< Table 2
  const char* unit;
};

/// The 12 factors in the study's order (A1 B1 C1 D1 A2 ... D3) with the Table 2 levels.
inline const std::array<straw_bond_factor, 12>& straw_bond_factors() {
  using P = straw_bond_parameters;
  static const std::array<straw_bond_factor, 12> f{{
      {"A1", "skin-skin normal stiffness per area", &P::A1, 4.00e9, 8.00e9, "N/m^3"},
      {"B1", "skin-skin shear stiffness per area", &P::B1, 3.00e8, 9.00e8, "N/m^3"},
      {"C1", "skin-skin critical normal stress", &P::C1, 1.00e8, 5.40e8, "Pa"},
      {"D1", "skin-skin critical shear stress", &P::D1, 1.00e7, 5.00e7, "Pa"},
      {"A2", "skin-pulp normal stiffness per area", &P::A2, 2.00e8, 1.00e9, "N/m^3"},
      {"B2", "skin-pulp shear stiffness per area", &P::B2, 2.00e8, 6.00e8, "N/m^3"},
      {"C2", "skin-pulp critical normal stress", &P::C2, 1.50e7, 5.50e7, "Pa"},
      {"D2", "skin-pulp critical shear stress", &P::D2, 2.50e5, 6.50e5, "Pa"},
      {"A3", "pulp-pulp normal stiffness per area", &P::A3, 2.00e7, 6.50e8, "N/m^3"},
      {"B3", "pulp-pulp shear stiffness per area", &P::B3, 6.00e6, 6.00e7, "N/m^3"},
      {"C3", "pulp-pulp critical normal stress", &P::C3, 4.50e5, 6.50e5, "Pa"},
      {"D3", "pulp-pulp critical shear stress", &P::D3, 2.50e5, 4.50e5, "Pa"},
  }};
  return f;
}

inline doe::factor_levels screening_levels(int factor) {
  const auto& f = straw_bond_factors().at(static_cast<std::size_t>(factor));
  return {f.name, f.low, f.high, doe::level_scale::linear};
}

/// Every factor at the centre of its Table 2 range.
inline straw_bond_parameters screening_centre() {
  straw_bond_parameters p;
  for (const auto& f : straw_bond_factors()) p.*f.member = 0.5 * (f.low + f.high);
  return p;
}

struct calibration_run {
  std::string stage;  ///< "screening", "path", "surface", "verification"
  int index = 0;      ///< run number within the stage (path: the step, may be negative)
  straw_bond_parameters bonds;
  std::uint64_t seed = 1;  ///< specimen (pulp fill) seed
};

/// Evaluates a batch of runs (in any order, in parallel if it likes) and returns one critical
/// load per run, in the order given.
using calibration_evaluator = std::function<std::vector<double>(const std::vector<calibration_run>&)>;

struct straw_calibration_settings {
  double target = 115.6;  ///< N, the experimental critical load (§3)
  double significance = 0.05;
  double path_step = 0.5;  ///< coded units of the leading factor per path step (the study: 0.5)
  int max_path_steps = 12;
  int path_batch = 2;  ///< path steps evaluated at once (fixed, so the runs do not depend on the caller's parallelism)
  int centre_points = 5;
  int surface_factors = 3;  ///< path factors in the Box-Behnken design, by |t|; 0 = all (at most 7)
  std::uint64_t seed = 1;

  void validate() const {
    check::positive("target load", target);
    check::in_open("significance", significance, 0.0, 1.0);
    check::positive("path step", path_step);
    if (max_path_steps < 2 || max_path_steps > 100) throw parameter_error("max path steps", max_path_steps, "[2, 100]");
    if (path_batch < 1) throw parameter_error("path batch", path_batch, "[1, inf)");
    if (centre_points < 2)
      throw parameter_error("centre points", centre_points, "[2, inf) (pure error needs replicates)");
    if (surface_factors != 0 && (surface_factors < 3 || surface_factors > 7))
      throw parameter_error("surface factors", surface_factors, "0 (every path factor) or [3, 7]");
  }
};

/// The specimen seed of a run: a SplitMix64 mix of the seed, the stage and the run number.
inline std::uint64_t specimen_seed(std::uint64_t seed, const std::string& stage, int index) {
  std::uint64_t x = seed;
  for (char c : stage) x = x * 1099511628211ull + static_cast<unsigned char>(c);
  x += 0x9e3779b97f4a7c15ull * static_cast<std::uint64_t>(static_cast<std::int64_t>(index) + 1000);
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  x ^= x >> 31;
  return x % 2147483647ull + 1;  // a positive 31-bit seed, printable and passable on command lines
}

struct screening_result {
  doe::design_matrix design;  ///< 20 x 19 coded; columns 0-11 the factors, 12-18 dummies
  std::vector<calibration_run> runs;
  Eigen::VectorXd response;
  doe::anova_table anova;        ///< linear model of the 12 factors
  std::vector<int> significant;  ///< factor indices, by |t| descending
  std::vector<int> ranking;      ///< all 12 by |t| descending
};

struct path_point {
  int step = 0;
  std::vector<double> coded;  ///< one per path factor (screening coding)
  calibration_run run;
  double response = 0.0;
};

struct path_result {
  std::vector<int> factors;          ///< the significant factors
  std::vector<double> coefficients;  ///< their screening coefficients (coded)
  bool descent = false;              ///< the centre lies above the target
  std::vector<path_point> points;    ///< by step, from 0 (the centre)
  int best = 0;                      ///< index into points: nearest the target
  bool crossed = false;              ///< the simulated load passed the target
};

struct surface_result {
  std::vector<int> factors;  ///< bond factor indices, path factors first
  std::vector<bool> padded;  ///< not significant: added so the design has three factors
  std::vector<doe::factor_levels> levels;
  doe::design_matrix design;  ///< coded Box-Behnken
  std::vector<calibration_run> runs;
  Eigen::VectorXd response;
  std::vector<doe::model_term> terms;  ///< full quadratic
  doe::anova_table anova;
};

struct optimum_result {
  Eigen::VectorXd coded;  ///< in the surface's coding
  straw_bond_parameters bonds;
  double predicted = 0.0, simulated = 0.0;
  double relative_error = 0.0;  ///< (target - simulated) / target, the study's delta
  bool inside_range = true;     ///< the target lies within the surface's observed loads
};

struct straw_calibration_result {
  screening_result screening;
  path_result path;
  surface_result surface;
  optimum_result optimum;
};

namespace detail {

inline straw_bond_parameters at_coded(const std::vector<int>& factors, const std::vector<double>& coded,
                                      const std::vector<doe::factor_levels>& levels,
                                      straw_bond_parameters p = screening_centre()) {
  for (std::size_t j = 0; j < factors.size(); ++j) {
    const auto& f = straw_bond_factors()[static_cast<std::size_t>(factors[j])];
    const double value = levels[j].to_actual(coded[j]);
    if (!(value > 0.0))
      throw parameter_error("factor " + std::string(f.name) + " on the calibration path", value,
                            "(0, inf): the path left the physical range before the load reached the target");
    p.*f.member = value;
  }
  return p;
}

inline std::vector<std::string> all_names() {
  std::vector<std::string> n;
  for (const auto& f : straw_bond_factors()) n.emplace_back(f.name);
  return n;
}

}  // namespace detail

inline screening_result run_screening(const straw_calibration_settings& s, const calibration_evaluator& evaluate) {
  screening_result out;
  out.design = doe::plackett_burman_for(12, 20);
  std::vector<int> factors(12);
  std::vector<doe::factor_levels> levels;
  for (int f = 0; f < 12; ++f) {
    factors[static_cast<std::size_t>(f)] = f;
    levels.push_back(screening_levels(f));
  }
  for (Eigen::Index r = 0; r < out.design.rows(); ++r) {
    std::vector<double> coded(12);
    for (int f = 0; f < 12; ++f) coded[static_cast<std::size_t>(f)] = out.design(r, f);
    const int index = static_cast<int>(r) + 1;
    out.runs.push_back(
        {"screening", index, detail::at_coded(factors, coded, levels), specimen_seed(s.seed, "screening", index)});
  }
  const std::vector<double> y = evaluate(out.runs);
  out.response = Eigen::Map<const Eigen::VectorXd>(y.data(), static_cast<Eigen::Index>(y.size()));
  out.anova = doe::analyze(out.design.leftCols(12), out.response, doe::model_terms(12, doe::model_kind::linear),
                           detail::all_names());
  out.ranking = factors;
  auto abs_t = [&](int f) { return std::abs(out.anova.terms[static_cast<std::size_t>(f)].t_value.value_or(0.0)); };
  std::stable_sort(out.ranking.begin(), out.ranking.end(), [&](int a, int b) { return abs_t(a) > abs_t(b); });
  for (int f : out.ranking)
    if (out.anova.terms[static_cast<std::size_t>(f)].p_value.value_or(1.0) < s.significance)
      out.significant.push_back(f);
  return out;
}

/// Steepest ascent/descent from the centre; the centre's load is simulated as step 0.
inline path_result run_path(const straw_calibration_settings& s, const screening_result& screening,
                            const calibration_evaluator& evaluate) {
  path_result out;
  out.factors = screening.significant;
  if (out.factors.empty()) out.factors.push_back(screening.ranking.front());  // nothing significant: the strongest
  std::vector<doe::factor_levels> levels;
  double leading = 0.0;
  for (int f : out.factors) {
    levels.push_back(screening_levels(f));
    out.coefficients.push_back(screening.anova.terms[static_cast<std::size_t>(f)].coefficient.value_or(0.0));
    leading = std::max(leading, std::abs(out.coefficients.back()));
  }
  if (!(leading > 1e-9 * std::max(1.0, std::abs(screening.anova.intercept))))
    throw parameter_error("largest of the screening coefficients", leading,
                          "non-zero: the load did not respond to any factor");
  auto point_at = [&](int step) {
    path_point p;
    p.step = step;
    const double sign = out.descent ? -1.0 : 1.0;
    for (double b : out.coefficients) p.coded.push_back(sign * step * s.path_step * b / leading);
    p.run = {"path", step, detail::at_coded(out.factors, p.coded, levels), specimen_seed(s.seed, "path", step)};
    return p;
  };
  auto evaluate_points = [&](std::vector<path_point> batch) {
    std::vector<calibration_run> runs;
    for (const auto& p : batch) runs.push_back(p.run);
    const auto y = evaluate(runs);
    for (std::size_t k = 0; k < batch.size(); ++k) batch[k].response = y[k];
    return batch;
  };
  // The centre decides the direction. It runs beside the first step in the direction the
  // screening's mean predicts (the centre's load in a linear model), so that no core waits for
  // it alone; the step is dropped (one wasted run) when the centre says otherwise.
  out.descent = screening.anova.intercept > s.target;
  std::vector<path_point> first{point_at(0)};
  try {
    first.push_back(point_at(1));
  } catch (const parameter_error&) {
  }
  first = evaluate_points(std::move(first));
  const bool predicted_descent = out.descent;
  out.descent = first[0].response > s.target;
  auto beyond = [&](double y) { return out.descent ? y <= s.target : y >= s.target; };
  out.points.push_back(first[0]);
  int step = 1;
  if (first.size() == 2 && out.descent == predicted_descent) {
    out.crossed = beyond(first[1].response);
    out.points.push_back(std::move(first[1]));
    step = 2;
  }
  bool unphysical = false;  // the next step would make a factor non-positive
  while (!out.crossed && !unphysical && step <= s.max_path_steps) {
    std::vector<path_point> batch;
    for (int k = 0; k < s.path_batch && step <= s.max_path_steps; ++k, ++step) {
      try {
        batch.push_back(point_at(step));
      } catch (const parameter_error&) {
        if (out.points.size() == 1 && batch.empty()) throw;  // not even one step is physical
        unphysical = true;
        break;
      }
    }
    for (auto& p : evaluate_points(std::move(batch))) {  // steps past the crossing are kept: they were run
      out.crossed = out.crossed || beyond(p.response);
      out.points.push_back(std::move(p));
    }
  }
  for (std::size_t k = 0; k < out.points.size(); ++k)
    if (std::abs(out.points[k].response - s.target) <
        std::abs(out.points[static_cast<std::size_t>(out.best)].response - s.target))
      out.best = static_cast<int>(k);
  return out;
}

/// The Box-Behnken design around the best path point, its path neighbours (steps best - 1 and
/// best + 1, which need not have been simulated) as low and high levels.
inline surface_result run_surface(const straw_calibration_settings& s, const screening_result& screening,
                                  const path_result& path, const calibration_evaluator& evaluate) {
  surface_result out;
  const int best_step = path.points[static_cast<std::size_t>(path.best)].step;
  std::vector<doe::factor_levels> screening_coding;
  for (int f : path.factors) screening_coding.push_back(screening_levels(f));
  double leading = 0.0;
  for (double b : path.coefficients) leading = std::max(leading, std::abs(b));
  auto coded_at = [&](int step) {
    std::vector<double> c;
    for (double b : path.coefficients) c.push_back((path.descent ? -1.0 : 1.0) * step * s.path_step * b / leading);
    return c;
  };
  const std::vector<double> below = coded_at(best_step - 1), above = coded_at(best_step + 1),
                            centre = coded_at(best_step);
  const straw_bond_parameters centre_bonds = detail::at_coded(path.factors, centre, screening_coding);
  const std::size_t in_surface = s.surface_factors == 0
                                     ? path.factors.size()
                                     : std::min(path.factors.size(), static_cast<std::size_t>(s.surface_factors));
  for (std::size_t j = 0; j < in_surface; ++j) {  // path factors come by |t|, largest first
    double lo = screening_coding[j].to_actual(below[j]), hi = screening_coding[j].to_actual(above[j]);
    if (lo > hi) std::swap(lo, hi);
    if (!(lo > 0.0))
      throw parameter_error("low level of " + screening_coding[j].name + " in the Box-Behnken design", lo,
                            "(0, inf): the best path point lies too close to zero; use a smaller path step");
    if (!(hi > lo)) {  // a factor with a zero coefficient: give it the padding width
      const double half = s.path_step * screening_coding[j].half_range();
      lo = screening_coding[j].to_actual(centre[j]) - half;
      hi = lo + 2.0 * half;
    }
    out.factors.push_back(path.factors[j]);
    out.padded.push_back(false);
    out.levels.push_back({screening_coding[j].name, lo, hi, doe::level_scale::linear});
  }
  for (int f : screening.ranking) {
    if (out.factors.size() >= 3) break;
    if (std::find(out.factors.begin(), out.factors.end(), f) != out.factors.end()) continue;
    const auto l = screening_levels(f);
    const double half = s.path_step * l.half_range();
    out.factors.push_back(f);
    out.padded.push_back(true);
    out.levels.push_back({l.name, l.centre() - half, l.centre() + half, doe::level_scale::linear});
  }
  const int k = static_cast<int>(out.factors.size());
  if (k > 7) throw parameter_error("significant factors", k, "[1, 7] for a Box-Behnken design");
  out.design = doe::box_behnken(k, s.centre_points);
  for (Eigen::Index r = 0; r < out.design.rows(); ++r) {
    std::vector<double> coded(static_cast<std::size_t>(k));
    for (int j = 0; j < k; ++j) coded[static_cast<std::size_t>(j)] = out.design(r, j);
    const int index = static_cast<int>(r) + 1;
    out.runs.push_back({"surface", index, detail::at_coded(out.factors, coded, out.levels, centre_bonds),
                        specimen_seed(s.seed, "surface", index)});
  }
  const auto y = evaluate(out.runs);
  out.response = Eigen::Map<const Eigen::VectorXd>(y.data(), static_cast<Eigen::Index>(y.size()));
  out.terms = doe::model_terms(k, doe::model_kind::quadratic);
  std::vector<std::string> names;
  for (const auto& l : out.levels) names.push_back(l.name);
  out.anova = doe::analyze(out.design, out.response, out.terms, names);
  return out;
}

/// The surface's solutions of "load = target" (or its closest approach), the one nearest the
/// design centre, simulated once more.
inline optimum_result run_optimum(const straw_calibration_settings& s, const surface_result& surface,
                                  const calibration_evaluator& evaluate) {
  optimum_result out;
  const int k = static_cast<int>(surface.factors.size());
  const doe::fitted_response fit{"critical load", surface.terms, surface.anova.coefficients};
  const double lo = surface.response.minCoeff(), hi = surface.response.maxCoeff();
  doe::response_goal goal;
  out.inside_range = s.target > lo && s.target < hi;
  if (out.inside_range) {
    goal.kind = doe::goal_kind::target;
    goal.lower = lo;
    goal.upper = hi;
    goal.target = s.target;
  } else {  // the target lies outside what the design saw: get as near as the region allows
    goal.kind = s.target >= hi ? doe::goal_kind::maximize : doe::goal_kind::minimize;
    goal.lower = lo;
    goal.upper = hi;
  }
  doe::optimize_options options;
  options.seed = s.seed;
  options.max_solutions = 64;
  const auto solutions = doe::optimize({fit}, {goal}, k, options);
  if (solutions.empty())
    throw parameter_error("optimisation", "no solution", "at least one point in the design region");
  // Among the equally good solutions, the one nearest the centre (the path's best point).
  const double best_d = solutions.front().desirability;
  std::size_t chosen = 0;
  for (std::size_t i = 0; i < solutions.size(); ++i)
    if (solutions[i].desirability >= best_d - 1e-6 && solutions[i].coded.norm() < solutions[chosen].coded.norm())
      chosen = i;
  out.coded = solutions[chosen].coded;
  out.predicted = fit.at(out.coded);
  straw_bond_parameters base = surface.runs.front().bonds;  // the factors not in the surface as there
  std::vector<double> coded(out.coded.data(), out.coded.data() + out.coded.size());
  out.bonds = detail::at_coded(surface.factors, coded, surface.levels, base);
  const auto y = evaluate({{"verification", 1, out.bonds, specimen_seed(s.seed, "verification", 1)}});
  out.simulated = y.front();
  out.relative_error = (s.target - out.simulated) / s.target;
  return out;
}

inline straw_calibration_result calibrate_straw(const straw_calibration_settings& s,
                                                const calibration_evaluator& evaluate) {
  s.validate();
  straw_calibration_result r;
  r.screening = run_screening(s, evaluate);
  r.path = run_path(s, r.screening, evaluate);
  r.surface = run_surface(s, r.screening, r.path, evaluate);
  r.optimum = run_optimum(s, r.surface, evaluate);
  return r;
}

}  // namespace tilth::study
