#pragma once
// Sphere-radius distributions for the factories, sampled by inverse CDF from a
// tilth::random_stream so that a seed gives the same radii with every compiler. The normal
// distribution is truncated to [low, high] (Boost.Math's quantile).
#include <algorithm>
#include <boost/math/distributions/normal.hpp>
#include <cmath>
#include <numeric>
#include <vector>

#include "tilth/core/errors.hpp"
#include "tilth/core/parameter_checks.hpp"
#include "tilth/core/random_stream.hpp"

namespace tilth {

class size_distribution {
 public:
  enum class kind { discrete, uniform, normal };

  /// One radius.
  static size_distribution constant(double radius) { return discrete({radius}, {1.0}); }
  /// Radii with relative weights (by count).
  static size_distribution discrete(std::vector<double> radii, std::vector<double> weights) {
    if (radii.empty() || radii.size() != weights.size())
      throw parameter_error("discrete size distribution", static_cast<double>(radii.size()),
                            "radii and weights of the same, non-zero length");
    for (double r : radii) check::positive("radius", r);
    for (double w : weights) check::non_negative("radius weight", w);
    const double total = std::accumulate(weights.begin(), weights.end(), 0.0);
    if (!(total > 0.0)) throw parameter_error("radius weights", total, "a positive sum");
    size_distribution d;
    d.kind_ = kind::discrete;
    d.radii_ = std::move(radii);
    for (double w : weights) d.cumulative_.push_back((d.cumulative_.empty() ? 0.0 : d.cumulative_.back()) + w / total);
    return d;
  }
  static size_distribution uniform(double low, double high) {
    check::positive("uniform radius low", low);
    if (!(high >= low)) throw parameter_error("uniform radius high", high, "[low, inf)");
    size_distribution d;
    d.kind_ = kind::uniform;
    d.low_ = low;
    d.high_ = high;
    return d;
  }
  /// Normal (mean, standard deviation) truncated to [low, high].
  static size_distribution normal(double mean, double deviation, double low, double high) {
    check::positive("normal radius mean", mean);
    check::positive("normal radius standard deviation", deviation);
    check::positive("normal radius low", low);
    if (!(high > low)) throw parameter_error("normal radius high", high, "(low, inf)");
    size_distribution d;
    d.kind_ = kind::normal;
    d.mean_ = mean;
    d.deviation_ = deviation;
    d.low_ = low;
    d.high_ = high;
    return d;
  }

  [[nodiscard]] double sample(random_stream& random) const {
    const double u = random.uniform();
    switch (kind_) {
      case kind::discrete: {
        const auto it = std::upper_bound(cumulative_.begin(), cumulative_.end(), u);
        return radii_[std::min<std::size_t>(static_cast<std::size_t>(it - cumulative_.begin()), radii_.size() - 1)];
      }
      case kind::uniform:
        return low_ + (high_ - low_) * u;
      case kind::normal: {
        const boost::math::normal_distribution<double> n(mean_, deviation_);
        const double a = boost::math::cdf(n, low_), b = boost::math::cdf(n, high_);
        return std::clamp(boost::math::quantile(n, std::clamp(a + (b - a) * u, 1e-300, 1.0 - 1e-16)), low_, high_);
      }
    }
    return low_;
  }
  [[nodiscard]] double largest() const {
    return kind_ == kind::discrete ? *std::max_element(radii_.begin(), radii_.end()) : high_;
  }

 private:
  kind kind_ = kind::discrete;
  std::vector<double> radii_, cumulative_;
  double low_ = 0.0, high_ = 0.0, mean_ = 0.0, deviation_ = 0.0;
};

}  // namespace tilth
