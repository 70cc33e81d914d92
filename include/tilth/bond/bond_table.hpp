#pragma once
// Parallel-bond parameters per pair of materials (a bond family: skin-skin, skin-pulp ...),
// EDEM "Hertz-Mindlin with Bonding" / Potyondy & Cundall (2004), docs/physics.md §4. SI units:
// stiffness per unit area in N/m^3 (Pa/m), strengths in Pa, radii in m.
#include <cmath>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "tilth/core/errors.hpp"
#include "tilth/core/parameter_checks.hpp"
#include "tilth/core/particle_store.hpp"

namespace tilth {

/// How a bond's radius R_B follows from the two spheres.
enum class bond_radius_rule {
  absolute,             ///< R_B = value (EDEM legacy "bonded disk radius")
  scale_of_smaller,     ///< R_B = value x min(r_i, r_j) (EDEM V2 "bonded disk scale", P&C lambda)
  contact_radius_mean,  ///< R_B = multiplier x (r_i + r_j)/2: the contact radius for equal spheres,
                        ///< the mean of the two contact radii otherwise (the straw study)
};

struct bond_parameters {
  std::string family;                      ///< a name for counts and events ("skin_skin")
  double normal_stiffness_per_area = 0.0;  ///< S_n, N/m^3
  double shear_stiffness_per_area = 0.0;   ///< S_t, N/m^3
  double critical_normal_stress = 0.0;     ///< sigma_c, Pa
  double critical_shear_stress = 0.0;      ///< tau_c, Pa
  bond_radius_rule radius_rule = bond_radius_rule::contact_radius_mean;
  double radius_value = 0.0;   ///< m (absolute) or scale (scale_of_smaller); unused otherwise
  double damping_ratio = 0.0;  ///< optional bond dashpots (off: EDEM has none)

  void validate() const {
    const std::string p = "bond " + (family.empty() ? std::string("family") : family);
    check::positive(p + ".normal_stiffness_per_area", normal_stiffness_per_area);
    check::positive(p + ".shear_stiffness_per_area", shear_stiffness_per_area);
    check::positive(p + ".critical_normal_stress", critical_normal_stress);
    check::positive(p + ".critical_shear_stress", critical_shear_stress);
    if (radius_rule != bond_radius_rule::contact_radius_mean) check::positive(p + ".radius_value", radius_value);
    check::non_negative(p + ".damping_ratio", damping_ratio);
  }
};

/// Symmetric table of bond families by material pair; pairs without an entry do not bond.
class bond_table {
 public:
  explicit bond_table(std::size_t materials = 0) : materials_(materials), index_(materials * materials, -1) {}

  /// The family of materials (a, b) = (b, a); returns its index.
  int set(material_id a, material_id b, bond_parameters p) {
    if (a >= materials_ || b >= materials_)
      throw parameter_error("bond material", static_cast<double>(std::max(a, b)),
                            "[0, " + std::to_string(materials_) + ")");
    if (p.family.empty()) p.family = "family_" + std::to_string(a) + "_" + std::to_string(b);
    p.validate();
    int& slot = index_[a * materials_ + b];
    if (slot < 0) {
      slot = static_cast<int>(families_.size());
      families_.push_back(p);
    } else {
      families_[static_cast<std::size_t>(slot)] = p;
    }
    index_[b * materials_ + a] = slot;
    return slot;
  }

  /// Family index of the pair, or -1.
  [[nodiscard]] int family(material_id a, material_id b) const {
    if (a >= materials_ || b >= materials_) return -1;
    return index_[a * materials_ + b];
  }
  [[nodiscard]] const bond_parameters& parameters(int family) const {
    return families_.at(static_cast<std::size_t>(family));
  }
  [[nodiscard]] std::size_t family_count() const noexcept { return families_.size(); }
  [[nodiscard]] std::size_t materials() const noexcept { return materials_; }

  /// R_B for spheres r_i, r_j of the family.
  [[nodiscard]] double bond_radius(int family, double r_i, double r_j, double contact_radius_multiplier) const {
    const bond_parameters& p = parameters(family);
    switch (p.radius_rule) {
      case bond_radius_rule::absolute:
        return p.radius_value;
      case bond_radius_rule::scale_of_smaller:
        return p.radius_value * std::min(r_i, r_j);
      case bond_radius_rule::contact_radius_mean:
        break;
    }
    return contact_radius_multiplier * 0.5 * (r_i + r_j);
  }

 private:
  std::size_t materials_;
  std::vector<int> index_;
  std::vector<bond_parameters> families_;
};

}  // namespace tilth
