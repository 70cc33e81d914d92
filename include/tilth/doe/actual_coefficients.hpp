#pragma once
// The fitted model in actual units: each coded factor x_f = (u_f - centre_f) / half_range_f,
// with u_f the actual value (linear scale) or its natural log (log scale), so every coded term
// expands into monomials of the u_f. The map from coded to actual coefficients is linear,
// b_actual = T b_coded, so the standard errors follow from T Cov T^T and the 95 % intervals
// from the same t limit as the coded ones.
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "tilth/doe/anova.hpp"
#include "tilth/doe/factor_levels.hpp"
#include "tilth/doe/model_terms.hpp"

namespace tilth::doe {

struct actual_coefficient {
  std::string term;  ///< "Intercept", "Temp", "Temp*Rate", "ln(K)^2" ...
  double coefficient = 0.0;
  std::optional<double> standard_error, ci_low, ci_high;
};

inline std::vector<actual_coefficient> actual_coefficients(const anova_table& fit, const std::vector<model_term>& terms,
                                                           const std::vector<factor_levels>& levels) {
  for (const auto& l : levels) l.validate();
  using monomial = std::vector<int>;  // sorted factor indices
  // Expansion of every coded column (intercept first) into monomials of the actual variables.
  std::vector<std::map<monomial, double>> expansion;
  expansion.push_back({{monomial{}, 1.0}});
  for (const auto& t : terms) {
    std::map<monomial, double> e{{monomial{}, 1.0}};
    for (int f : t.factors) {
      const auto& l = levels.at(static_cast<std::size_t>(f));
      const double slope = 1.0 / l.half_range(), offset = -l.centre() / l.half_range();
      std::map<monomial, double> next;
      for (const auto& [m, c] : e) {
        monomial with = m;
        with.insert(std::upper_bound(with.begin(), with.end(), f), f);
        next[with] += c * slope;
        next[m] += c * offset;
      }
      e = std::move(next);
    }
    expansion.push_back(std::move(e));
  }
  // Rows: the intercept, the model's own terms in model order, then any other monomial.
  std::vector<monomial> rows{monomial{}};
  for (const auto& t : terms) {
    monomial m = t.factors;
    std::sort(m.begin(), m.end());
    if (std::find(rows.begin(), rows.end(), m) == rows.end()) rows.push_back(m);
  }
  for (const auto& e : expansion)
    for (const auto& [m, c] : e)
      if (std::find(rows.begin(), rows.end(), m) == rows.end()) rows.push_back(m);
  Eigen::MatrixXd transform =
      Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(rows.size()), static_cast<Eigen::Index>(expansion.size()));
  for (std::size_t col = 0; col < expansion.size(); ++col)
    for (const auto& [m, c] : expansion[col]) {
      const auto row = std::find(rows.begin(), rows.end(), m) - rows.begin();
      transform(row, static_cast<Eigen::Index>(col)) = c;
    }
  const Eigen::VectorXd b = transform * fit.coefficients;
  Eigen::MatrixXd covariance;
  if (fit.covariance.size() > 0) covariance = transform * fit.covariance * transform.transpose();

  std::vector<std::string> names;
  for (const auto& l : levels) names.push_back(l.scale == level_scale::log ? "ln(" + l.name + ")" : l.name);
  std::vector<actual_coefficient> out;
  for (std::size_t r = 0; r < rows.size(); ++r) {
    actual_coefficient a;
    a.term = rows[r].empty() ? "Intercept" : term_name(model_term{rows[r]}, names);
    a.coefficient = b[static_cast<Eigen::Index>(r)];
    if (covariance.size() > 0 && fit.t_limit) {
      a.standard_error =
          std::sqrt(std::max(0.0, covariance(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(r))));
      a.ci_low = a.coefficient - *fit.t_limit * *a.standard_error;
      a.ci_high = a.coefficient + *fit.t_limit * *a.standard_error;
    }
    out.push_back(a);
  }
  return out;
}

}  // namespace tilth::doe
