#pragma once
// Optimisation of fitted response surfaces inside the coded design box [-1, 1]^k.
// Goals per response follow Derringer & Suich (1980, J. Quality Technology 12:214):
// - maximize: d = ((y - L)/(U - L))^w, 0 below L, 1 above U;
// - minimize: d = ((U - y)/(U - L))^w, 1 below L, 0 above U;
// - target T: ((y - L)/(T - L))^w below T and ((U - y)/(U - T))^w above, 0 outside [L, U].
// Several responses combine as the importance-weighted geometric mean D. A single response to
// maximise or minimise is optimised directly (its desirability saturates at U and would stop
// short of the true optimum). Where D = 0 the search follows the distance back into the
// acceptable ranges, so a start outside them still finds its way.
// Search: bounded Nelder-Mead (vertices clamped to the box) from the centre and
// seeded random starts, each restarted once from its end point and polished by projected
// gradient ascent (a simplex can stall on a face of the box); the ends are clustered and the
// distinct solutions listed best first.
#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "tilth/core/errors.hpp"
#include "tilth/core/random_stream.hpp"
#include "tilth/doe/model_terms.hpp"

namespace tilth::doe {

struct fitted_response {
  std::string name;
  std::vector<model_term> terms;
  Eigen::VectorXd coefficients;  ///< intercept, then the terms (coded units)
  [[nodiscard]] double at(const Eigen::VectorXd& coded) const { return predict(terms, coefficients, coded); }
};

enum class goal_kind { maximize, minimize, target };

struct response_goal {
  goal_kind kind = goal_kind::maximize;
  double lower = 0.0, upper = 1.0;  ///< L and U
  double target = 0.0;              ///< T, for goal_kind::target
  double weight = 1.0;              ///< shape exponent w
  double importance = 1.0;          ///< exponent r in D = (prod d_i^r_i)^(1 / sum r_i)

  void validate(const std::string& name) const {
    if (!(lower < upper))
      throw parameter_error(
          "desirability range of " + name,
          "[" + tilth::detail::format_number(lower) + ", " + tilth::detail::format_number(upper) + "]",
          "lower < upper");
    if (kind == goal_kind::target && !(target >= lower && target <= upper))
      throw parameter_error(
          "target of " + name, target,
          "[" + tilth::detail::format_number(lower) + ", " + tilth::detail::format_number(upper) + "]");
    if (!(weight > 0.0)) throw parameter_error("desirability weight of " + name, weight, "(0, inf)");
    if (!(importance > 0.0)) throw parameter_error("importance of " + name, importance, "(0, inf)");
  }
};

inline double desirability(const response_goal& g, double y) {
  const double L = g.lower, U = g.upper;
  switch (g.kind) {
    case goal_kind::maximize:
      return y <= L ? 0.0 : y >= U ? 1.0 : std::pow((y - L) / (U - L), g.weight);
    case goal_kind::minimize:
      return y >= U ? 0.0 : y <= L ? 1.0 : std::pow((U - y) / (U - L), g.weight);
    case goal_kind::target:
      if (y < L || y > U) return 0.0;
      if (y <= g.target) return g.target > L ? std::pow((y - L) / (g.target - L), g.weight) : 1.0;
      return U > g.target ? std::pow((U - y) / (U - g.target), g.weight) : 1.0;
  }
  return 0.0;
}

struct optimum {
  Eigen::VectorXd coded;
  std::vector<double> responses;  ///< predicted, one per response
  double desirability = 0.0;
};

struct optimize_options {
  int random_starts = 64;
  std::uint64_t seed = 1;
  double distinct_distance = 0.1;  ///< coded distance below which two ends are one solution
  int max_solutions = 10;
};

namespace detail {

/// Nelder-Mead maximisation in the box [-1, 1]^k; returns the best vertex.
template <class Objective>
Eigen::VectorXd nelder_mead_in_box(const Objective& f, Eigen::VectorXd start, double step) {
  const auto k = start.size();
  auto clamp = [](Eigen::VectorXd x) { return x.cwiseMax(-1.0).cwiseMin(1.0).eval(); };
  std::vector<Eigen::VectorXd> v{clamp(start)};
  for (Eigen::Index i = 0; i < k; ++i) {
    Eigen::VectorXd x = v[0];
    x[i] += x[i] + step <= 1.0 ? step : -step;
    v.push_back(clamp(x));
  }
  std::vector<double> fv;
  for (const auto& x : v) fv.push_back(f(x));
  for (int iteration = 0; iteration < 400 * static_cast<int>(k) + 400; ++iteration) {
    std::vector<std::size_t> order(v.size());
    for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
    std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return fv[a] > fv[b]; });
    const std::size_t best = order.front(), worst = order.back(), second = order[order.size() - 2];
    double size = 0.0;
    for (const auto& x : v) size = std::max(size, (x - v[best]).cwiseAbs().maxCoeff());
    if (size < 1e-10 || std::abs(fv[best] - fv[worst]) <= 1e-14 * (1.0 + std::abs(fv[best]))) {
      if (size < 1e-7) break;
    }
    Eigen::VectorXd centroid = Eigen::VectorXd::Zero(k);
    for (std::size_t i = 0; i < v.size(); ++i)
      if (i != worst) centroid += v[i];
    centroid /= static_cast<double>(k);
    const Eigen::VectorXd reflected = clamp(centroid + (centroid - v[worst]));
    const double fr = f(reflected);
    if (fr > fv[best]) {
      const Eigen::VectorXd expanded = clamp(centroid + 2.0 * (centroid - v[worst]));
      const double fe = f(expanded);
      if (fe > fr) {
        v[worst] = expanded;
        fv[worst] = fe;
      } else {
        v[worst] = reflected;
        fv[worst] = fr;
      }
    } else if (fr > fv[second]) {
      v[worst] = reflected;
      fv[worst] = fr;
    } else {
      const Eigen::VectorXd contracted = fr > fv[worst] ? clamp(centroid + 0.5 * (reflected - centroid))
                                                        : clamp(centroid + 0.5 * (v[worst] - centroid));
      const double fc = f(contracted);
      if (fc > std::max(fr, fv[worst])) {
        v[worst] = contracted;
        fv[worst] = fc;
      } else {
        for (std::size_t i = 0; i < v.size(); ++i)
          if (i != best) {
            v[i] = clamp(v[best] + 0.5 * (v[i] - v[best]));
            fv[i] = f(v[i]);
          }
      }
    }
  }
  return v[static_cast<std::size_t>(std::max_element(fv.begin(), fv.end()) - fv.begin())];
}

/// Projected gradient ascent (central differences, backtracking): takes a Nelder-Mead end that
/// stalled on a face of the box to the optimum along that face. Only ever accepts improvements.
template <class Objective>
Eigen::VectorXd polish_in_box(const Objective& f, Eigen::VectorXd x) {
  const auto k = x.size();
  double value = f(x), step = 0.1;
  for (int iteration = 0; iteration < 2000 && step > 1e-13; ++iteration) {
    Eigen::VectorXd gradient(k);
    for (Eigen::Index i = 0; i < k; ++i) {
      Eigen::VectorXd up = x, down = x;
      up[i] = std::min(1.0, x[i] + 1e-7);
      down[i] = std::max(-1.0, x[i] - 1e-7);
      gradient[i] = (f(up) - f(down)) / (up[i] - down[i]);
    }
    if (!(gradient.norm() > 0.0)) break;
    const Eigen::VectorXd trial = (x + step * gradient / gradient.norm()).cwiseMax(-1.0).cwiseMin(1.0);
    const double trial_value = f(trial);
    if (trial_value > value) {
      x = trial;
      value = trial_value;
      step *= 1.5;
    } else
      step *= 0.5;
  }
  return x;
}

}  // namespace detail

/// The distinct optima of the combined goal in the coded box, best first.
inline std::vector<optimum> optimize(const std::vector<fitted_response>& responses,
                                     const std::vector<response_goal>& goals, int factors,
                                     const optimize_options& options = {}) {
  if (responses.empty() || responses.size() != goals.size())
    throw parameter_error("goals", static_cast<double>(goals.size()),
                          "one per response (" + std::to_string(responses.size()) + ")");
  if (factors < 1) throw parameter_error("factors", factors, "[1, inf)");
  for (std::size_t i = 0; i < goals.size(); ++i) goals[i].validate(responses[i].name);
  const bool direct = responses.size() == 1 && goals[0].kind != goal_kind::target;
  const double sign = direct && goals[0].kind == goal_kind::minimize ? -1.0 : 1.0;

  auto combined = [&](const Eigen::VectorXd& x) {
    double log_sum = 0.0, importance = 0.0;
    for (std::size_t i = 0; i < responses.size(); ++i) {
      const double d = desirability(goals[i], responses[i].at(x));
      if (d <= 0.0) return 0.0;
      log_sum += goals[i].importance * std::log(d);
      importance += goals[i].importance;
    }
    return std::exp(log_sum / importance);
  };
  auto objective = [&](const Eigen::VectorXd& x) {
    if (direct) return sign * responses[0].at(x);
    const double d = combined(x);
    if (d > 0.0) return d;
    double outside = 0.0;  // relative distance outside the acceptable ranges
    for (std::size_t i = 0; i < responses.size(); ++i) {
      const double y = responses[i].at(x), span = goals[i].upper - goals[i].lower;
      if (y < goals[i].lower) outside += (goals[i].lower - y) / span;
      if (y > goals[i].upper) outside += (y - goals[i].upper) / span;
    }
    return -outside;
  };

  std::vector<Eigen::VectorXd> starts{Eigen::VectorXd::Zero(factors)};
  random_stream random(options.seed);
  for (int s = 0; s < options.random_starts; ++s) {
    Eigen::VectorXd x(factors);
    for (int f = 0; f < factors; ++f) x[f] = random.uniform(-1.0, 1.0);
    starts.push_back(x);
  }
  struct end_point {
    Eigen::VectorXd x;
    double value;
  };
  std::vector<end_point> ends;
  for (const auto& s : starts) {
    Eigen::VectorXd x = detail::nelder_mead_in_box(objective, s, 0.25);
    x = detail::nelder_mead_in_box(objective, x, 0.05);
    x = detail::polish_in_box(objective, x);
    ends.push_back({x, objective(x)});
  }
  std::stable_sort(ends.begin(), ends.end(), [](const end_point& a, const end_point& b) { return a.value > b.value; });
  std::vector<optimum> out;
  for (const auto& e : ends) {
    if (static_cast<int>(out.size()) >= options.max_solutions) break;
    bool distinct = true;
    for (const auto& o : out)
      if ((o.coded - e.x).norm() < options.distinct_distance) {
        distinct = false;
        break;
      }
    if (!distinct) continue;
    optimum o;
    o.coded = e.x;
    for (const auto& r : responses) o.responses.push_back(r.at(e.x));
    o.desirability = combined(e.x);
    out.push_back(o);
  }
  return out;
}

}  // namespace tilth::doe
