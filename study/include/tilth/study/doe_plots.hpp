#pragma once
// Plots of a design-of-experiments analysis through gnuplot (see gnuplot.hpp): the Pareto chart
// of the effects' |t| with the t limit, predicted against actual, and contour maps of a fitted
// surface over two coded factors. The data go inside the script (gnuplot datablocks), so a plot
// leaves only its PNG; each returns false when gnuplot is missing. Maps use viridis (Smith and
// van der Walt 2015, the matplotlib default: perceptually uniform, readable in grey and by the
// colour-blind), never a rainbow.
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "tilth/core/errors.hpp"
#include "tilth/doe/anova.hpp"
#include "tilth/doe/optimize.hpp"
#include "tilth/study/gnuplot.hpp"

namespace tilth::study {

inline bool pareto_plot(const doe::anova_table& a, const std::filesystem::path& png,
                        const std::string& title = "Pareto chart of effects (|t|)") {
  std::vector<const doe::anova_row*> rows;
  for (const auto& t : a.terms) rows.push_back(&t);
  std::stable_sort(rows.begin(), rows.end(), [](auto* x, auto* y) {
    return std::abs(x->t_value.value_or(0)) > std::abs(y->t_value.value_or(0));
  });
  std::ostringstream data;
  data << "# term |t| sign\n";
  for (std::size_t i = 0; i < rows.size(); ++i)
    data << i << " \"" << rows[i]->source << "\" " << std::abs(rows[i]->t_value.value_or(0)) << ' '
         << (rows[i]->t_value.value_or(0) >= 0 ? 1 : 0) << '\n';
  std::ostringstream script;
  script << gnuplot_datablock("$effects", data.str()) << "set title " << gnuplot_string(title)
         << "\nset xlabel 'model term'\nset ylabel '|t value| (dimensionless)'\nset style fill solid 0.7\nset boxwidth "
            "0.7\n"
         << "set xtics rotate by -45\nset key top center\nset yrange [0:*]\n";
  if (a.t_limit)
    script << "set arrow from graph 0, first " << *a.t_limit << " to graph 1, first " << *a.t_limit
           << " nohead dt 2 lw 2 front\n"
           << "set label 't limit " << *a.t_limit << "' at graph 0.98, first " << *a.t_limit
           << " right offset 0,0.7 front\n";
  script << "plot $effects using 1:($4==1?$3:1/0):xtic(2) with boxes lc rgb '#d95f02' title 'positive', "
         << "$effects using 1:($4==0?$3:1/0):xtic(2) with boxes lc rgb '#1b9e77' title 'negative'";
  return plot_png(png, script.str());
}

/// Predicted (by the fit) against actual responses, with the line of equality.
inline bool predicted_vs_actual_plot(const Eigen::VectorXd& actual, const Eigen::VectorXd& predicted,
                                     const std::filesystem::path& png, const std::string& unit) {
  std::ostringstream data;
  data.precision(10);
  data << "# actual predicted\n";
  for (Eigen::Index i = 0; i < actual.size(); ++i) data << actual[i] << ' ' << predicted[i] << '\n';
  const double lo = std::min(actual.minCoeff(), predicted.minCoeff()),
               hi = std::max(actual.maxCoeff(), predicted.maxCoeff());
  const double pad = 0.05 * (hi - lo + 1e-12);
  std::ostringstream script;
  script << gnuplot_datablock("$runs", data.str()) << "set title 'Predicted vs actual'\nset xlabel 'actual (" << unit
         << ")'\nset ylabel 'predicted (" << unit << ")'\nset grid\nset key top left\n"
         << "set xrange [" << lo - pad << ':' << hi + pad << "]\nset yrange [" << lo - pad << ':' << hi + pad << "]\n"
         << "plot x with lines dt 2 lc rgb '#888888' title 'equality', "
         << "$runs using 1:2 with points pt 7 ps 1.4 lc rgb '#1b9e77' title 'runs'";
  return plot_png(png, script.str());
}

/// A label as a gnuplot string expression, broken into two lines at the space nearest its middle
/// when it is longer than `width` characters (a map's y label is shorter than its text).
inline std::string two_line_label(const std::string& label, std::size_t width = 40) {
  if (label.size() <= width) return gnuplot_string(label);
  const std::size_t middle = label.size() / 2;
  auto off_middle = [middle](std::size_t k) { return k > middle ? k - middle : middle - k; };
  std::size_t best = std::string::npos;
  for (std::size_t k = label.find(' '); k != std::string::npos; k = label.find(' ', k + 1))
    if (best == std::string::npos || off_middle(k) < off_middle(best)) best = k;
  if (best == std::string::npos) return gnuplot_string(label);
  return gnuplot_string(label.substr(0, best)) + ".\"\\n\"." + gnuplot_string(label.substr(best + 1));
}

/// Contours of a fit over coded factors a and b (from -1 to 1), the others at `held`; axes in
/// actual values by the given linear maps (centre, half range). The labels name quantity and
/// unit ("A1 skin-skin normal stiffness per area (N/m^3)"); `response_label` labels the colour
/// bar. A finite target_level draws that one contour in white.
inline bool contour_plot(const doe::fitted_response& fit, const Eigen::VectorXd& held, int a, int b,
                         const std::string& label_a, const std::string& label_b, std::pair<double, double> map_a,
                         std::pair<double, double> map_b, const std::filesystem::path& png, const std::string& title,
                         const std::string& response_label, double target_level = std::nan("")) {
  const int n = 41;
  std::ostringstream data;
  data.precision(10);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      Eigen::VectorXd x = held;
      x[a] = -1.0 + 2.0 * i / (n - 1);
      x[b] = -1.0 + 2.0 * j / (n - 1);
      data << map_a.first + x[a] * map_a.second << ' ' << map_b.first + x[b] * map_b.second << ' ' << fit.at(x) << '\n';
    }
    data << '\n';
  }
  std::ostringstream script;
  // Map view: the y label rotated beside the axis (gnuplot leaves it off the map otherwise), the
  // colour bar labelled, ten contour lines in black or the target's in white.
  script << gnuplot_datablock("$surface", data.str()) << "set autoscale fix\nset title " << gnuplot_string(title)
         << "\nset xlabel " << gnuplot_string(label_a) << "\nset lmargin 15\nset ylabel " << two_line_label(label_b)
         << " rotate by 90 offset -2,0\nset cblabel " << gnuplot_string(response_label) << " rotate by 90\n"
         << "set format x '%.3g'\nset format y '%.3g'\nset view map\nset pm3d map\nset contour base\n"
         << viridis_palette();
  if (std::isfinite(target_level))
    script << "set cntrparam levels discrete " << target_level << "\nset cntrlabel onecolor\nset key bottom right\n"
           << "splot $surface using 1:2:3 with pm3d notitle, $surface using 1:2:3 with lines nosurface lw 3 "
           << "lc rgb 'white' title " << gnuplot_string("target " + tilth::detail::format_number(target_level));
  else
    script << "set cntrparam levels 10\nset cntrlabel onecolor\nset key off\n"
           << "splot $surface using 1:2:3 with pm3d, $surface using 1:2:3 with lines nosurface lc rgb 'black'";
  return plot_png(png, script.str());
}

}  // namespace tilth::study
