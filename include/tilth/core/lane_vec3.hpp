#pragma once
// lane_vec3: three doubles held by value, for contact math that the compiler runs across
// contacts, one contact per SIMD lane (the engine's pair loop, simulation.hpp).
//
// Why not vec3 (Eigen): GCC's loop vectoriser cannot turn a batch of contacts into lanes when
// the math goes through Eigen's fixed-size objects (measured with g++ 12 -fopt-info-vec: they
// are built through memory, "evolution of base is not affine", and written with 2-wide SSE
// packets). Plain doubles in registers vectorise 4-wide under AVX2. Outside the hot loops
// the two convert freely (to_lane, to_vec3).
#include <array>
#include <cstddef>
#include <limits>

#include "tilth/core/inline.hpp"
#include "tilth/core/vec3.hpp"

namespace tilth {

struct lane_vec3 {
  double x = 0.0, y = 0.0, z = 0.0;
};

TILTH_INLINE lane_vec3 operator+(const lane_vec3& a, const lane_vec3& b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
TILTH_INLINE lane_vec3 operator-(const lane_vec3& a, const lane_vec3& b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
TILTH_INLINE lane_vec3 operator-(const lane_vec3& a) { return {-a.x, -a.y, -a.z}; }
TILTH_INLINE lane_vec3 operator*(double s, const lane_vec3& a) { return {s * a.x, s * a.y, s * a.z}; }
TILTH_INLINE lane_vec3 operator*(const lane_vec3& a, double s) { return {a.x * s, a.y * s, a.z * s}; }
TILTH_INLINE lane_vec3 operator/(const lane_vec3& a, double s) { return {a.x / s, a.y / s, a.z / s}; }
TILTH_INLINE double dot(const lane_vec3& a, const lane_vec3& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
TILTH_INLINE double squared_norm(const lane_vec3& a) { return dot(a, a); }
TILTH_INLINE lane_vec3 cross(const lane_vec3& a, const lane_vec3& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
/// `condition ? a : b` per component: a select, not a branch, so a loop over lanes stays straight.
TILTH_INLINE lane_vec3 select(bool condition, const lane_vec3& a, const lane_vec3& b) {
  return {condition ? a.x : b.x, condition ? a.y : b.y, condition ? a.z : b.z};
}

// A law's settings in the lane forms are numbers, applied by exact arithmetic: GCC 12's
// vectoriser rejects a select on a loop-invariant bool. Each part turns its settings into a
// lane_settings struct once (settings_for_lanes), and the engine hides their values from the
// optimiser (opaque_to_optimiser), which would otherwise fold them back into selects.
/// 0 when `on`, -inf when not: max(x, y + offset_unless_off(on)) is max(x, y) on, x off (x, y finite).
TILTH_INLINE double offset_unless_off(bool on) { return on ? 0.0 : -std::numeric_limits<double>::infinity(); }
/// 1 when `on`, 0 when not: weight a + (1 - weight) b is a or b, exactly, for finite a and b.
TILTH_INLINE double weight_of(bool on) { return on ? 1.0 : 0.0; }
TILTH_INLINE lane_vec3 blend(double weight, const lane_vec3& a, const lane_vec3& b) {
  return weight * a + (1.0 - weight) * b;
}

/// Makes the compiler forget what it knows of `value` (a settings struct), at no cost.
template <class T>
TILTH_INLINE void opaque_to_optimiser(T& value) {
#if defined(__GNUC__) || defined(__clang__)
  asm volatile("" : : "r"(&value) : "memory");
#else
  (void)value;
#endif
}

/// A part's contact history in lane form: N vectors (the engine keeps each as three arrays
/// across a batch of contacts, which the vectoriser reads as lanes).
template <std::size_t N>
using lane_vectors = std::array<lane_vec3, N>;

TILTH_INLINE lane_vec3 to_lane(const vec3& v) { return {v[0], v[1], v[2]}; }
TILTH_INLINE vec3 to_vec3(const lane_vec3& v) { return vec3(v.x, v.y, v.z); }

}  // namespace tilth
