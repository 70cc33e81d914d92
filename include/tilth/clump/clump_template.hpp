#pragma once
// Clump templates: member spheres in the clump's own frame. The five soil shapes of the straw
// study (sphere, cylinder, pie, triangle prism, quadrangular prism; radial size 2.2-3.0 mm),
// parameterised by the radial size S (the radius of the circle, in the shape's cross-section,
// that the member envelope fills) and the member radius r, and user templates from CSV
// (columns x,y,z,r in metres). Members overlap; mass_properties counts the overlap once.
#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "tilth/core/errors.hpp"
#include "tilth/core/parameter_checks.hpp"
#include "tilth/core/vec3.hpp"
#include "tilth/io/csv_table.hpp"

namespace tilth {

struct clump_member {
  vec3 offset = vec3::Zero();  ///< in the template frame, m
  double radius = 0.0;         ///< m
};

struct clump_template {
  std::string name;
  std::vector<clump_member> members;

  void validate() const {
    if (members.empty()) throw parameter_error("clump template " + name, "no members", "at least one member sphere");
    for (std::size_t k = 0; k < members.size(); ++k) {
      check::positive("clump template " + name + " member " + std::to_string(k) + " radius", members[k].radius);
      check::finite("clump template " + name + " member " + std::to_string(k) + " offset", members[k].offset);
    }
  }
};

/// A template from CSV x,y,z,r (m); errors name the row and column.
inline clump_template clump_template_from_csv(const std::string& path, double length_scale = 1.0) {
  check::positive("length scale", length_scale);
  const auto t = io::csv_table::read(path);
  const auto cx = t.column("x"), cy = t.column("y"), cz = t.column("z"), cr = t.column("r");
  clump_template out;
  out.name = path;
  for (std::size_t row = 0; row < t.rows(); ++row) {
    const double r = t.number(row, cr);
    if (!(r > 0.0)) t.fail(row, cr, "radius must be > 0");
    out.members.push_back(
        {length_scale * vec3(t.number(row, cx), t.number(row, cy), t.number(row, cz)), length_scale * r});
  }
  if (out.members.empty()) throw io::csv_error(path + ": no member rows");
  return out;
}

enum class soil_shape { sphere, cylinder, pie, triangle_prism, quadrangular_prism };

namespace detail {
/// Members of radius r on a square grid of spacing r in the plane z = 0, centres kept where
/// `inside(x, y)` holds (the shape shrunk by r, so the envelope is the shape).
template <class Inside>
void fill_layer(std::vector<clump_member>& out, double extent, double r, double z, Inside inside) {
  const int n = static_cast<int>(std::ceil(extent / r));
  for (int i = -n; i <= n; ++i)
    for (int j = -n; j <= n; ++j) {
      const double x = i * r, y = j * r;
      if (inside(x, y)) out.push_back({vec3(x, y, z), r});
    }
}
}  // namespace detail

/// One of the study's soil shapes; the layers of the prisms and the pie are two members thick.
inline clump_template soil_clump(soil_shape shape, double radial_size, double member_radius) {
  check::positive("radial size", radial_size);
  check::positive("member radius", member_radius);
  if (member_radius > radial_size) throw parameter_error("member radius", member_radius, "(0, radial size]");
  const double S = radial_size, r = member_radius, core = S - r;  // centres within the shrunk shape
  clump_template t;
  const double layers[] = {-0.5 * r, 0.5 * r};
  switch (shape) {
    case soil_shape::sphere:
      t.name = "sphere";
      t.members.push_back({vec3::Zero(), S});
      break;
    case soil_shape::cylinder: {  // a rod of diameter 2r and length 2S along z
      t.name = "cylinder";
      const int n = std::max(1, static_cast<int>(std::round(2.0 * core / r)));
      for (int k = 0; k <= n; ++k) t.members.push_back({vec3(0, 0, -core + 2.0 * core * k / n), r});
      break;
    }
    case soil_shape::pie:  // a quarter disc of radius S
      t.name = "pie";
      for (double z : layers)
        detail::fill_layer(t.members, S, r, z, [&](double x, double y) {
          return x >= 0.0 && y >= 0.0 && std::hypot(x, y) <= core + 1e-12 * S;
        });
      break;
    case soil_shape::triangle_prism:  // equilateral triangle with circumradius S
      t.name = "triangle_prism";
      for (double z : layers)
        detail::fill_layer(t.members, S, r, z, [&](double x, double y) {
          // Inside the triangle of circumradius `core`: three half-planes at distance core/2.
          for (int e = 0; e < 3; ++e) {
            const double a = std::numbers::pi / 2.0 + 2.0 * std::numbers::pi * e / 3.0 + std::numbers::pi / 3.0;
            if (x * std::cos(a) + y * std::sin(a) > 0.5 * core + 1e-12 * S) return false;
          }
          return true;
        });
      break;
    case soil_shape::quadrangular_prism:  // square with circumradius S
      t.name = "quadrangular_prism";
      for (double z : layers)
        detail::fill_layer(t.members, S, r, z, [&](double x, double y) {
          const double half = core / std::numbers::sqrt2 + 1e-12 * S;
          return std::abs(x) <= half && std::abs(y) <= half;
        });
      break;
  }
  if (t.members.empty()) t.members.push_back({vec3::Zero(), r});
  return t;
}

}  // namespace tilth
