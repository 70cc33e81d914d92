#pragma once
// Mass, centre of mass and inertia of a union of spheres (overlaps counted once), by voxel
// integration: the bounding box is cut into cells of edge h (`cells` along its longest edge),
// each cell centre inside any member counts its volume, and the inertia adds the cell's own
// h^2/6 term (Yade's scheme, docs/physics.md §5.1). The integration runs at h and at 2h; the
// relative change of the volume is reported as the error estimate. Principal axes by Eigen's
// self-adjoint eigen-solver, sorted I1 <= I2 <= I3, right-handed.
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

#include "tilth/clump/clump_mass_properties.hpp"
#include "tilth/clump/clump_template.hpp"
#include "tilth/core/errors.hpp"

namespace tilth {

namespace detail {
inline void voxel_integrate(const clump_template& t, double density, int cells, double& volume, vec3& com,
                            Eigen::Matrix3d& second) {
  vec3 lo = vec3::Constant(1e300), hi = vec3::Constant(-1e300);
  for (const auto& m : t.members) {
    lo = lo.cwiseMin(m.offset - vec3::Constant(m.radius));
    hi = hi.cwiseMax(m.offset + vec3::Constant(m.radius));
  }
  const double h = (hi - lo).maxCoeff() / cells;
  const Eigen::Vector3i n = ((hi - lo) / h).array().ceil().cast<int>().max(1);
  lo = 0.5 * (lo + hi) - 0.5 * h * n.cast<double>();  // the grid centred on the box keeps its symmetries
  double v = 0.0;
  vec3 first = vec3::Zero();
  Eigen::Matrix3d outer = Eigen::Matrix3d::Zero();
  const double cell_volume = h * h * h;
  for (int i = 0; i < n.x(); ++i)
    for (int j = 0; j < n.y(); ++j)
      for (int k = 0; k < n.z(); ++k) {
        const vec3 x = lo + h * vec3(i + 0.5, j + 0.5, k + 0.5);
        bool inside = false;
        for (const auto& m : t.members)
          if ((x - m.offset).squaredNorm() <= m.radius * m.radius) {
            inside = true;
            break;
          }
        if (!inside) continue;
        v += cell_volume;
        first += cell_volume * x;
        outer += cell_volume * (x * x.transpose());
      }
  volume = v;
  com = first / v;
  // Second moment about the centre of mass, including each cell's own h^2/12 per axis.
  second = density * (outer - v * com * com.transpose() + v * (h * h / 12.0) * Eigen::Matrix3d::Identity());
}
}  // namespace detail

inline clump_mass_properties mass_properties(const clump_template& t, double density, int cells = 160) {
  t.validate();
  check::positive("density", density);
  if (cells < 8 || cells > 2000) throw parameter_error("voxel cells", cells, "[8, 2000]");
  clump_mass_properties out;
  if (t.members.size() == 1) {  // exact
    const auto& m = t.members[0];
    out.volume = 4.0 / 3.0 * std::numbers::pi * m.radius * m.radius * m.radius;
    out.mass = density * out.volume;
    out.centre_of_mass = m.offset;
    out.inertia = 0.4 * out.mass * m.radius * m.radius * Eigen::Matrix3d::Identity();
  } else {
    double coarse_volume = 0.0;
    vec3 coarse_com;
    Eigen::Matrix3d coarse_second;
    detail::voxel_integrate(t, density, cells / 2, coarse_volume, coarse_com, coarse_second);
    Eigen::Matrix3d second;
    detail::voxel_integrate(t, density, cells, out.volume, out.centre_of_mass, second);
    out.mass = density * out.volume;
    out.volume_error_estimate = std::abs(out.volume - coarse_volume) / out.volume;
    out.inertia = second.trace() * Eigen::Matrix3d::Identity() - second;  // I = tr(S) 1 - S
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen(out.inertia);
  out.principal_moments = eigen.eigenvalues();  // ascending
  out.principal_axes = eigen.eigenvectors();
  if (out.principal_axes.determinant() < 0.0) out.principal_axes.col(2) *= -1.0;
  return out;
}

}  // namespace tilth
