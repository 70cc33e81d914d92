#pragma once
// Terms of a polynomial response-surface model in coded factors: a term is the product of
// the factors it lists (none: the intercept; {a}: main effect; {a, b}: interaction;
// {a, a}: square). Names follow Design-Expert: A, A*B, A^2.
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
  if (t.factors.size() == 2 && t.factors[0] == t.factors[1]) return factor_names.at(t.factors[0]) + "^2";
  std::string name;
  for (std::size_t k = 0; k < t.factors.size(); ++k) {
    if (k) name += "*";
    name += factor_names.at(t.factors[k]);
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

}  // namespace tilth::doe
