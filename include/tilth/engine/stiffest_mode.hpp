#pragma once
// The stiffest vibration mode of the contacts as they stand, and the step it allows
// (docs/physics.md §6, "A loaded bed"). Every free sphere and every rigid body is a block of six
// degrees of freedom (translation u, rotation theta); a contact moves its point on each side by
// u + theta x r (r: the contact point's arm from the block's centre of mass) and answers the
// relative displacement d with k_n (n.d) n + k_t (d - (n.d) n), the Hertz and Mindlin tangent
// stiffnesses; its dashpots answer the velocity alike with c_n and c_t. The largest omega^2 of
// K x = omega^2 M x comes from power iteration in the mass inner product, the mode's damping
// ratio from zeta = x.C x / (2 omega x.M x), and the central-difference (velocity Verlet) step
// from the damped central-difference bound dt <= 2 (sqrt(1 + zeta^2) - zeta) / omega (as quoted
// from Belytschko, Liu & Moran 2000, ch. 6; the engine's threshold is measured against it in
// validation/stability_test.cpp).
// A clump turns under a contact on any member, so its rotations, which a per-sphere estimate
// of the normal modes misses, are in the count.
#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "tilth/core/vec3.hpp"

namespace tilth::engine {

/// A free sphere or a rigid body, its inertia in the space frame.
struct mode_block {
  double mass = 0.0;
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d inverse_inertia = Eigen::Matrix3d::Zero();
};

/// One touching contact between blocks a and b (b = mode_contact::wall for a fixed partner).
struct mode_contact {
  static constexpr std::uint32_t wall = 0xffffffffu;
  std::uint32_t a = 0, b = wall;
  vec3 arm_a = vec3::Zero(), arm_b = vec3::Zero();  ///< contact point from each block's centre of mass
  vec3 normal = vec3::UnitZ();                      ///< unit
  double normal_stiffness = 0.0, tangential_stiffness = 0.0;
  double normal_damping = 0.0, tangential_damping = 0.0;
};

struct stiffest_mode {
  double angular_frequency = 0.0;  ///< omega of the stiffest mode, rad/s (0: no contact)
  double damping_ratio = 0.0;      ///< its zeta
  /// 2 (sqrt(1 + zeta^2) - zeta) / omega; infinity without contacts.
  double critical_time_step = std::numeric_limits<double>::infinity();
  int iterations = 0;
  std::size_t block = 0;      ///< the block that moves most in the mode (mass-weighted)
  vec3 where = vec3::Zero();  ///< its centre of mass (filled by simulation::stiffest_mode)

  template <class Archive>
  void checkpoint(Archive& a) {
    a(angular_frequency, damping_ratio, critical_time_step, iterations, block, where);
  }
};

/// A vector over the blocks, six entries each (translation, rotation): a mode's shape.
using mode_shape = std::vector<Eigen::Matrix<double, 6, 1>>;

namespace detail {

using block_vectors = mode_shape;

/// y = K x (stiffness: true) or C x (the dashpots), summed over the contacts.
inline void apply_contacts(const std::vector<mode_contact>& contacts, bool stiffness, const block_vectors& x,
                           block_vectors& y) {
  for (auto& v : y) v.setZero();
  for (const mode_contact& c : contacts) {
    const auto& xa = x[c.a];
    vec3 d = xa.head<3>() + vec3(xa.tail<3>()).cross(c.arm_a);
    if (c.b != mode_contact::wall) {
      const auto& xb = x[c.b];
      d -= xb.head<3>() + vec3(xb.tail<3>()).cross(c.arm_b);
    }
    const double along = c.normal.dot(d);
    const double kn = stiffness ? c.normal_stiffness : c.normal_damping;
    const double kt = stiffness ? c.tangential_stiffness : c.tangential_damping;
    const vec3 f = kn * along * c.normal + kt * (d - along * c.normal);
    y[c.a].head<3>() += f;
    y[c.a].tail<3>() += c.arm_a.cross(f);
    if (c.b != mode_contact::wall) {
      y[c.b].head<3>() -= f;
      y[c.b].tail<3>() -= c.arm_b.cross(f);
    }
  }
}

inline double mass_product(const std::vector<mode_block>& blocks, const block_vectors& x, const block_vectors& y) {
  double s = 0.0;
  for (std::size_t k = 0; k < blocks.size(); ++k)
    s += blocks[k].mass * x[k].head<3>().dot(y[k].head<3>()) +
         vec3(x[k].tail<3>()).dot(blocks[k].inertia * vec3(y[k].tail<3>()));
  return s;
}

inline double plain_product(const block_vectors& x, const block_vectors& y) {
  double s = 0.0;
  for (std::size_t k = 0; k < x.size(); ++k) s += x[k].dot(y[k]);
  return s;
}

}  // namespace detail

/// Power iteration for the stiffest mode; stops when omega^2 changes by less than `tolerance`
/// (relative) over 20 iterations, or after `max_iterations`. It starts from `warm` when that has
/// one entry per block (the last search's shape: a slowly changing bed then converges in a few
/// dozen iterations), else from a fixed vector (a hash of the index), so the estimate is
/// reproducible; `warm`, when given, receives the shape found. Blocks without a contact do not
/// take part.
inline stiffest_mode find_stiffest_mode(const std::vector<mode_block>& blocks,
                                        const std::vector<mode_contact>& contacts, int max_iterations = 5000,
                                        double tolerance = 1e-7, mode_shape* warm = nullptr) {
  stiffest_mode result;
  if (contacts.empty()) return result;
  const std::size_t n = blocks.size();
  std::vector<char> touched(n, 0);
  for (const mode_contact& c : contacts) {
    touched[c.a] = 1;
    if (c.b != mode_contact::wall) touched[c.b] = 1;
  }
  detail::block_vectors x(n), y(n);
  const bool from_warm = warm && warm->size() == n;
  double warm_scale = 0.0;  // 1e-3 of the warm shape's rms entry
  if (from_warm) {
    for (const auto& v : *warm) warm_scale += v.squaredNorm();
    warm_scale = 1e-3 * std::sqrt(warm_scale / static_cast<double>(6 * n));
  }
  for (std::size_t k = 0; k < n; ++k)
    for (int d = 0; d < 6; ++d) {
      std::uint64_t h = (k * 6 + static_cast<std::uint64_t>(d) + 1) * 0x9E3779B97F4A7C15ull;
      h ^= h >> 31;
      // A little of the fixed vector joins the warm start, so a mode that was not excited
      // before (a new contact) can still grow.
      const double fixed = static_cast<double>(h % 2001) / 1000.0 - 1.0;
      x[k][d] = !touched[k] ? 0.0 : from_warm ? (*warm)[k][d] + warm_scale * fixed : fixed;
    }
  double omega_squared = 0.0, previous = 0.0;
  for (int it = 1; it <= max_iterations; ++it) {
    detail::apply_contacts(contacts, true, x, y);
    // omega^2 by the Rayleigh quotient x.K x / x.M x; the next iterate M^-1 K x, normalised.
    omega_squared = detail::plain_product(x, y) / detail::mass_product(blocks, x, x);
    for (std::size_t k = 0; k < n; ++k) {
      x[k].head<3>() = y[k].head<3>() / blocks[k].mass;
      x[k].tail<3>() = blocks[k].inverse_inertia * vec3(y[k].tail<3>());
    }
    const double norm = std::sqrt(detail::mass_product(blocks, x, x));
    if (!(norm > 0.0)) break;
    for (auto& v : x) v /= norm;
    result.iterations = it;
    if (it % 20 == 0) {
      if (std::abs(omega_squared - previous) <= tolerance * omega_squared) break;
      previous = omega_squared;
    }
  }
  if (warm) *warm = x;
  detail::apply_contacts(contacts, true, x, y);
  const double mass_norm = detail::mass_product(blocks, x, x);
  omega_squared = std::max(omega_squared, detail::plain_product(x, y) / mass_norm);
  detail::apply_contacts(contacts, false, x, y);
  const double damping = detail::plain_product(x, y) / mass_norm;  // x.C x / x.M x = 2 zeta omega
  if (!(omega_squared > 0.0)) return result;
  double most = -1.0;
  for (std::size_t k = 0; k < n; ++k) {
    const double e = blocks[k].mass * x[k].head<3>().squaredNorm() +
                     vec3(x[k].tail<3>()).dot(blocks[k].inertia * vec3(x[k].tail<3>()));
    if (e > most) {
      most = e;
      result.block = k;
    }
  }
  result.angular_frequency = std::sqrt(omega_squared);
  result.damping_ratio = 0.5 * damping / result.angular_frequency;
  const double z = result.damping_ratio;
  result.critical_time_step = 2.0 * (std::sqrt(1.0 + z * z) - z) / result.angular_frequency;
  return result;
}

}  // namespace tilth::engine
