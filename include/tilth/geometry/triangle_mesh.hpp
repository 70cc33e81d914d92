#pragma once
// Triangle-mesh walls. Vertices are welded (within a tolerance) so that triangles sharing an
// edge or a vertex share its id; validation refuses non-finite coordinates, degenerate
// triangles (area below tolerance^2), edges used by more than two triangles and neighbours
// with opposite orientation.
//
// Sphere-triangle contact (Ericson, Real-Time Collision Detection §5.1.5): the closest point
// of each triangle and its region - face, edge or vertex. Two-sided: the normal points from
// the closest point to the sphere centre. Features have global ids so that a shared edge or
// vertex is one contact. An edge or vertex contact is a ghost, and dropped, when a triangle
// next to that edge or vertex comes closer to the centre than it: the sphere's nearest
// approach to that region lies inside the neighbour (a face, or an edge in its interior), and
// the shared boundary is just the rim of the same contact patch seen from the other triangle.
// So a sphere rolling over a flat mesh sees exactly one contact everywhere - the plane's - and
// a sphere on a convex edge sees the edge once; two faces meeting in a concave corner are two
// contacts, as they should be.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "tilth/core/errors.hpp"
#include "tilth/core/vec3.hpp"
#include "tilth/geometry/surface_contact.hpp"

namespace tilth {

class triangle_mesh {
 public:
  using triangle = std::array<vec3, 3>;

  /// Builds the mesh from triangle corners; `weld` merges vertices closer than it (m).
  static triangle_mesh from_triangles(const std::vector<triangle>& corners, double weld = 1e-9,
                                      const std::string& what = "mesh") {
    if (corners.empty()) throw parameter_error(what + " triangles", 0.0, "at least one triangle");
    if (!(weld > 0.0)) throw parameter_error(what + " weld tolerance", weld, "(0, inf)");
    triangle_mesh m;
    std::map<std::array<long long, 3>, std::uint32_t> index;
    auto vertex_id = [&](const vec3& x) {
      const std::array<long long, 3> key{std::llround(x.x() / weld), std::llround(x.y() / weld),
                                         std::llround(x.z() / weld)};
      const auto it = index.find(key);
      if (it != index.end()) return it->second;
      const auto id = static_cast<std::uint32_t>(m.vertices_.size());
      m.vertices_.push_back(x);
      index.emplace(key, id);
      return id;
    };
    for (std::size_t t = 0; t < corners.size(); ++t) {
      for (const vec3& c : corners[t])
        if (!c.allFinite())
          throw parameter_error(what + " triangle " + std::to_string(t), "a non-finite vertex", "finite coordinates");
      const vec3 area2 = (corners[t][1] - corners[t][0]).cross(corners[t][2] - corners[t][0]);
      if (!(area2.norm() > weld * weld))
        throw parameter_error(what + " triangle " + std::to_string(t), "degenerate (zero area)",
                              "triangles with three distinct, non-collinear corners");
      std::array<std::uint32_t, 3> v{vertex_id(corners[t][0]), vertex_id(corners[t][1]), vertex_id(corners[t][2])};
      if (v[0] == v[1] || v[1] == v[2] || v[0] == v[2])
        throw parameter_error(what + " triangle " + std::to_string(t), "two corners welded together",
                              "corners further apart than the weld tolerance");
      m.triangles_.push_back(v);
    }
    m.build_topology(what);
    return m;
  }

  [[nodiscard]] const std::vector<vec3>& vertices() const noexcept { return vertices_; }
  [[nodiscard]] const std::vector<std::array<std::uint32_t, 3>>& triangles() const noexcept { return triangles_; }
  [[nodiscard]] std::size_t edge_count() const noexcept { return edges_.size(); }
  [[nodiscard]] std::size_t feature_count() const noexcept {
    return triangles_.size() + edges_.size() + vertices_.size();
  }

  /// The vertices (what a motion changes) through a checkpoint archive (io/checkpoint.hpp);
  /// the topology is the program's, checked by its size.
  template <class Archive>
  void checkpoint(Archive& a) {
    a.expect("mesh triangles", triangles_.size());
    a.expect("mesh vertices", vertices_.size());
    a(vertices_);
  }

  /// Moves every vertex rigidly: x -> centre + R (x - centre) + shift.
  void transform(const Eigen::Matrix3d& rotation, const vec3& centre, const vec3& shift) {
    for (vec3& x : vertices_) x = centre + rotation * (x - centre) + shift;
  }

  [[nodiscard]] std::pair<vec3, vec3> bounds() const {
    vec3 lo = vec3::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
    for (const vec3& x : vertices_) {
      lo = lo.cwiseMin(x);
      hi = hi.cwiseMax(x);
    }
    return {lo, hi};
  }

  /// The contacts of a sphere at `centre` whose surface comes within `reach` of the mesh,
  /// without double counting (see the header). Appends to `out`.
  void contacts(const vec3& centre, double reach, std::vector<mesh_contact>& out) const {
    scratch_.clear();
    near_.clear();
    for (std::uint32_t t = 0; t < triangles_.size(); ++t) {
      const auto& v = triangles_[t];
      const vec3 a = vertices_[v[0]], b = vertices_[v[1]], c = vertices_[v[2]];
      // Cheap reject on the bounding box of the triangle.
      const vec3 lo = a.cwiseMin(b).cwiseMin(c) - vec3::Constant(reach),
                 hi = a.cwiseMax(b).cwiseMax(c) + vec3::Constant(reach);
      if ((centre.array() < lo.array()).any() || (centre.array() > hi.array()).any()) continue;
      int corner = -1, edge = -1;
      const vec3 q = closest_point(centre, a, b, c, corner, edge);
      const vec3 d = centre - q;
      const double distance = d.norm();
      if (!(distance < reach) || !(distance > 0.0)) continue;
      near_.push_back({t, distance});
      mesh_contact m;
      m.point = q;
      m.normal = d / distance;
      m.distance = distance;
      if (corner >= 0) {
        m.region = mesh_region::vertex;
        m.feature = static_cast<std::uint32_t>(triangles_.size() + edges_.size() + v[static_cast<std::size_t>(corner)]);
      } else if (edge >= 0) {
        m.region = mesh_region::edge;
        m.feature = static_cast<std::uint32_t>(triangles_.size() + triangle_edges_[t][static_cast<std::size_t>(edge)]);
      } else {
        m.region = mesh_region::face;
        m.feature = t;
      }
      scratch_.push_back(m);
    }
    const std::size_t first = out.size();
    // Two triangles may see one closest point as different features when it lies on their
    // shared edge: one as a face point, the other as an edge point, as rounding falls (fused
    // multiply-add builds differ here). Points closer than this are one contact.
    const double same_point_squared = (1e-9 * reach) * (1e-9 * reach);
    for (const mesh_contact& m : scratch_) {
      bool keep = true;
      if (m.region != mesh_region::face) {
        // A ghost if a triangle at this edge or vertex is closer (by more than round-off).
        const double closer = m.distance * (1.0 - 1e-12);
        for (const auto& [t, distance] : near_)
          if (distance < closer &&
              (m.region == mesh_region::edge ? edge_touches_face(m.feature, t) : vertex_touches_face(m.feature, t))) {
            keep = false;
            break;
          }
      }
      for (std::size_t k = first; k < out.size() && keep; ++k) {
        if (out[k].feature == m.feature)
          keep = false;
        else if ((out[k].point - m.point).squaredNorm() <= same_point_squared) {
          // The same point: keep the feature of the highest dimension (face, then edge).
          if (m.region < out[k].region) out[k] = m;
          keep = false;
        }
      }
      if (keep) out.push_back(m);
    }
  }

 private:
  void build_topology(const std::string& what) {
    std::map<std::pair<std::uint32_t, std::uint32_t>, std::uint32_t> edge_index;
    std::map<std::pair<std::uint32_t, std::uint32_t>, int> directed;
    triangle_edges_.resize(triangles_.size());
    for (std::size_t t = 0; t < triangles_.size(); ++t)
      for (int k = 0; k < 3; ++k) {
        const std::uint32_t a = triangles_[t][static_cast<std::size_t>(k)],
                            b = triangles_[t][static_cast<std::size_t>((k + 1) % 3)];
        if (++directed[{a, b}] > 1)
          throw parameter_error(what + " triangle " + std::to_string(t),
                                "inconsistent orientation with a neighbour (an edge used twice in the same direction)",
                                "neighbouring triangles wound the same way");
        const auto key = std::minmax(a, b);
        auto it = edge_index.find({key.first, key.second});
        if (it == edge_index.end()) {
          it = edge_index.emplace(std::pair{key.first, key.second}, static_cast<std::uint32_t>(edges_.size())).first;
          edges_.push_back({key.first, key.second});
          edge_triangles_.push_back({});
        }
        if (edge_triangles_[it->second].size() >= 2)
          throw parameter_error(what + " edge " + std::to_string(it->second), "shared by more than two triangles",
                                "a manifold mesh");
        edge_triangles_[it->second].push_back(static_cast<std::uint32_t>(t));
        triangle_edges_[t][static_cast<std::size_t>(k)] = it->second;
      }
  }

  [[nodiscard]] bool edge_touches_face(std::uint32_t edge_feature, std::uint32_t face) const {
    const auto e = edge_feature - static_cast<std::uint32_t>(triangles_.size());
    for (std::uint32_t t : edge_triangles_[e])
      if (t == face) return true;
    return false;
  }
  [[nodiscard]] bool vertex_touches_face(std::uint32_t vertex_feature, std::uint32_t face) const {
    const auto v = vertex_feature - static_cast<std::uint32_t>(triangles_.size() + edges_.size());
    const auto& tri = triangles_[face];
    return tri[0] == v || tri[1] == v || tri[2] == v;
  }

  /// Closest point of triangle abc to p; `corner` (0..2) or `edge` (0: ab, 1: bc, 2: ca) when
  /// it lies on one, both -1 inside the face.
  static vec3 closest_point(const vec3& p, const vec3& a, const vec3& b, const vec3& c, int& corner, int& edge) {
    corner = edge = -1;
    const vec3 ab = b - a, ac = c - a, ap = p - a;
    const double d1 = ab.dot(ap), d2 = ac.dot(ap);
    if (d1 <= 0.0 && d2 <= 0.0) {
      corner = 0;
      return a;
    }
    const vec3 bp = p - b;
    const double d3 = ab.dot(bp), d4 = ac.dot(bp);
    if (d3 >= 0.0 && d4 <= d3) {
      corner = 1;
      return b;
    }
    const double vc = d1 * d4 - d3 * d2;
    if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) {
      edge = 0;
      return a + (d1 / (d1 - d3)) * ab;
    }
    const vec3 cp = p - c;
    const double d5 = ab.dot(cp), d6 = ac.dot(cp);
    if (d6 >= 0.0 && d5 <= d6) {
      corner = 2;
      return c;
    }
    const double vb = d5 * d2 - d1 * d6;
    if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) {
      edge = 2;
      return a + (d2 / (d2 - d6)) * ac;
    }
    const double va = d3 * d6 - d5 * d4;
    if (va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0) {
      edge = 1;
      return b + ((d4 - d3) / ((d4 - d3) + (d5 - d6))) * (c - b);
    }
    const double denom = 1.0 / (va + vb + vc);
    return a + ab * (vb * denom) + ac * (vc * denom);
  }

  std::vector<vec3> vertices_;
  std::vector<std::array<std::uint32_t, 3>> triangles_;
  std::vector<std::array<std::uint32_t, 3>> triangle_edges_;
  std::vector<std::array<std::uint32_t, 2>> edges_;
  std::vector<std::vector<std::uint32_t>> edge_triangles_;
  mutable std::vector<mesh_contact> scratch_;
  mutable std::vector<std::pair<std::uint32_t, double>> near_;  ///< triangles in reach and their distance
};

/// Two triangles spanning the rectangle centre +- half_u u +- half_v v (u, v orthonormal).
inline triangle_mesh rectangle_mesh(const vec3& centre, const vec3& u, const vec3& v, double half_u, double half_v,
                                    int divisions = 1) {
  if (divisions < 1) throw parameter_error("rectangle divisions", divisions, "[1, 1000]");
  std::vector<triangle_mesh::triangle> t;
  const double du = 2.0 * half_u / divisions, dv = 2.0 * half_v / divisions;
  for (int i = 0; i < divisions; ++i)
    for (int j = 0; j < divisions; ++j) {
      const vec3 p00 = centre + (-half_u + i * du) * u + (-half_v + j * dv) * v;
      const vec3 p10 = p00 + du * u, p01 = p00 + dv * v, p11 = p00 + du * u + dv * v;
      t.push_back({p00, p10, p11});
      t.push_back({p00, p11, p01});
    }
  return triangle_mesh::from_triangles(t, 1e-9 * std::max(half_u, half_v), "rectangle");
}

}  // namespace tilth
