#pragma once
// orientation_lanes: the clumps' orientation update (docs/physics.md §5.2: LIGGGHTS/LAMMPS'
// Richardson iteration) in lane form, one clump per SIMD lane, as the bond update runs bonds
// (bond/bond_lanes.hpp).
//
// One clump's update is a chain of dependent steps (rotation matrix, rate, a normalised
// quaternion, and again): run one clump at a time it waits on the latency of each square root and
// division. Gathered into a batch of clumps, the same arithmetic runs as a straight loop that the
// compiler vectorises, and the clumps of a batch hide each other's latency. rigid_body's own
// advance_orientation calls the same function on one clump: one formula for both.
#include <cmath>
#include <cstddef>

#include "tilth/core/inline.hpp"

namespace tilth::detail {

/// Clumps per batch: the batch's arrays stay in L1.
inline constexpr std::size_t orientation_batch_size = 64;

/// What a batch reads and writes: the orientation q (body -> space, updated in place), the
/// angular momentum L in space and I^-1 in the body frame (zero where a moment is zero); out,
/// the rotation matrix R(q) (row-major) and the spin w of the orientation at the end.
struct orientation_batch {
  static constexpr std::size_t n = orientation_batch_size;
  alignas(64) double qw[n], qx[n], qy[n], qz[n];
  alignas(64) double lx[n], ly[n], lz[n];
  alignas(64) double ix[n], iy[n], iz[n];
  alignas(64) double r00[n], r01[n], r02[n], r10[n], r11[n], r12[n], r20[n], r21[n], r22[n];
  alignas(64) double wx[n], wy[n], wz[n];
};

/// R(q), as Eigen's Quaternion::toRotationMatrix writes it.
struct rotation_lane {
  double r00, r01, r02, r10, r11, r12, r20, r21, r22;
};
TILTH_INLINE rotation_lane rotation_of(double qw, double qx, double qy, double qz) {
  const double tx = 2.0 * qx, ty = 2.0 * qy, tz = 2.0 * qz;
  const double twx = tx * qw, twy = ty * qw, twz = tz * qw;
  const double txx = tx * qx, txy = ty * qx, txz = tz * qx;
  const double tyy = ty * qy, tyz = tz * qy, tzz = tz * qz;
  return {1.0 - (tyy + tzz), txy - twz, txz + twy, txy + twz,        1.0 - (txx + tzz),
          tyz - twx,         txz - twy, tyz + twx, 1.0 - (txx + tyy)};
}

/// w = R I^-1 R^T L.
TILTH_INLINE void rate_of(const rotation_lane& r, double lx, double ly, double lz, double ix, double iy, double iz,
                          double& wx, double& wy, double& wz) {
  const double bx = (r.r00 * lx + r.r10 * ly + r.r20 * lz) * ix;
  const double by = (r.r01 * lx + r.r11 * ly + r.r21 * lz) * iy;
  const double bz = (r.r02 * lx + r.r12 * ly + r.r22 * lz) * iz;
  wx = r.r00 * bx + r.r01 * by + r.r02 * bz;
  wy = r.r10 * bx + r.r11 * by + r.r12 * bz;
  wz = r.r20 * bx + r.r21 * by + r.r22 * bz;
}

/// w = R(q) I^-1 R(q)^T L.
TILTH_INLINE void body_rate(double qw, double qx, double qy, double qz, double lx, double ly, double lz, double ix,
                            double iy, double iz, double& wx, double& wy, double& wz) {
  rate_of(rotation_of(qw, qx, qy, qz), lx, ly, lz, ix, iy, iz, wx, wy, wz);
}

/// q + h/2 (0, w) q, normalised (one reciprocal square root).
TILTH_INLINE void turned(double qw, double qx, double qy, double qz, double wx, double wy, double wz, double h,
                         double& ow, double& ox, double& oy, double& oz) {
  const double s = 0.5 * h;
  const double dw = -(wx * qx + wy * qy + wz * qz);
  const double dx = qw * wx + (wy * qz - wz * qy);
  const double dy = qw * wy + (wz * qx - wx * qz);
  const double dz = qw * wz + (wx * qy - wy * qx);
  const double nw = qw + s * dw, nx = qx + s * dx, ny = qy + s * dy, nz = qz + s * dz;
  const double scale = 1.0 / std::sqrt(nw * nw + nx * nx + ny * ny + nz * nz);
  ow = nw * scale, ox = nx * scale, oy = ny * scale, oz = nz * scale;
}

/// One clump's orientation a full step dt on (q in place):
///   q_full = |q + dt/2 w(q) q|, q_half = |q + dt/4 w(q) q|, q_half = |q_half + dt/4 w(q_half) q_half|,
///   q = |2 q_half - q_full|.
TILTH_INLINE void advance_orientation_lane(double& qw, double& qx, double& qy, double& qz, double lx, double ly,
                                           double lz, double ix, double iy, double iz, double dt) {
  double wx, wy, wz;
  body_rate(qw, qx, qy, qz, lx, ly, lz, ix, iy, iz, wx, wy, wz);
  double fw, fx, fy, fz, hw, hx, hy, hz;
  turned(qw, qx, qy, qz, wx, wy, wz, dt, fw, fx, fy, fz);
  turned(qw, qx, qy, qz, wx, wy, wz, 0.5 * dt, hw, hx, hy, hz);
  body_rate(hw, hx, hy, hz, lx, ly, lz, ix, iy, iz, wx, wy, wz);
  turned(hw, hx, hy, hz, wx, wy, wz, 0.5 * dt, hw, hx, hy, hz);
  const double nw = 2.0 * hw - fw, nx = 2.0 * hx - fx, ny = 2.0 * hy - fy, nz = 2.0 * hz - fz;
  const double scale = 1.0 / std::sqrt(nw * nw + nx * nx + ny * ny + nz * nz);
  qw = nw * scale, qx = nx * scale, qy = ny * scale, qz = nz * scale;
}

/// Clumps [0, count) of the batch (count <= orientation_batch_size): the orientation a step dt
/// on if Advance, then R and w of the orientation.
template <bool Advance>
void advance_orientations(orientation_batch& b, std::size_t count, double dt) {
  TILTH_NO_ALIAS_LOOP
  for (std::size_t k = 0; k < count; ++k) {
    if constexpr (Advance)
      advance_orientation_lane(b.qw[k], b.qx[k], b.qy[k], b.qz[k], b.lx[k], b.ly[k], b.lz[k], b.ix[k], b.iy[k], b.iz[k],
                               dt);
    const rotation_lane r = rotation_of(b.qw[k], b.qx[k], b.qy[k], b.qz[k]);
    b.r00[k] = r.r00, b.r01[k] = r.r01, b.r02[k] = r.r02;
    b.r10[k] = r.r10, b.r11[k] = r.r11, b.r12[k] = r.r12;
    b.r20[k] = r.r20, b.r21[k] = r.r21, b.r22[k] = r.r22;
    rate_of(r, b.lx[k], b.ly[k], b.lz[k], b.ix[k], b.iy[k], b.iz[k], b.wx[k], b.wy[k], b.wz[k]);
  }
}

}  // namespace tilth::detail
