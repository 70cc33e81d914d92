#pragma once
// A direct shear curve and what it gives: the peak over the whole travel and the shear strength,
// the highest moving mean up to a displacement (docs/soil-model.md, "Direct shear").
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

namespace tilth {

struct soil_shear_point {
  double time = 0.0;           ///< s since the shear started
  double displacement = 0.0;   ///< m
  double shear_stress = 0.0;   ///< Pa, on the nominal area
  double normal_stress = 0.0;  ///< Pa, the lid's
  double lid_height = 0.0;     ///< m above the floor (dilation)
  std::size_t intact_bonds = 0;
  std::size_t straw_intact_bonds = 0;  ///< of a composite sample's straw (0 for the soil alone)

  template <class Archive>
  void checkpoint(Archive& a) {
    a(time, displacement, shear_stress, normal_stress, lid_height, intact_bonds, straw_intact_bonds);
  }
};

/// What a curve gives: its peak over the whole travel, and the shear strength by the rule of
/// soil_shear_setup::strength_displacement; both of the curve smoothed by a moving mean.
struct soil_shear_strength {
  double peak = 0.0, peak_displacement = 0.0;          ///< Pa, m
  double strength = 0.0, strength_displacement = 0.0;  ///< Pa, m (where the highest mean lies)
};

/// `smoothing` and `up_to` in metres of displacement; the points equally spaced in it.
inline soil_shear_strength shear_strength(const std::vector<soil_shear_point>& curve, double smoothing, double up_to) {
  soil_shear_strength r;
  if (curve.size() < 2) return r;
  const double spacing =
      (curve.back().displacement - curve.front().displacement) / static_cast<double>(curve.size() - 1);
  const auto window = std::clamp<std::size_t>(
      static_cast<std::size_t>(std::llround(smoothing / std::max(spacing, 1e-300))), 1, curve.size());
  double sum = 0.0;
  bool first = true, strength_found = false;
  for (std::size_t k = 0; k < curve.size(); ++k) {
    sum += curve[k].shear_stress;
    if (k >= window) sum -= curve[k - window].shear_stress;
    if (k + 1 < window) continue;
    const double mean = sum / static_cast<double>(window);
    const double at = 0.5 * (curve[k + 1 - window].displacement + curve[k].displacement);
    if (first || mean > r.peak) r.peak = mean, r.peak_displacement = at;
    if (at <= up_to && (!strength_found || mean > r.strength)) r.strength = mean, r.strength_displacement = at;
    first = false;
    strength_found = strength_found || at <= up_to;
  }
  return r;
}

}  // namespace tilth
