#pragma once
// Quasi-static, displacement-controlled approach and retraction of two spheres, or of a sphere
// and a rigid wall, through a normal contact law: the force-overlap curve users plot to see
// their law, and the tests read. The spheres do not move by themselves: at each point the
// overlap is imposed with zero velocity (no damping) and the law is evaluated once with its
// history carried along, so hysteresis (the lammps JKR convention) shows.
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "tilth/core/contact_kinematics.hpp"
#include "tilth/core/errors.hpp"
#include "tilth/core/parameter_checks.hpp"
#include "tilth/core/particle_store.hpp"
#include "tilth/material/material_table.hpp"

namespace tilth {

struct contact_curve_setup {
  bool wall = false;            ///< sphere against a rigid wall instead of a second sphere
  double radius = 0.0;          ///< m
  double radius2 = 0.0;         ///< m; 0: the first radius
  double youngs_modulus = 0.0;  ///< Pa, both bodies (the wall is rigid)
  double poisson_ratio = 0.3;
  double surface_energy = 0.0;  ///< J/m^2 (EDEM gamma)
  double max_overlap = 0.0;     ///< m; the turning point of the approach
  double start_gap = 0.0;       ///< m; 0: 1.5 x the law's reach, at least 0.2 max_overlap
  int points = 200;             ///< per phase
};

struct contact_curve_point {
  double separation;    ///< surface gap, -overlap (m)
  double overlap;       ///< m
  double normal_force;  ///< N, positive repulsive
  bool approach;        ///< phase
};

template <class NormalLaw>
std::vector<contact_curve_point> contact_curve(const contact_curve_setup& s, const NormalLaw& law = {}) {
  check::positive("radius", s.radius);
  if (!s.wall && s.radius2 != 0.0) check::positive("radius2", s.radius2);
  check::positive("youngs-modulus", s.youngs_modulus);
  check::in_open("poisson", s.poisson_ratio, -1.0, 0.5);
  check::non_negative("surface-energy", s.surface_energy);
  check::positive("max-overlap", s.max_overlap);
  if (s.max_overlap >= s.radius) throw parameter_error("max-overlap", s.max_overlap, "(0, radius)");
  if (s.points < 2 || s.points > 10000000) throw parameter_error("points", s.points, "[2, 1e7]");

  material_table materials;
  const material_id m =
      materials.add(material::from_youngs_modulus("sphere", 1000.0, s.youngs_modulus, s.poisson_ratio));
  const material_id w = materials.add(material::rigid_wall("wall"));
  materials.set_default_interaction(1.0, 0.0, 0.0);
  materials.set_default_cohesion(s.surface_energy);
  const pair_parameters pp = materials.resolve(m, s.wall ? w : m);

  particle_store p;
  const double r1 = s.radius, r2 = s.wall ? 0.0 : (s.radius2 > 0.0 ? s.radius2 : s.radius);
  p.add_sphere({vec3::Zero(), r1, m}, 1000.0);
  if (!s.wall) p.add_sphere({vec3(0.0, 0.0, -(r1 + r2)), r2, m}, 1000.0);
  const double reach = law.interaction_range(pp, r1, s.wall ? std::numeric_limits<double>::infinity() : r2);
  const double gap = s.start_gap > 0.0 ? s.start_gap : std::max(1.5 * reach, 0.2 * s.max_overlap);

  typename NormalLaw::history history{};
  std::vector<contact_curve_point> out;
  auto evaluate = [&](double overlap, bool approach) {
    const double distance = (s.wall ? r1 : r1 + r2) - overlap;
    contact_kinematics k = s.wall ? make_wall_kinematics(p, 0, vec3::UnitZ(), overlap, vec3::Zero(), 1.0)
                                  : make_pair_kinematics(p, 0, 1, vec3(0.0, 0.0, distance), distance, 1.0);
    k.overlap = overlap;                                            // exact, not through the distance
    if (overlap < -reach) history = typename NormalLaw::history{};  // out of reach: the engine forgets
    const double force = overlap < -reach ? 0.0 : law(k, pp, history).force;
    out.push_back({-overlap, overlap, force, approach});
  };
  for (int k = 0; k < s.points; ++k) evaluate(-gap + (s.max_overlap + gap) * k / (s.points - 1), true);
  for (int k = s.points - 1; k >= 0; --k) evaluate(-gap + (s.max_overlap + gap) * k / (s.points - 1), false);
  return out;
}

}  // namespace tilth
