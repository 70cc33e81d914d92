#pragma once
// Vector and rotation aliases over Eigen: one place decides the linear-algebra types.
#include <Eigen/Core>
#include <Eigen/Geometry>

namespace tilth {

using vec3 = Eigen::Vector3d;
using mat3 = Eigen::Matrix3d;
using quat = Eigen::Quaterniond;

}  // namespace tilth
