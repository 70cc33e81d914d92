#pragma once
// Least-squares fit of a polynomial model in coded factors and its ANOVA as Design-Expert
// reports it: partial (type III) sums of squares per term, model, residual, lack of fit and
// pure error (from replicated design points), corrected total; R^2, adjusted and predicted
// R^2 (PRESS), adequate precision, standard deviation, mean, C.V. %; coefficients with
// standard errors and 95 % intervals; the two-sided t limit of a Pareto chart of effects.
// F and t distributions from Boost.Math. The fit solves the normal equations of the column-
// equilibrated model matrix with Eigen's pivoted LDLT, which also gives (X^T X)^-1 and reveals
// the rank: an aliased or singular model is an error, never a number. (The model matrix is in
// coded factors, so its condition number is small - 1 for the two-level designs, under 10 for
// Box-Behnken's quadratics - and squaring it costs nothing in precision; Eigen's column-pivoting
// QR, used before, gave the same tables and compiled 5 s longer in every unit that fits.)
#include <Eigen/Dense>
#include <boost/math/distributions/fisher_f.hpp>
#include <boost/math/distributions/students_t.hpp>
#include <cmath>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "tilth/core/errors.hpp"
#include "tilth/doe/model_terms.hpp"

namespace tilth::doe {

struct anova_row {
  std::string source;
  double sum_of_squares = 0.0;
  int df = 0;
  double mean_square = 0.0;
  std::optional<double> f_value, p_value;
  std::optional<double> coefficient;  ///< coded units; terms only
  std::optional<double> standard_error, ci_low, ci_high, t_value;
};

struct anova_table {
  std::vector<anova_row> terms;
  anova_row model, residual, cor_total;
  std::optional<anova_row> lack_of_fit, pure_error;
  double intercept = 0.0;
  double r2 = 0.0, adj_r2 = 0.0;
  std::optional<double> pred_r2;  ///< none when a run has leverage 1 (PRESS undefined)
  double adeq_precision = 0.0, std_dev = 0.0, mean = 0.0, cv_percent = 0.0;
  std::optional<double> t_limit;  ///< t(0.975, residual df); none without residual df
  Eigen::VectorXd coefficients;   ///< intercept first, then the terms
  Eigen::MatrixXd covariance;     ///< of the coefficients, MS_residual (X^T X)^-1; empty without residual df
};

namespace detail {

inline anova_row make_row(std::string source, double sum_of_squares, int df) {
  anova_row row;
  row.source = std::move(source);
  row.sum_of_squares = sum_of_squares;
  row.df = df;
  return row;
}

/// A least-squares fit: coefficients and (X^T X)^-1 (when asked for).
struct least_squares_fit {
  Eigen::VectorXd coefficients;
  Eigen::MatrixXd xtx_inverse;
};

/// Fits y ~ x through the normal equations of x with unit-norm columns (which keeps their
/// condition number that of x's correlation structure, not of the columns' scales). Throws
/// naming the rank when a column is a combination of the others within 1e-10 of the largest
/// pivot (a condition number of x's scaled columns above about 1e5).
inline least_squares_fit fit_least_squares(const Eigen::MatrixXd& x, const Eigen::VectorXd& y, bool with_inverse) {
  const Eigen::Index p = x.cols();
  Eigen::VectorXd scale(p);
  for (Eigen::Index c = 0; c < p; ++c) {
    const double norm = x.col(c).norm();
    scale[c] = norm > 0.0 ? 1.0 / norm : 0.0;
  }
  const Eigen::MatrixXd scaled = x * scale.asDiagonal();
  const Eigen::LDLT<Eigen::MatrixXd> ldlt(scaled.transpose() * scaled);
  const Eigen::VectorXd pivots = ldlt.vectorD().cwiseAbs();
  const double largest = pivots.size() > 0 ? pivots.maxCoeff() : 0.0;
  const auto rank = static_cast<Eigen::Index>((pivots.array() > 1e-10 * largest).count());
  if (rank < p || ldlt.info() != Eigen::Success)
    throw parameter_error("model", "rank " + std::to_string(rank) + " of " + std::to_string(p) + " terms",
                          "a full-rank model (some terms are aliased in this design)");
  least_squares_fit out;
  out.coefficients = scale.cwiseProduct(ldlt.solve(scaled.transpose() * y));
  if (with_inverse)
    out.xtx_inverse = scale.asDiagonal() * ldlt.solve(Eigen::MatrixXd::Identity(p, p)) * scale.asDiagonal();
  return out;
}

inline double residual_sum_of_squares(const Eigen::MatrixXd& x, const Eigen::VectorXd& y) {
  return (y - x * fit_least_squares(x, y, false).coefficients).squaredNorm();
}

/// Sums of squares found as differences can come out a rounding error below zero.
inline double non_negative(double sum_of_squares) { return sum_of_squares > 0.0 ? sum_of_squares : 0.0; }

inline void set_f(anova_row& row, double residual_mean_square, int residual_df) {
  row.mean_square = row.df > 0 ? row.sum_of_squares / row.df : 0.0;
  if (residual_df <= 0 || row.df <= 0 || !(residual_mean_square > 0.0)) return;
  row.f_value = row.mean_square / residual_mean_square;
  const boost::math::fisher_f distribution(row.df, residual_df);
  row.p_value = boost::math::cdf(boost::math::complement(distribution, *row.f_value));
}

}  // namespace detail

/// Fits y = b0 + sum b_t term_t(x) over the coded design and returns its ANOVA.
inline anova_table analyze(const Eigen::MatrixXd& design, const Eigen::VectorXd& response,
                           const std::vector<model_term>& terms, const std::vector<std::string>& factor_names) {
  const Eigen::Index n = design.rows();
  const auto p = static_cast<Eigen::Index>(terms.size()) + 1;
  if (response.size() != n)
    throw parameter_error("response rows", static_cast<double>(response.size()), "the number of runs");
  if (static_cast<Eigen::Index>(factor_names.size()) != design.cols())
    throw parameter_error("factor names", static_cast<double>(factor_names.size()), "one per design column");
  if (n < p)
    throw parameter_error("runs", static_cast<double>(n),
                          "at least the number of model terms (" + std::to_string(p) + ")");
  if (!response.allFinite()) throw parameter_error("response", "a non-finite value", "finite numbers");

  const Eigen::MatrixXd x = model_matrix(design, terms);
  detail::least_squares_fit fit = detail::fit_least_squares(x, response, true);
  anova_table out;
  out.coefficients = std::move(fit.coefficients);
  out.intercept = out.coefficients[0];
  const Eigen::VectorXd fitted = x * out.coefficients;
  const Eigen::VectorXd residuals = response - fitted;
  const double ss_residual = residuals.squaredNorm();
  const int df_residual = static_cast<int>(n - p);
  out.mean = response.mean();
  const double ss_total = (response.array() - out.mean).square().sum();

  out.residual = detail::make_row("Residual", ss_residual, df_residual);
  out.residual.mean_square = df_residual > 0 ? ss_residual / df_residual : 0.0;
  const double ms_residual = out.residual.mean_square;
  out.cor_total = detail::make_row("Cor Total", ss_total, static_cast<int>(n - 1));
  out.cor_total.mean_square = ss_total / static_cast<double>(n - 1);
  out.model = detail::make_row("Model", detail::non_negative(ss_total - ss_residual), static_cast<int>(p - 1));
  detail::set_f(out.model, ms_residual, df_residual);

  // (X^T X)^{-1} for standard errors and leverages.
  const Eigen::MatrixXd& xtx_inverse = fit.xtx_inverse;
  if (df_residual > 0) {
    out.covariance = ms_residual * xtx_inverse;
    const boost::math::students_t t_distribution(df_residual);
    out.t_limit = boost::math::quantile(t_distribution, 0.975);
  }
  for (std::size_t t = 0; t < terms.size(); ++t) {
    const auto column = static_cast<Eigen::Index>(t) + 1;
    Eigen::MatrixXd reduced(n, p - 1);
    reduced << x.leftCols(column), x.rightCols(p - column - 1);
    anova_row row =
        detail::make_row(term_name(terms[t], factor_names),
                         detail::non_negative(detail::residual_sum_of_squares(reduced, response) - ss_residual), 1);
    detail::set_f(row, ms_residual, df_residual);
    row.coefficient = out.coefficients[column];
    if (df_residual > 0) {
      row.standard_error = std::sqrt(ms_residual * xtx_inverse(column, column));
      row.t_value = *row.coefficient / *row.standard_error;
      row.ci_low = *row.coefficient - *out.t_limit * *row.standard_error;
      row.ci_high = *row.coefficient + *out.t_limit * *row.standard_error;
    }
    out.terms.push_back(row);
  }

  // Pure error from runs at identical design points; lack of fit is the rest of the residual.
  std::map<std::vector<double>, std::vector<Eigen::Index>> points;
  for (Eigen::Index r = 0; r < n; ++r) {
    std::vector<double> key(static_cast<std::size_t>(design.cols()));
    for (Eigen::Index c = 0; c < design.cols(); ++c) key[static_cast<std::size_t>(c)] = design(r, c);
    points[key].push_back(r);
  }
  double ss_pure = 0.0;
  int df_pure = 0;
  for (const auto& [key, runs] : points) {
    if (runs.size() < 2) continue;
    double m = 0.0;
    for (Eigen::Index r : runs) m += response[r];
    m /= static_cast<double>(runs.size());
    for (Eigen::Index r : runs) ss_pure += (response[r] - m) * (response[r] - m);
    df_pure += static_cast<int>(runs.size()) - 1;
  }
  if (df_pure > 0) {
    out.pure_error = detail::make_row("Pure Error", ss_pure, df_pure);
    out.pure_error->mean_square = ss_pure / df_pure;
    const int df_lack = df_residual - df_pure;
    if (df_lack > 0) {
      out.lack_of_fit = detail::make_row("Lack of Fit", detail::non_negative(ss_residual - ss_pure), df_lack);
      detail::set_f(*out.lack_of_fit, out.pure_error->mean_square, df_pure);
    }
  }

  out.r2 = 1.0 - ss_residual / ss_total;
  out.adj_r2 = df_residual > 0 ? 1.0 - (ss_residual / df_residual) / (ss_total / static_cast<double>(n - 1)) : out.r2;
  // PRESS from leverages h_ii = x_i (X^T X)^{-1} x_i^T.
  double press = 0.0;
  bool press_defined = true;
  double mean_leverage = 0.0;
  for (Eigen::Index r = 0; r < n; ++r) {
    const double h = x.row(r) * xtx_inverse * x.row(r).transpose();
    mean_leverage += h / static_cast<double>(n);
    if (!(1.0 - h > 1e-10))
      press_defined = false;
    else
      press += std::pow(residuals[r] / (1.0 - h), 2);
  }
  if (press_defined) out.pred_r2 = 1.0 - press / ss_total;
  out.std_dev = std::sqrt(ms_residual);
  out.cv_percent = 100.0 * out.std_dev / out.mean;
  // Adequate precision: range of the predictions over the average prediction error,
  // sqrt(mean V(y_hat)) = sqrt(p sigma^2 / n).
  const double prediction_error = std::sqrt(mean_leverage * ms_residual);
  out.adeq_precision = prediction_error > 0.0 ? (fitted.maxCoeff() - fitted.minCoeff()) / prediction_error : 0.0;
  return out;
}

}  // namespace tilth::doe
