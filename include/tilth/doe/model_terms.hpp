#pragma once
// Terms of a polynomial response-surface model in coded factors: a term is the product of
// the factors it lists (none: the intercept; {a}: main effect; {a, b}: interaction;
// {a, a}: square). Names follow Design-Expert: A, A*B, A^2.
#include <algorithm>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "tilth/core/errors.hpp"

namespace tilth::doe {

struct model_term {
  std::vector<int> factors;
};

enum class model_kind { linear, interaction, quadratic };

/// The terms (without the intercept) of a linear, two-factor-interaction or full quadratic model.
inline std::vector<model_term> model_terms(int factors, model_kind kind) {
  std::vector<model_term> terms;
  for (int a = 0; a < factors; ++a) terms.push_back({{a}});
  if (kind != model_kind::linear)
    for (int a = 0; a < factors; ++a)
      for (int b = a + 1; b < factors; ++b) terms.push_back({{a, b}});
  if (kind == model_kind::quadratic)
    for (int a = 0; a < factors; ++a) terms.push_back({{a, a}});
  return terms;
}

inline std::string term_name(const model_term& t, const std::vector<std::string>& factor_names) {
  if (t.factors.empty()) return "intercept";
  // Runs of one factor print as powers: {a, a} -> A^2, {a, a, b} -> A^2*B.
  std::string name;
  for (std::size_t k = 0; k < t.factors.size();) {
    std::size_t run = 1;
    while (k + run < t.factors.size() && t.factors[k + run] == t.factors[k]) ++run;
    if (!name.empty()) name += "*";
    name += factor_names.at(static_cast<std::size_t>(t.factors[k]));
    if (run > 1) name.append(1, '^').append(std::to_string(run));  // not "^" + s: GCC bug 105651
    k += run;
  }
  return name;
}

/// Model matrix: a column of ones, then one column per term.
inline Eigen::MatrixXd model_matrix(const Eigen::MatrixXd& design, const std::vector<model_term>& terms) {
  Eigen::MatrixXd x(design.rows(), static_cast<Eigen::Index>(terms.size()) + 1);
  x.col(0).setOnes();
  for (std::size_t t = 0; t < terms.size(); ++t) {
    Eigen::VectorXd column = Eigen::VectorXd::Ones(design.rows());
    for (int f : terms[t].factors) {
      if (f < 0 || f >= design.cols()) throw parameter_error("model term factor", f, "[0, factors)");
      column = column.cwiseProduct(design.col(f));
    }
    x.col(static_cast<Eigen::Index>(t) + 1) = column;
  }
  return x;
}

/// The model's prediction at one coded point: coefficients are the intercept, then the terms.
inline double predict(const std::vector<model_term>& terms, const Eigen::VectorXd& coefficients,
                      const Eigen::VectorXd& point) {
  double y = coefficients[0];
  for (std::size_t t = 0; t < terms.size(); ++t) {
    double v = coefficients[static_cast<Eigen::Index>(t) + 1];
    for (int f : terms[t].factors) v *= point[f];
    y += v;
  }
  return y;
}

/// Parses a term such as "A", "A*B", "A^2" or "A*B*C" against the factor names.
inline model_term parse_term(const std::string& text, const std::vector<std::string>& factor_names) {
  auto index_of = [&](const std::string& name) {
    for (std::size_t f = 0; f < factor_names.size(); ++f)
      if (factor_names[f] == name) return static_cast<int>(f);
    std::string known;
    for (const auto& n : factor_names) known += (known.empty() ? "" : ", ") + n;
    throw parameter_error("model term", "'" + text + "'", "products of the factors " + known + " (A, A*B, A^2)");
  };
  model_term term;
  std::size_t start = 0;
  while (start <= text.size()) {
    const auto star = text.find('*', start);
    std::string part = text.substr(start, star == std::string::npos ? std::string::npos : star - start);
    int power = 1;
    if (const auto caret = part.find('^'); caret != std::string::npos) {
      const std::string exponent = part.substr(caret + 1);
      if (exponent != "2" && exponent != "3")
        throw parameter_error("model term", "'" + text + "'", "powers ^2 or ^3 of a factor");
      power = exponent[0] - '0';
      part = part.substr(0, caret);
    }
    const int f = index_of(part);
    for (int k = 0; k < power; ++k) term.factors.push_back(f);
    if (star == std::string::npos) break;
    start = star + 1;
  }
  std::sort(term.factors.begin(), term.factors.end());
  return term;
}

}  // namespace tilth::doe
