#pragma once
// bond_lanes: the parallel-bond update (docs/physics.md §4.2) in lane form, one bond per SIMD
// lane, the way the engine's pair loop runs contacts (core/lane_vec3.hpp).
//
// parallel_bonds keeps its intact bonds as structure-of-arrays (bond_arrays) and runs them in
// batches of `bond_batch`: a scalar loop gathers the spheres' relative motion into the batch
// (bond_motion), then one straight loop over the batch, which the compiler vectorises, turns the
// stored shear force and bending moment with the pair, increments the bond's forces, tests
// failure and writes the forces for each end into bond_output. No branch depends on a bond:
// failure is a mask (the forces of a bond that fails are zero), damping and the first,
// motionless evaluation are template parameters.
//
// The turn about the normal by the mean spin theta uses cos and sin as polynomials in theta:
// exact to rounding for |theta| < 0.05 rad per step, relative error below 1e-13 at 0.5 rad (a
// sphere turning that far in one step has long failed the engine's stability checks).
// The turn that takes last step's normal a to this step's b is R v = c v + u x v + u (u.v)/(1 + c)
// with u = a x b, c = a.b: no square root, exact for a = b.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "tilth/core/inline.hpp"
#include "tilth/core/lane_vec3.hpp"

namespace tilth::detail {

/// Bonds per batch: the batch's gathered motion and its outputs stay in L1.
inline constexpr std::size_t bond_batch = 64;

/// The intact bonds, structure of arrays, in formation order. Constants are per bond (the
/// family's stiffness times the bond's section), so the lanes never look up a family.
struct bond_arrays {
  std::vector<std::uint32_t> i, j, formed_index;
  std::vector<std::int32_t> family;
  std::vector<double> radius, lever_fraction;  ///< R_B; r_i / (r_i + r_j)
  std::vector<double> axial_stiffness, shear_stiffness, twist_stiffness,
      bending_stiffness;                                                             ///< S_n A, S_t A, S_t J, S_n I
  std::vector<double> inverse_area, radius_over_inertia, radius_over_polar;          ///< 1/A, R/I, R/J
  std::vector<double> normal_strength, shear_strength;                               ///< sigma_c, tau_c
  std::vector<double> axial_damping, shear_damping, twist_damping, bending_damping;  ///< 2 zeta sqrt(m* k), per mode
  // State: F_n, F_t, M_n, M_t and the normal at the last update.
  std::vector<double> normal_force, twist_moment;
  std::vector<double> shear_x, shear_y, shear_z, bending_x, bending_y, bending_z, normal_x, normal_y, normal_z;

  [[nodiscard]] std::size_t size() const noexcept { return i.size(); }

  /// Applies f(vector) to every array (for resizing and compaction).
  template <class F>
  void for_each_array(F f) {
    f(i), f(j), f(formed_index), f(family), f(radius), f(lever_fraction);
    f(axial_stiffness), f(shear_stiffness), f(twist_stiffness), f(bending_stiffness);
    f(inverse_area), f(radius_over_inertia), f(radius_over_polar), f(normal_strength), f(shear_strength);
    f(axial_damping), f(shear_damping), f(twist_damping), f(bending_damping);
    f(normal_force), f(twist_moment), f(shear_x), f(shear_y), f(shear_z);
    f(bending_x), f(bending_y), f(bending_z), f(normal_x), f(normal_y), f(normal_z);
  }
};

/// What one batch reads of its spheres: relative position, velocity and both spins.
struct bond_motion {
  alignas(64) double dx[bond_batch], dy[bond_batch], dz[bond_batch];  ///< x_i - x_j
  alignas(64) double vx[bond_batch], vy[bond_batch], vz[bond_batch];  ///< v_i - v_j
  alignas(64) double wix[bond_batch], wiy[bond_batch], wiz[bond_batch];
  alignas(64) double wjx[bond_batch], wjy[bond_batch], wjz[bond_batch];
};

/// Per intact bond end - slot k is bond k's end at i, slot n + k its end at j (n intact bonds) -
/// the force and torque on that end's sphere; per bond, the failure test (broken 1 or 0, with
/// the stresses that decided it). A sphere sums its ends' slots without knowing which end it is.
struct bond_output {
  std::vector<double> force_x, force_y, force_z, torque_x, torque_y, torque_z;  ///< 2n slots
  std::vector<double> broken, normal_stress, shear_stress;                      ///< n
  std::size_t bonds = 0;

  void resize(std::size_t n) {
    bonds = n;
    for (auto* v : {&force_x, &force_y, &force_z, &torque_x, &torque_y, &torque_z}) v->resize(2 * n);
    for (auto* v : {&broken, &normal_stress, &shear_stress}) v->resize(n);
  }
};

/// The settings of the lanes as numbers (a select on a loop-invariant bool would not vectorise).
struct bond_lane_settings {
  double time_step = 0.0;
  double signed_tension = 1.0;  ///< 1: sigma from -F_n (P&C); 0: from |F_n| (LIGGGHTS)
};

TILTH_INLINE lane_vec3 lane_at(const double* x, const double* y, const double* z, std::size_t k) {
  return {x[k], y[k], z[k]};
}
TILTH_INLINE void store_at(double* x, double* y, double* z, std::size_t k, const lane_vec3& v) {
  x[k] = v.x;
  y[k] = v.y;
  z[k] = v.z;
}
TILTH_INLINE double lane_abs(double x) { return x < 0.0 ? -x : x; }

/// Updates bonds [first, first + count) of `b` (count <= bond_batch) from the gathered motion
/// `m` (lane k is bond first + k) and writes their outputs at the same indices of `out`.
/// Moved: false for the first evaluation of a run (no motion: forces from the stored state).
template <bool Moved, bool Damped>
void update_bond_lanes(bond_arrays& b, const bond_motion& m, bond_output& out, std::size_t first, std::size_t count,
                       bond_lane_settings s) {
  opaque_to_optimiser(s);
  const double dt = s.time_step, signed_weight = s.signed_tension;
  const double* __restrict lf = b.lever_fraction.data() + first;
  const double* __restrict kn = b.axial_stiffness.data() + first;
  const double* __restrict ks = b.shear_stiffness.data() + first;
  const double* __restrict kt = b.twist_stiffness.data() + first;
  const double* __restrict kb = b.bending_stiffness.data() + first;
  const double* __restrict inv_area = b.inverse_area.data() + first;
  const double* __restrict r_over_i = b.radius_over_inertia.data() + first;
  const double* __restrict r_over_j = b.radius_over_polar.data() + first;
  const double* __restrict sigma_c = b.normal_strength.data() + first;
  const double* __restrict tau_c = b.shear_strength.data() + first;
  const double* __restrict cn = b.axial_damping.data() + first;
  const double* __restrict cs = b.shear_damping.data() + first;
  const double* __restrict ct = b.twist_damping.data() + first;
  const double* __restrict cb = b.bending_damping.data() + first;
  double* __restrict fn_state = b.normal_force.data() + first;
  double* __restrict mt_state = b.twist_moment.data() + first;
  double* __restrict sx = b.shear_x.data() + first;
  double* __restrict sy = b.shear_y.data() + first;
  double* __restrict sz = b.shear_z.data() + first;
  double* __restrict bx = b.bending_x.data() + first;
  double* __restrict by = b.bending_y.data() + first;
  double* __restrict bz = b.bending_z.data() + first;
  double* __restrict nx = b.normal_x.data() + first;
  double* __restrict ny = b.normal_y.data() + first;
  double* __restrict nz = b.normal_z.data() + first;
  const std::size_t j_end = out.bonds + first;
  double* __restrict fix = out.force_x.data() + first;
  double* __restrict fiy = out.force_y.data() + first;
  double* __restrict fiz = out.force_z.data() + first;
  double* __restrict fjx = out.force_x.data() + j_end;
  double* __restrict fjy = out.force_y.data() + j_end;
  double* __restrict fjz = out.force_z.data() + j_end;
  double* __restrict tix = out.torque_x.data() + first;
  double* __restrict tiy = out.torque_y.data() + first;
  double* __restrict tiz = out.torque_z.data() + first;
  double* __restrict tjx = out.torque_x.data() + j_end;
  double* __restrict tjy = out.torque_y.data() + j_end;
  double* __restrict tjz = out.torque_z.data() + j_end;
  double* __restrict broken = out.broken.data() + first;
  double* __restrict sigma_out = out.normal_stress.data() + first;
  double* __restrict tau_out = out.shear_stress.data() + first;
  TILTH_NO_ALIAS_LOOP
  for (std::size_t k = 0; k < count; ++k) {
    const lane_vec3 d = lane_at(m.dx, m.dy, m.dz, k);
    const double distance = std::sqrt(squared_norm(d));
    const lane_vec3 n = d * (1.0 / distance);  // one division, not three
    const lane_vec3 old_normal = lane_at(nx, ny, nz, k);
    // The step's motion is resolved in the mid-step frame (a pair that only turns is not stretched).
    lane_vec3 mid = n;
    if constexpr (Moved) {
      const lane_vec3 sum = old_normal + n;
      mid = sum * (1.0 / std::sqrt(squared_norm(sum)));
    }
    const double lever_i = distance * lf[k], lever_j = distance - lever_i;
    const lane_vec3 wi = lane_at(m.wix, m.wiy, m.wiz, k), wj = lane_at(m.wjx, m.wjy, m.wjz, k);
    const lane_vec3 v = lane_at(m.vx, m.vy, m.vz, k);
    const double v_n = dot(v, mid);
    const lane_vec3 v_t = v - v_n * mid + cross(mid, lever_i * wi + lever_j * wj);
    const lane_vec3 w = wi - wj;
    const double w_n = dot(w, mid);
    const lane_vec3 w_t = w - w_n * mid;
    lane_vec3 shear = lane_at(sx, sy, sz, k), bending = lane_at(bx, by, bz, k);
    double normal_force = fn_state[k], twist_moment = mt_state[k];
    if constexpr (Moved) {
      // Turn the stored tangential vectors with the pair: old normal to new, then about the
      // new normal by the mean spin.
      const lane_vec3 u = cross(old_normal, n);
      const double c = dot(old_normal, n), inverse_one_plus_c = 1.0 / (1.0 + c);
      const double theta = 0.5 * dot(wi + wj, mid) * dt, t2 = theta * theta;
      // Multiplications by the reciprocals (constants): a division is 4-8 times the cost in a lane.
      const double sin_theta =
          theta *
          (1.0 - t2 * (1.0 / 6.0) *
                     (1.0 - t2 * (1.0 / 20.0) *
                                (1.0 - t2 * (1.0 / 42.0) * (1.0 - t2 * (1.0 / 72.0) * (1.0 - t2 * (1.0 / 110.0))))));
      const double one_minus_cos =
          0.5 * t2 *
          (1.0 - t2 * (1.0 / 12.0) *
                     (1.0 - t2 * (1.0 / 30.0) *
                                (1.0 - t2 * (1.0 / 56.0) * (1.0 - t2 * (1.0 / 90.0) * (1.0 - t2 * (1.0 / 132.0))))));
      const auto turn = [&](const lane_vec3& x) TILTH_LAMBDA_INLINE {
        const lane_vec3 a = c * x + cross(u, x) + (dot(u, x) * inverse_one_plus_c) * u;
        // No projection onto the bond's plane here: the one after the increments below removes
        // the normal part of the sum (a projection is linear and idempotent).
        return (1.0 - one_minus_cos) * a + sin_theta * cross(n, a) + (dot(n, a) * one_minus_cos) * n;
      };
      shear = turn(shear);
      bending = turn(bending);
      normal_force -= kn[k] * v_n * dt;
      shear = shear - (ks[k] * dt) * v_t;
      twist_moment -= kt[k] * w_n * dt;
      bending = bending - (kb[k] * dt) * w_t;
      shear = shear - dot(shear, n) * n;
      bending = bending - dot(bending, n) * n;
      fn_state[k] = normal_force;
      mt_state[k] = twist_moment;
      store_at(sx, sy, sz, k, shear);
      store_at(bx, by, bz, k, bending);
      store_at(nx, ny, nz, k, n);
    }
    // Failure: a mask, not a branch.
    const double axial = signed_weight * -normal_force + (1.0 - signed_weight) * lane_abs(normal_force);
    const double sigma = axial * inv_area[k] + std::sqrt(squared_norm(bending)) * r_over_i[k];
    const double tau = std::sqrt(squared_norm(shear)) * inv_area[k] + lane_abs(twist_moment) * r_over_j[k];
    const double fails = ((sigma >= sigma_c[k]) | (tau >= tau_c[k])) ? 1.0 : 0.0;
    lane_vec3 force = normal_force * n + shear, twist = twist_moment * n;
    if constexpr (Damped) {
      force = force - (cn[k] * v_n) * n - cs[k] * v_t;
      twist = twist - (ct[k] * w_n) * n;
      bending = bending - cb[k] * w_t;
    }
    const lane_vec3 tangential = force - dot(force, n) * n;
    const double keep = 1.0 - fails;
    const lane_vec3 arm_torque = cross(n, tangential);
    const lane_vec3 applied = keep * force;
    store_at(fix, fiy, fiz, k, applied);
    store_at(fjx, fjy, fjz, k, -applied);
    store_at(tix, tiy, tiz, k, keep * (twist + bending - lever_i * arm_torque));
    store_at(tjx, tjy, tjz, k, keep * (-lever_j * arm_torque - twist - bending));
    broken[k] = fails;
    sigma_out[k] = sigma;
    tau_out[k] = tau;
  }
}

}  // namespace tilth::detail
