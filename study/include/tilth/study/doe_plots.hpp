#pragma once
// Plots of a design-of-experiments analysis through gnuplot (see gnuplot.hpp): the Pareto chart
// of the effects' |t| with the t limit, predicted against actual, and contour maps of a fitted
// surface over two coded factors. Each writes its data beside the PNG (`<png>.dat`) and returns
// false when gnuplot is missing.
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "tilth/doe/anova.hpp"
#include "tilth/doe/optimize.hpp"
#include "tilth/io/atomic_file.hpp"
#include "tilth/study/gnuplot.hpp"

namespace tilth::study {

inline bool pareto_plot(const doe::anova_table& a, const std::filesystem::path& png,
                        const std::string& title = "Pareto chart of effects (|t|)") {
  std::vector<const doe::anova_row*> rows;
  for (const auto& t : a.terms) rows.push_back(&t);
  std::stable_sort(rows.begin(), rows.end(), [](auto* x, auto* y) {
    return std::abs(x->t_value.value_or(0)) > std::abs(y->t_value.value_or(0));
  });
  std::filesystem::path data = png;
  data += ".dat";
  io::write_file_atomically(data, [&](std::ostream& out) {
    out << "# term |t| sign\n";
    for (std::size_t i = 0; i < rows.size(); ++i)
      out << i << " \"" << rows[i]->source << "\" " << std::abs(rows[i]->t_value.value_or(0)) << ' '
          << (rows[i]->t_value.value_or(0) >= 0 ? 1 : 0) << '\n';
  });
  std::ostringstream script;
  script << "set title " << gnuplot_string(title)
         << "\nset ylabel '|t value|'\nset style fill solid 0.7\nset boxwidth 0.7\n"
         << "set xtics rotate by -45\nset key top center\nset yrange [0:*]\n";
  if (a.t_limit)
    script << "set arrow from graph 0, first " << *a.t_limit << " to graph 1, first " << *a.t_limit
           << " nohead dt 2 lw 2 front\n"
           << "set label 't limit " << *a.t_limit << "' at graph 0.98, first " << *a.t_limit
           << " right offset 0,0.7 front\n";
  script << "plot " << gnuplot_string(data.string())
         << " using 1:($4==1?$3:1/0):xtic(2) with boxes lc rgb '#d95f02' title 'positive', "
         << "'' using 1:($4==0?$3:1/0):xtic(2) with boxes lc rgb '#1b9e77' title 'negative'";
  return plot_png(png, script.str());
}

/// Predicted (by the fit) against actual responses, with the line of equality.
inline bool predicted_vs_actual_plot(const Eigen::VectorXd& actual, const Eigen::VectorXd& predicted,
                                     const std::filesystem::path& png, const std::string& unit) {
  std::filesystem::path data = png;
  data += ".dat";
  io::write_file_atomically(data, [&](std::ostream& out) {
    out.precision(10);
    out << "# actual predicted\n";
    for (Eigen::Index i = 0; i < actual.size(); ++i) out << actual[i] << ' ' << predicted[i] << '\n';
  });
  const double lo = std::min(actual.minCoeff(), predicted.minCoeff()),
               hi = std::max(actual.maxCoeff(), predicted.maxCoeff());
  const double pad = 0.05 * (hi - lo + 1e-12);
  std::ostringstream script;
  script << "set title 'Predicted vs actual'\nset xlabel 'actual (" << unit << ")'\nset ylabel 'predicted (" << unit
         << ")'\nset grid\nset key top left\n"
         << "set xrange [" << lo - pad << ':' << hi + pad << "]\nset yrange [" << lo - pad << ':' << hi + pad << "]\n"
         << "plot x with lines dt 2 lc rgb '#888888' title 'equality', " << gnuplot_string(data.string())
         << " using 1:2 with points pt 7 ps 1.4 lc rgb '#1b9e77' title 'runs'";
  return plot_png(png, script.str());
}

/// Contours of a fit over coded factors a and b (from -1 to 1), the others at `held`; axes in
/// actual values by the given linear maps (centre, half range).
inline bool contour_plot(const doe::fitted_response& fit, const Eigen::VectorXd& held, int a, int b,
                         const std::string& name_a, const std::string& name_b, std::pair<double, double> map_a,
                         std::pair<double, double> map_b, const std::filesystem::path& png, const std::string& title,
                         double target_level = std::nan("")) {
  std::filesystem::path data = png;
  data += ".dat";
  const int n = 41;
  io::write_file_atomically(data, [&](std::ostream& out) {
    out.precision(10);
    for (int i = 0; i < n; ++i) {
      for (int j = 0; j < n; ++j) {
        Eigen::VectorXd x = held;
        x[a] = -1.0 + 2.0 * i / (n - 1);
        x[b] = -1.0 + 2.0 * j / (n - 1);
        out << map_a.first + x[a] * map_a.second << ' ' << map_b.first + x[b] * map_b.second << ' ' << fit.at(x)
            << '\n';
      }
      out << '\n';
    }
  });
  std::ostringstream script;
  script << "set autoscale fix\nset title " << gnuplot_string(title) << "\nset xlabel " << gnuplot_string(name_a)
         << "\nset ylabel " << gnuplot_string(name_b) << "\nset view map\nset pm3d map\n"
         << "set contour base\nset cntrparam levels 10\nset cntrlabel onecolor\nset palette rgb 33,13,10\nset key off\n"
         << "splot " << gnuplot_string(data.string())
         << " using 1:2:3 with pm3d, '' using 1:2:3 with lines nosurface lc rgb 'black'";
  if (std::isfinite(target_level)) {
    // The target contour, drawn in white over the map.
    script.str("");
    script << "set autoscale fix\nset title " << gnuplot_string(title) << "\nset xlabel " << gnuplot_string(name_a)
           << "\nset ylabel " << gnuplot_string(name_b) << "\nset view map\n"
           << "set contour base\nset cntrparam levels discrete " << target_level
           << "\nset palette rgb 33,13,10\nset key bottom right\n"
           << "set pm3d map\nsplot " << gnuplot_string(data.string())
           << " using 1:2:3 with pm3d notitle, '' using 1:2:3 with lines nosurface lw 3 lc rgb 'white' title 'target "
              "load'";
  }
  return plot_png(png, script.str());
}

}  // namespace tilth::study
