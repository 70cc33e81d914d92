// tilth-doe: designs, ANOVA, steepest ascent and optimisation of response surfaces, in the
// way Design-Expert reports them. See examples/doe/README.md for the contract.
#include "program_entries.hpp"

#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <iomanip>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "tilth/doe/actual_coefficients.hpp"
#include "tilth/doe/anova.hpp"
#include "tilth/doe/factor_levels.hpp"
#include "tilth/doe/factor_names.hpp"
#include "tilth/doe/fractional_factorial.hpp"
#include "tilth/doe/optimize.hpp"
#include "tilth/doe/plackett_burman.hpp"
#include "tilth/doe/response_surface_designs.hpp"
#include "tilth/doe/run_order.hpp"
#include "tilth/doe/steepest_ascent.hpp"
#include "tilth/io/csv_table.hpp"
#include "tilth/study/command_line.hpp"
#include "tilth/study/doe_plots.hpp"
#include "tilth/study/gnuplot.hpp"

namespace tilth_examples::doe {

namespace {

using json = nlohmann::ordered_json;
namespace doe = tilth::doe;

/// Bad input from the user: one line on stderr, exit status 2.
struct input_error : std::runtime_error {
  using std::runtime_error::runtime_error;
};

std::vector<std::string> split_list(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream in(s);
  std::string item;
  while (std::getline(in, item, ','))
    if (!item.empty()) out.push_back(item);
  return out;
}

std::string number(double v) {
  std::ostringstream out;
  out << std::setprecision(10) << v;
  return out.str();
}

// ---- levels.csv: factor,low,high[,scale] ----
std::map<std::string, doe::factor_levels> read_levels(const std::string& path) {
  const auto t = tilth::io::csv_table::read(path);
  const auto cf = t.column("factor"), cl = t.column("low"), ch = t.column("high");
  const bool has_scale = t.has_column("scale");
  std::map<std::string, doe::factor_levels> out;
  for (std::size_t r = 0; r < t.rows(); ++r) {
    doe::factor_levels l;
    l.name = t.text(r, cf);
    l.low = t.number(r, cl);
    l.high = t.number(r, ch);
    try {
      if (has_scale) l.scale = doe::parse_level_scale(t.text(r, t.column("scale")));
      l.validate();
    } catch (const tilth::parameter_error& e) {
      t.fail(r, has_scale ? t.column("scale") : ch, e.what());
    }
    out[l.name] = l;
  }
  return out;
}

std::vector<doe::factor_levels> levels_for(const std::map<std::string, doe::factor_levels>& all,
                                           const std::vector<std::string>& names, const std::string& path) {
  std::vector<doe::factor_levels> out;
  for (const auto& n : names) {
    const auto it = all.find(n);
    if (it == all.end()) throw input_error(path + ": no levels for factor '" + n + "'");
    out.push_back(it->second);
  }
  return out;
}

// ---- runs.csv ----
struct runs_data {
  std::vector<std::string> factors;
  Eigen::MatrixXd design;
  Eigen::VectorXd response;
};

bool ignored_column(const std::string& name) {
  return name == "run" || name == "std_order" || (name.size() > 7 && name.substr(name.size() - 7) == "_actual");
}

runs_data read_runs(const std::string& path, const std::string& response,
                    const std::vector<std::string>& factor_columns) {
  const auto t = tilth::io::csv_table::read(path);
  const auto cr = t.column(response);
  runs_data d;
  std::vector<std::size_t> columns;
  if (!factor_columns.empty()) {
    for (const auto& f : factor_columns) columns.push_back(t.column(f));
  } else {
    for (std::size_t c = 0; c < t.header().size(); ++c)
      if (c != cr && !ignored_column(t.header()[c])) columns.push_back(c);
  }
  if (columns.empty()) throw input_error(path + ": no factor columns besides the response '" + response + "'");
  for (auto c : columns) d.factors.push_back(t.header()[c]);
  if (t.rows() == 0) throw input_error(path + ": no runs");
  d.design.resize(static_cast<Eigen::Index>(t.rows()), static_cast<Eigen::Index>(columns.size()));
  d.response.resize(static_cast<Eigen::Index>(t.rows()));
  for (std::size_t r = 0; r < t.rows(); ++r) {
    for (std::size_t k = 0; k < columns.size(); ++k) {
      const double v = t.number(r, columns[k]);
      if (std::abs(v) > 10.0)
        t.fail(r, columns[k],
               number(v) + " is not a coded level (expected within [-10, 10]; give coded values, not actual ones)");
      d.design(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(k)) = v;
    }
    d.response[static_cast<Eigen::Index>(r)] = t.number(r, cr);
  }
  for (std::size_t k = 0; k < columns.size(); ++k) {
    const auto col = d.design.col(static_cast<Eigen::Index>(k));
    if (col.maxCoeff() == col.minCoeff())
      throw input_error(path + ": column '" + d.factors[k] + "' is constant (" + number(col[0]) +
                        " in every row): it is not a factor");
  }
  return d;
}

std::vector<doe::model_term> model_for(const std::string& model, const std::string& terms_text,
                                       const std::vector<std::string>& names) {
  if (!terms_text.empty()) {
    std::vector<doe::model_term> terms;
    for (const auto& t : split_list(terms_text)) terms.push_back(doe::parse_term(t, names));
    return terms;
  }
  const int k = static_cast<int>(names.size());
  if (model == "linear") return doe::model_terms(k, doe::model_kind::linear);
  if (model == "interaction") return doe::model_terms(k, doe::model_kind::interaction);
  return doe::model_terms(k, doe::model_kind::quadratic);
}

doe::anova_table fit(const runs_data& d, const std::vector<doe::model_term>& terms, const std::string& path) {
  const auto p = static_cast<Eigen::Index>(terms.size()) + 1;
  if (d.design.rows() < p)
    throw input_error(path + ": " + std::to_string(d.design.rows()) + " runs are fewer than the " + std::to_string(p) +
                      " coefficients of the model (intercept and " + std::to_string(terms.size()) + " terms)");
  return doe::analyze(d.design, d.response, terms, d.factors);
}

json optional_number(const std::optional<double>& v) { return v ? json(*v) : json(nullptr); }

json row_json(const doe::anova_row& r, bool with_estimates) {
  json j;
  j["source"] = r.source;
  j["coefficient"] = optional_number(r.coefficient);
  j["sum_of_squares"] = r.sum_of_squares;
  j["df"] = r.df;
  j["mean_square"] = r.mean_square;
  j["f_value"] = optional_number(r.f_value);
  j["p_value"] = optional_number(r.p_value);
  if (with_estimates) {
    j["standard_error"] = optional_number(r.standard_error);
    j["t_value"] = optional_number(r.t_value);
    j["ci_low"] = optional_number(r.ci_low);
    j["ci_high"] = optional_number(r.ci_high);
  }
  return j;
}

std::string cell(const std::optional<double>& v, int precision = 4, bool fixed = false) {
  if (!v) return "";
  std::ostringstream out;
  if (fixed) out << std::fixed;
  out << std::setprecision(precision) << *v;
  return out.str();
}

std::string p_cell(const std::optional<double>& p) {
  if (!p) return "";
  if (*p < 0.0001) return "< 0.0001";
  return cell(p, 4, true);
}

void print_anova(const doe::anova_table& a, const std::string& response) {
  std::printf("ANOVA for %s (partial sums of squares, type III)\n\n", response.c_str());
  std::printf("%-14s %14s %4s %14s %10s %10s\n", "Source", "Sum of Sq.", "df", "Mean Sq.", "F value", "p-value");
  auto line = [](const doe::anova_row& r) {
    std::printf("%-14s %14s %4d %14s %10s %10s\n", r.source.c_str(), cell(r.sum_of_squares, 6).c_str(), r.df,
                r.df > 0 ? cell(r.mean_square, 6).c_str() : "", cell(r.f_value, 4).c_str(), p_cell(r.p_value).c_str());
  };
  line(a.model);
  for (const auto& t : a.terms) line(t);
  line(a.residual);
  if (a.lack_of_fit) line(*a.lack_of_fit);
  if (a.pure_error) line(*a.pure_error);
  line(a.cor_total);
  std::printf("\nStd. Dev. %-12s R²           %.4f\n", cell(a.std_dev, 5).c_str(), a.r2);
  std::printf("Mean      %-12s Adjusted R²  %.4f\n", cell(a.mean, 6).c_str(), a.adj_r2);
  std::printf("C.V. %%    %-12s Predicted R² %s\n", cell(a.cv_percent, 4).c_str(),
              a.pred_r2 ? cell(a.pred_r2, 4, true).c_str() : "n/a");
  std::printf("                       Adeq Precision %.4f\n", a.adeq_precision);
  std::printf("\nCoefficients in coded units (t limit %s)\n\n", a.t_limit ? cell(a.t_limit, 6).c_str() : "n/a");
  std::printf("%-14s %14s %12s %12s %12s %9s\n", "Term", "Estimate", "Std. Error", "95% CI low", "95% CI high",
              "t value");
  std::printf("%-14s %14s\n", "Intercept", cell(a.intercept, 6).c_str());
  for (const auto& t : a.terms)
    std::printf("%-14s %14s %12s %12s %12s %9s\n", t.source.c_str(), cell(t.coefficient, 6).c_str(),
                cell(t.standard_error, 5).c_str(), cell(t.ci_low, 5).c_str(), cell(t.ci_high, 5).c_str(),
                cell(t.t_value, 4).c_str());
}

void pareto_plot(const doe::anova_table& a, const std::string& png) {
  if (!tilth::study::pareto_plot(a, png))
    std::fprintf(stderr, "tilth-doe: gnuplot not available, no %s drawn%s\n", png.c_str(),
                 tilth::study::keep_plot_scripts() ? " (its script kept as <png>.gp)" : "");
}

// ---- subcommands ----
int run_design(const std::string& kind, int factors, int runs, int centre, const std::string& alpha, int fraction,
               const std::string& names_text, const std::string& levels_path, bool dummies,
               std::optional<std::uint64_t> seed) {
  doe::design_matrix d;
  std::vector<std::string> names = names_text.empty() ? doe::default_factor_names(factors) : split_list(names_text);
  if (static_cast<int>(names.size()) != factors)
    throw tilth::parameter_error("--names", std::to_string(names.size()) + " names",
                                 "one name per factor (" + std::to_string(factors) + ")");
  std::vector<std::string> columns = names;
  std::string comment;
  if (kind == "pb") {
    d = doe::plackett_burman_for(factors, runs);
    if (dummies)
      columns = doe::plackett_burman_column_names(names, static_cast<int>(d.rows()));
    else
      d = d.leftCols(factors).eval();
  } else if (kind == "bbd") {
    d = doe::box_behnken(factors, centre >= 0 ? centre : doe::default_box_behnken_centre_points(factors));
  } else if (kind == "ccd") {
    const auto a = alpha == "face"        ? doe::axial_distance::face_centred
                   : alpha == "inscribed" ? doe::axial_distance::inscribed
                                          : doe::axial_distance::rotatable;
    d = doe::central_composite(factors, centre >= 0 ? centre : (factors == 2 ? 5 : 6), a);
  } else {
    const auto f = doe::fractional_factorial(factors, fraction);
    d = f.design;
    if (fraction > 0) {
      comment = "# 2^(" + std::to_string(factors) + "-" + std::to_string(fraction) + ") resolution " +
                std::to_string(f.resolution) + ", generators";
      for (const auto& g : f.generators) comment += " " + g;
      comment += " (letters are factor positions)";
    }
  }
  std::vector<doe::factor_levels> levels;
  if (!levels_path.empty()) levels = levels_for(read_levels(levels_path), names, levels_path);
  std::vector<int> order(static_cast<std::size_t>(d.rows()));
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
  if (seed) order = doe::random_run_order(static_cast<int>(d.rows()), *seed);
  if (!comment.empty()) std::printf("%s\n", comment.c_str());
  std::string header = "run";
  for (const auto& c : columns) header.append(1, ',').append(c);
  for (const auto& l : levels) header.append(1, ',').append(l.name + "_actual");
  if (seed) header += ",std_order";
  std::printf("%s\n", header.c_str());
  for (Eigen::Index i = 0; i < d.rows(); ++i) {
    const Eigen::Index r = order[static_cast<std::size_t>(i)];
    std::string line = std::to_string(i + 1);
    for (Eigen::Index c = 0; c < d.cols(); ++c) line.append(1, ',').append(number(d(r, c)));
    for (std::size_t f = 0; f < levels.size(); ++f)
      line.append(1, ',').append(number(levels[f].to_actual(d(r, static_cast<Eigen::Index>(f)))));
    if (seed) line.append(1, ',').append(std::to_string(r + 1));
    std::printf("%s\n", line.c_str());
  }
  return 0;
}

int run_analyze(const std::string& input, const std::string& response, const std::string& model,
                const std::string& terms_text, const std::string& factor_columns, const std::string& levels_path,
                bool as_json, const std::string& pareto) {
  const runs_data d = read_runs(input, response, split_list(factor_columns));
  const auto terms = model_for(model, terms_text, d.factors);
  const auto a = fit(d, terms, input);
  std::vector<doe::actual_coefficient> actual;
  if (!levels_path.empty())
    actual = doe::actual_coefficients(a, terms, levels_for(read_levels(levels_path), d.factors, levels_path));
  if (!pareto.empty()) pareto_plot(a, pareto);
  if (as_json) {
    json j;
    j["response"] = response;
    j["terms"] = json::array();
    for (const auto& t : a.terms) j["terms"].push_back(row_json(t, true));
    j["model"] = row_json(a.model, false);
    j["residual"] = row_json(a.residual, false);
    j["lack_of_fit"] = a.lack_of_fit ? row_json(*a.lack_of_fit, false) : json(nullptr);
    j["pure_error"] = a.pure_error ? row_json(*a.pure_error, false) : json(nullptr);
    j["cor_total"] = row_json(a.cor_total, false);
    j["intercept"] = a.intercept;
    j["r2"] = a.r2;
    j["adj_r2"] = a.adj_r2;
    j["pred_r2"] = optional_number(a.pred_r2);
    j["adeq_precision"] = a.adeq_precision;
    j["std_dev"] = a.std_dev;
    j["mean"] = a.mean;
    j["cv_percent"] = a.cv_percent;
    j["t_limit"] = optional_number(a.t_limit);
    if (!actual.empty()) {
      j["actual_coefficients"] = json::array();
      for (const auto& c : actual)
        j["actual_coefficients"].push_back({{"term", c.term},
                                            {"coefficient", c.coefficient},
                                            {"standard_error", optional_number(c.standard_error)},
                                            {"ci_low", optional_number(c.ci_low)},
                                            {"ci_high", optional_number(c.ci_high)}});
    }
    std::cout << j.dump(2) << '\n';
    return 0;
  }
  print_anova(a, response);
  if (!actual.empty()) {
    std::printf("\nFinal equation in terms of actual factors (log-scale factors enter as ln):\n\n%s =\n",
                response.c_str());
    for (const auto& c : actual)
      std::printf("  %+16.8g %s%s   (s.e. %s)\n", c.coefficient, c.term == "Intercept" ? "" : "* ",
                  c.term == "Intercept" ? "" : c.term.c_str(), cell(c.standard_error, 4).c_str());
  }
  return 0;
}

int run_steepest(const std::string& input, const std::string& response, const std::string& path_factors,
                 const std::string& step_text, int steps, const std::string& levels_path, bool descent) {
  const runs_data d = read_runs(input, response, {});
  const auto a = fit(d, doe::model_terms(static_cast<int>(d.factors.size()), doe::model_kind::linear), input);
  const auto chosen = split_list(path_factors);
  if (chosen.empty())
    throw tilth::parameter_error("--factors", "''", "a comma-separated list of factor columns of " + input);
  std::vector<std::size_t> index;
  std::vector<double> coefficients;
  for (const auto& name : chosen) {
    const auto it = std::find(d.factors.begin(), d.factors.end(), name);
    if (it == d.factors.end()) throw input_error(input + ": no factor column '" + name + "' for the path");
    index.push_back(static_cast<std::size_t>(it - d.factors.begin()));
    coefficients.push_back(*a.terms[index.back()].coefficient);
  }
  const auto eq = step_text.find('=');
  if (eq == std::string::npos) throw tilth::parameter_error("--step", step_text, "FACTOR=VALUE, e.g. A3=0.5");
  const std::string ref_name = step_text.substr(0, eq);
  const auto ref = std::find(chosen.begin(), chosen.end(), ref_name);
  if (ref == chosen.end()) throw tilth::parameter_error("--step factor", ref_name, "one of --factors " + path_factors);
  double value = 0.0;
  try {
    std::size_t used = 0;
    value = std::stod(step_text.substr(eq + 1), &used);
    if (used != step_text.size() - eq - 1) throw std::invalid_argument("trailing");
  } catch (const std::exception&) {
    throw tilth::parameter_error("--step value", step_text.substr(eq + 1), "a number");
  }
  std::vector<doe::factor_levels> levels;
  if (!levels_path.empty()) levels = levels_for(read_levels(levels_path), chosen, levels_path);
  const auto reference = static_cast<std::size_t>(ref - chosen.begin());
  const double coded = levels.empty() ? std::abs(value) : doe::coded_step(levels[reference], value);
  const auto path = doe::steepest_path(coefficients, reference, coded, steps, descent);
  std::string header = "step";
  for (const auto& n : chosen) header.append(1, ',').append(n);
  for (const auto& n : chosen)
    if (!levels.empty()) header.append(1, ',').append(n + "_actual");
  header.append(",predicted_").append(response);
  std::printf("# %s of the linear model in %zu factors; other factors at their centre; b:",
              descent ? "steepest descent" : "steepest ascent", d.factors.size());
  for (std::size_t k = 0; k < chosen.size(); ++k)
    std::printf(" %s=%s", chosen[k].c_str(), number(coefficients[k]).c_str());
  std::printf("\n%s\n", header.c_str());
  for (int s = 0; s <= steps; ++s) {
    const std::vector<double> x =
        s == 0 ? std::vector<double>(chosen.size(), 0.0) : path[static_cast<std::size_t>(s - 1)];
    double y = a.intercept;
    for (std::size_t k = 0; k < chosen.size(); ++k) y += coefficients[k] * x[k];
    std::string line = std::to_string(s);
    for (double v : x) line.append(1, ',').append(number(v));
    for (std::size_t k = 0; k < levels.size(); ++k) line.append(1, ',').append(number(levels[k].to_actual(x[k])));
    line.append(1, ',').append(number(y));
    std::printf("%s\n", line.c_str());
  }
  return 0;
}

int run_optimize(const std::string& input, const std::string& response, const std::string& model,
                 const std::string& terms_text, const std::string& factor_columns, std::optional<double> target,
                 bool maximize, bool minimize, std::optional<double> lower, std::optional<double> upper,
                 const std::string& levels_path, int solutions, int starts, std::uint64_t seed, bool as_json) {
  if (static_cast<int>(target.has_value()) + static_cast<int>(maximize) + static_cast<int>(minimize) != 1)
    throw tilth::parameter_error("goal", "none or several", "exactly one of --target T, --maximize, --minimize");
  const runs_data d = read_runs(input, response, split_list(factor_columns));
  const auto terms = model_for(model, terms_text, d.factors);
  const auto a = fit(d, terms, input);
  doe::fitted_response surface{response, terms, a.coefficients};
  doe::response_goal goal;
  goal.kind = target ? doe::goal_kind::target : maximize ? doe::goal_kind::maximize : doe::goal_kind::minimize;
  goal.lower = lower.value_or(d.response.minCoeff());
  goal.upper = upper.value_or(d.response.maxCoeff());
  if (target) {
    goal.target = *target;
    if (!lower) goal.lower = std::min(goal.lower, *target);
    if (!upper) goal.upper = std::max(goal.upper, *target);
  }
  doe::optimize_options options;
  options.max_solutions = solutions;
  options.random_starts = starts;
  options.seed = seed;
  const auto found = doe::optimize({surface}, {goal}, static_cast<int>(d.factors.size()), options);
  std::vector<doe::factor_levels> levels;
  if (!levels_path.empty()) levels = levels_for(read_levels(levels_path), d.factors, levels_path);
  const std::string goal_text = target ? "target " + number(*target) : maximize ? "maximize" : "minimize";
  if (as_json) {
    json j;
    j["response"] = response;
    j["goal"] = goal_text;
    j["lower"] = goal.lower;
    j["upper"] = goal.upper;
    j["solutions"] = json::array();
    for (const auto& s : found) {
      json sj, coded, actual;
      for (std::size_t f = 0; f < d.factors.size(); ++f) coded[d.factors[f]] = s.coded[static_cast<Eigen::Index>(f)];
      for (std::size_t f = 0; f < levels.size(); ++f)
        actual[d.factors[f]] = levels[f].to_actual(s.coded[static_cast<Eigen::Index>(f)]);
      sj["coded"] = coded;
      sj["actual"] = levels.empty() ? json(nullptr) : actual;
      sj["predicted"] = s.responses[0];
      sj["desirability"] = s.desirability;
      j["solutions"].push_back(sj);
    }
    std::cout << j.dump(2) << '\n';
    return 0;
  }
  std::printf(
      "Optimisation of %s (%s; desirability range [%s, %s]) in the coded box [-1, 1]^%zu, %zu distinct solutions\n\n",
      response.c_str(), goal_text.c_str(), number(goal.lower).c_str(), number(goal.upper).c_str(), d.factors.size(),
      found.size());
  std::string header = "solution";
  for (const auto& f : d.factors) header.append(1, ',').append(f);
  for (const auto& l : levels) header.append(1, ',').append(l.name + "_actual");
  header.append(",predicted_").append(response).append(",desirability");
  std::printf("%s\n", header.c_str());
  for (std::size_t i = 0; i < found.size(); ++i) {
    std::string line = std::to_string(i + 1);
    for (Eigen::Index f = 0; f < found[i].coded.size(); ++f) line.append(1, ',').append(number(found[i].coded[f]));
    for (std::size_t f = 0; f < levels.size(); ++f)
      line.append(1, ',').append(number(levels[f].to_actual(found[i].coded[static_cast<Eigen::Index>(f)])));
    line.append(1, ',').append(number(found[i].responses[0]) + "," + number(found[i].desirability));
    std::printf("%s\n", line.c_str());
  }
  return 0;
}

}  // namespace

int run(int argc, char** argv) {
  CLI::App app{
      "tilth-doe: design of experiments and response surfaces (designs, ANOVA as Design-Expert reports it, "
      "steepest ascent, optimisation). Bad input: one error line, exit status 2."};
  app.require_subcommand(1);

  auto* design =
      app.add_subcommand("design", "print a coded design as CSV: run,<factors>[,<factor>_actual...][,std_order]");
  std::string kind;
  int factors = 0, runs = 0, centre = -1, fraction = 0;
  std::string alpha = "rotatable", names, levels_path;
  bool dummies = false;
  std::uint64_t seed = 0;
  design->add_option("kind", kind, "pb | bbd | ccd | factorial")
      ->required()
      ->check(CLI::IsMember({"pb", "bbd", "ccd", "factorial"}));
  design->add_option("--factors", factors, "number of factors")->required();
  design->add_option("--runs", runs,
                     "pb: run count, a multiple of 4 in [8, 48] (default: the smallest above the factors)");
  design->add_option("--center,--centre", centre,
                     "bbd, ccd: centre points (default bbd 5 for 3-5 factors, 6 for 6-7; ccd 5 for 2, else 6)");
  design->add_option("--alpha", alpha, "ccd: rotatable | face | inscribed")
      ->check(CLI::IsMember({"rotatable", "face", "inscribed"}));
  design->add_option("--fraction", fraction, "factorial: p of the 2^(k-p) fraction (default 0, the full factorial)");
  design->add_option("--names", names, "comma-separated factor names (default A, B, C ... without I)");
  design->add_option("--levels", levels_path,
                     "levels.csv (factor,low,high[,scale linear|log]) to add <factor>_actual columns");
  design->add_flag("--dummies", dummies, "pb: also print the dummy columns dummy_1 ...");
  auto* seed_option =
      design->add_option("--randomize", seed, "randomise the run order with this seed (adds std_order)");

  auto* analyze = app.add_subcommand("analyze", "fit a model to runs.csv and print its ANOVA");
  std::string input, response, model = "linear", terms, factor_columns, pareto;
  bool as_json = false;
  analyze
      ->add_option("--input", input,
                   "runs.csv: coded factor columns and the response (run, std_order and *_actual ignored)")
      ->required();
  analyze->add_option("--response", response, "response column")->required();
  analyze->add_option("--model", model, "linear | interaction | quadratic")
      ->check(CLI::IsMember({"linear", "interaction", "quadratic"}));
  analyze->add_option("--terms", terms, "explicit model terms, e.g. A,B,A*B,A^2 (overrides --model)");
  analyze->add_option("--factor-columns", factor_columns, "which columns are factors (default: every other column)");
  analyze->add_option("--levels", levels_path, "levels.csv: also print the coefficients in actual units");
  analyze->add_option("--pareto", pareto, "write a Pareto chart of the effects' |t| to this PNG (gnuplot)");
  analyze->add_flag("--json", as_json, "print one JSON object");

  auto* steepest = app.add_subcommand("steepest", "the path of steepest ascent from the linear model of runs.csv");
  std::string path_factors, step_text;
  int steps = 5;
  bool descent = false;
  steepest->add_option("--input", input, "runs.csv (screening design and response)")->required();
  steepest->add_option("--response", response, "response column")->required();
  steepest->add_option("--factors", path_factors, "factors on the path, e.g. A3,B3,A1")->required();
  steepest
      ->add_option(
          "--step", step_text,
          "FACTOR=VALUE: the reference factor's step (coded units; actual units with --levels, a ratio for log scale)")
      ->required();
  steepest->add_option("--steps", steps, "number of steps")->required();
  steepest->add_option("--levels", levels_path, "levels.csv: step in actual units and actual columns");
  steepest->add_flag("--descent", descent, "descend instead of ascend");

  auto* optimize = app.add_subcommand("optimize", "optimise the fitted surface inside the coded design box");
  double target_value = 0, lower_value = 0, upper_value = 0;
  bool maximize = false, minimize = false;
  int solutions = 5, starts = 64;
  std::uint64_t optimize_seed = 1;
  optimize->add_option("--input", input, "runs.csv")->required();
  optimize->add_option("--response", response, "response column")->required();
  optimize->add_option("--model", model, "linear | interaction | quadratic (default quadratic)")
      ->check(CLI::IsMember({"linear", "interaction", "quadratic"}));
  optimize->add_option("--terms", terms, "explicit model terms (overrides --model)");
  optimize->add_option("--factor-columns", factor_columns, "which columns are factors (default: every other column)");
  auto* target_option = optimize->add_option("--target", target_value, "hit this response value");
  optimize->add_flag("--maximize", maximize, "maximise the response");
  optimize->add_flag("--minimize", minimize, "minimise the response");
  auto* lower_option =
      optimize->add_option("--lower", lower_value, "desirability lower limit L (default: smallest observed)");
  auto* upper_option =
      optimize->add_option("--upper", upper_value, "desirability upper limit U (default: largest observed)");
  optimize->add_option("--levels", levels_path, "levels.csv: also print actual values");
  optimize->add_option("--solutions", solutions, "at most this many distinct solutions (default 5)");
  optimize->add_option("--starts", starts, "random starts of the local search (default 64)");
  optimize->add_option("--seed", optimize_seed, "seed of the starts (default 1)");
  optimize->add_flag("--json", as_json, "print one JSON object");

  tilth::study::add_plot_options(app);
  if (const int status = tilth::study::parse_command_line(app, argc, argv); status >= 0) return status;
  try {
    if (design->parsed())
      return run_design(kind, factors, runs, centre, alpha, fraction, names, levels_path, dummies,
                        seed_option->count() ? std::optional<std::uint64_t>(seed) : std::nullopt);
    if (analyze->parsed())
      return run_analyze(input, response, model, terms, factor_columns, levels_path, as_json, pareto);
    if (steepest->parsed()) return run_steepest(input, response, path_factors, step_text, steps, levels_path, descent);
    if (optimize->parsed()) {
      if (model == "linear" && !optimize->count("--model")) model = "quadratic";
      return run_optimize(input, response, model, terms, factor_columns,
                          target_option->count() ? std::optional<double>(target_value) : std::nullopt, maximize,
                          minimize, lower_option->count() ? std::optional<double>(lower_value) : std::nullopt,
                          upper_option->count() ? std::optional<double>(upper_value) : std::nullopt, levels_path,
                          solutions, starts, optimize_seed, as_json);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "tilth-doe: %s\n", e.what());
    return 2;
  }
  return 0;
}

}  // namespace tilth_examples::doe
