#pragma once
// What a clump's mass properties are: volume, mass, centre of mass, inertia and its principal
// axes, in the template's frame. mass_properties() (clump/mass_properties.hpp) computes them;
// the engine only reads them, so it includes this header and not the voxel integration with its
// eigen-solver (half of the engine header's compile time).
#include <Eigen/Core>

#include "tilth/core/vec3.hpp"

namespace tilth {

struct clump_mass_properties {
  double volume = 0.0, mass = 0.0;
  vec3 centre_of_mass = vec3::Zero();                            ///< in the template frame
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();             ///< about the centre of mass, template axes
  vec3 principal_moments = vec3::Zero();                         ///< I1 <= I2 <= I3
  Eigen::Matrix3d principal_axes = Eigen::Matrix3d::Identity();  ///< columns: the axes in the template frame
  double volume_error_estimate = 0.0;                            ///< |V(h) - V(2h)| / V(h)
};

}  // namespace tilth
