#pragma once
// The straw on a bed of the study's bonded soil (docs/contact-calibration.md §5): the scene the
// three contact-calibration tests share. One simulation holds both models (Hertz-Mindlin + JKR,
// JKR only where a pair has a surface energy: soil-soil and the bed's floor; type A rolling
// friction with implicit moments; parallel bonds in four families: the straw's three and
// soil-soil, never straw-soil).
//
// The bed: soil clumps (soil/soil_model.hpp) rained into a bin whose floor is a profile z(x) in
// the x-z plane (flat, or an incline meeting a flat) between side walls at y = +-width/2 and end
// walls at the profile's ends, all triangle meshes that may move together (the tilting test
// turns the whole bin). The floor is of soil (the soil-soil pair, cohesion included): the bed
// stands for the top of a deep soil body, so its lowest layer holds to what lies beneath as to
// more soil, and a layer on a 30 deg incline stays (soil-steel friction 0.5 alone would let it
// slide). The walls are steel. Once the bed is at rest the straw is added and every bond forms
// at once (soil-soil in the bed, the straw's own), stress-free.
//
// The straw: the bonded two-material segment of the straw model (straw/straw_segment.hpp), or
// as an option the same spheres as one rigid body (its skin as the members; the mass, centre
// and inertia of skin and pulp together). Straw-soil contact: one set of values for skin-soil
// and pulp-soil by default (the pulp touches soil only at the cut ends), no cohesion.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <memory>
#include <numbers>
#include <optional>
#include <string>
#include <vector>

#include "tilth/bond/parallel_bonds.hpp"
#include "tilth/clump/clump_template.hpp"
#include "tilth/contact/hertz_mindlin_jkr.hpp"
#include "tilth/core/errors.hpp"
#include "tilth/core/parameter_checks.hpp"
#include "tilth/factory/fill.hpp"
#include "tilth/geometry/triangle_mesh.hpp"
#include "tilth/geometry/wall_motion.hpp"
#include "tilth/neighbour/linked_cell.hpp"
#include "tilth/neighbour/verlet_list.hpp"
#include "tilth/scenario/straw_soil_setup.hpp"
#include "tilth/scenario/tracked_spheres.hpp"
#include "tilth/simulation.hpp"
#include "tilth/soil/soil_model.hpp"
#include "tilth/straw/straw_segment.hpp"

namespace tilth {

class straw_soil_rig {
 public:
  using law_type = hertz_mindlin_jkr;
  using simulation_type = simulation<law_type, parallel_bonds, velocity_verlet, verlet_list<linked_cell>>;

  /// Builds the bin and rains the soil in (not yet settled); `motion` moves the whole bin.
  explicit straw_soil_rig(const straw_soil_setup& s, wall_motion motion = {})
      : setup_(s), maker_(s.soil_particles, s.soil.density) {
    s.validate();
    make_materials();
    const auto& f = s.floor;
    const double x0 = f.front().x, x1 = f.back().x, half = 0.5 * s.width;
    double z_low = f.front().z, z_high = f.front().z, floor_area = 0.0;
    for (std::size_t k = 1; k < f.size(); ++k) {
      z_low = std::min(z_low, f[k].z);
      z_high = std::max(z_high, f[k].z);
      floor_area += std::hypot(f[k].x - f[k - 1].x, f[k].z - f[k - 1].z) * s.width;
    }
    top_ = z_high + s.wall_height;
    // The particles: as many as make the bed's depth over the floor at the solid fraction.
    double mean_volume = 0.0;
    {
      const auto trial = maker_.draw(1000, s.seed);
      for (const auto& p : trial) mean_volume += maker_.make(p).mass.volume / 1000.0;
    }
    const auto count =
        static_cast<std::size_t>(std::ceil(s.bed_solid_fraction * floor_area * s.bed_depth / mean_volume));
    const auto particles = maker_.draw(count, s.seed);

    simulation_settings settings;
    const double reach = maker_.largest_reach();
    const double room = std::max({x1 - x0, s.width, top_ - z_low}) + 0.3;  // a tilted bin and a dropped straw
    settings.domain_lower = vec3(x0 - room, -half - room, z_low - room);
    settings.domain_upper = vec3(x1 + room, half + room, top_ + room);
    settings.threads = s.threads;
    settings.time_step = 1e-12;  // set below
    bond_settings formation;
    formation.formation_time = 1e30;  // formed by add_straw(), with the straw
    formation.contact_radius_multiplier = std::max(s.soil.contact_radius_multiplier, s.straw.contact_radius_multiplier);
    if (s.soil.contact_radius_multiplier != s.straw.contact_radius_multiplier)
      throw parameter_error(
          "straw contact radius multiplier", s.straw.contact_radius_multiplier,
          "the soil's (" + detail::format_number(s.soil.contact_radius_multiplier) + "): one bond model forms both");
    law_type law;
    law.rolling().integration = constant_torque::scheme::implicit;
    double smallest_member = std::numeric_limits<double>::infinity();
    for (const auto& p : particles) smallest_member = std::min(smallest_member, maker_.make(p).shape.members[0].radius);
    const double skin = std::min({s.straw.skin_radius, s.straw.pulp_small_radius, smallest_member});
    sim_ = std::make_unique<simulation_type>(table_, settings, law, verlet_list<linked_cell>(0.2 * skin),
                                             parallel_bonds(make_bonds(), formation));

    // The bin: floor strips, two sides (profile polygons), two ends; turned by `motion` together.
    std::vector<triangle_mesh::triangle> floor_triangles, side_triangles;
    for (std::size_t k = 1; k < f.size(); ++k) {
      const vec3 a(f[k - 1].x, -half, f[k - 1].z), b(f[k].x, -half, f[k].z), c(f[k].x, half, f[k].z),
          d(f[k - 1].x, half, f[k - 1].z);
      floor_triangles.push_back({a, b, c});
      floor_triangles.push_back({a, c, d});
      for (double y : {-half, half}) {  // a quadrilateral from the floor segment up to the top
        const vec3 p(f[k - 1].x, y, f[k - 1].z), q(f[k].x, y, f[k].z), r(f[k].x, y, top_), t(f[k - 1].x, y, top_);
        side_triangles.push_back({p, q, r});
        side_triangles.push_back({p, r, t});
      }
    }
    for (double x : {x0, x1}) {
      const double z = floor_height(f, x);
      const vec3 p(x, -half, z), q(x, half, z), r(x, half, top_), t(x, -half, top_);
      side_triangles.push_back({p, q, r});
      side_triangles.push_back({p, r, t});
    }
    floor_surface_ = sim_->add_mesh(triangle_mesh::from_triangles(floor_triangles, 1e-9, "bin floor"), soil_, motion);
    for (std::size_t k = 0; k < side_triangles.size(); k += 2)  // each wall its own mesh (no shared edges)
      sim_->add_mesh(triangle_mesh::from_triangles({side_triangles[k], side_triangles[k + 1]}, 1e-9, "bin wall"),
                     steel_, motion);

    // Placement: at random in the bin above the floor, up to the height that holds them loose.
    const double loose = 0.2;
    const double column = std::max(3.0 * reach, s.bed_solid_fraction / loose * s.bed_depth + 2.0 * reach);
    const fill_region region = fill_region::box(vec3(x0, -half, z_low), vec3(x1, half, z_high + column));
    double largest_member = 0.0;
    for (const auto& p : particles) largest_member = std::max(largest_member, maker_.make(p).shape.members[0].radius);
    sphere_filler filler(region, std::max(largest_member, 0.5 * reach), s.seed + 1);
    const auto above_floor = [&](const vec3& x, double extent) {  // above the floor, within the column over it
      const double z = floor_height(f, x.x());
      return x.z() - extent >= z + 0.5 * reach && x.z() + extent <= z + column;
    };
    for (const auto& particle : particles) {
      const soil_clump_type c = maker_.make(particle);
      const auto placed = place_clump(c, region, filler, above_floor);
      if (!placed)
        throw parameter_error("soil particles", static_cast<double>(particles.size()),
                              "placeable above the floor: stopped at " + std::to_string(sim_->bodies().size()) +
                                  " (lower the bed depth or the solid fraction)");
      sim_->add_clump(c.shape, c.mass, soil_, placed->first, placed->second);
      soil_volume_ += c.mass.volume;
    }
    soil_spheres_ = sim_->particles().size();
    set_stable_step();
  }

  /// Lets the rained-in bed come to rest: rms speed of its clumps below rest_speed, checked every
  /// 200 steps after 0.05 s. Throws when it has not by max_settle_time.
  void settle() {
    double mass = 0.0;
    for (const auto& b : sim_->bodies()) mass += b.mass;
    const double threshold = 0.5 * mass * setup_.rest_speed * setup_.rest_speed;
    const double start = sim_->time();
    const auto steps = static_cast<std::uint64_t>(setup_.max_settle_time / sim_->time_step());
    sim_->run(
        steps, [](const auto&) {}, 200,
        [&](const auto& x) { return x.time() - start > 0.05 && x.kinetic_energy() < threshold; });
    check_runaway("settling");
    if (sim_->kinetic_energy() >= threshold)
      throw parameter_error("max settle time", setup_.max_settle_time,
                            "enough time for the bed to come to rest (rms speed " +
                                detail::format_number(std::sqrt(2.0 * sim_->kinetic_energy() / mass)) +
                                " m/s after it, rest below " + detail::format_number(setup_.rest_speed) + " m/s)");
    settle_time_ = sim_->time() - start;
  }

  /// Consolidates a level bed as a laboratory bin is prepared: a steel plate over the whole bin
  /// comes down at `speed` until the mean pressure on it reaches `pressure`, holds for `hold`,
  /// goes back up until it no longer touches, and is put away; the bed then settles again.
  /// Returns the bed's top after it (m). For a level floor only.
  double consolidate(double pressure, double speed = 0.05, double hold = 0.02, double max_time = 0.5) {
    check::positive("bed pressure", pressure);
    check::positive("consolidation speed", speed);
    const auto& f = setup_.floor;
    for (const auto& point : f)
      if (point.z != f.front().z)
        throw parameter_error("bed pressure", pressure, "0 on a floor that is not level (a plate presses a level bed)");
    const double area = (f.back().x - f.front().x) * setup_.width;
    const auto velocity = std::make_shared<double>(-speed);
    const double top = bed_top(0.5 * (f.front().x + f.back().x), 0.5 * (f.back().x - f.front().x) + 1.0);
    const std::size_t plate = sim_->add_wall(plane::through(vec3(0, 0, top + 1e-3), -vec3::UnitZ(), steel_));
    sim_->set_wall_motion(plate, [velocity](double) { return vec3(0, 0, *velocity); });
    const auto load = [&](const simulation_type& x) { return x.wall_force(plate).z() / area; };
    const auto limit = static_cast<std::uint64_t>(max_time / sim_->time_step());
    sim_->run(
        limit, [](const auto&) {}, 1, [&](const auto& x) { return load(x) >= pressure; });
    if (load(*sim_) < pressure)
      throw parameter_error("bed pressure", pressure,
                            "a pressure the plate reaches within " + detail::format_number(max_time) +
                                " s (it reached " + detail::format_number(load(*sim_)) + " Pa)");
    *velocity = 0.0;
    sim_->run(static_cast<std::uint64_t>(hold / sim_->time_step()));
    consolidation_pressure_ = load(*sim_);
    *velocity = speed;
    sim_->run(
        limit, [](const auto&) {}, 1, [&](const auto& x) { return load(x) <= 0.0; });
    *velocity = 0.0;
    sim_->set_wall_point(plate, vec3(0, 0, top_ + 0.2));  // away from the bed and the straw
    check_runaway("consolidation");
    settle();
    return bed_top(0.5 * (f.front().x + f.back().x), 0.5 * (f.back().x - f.front().x) + 1.0);
  }

  /// The highest point of the bed's spheres within `half_x` of x (and across the bin), m; the
  /// floor's height there when none is.
  [[nodiscard]] double bed_top(double x, double half_x) const {
    const auto& p = sim_->particles();
    double top = -std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < p.size(); ++i) {
      if (p.material[i] != soil_ || std::abs(p.position[i].x() - x) > half_x) continue;
      top = std::max(top, p.position[i].z() + p.radius[i]);
    }
    return std::isfinite(top) ? top : floor_height(setup_.floor, x);
  }

  /// Adds the straw: its axis along `axis`, its centre of mass at `centre`, moving at `velocity`;
  /// then forms every bond and sets the step (time_step_fraction of the stable limit, which the
  /// straw's bonds now bound). Returns the straw's spheres to track.
  tracked_spheres add_straw(const vec3& centre, const vec3& axis, const vec3& velocity = vec3::Zero()) {
    if (straw_) throw parameter_error("straw", "added twice", "one straw");
    const straw_layout layout = build_straw_layout(setup_.straw);
    // The layout runs along z from 0; its centre of mass to the origin, z to `axis`.
    double mass = 0.0;
    vec3 com = vec3::Zero();
    const auto density = [&](const straw_sphere& x) {
      return x.kind == straw_sphere_kind::skin ? setup_.straw_materials.skin.density
                                               : setup_.straw_materials.pulp.density;
    };
    for (const auto& x : layout.spheres) {
      const double m = density(x) * 4.0 / 3.0 * std::numbers::pi * std::pow(x.radius, 3);
      mass += m;
      com += m * x.position;
    }
    com /= mass;
    const Eigen::Quaterniond turn = Eigen::Quaterniond::FromTwoVectors(vec3::UnitZ(), axis.normalized());
    const std::size_t first = sim_->particles().size();
    if (setup_.straw_body == straw_body_kind::bonded) {
      for (const auto& x : layout.spheres)
        sim_->add_sphere({centre + turn * (x.position - com), x.radius,
                          x.kind == straw_sphere_kind::skin ? skin_ : pulp_, velocity});
    } else {
      // One body: the skin spheres as members (only they meet the soil), the mass properties of
      // all (the spheres do not overlap, so the sums are exact).
      clump_template t{"straw", {}};
      clump_mass_properties props;
      Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();
      for (const auto& x : layout.spheres) {
        const double v = 4.0 / 3.0 * std::numbers::pi * std::pow(x.radius, 3), m = density(x) * v;
        const vec3 d = x.position - com;
        inertia += m * (0.4 * x.radius * x.radius * Eigen::Matrix3d::Identity() +
                        (d.squaredNorm() * Eigen::Matrix3d::Identity() - d * d.transpose()));
        props.volume += v;
        if (x.kind == straw_sphere_kind::skin) t.members.push_back({x.position, x.radius});
      }
      props.mass = mass;
      props.centre_of_mass = com;
      props.inertia = inertia;
      const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen(inertia);
      props.principal_moments = eigen.eigenvalues();
      props.principal_axes = eigen.eigenvectors();
      if (props.principal_axes.determinant() < 0.0) props.principal_axes.col(0) *= -1.0;
      sim_->add_clump(t, props, skin_, centre, turn, velocity);
    }
    straw_ = true;
    straw_mass_ = mass;
    straw_spheres_ = sim_->particles().size() - first;
    // The step: the bed's (time_step_fraction of the soil's limit, where its JKR contacts settle),
    // at most the contacts' stable limit with the straw (Rayleigh of its spheres, Hertz at its
    // speed), and the bonds at the straw compression's converged resolution (the stiffest bond's
    // period over steps_per_bond_period).
    const double bed_step = sim_->time_step();
    sim_->set_time_step(1e-12);
    const double contacts = sim_->stable_time_step();
    sim_->bonds().form_now(*sim_);
    bond_step_ = sim_->bonds().shortest_period() / setup_.steps_per_bond_period;
    sim_->set_time_step(std::min({bed_step, contacts, bond_step_}));
    return tracked_spheres::from(sim_->particles(), first);
  }

  /// Runs `steps`, stopping with a diagnosis when a sphere runs away.
  void run(std::uint64_t steps) {
    sim_->run(steps);
    check_runaway("test");
  }

  [[nodiscard]] simulation_type& sim() noexcept { return *sim_; }
  [[nodiscard]] const simulation_type& sim() const noexcept { return *sim_; }
  [[nodiscard]] const straw_soil_setup& setup() const noexcept { return setup_; }
  [[nodiscard]] std::size_t soil_particles() const noexcept {
    return sim_->bodies().size() - (straw_ && rigid() ? 1 : 0);
  }
  [[nodiscard]] std::size_t soil_spheres() const noexcept { return soil_spheres_; }
  [[nodiscard]] std::size_t straw_spheres() const noexcept { return straw_spheres_; }
  [[nodiscard]] double straw_mass() const noexcept { return straw_mass_; }
  [[nodiscard]] double settle_time() const noexcept { return settle_time_; }
  /// The plate's pressure at the end of the hold (Pa; 0: not consolidated).
  [[nodiscard]] double consolidation_pressure() const noexcept { return consolidation_pressure_; }
  /// The bonds' share of the step: their stiffest period / steps_per_bond_period (s).
  [[nodiscard]] double bond_step() const noexcept { return bond_step_; }
  [[nodiscard]] bool rigid() const noexcept { return setup_.straw_body == straw_body_kind::rigid; }
  [[nodiscard]] material_id soil_material() const noexcept { return soil_; }
  /// Straw bonds intact now and formed (0 for a rigid straw).
  [[nodiscard]] std::size_t straw_bonds_intact() const {
    std::size_t n = 0;
    for (int f = 0; f < 3; ++f) n += sim_->bonds().intact_count(f);
    return n;
  }
  [[nodiscard]] std::size_t straw_bonds_formed() const {
    std::size_t n = 0;
    for (int f = 0; f < 3; ++f) n += sim_->bonds().formed_count(f);
    return n;
  }
  [[nodiscard]] std::size_t soil_bonds_formed() const { return sim_->bonds().formed_count(3); }
  [[nodiscard]] std::size_t soil_bonds_intact() const { return sim_->bonds().intact_count(3); }

 private:
  void make_materials() {
    const auto& sm = setup_.straw_materials;
    const auto& so = setup_.soil;
    skin_ =
        table_.add(material::from_shear_modulus("skin", sm.skin.density, sm.skin.shear_modulus, sm.skin.poisson_ratio));
    pulp_ =
        table_.add(material::from_shear_modulus("pulp", sm.pulp.density, sm.pulp.shear_modulus, sm.pulp.poisson_ratio));
    soil_ = table_.add(material::from_shear_modulus("soil", so.density, so.shear_modulus, so.poisson_ratio));
    steel_ = table_.add(
        material::from_shear_modulus("steel", so.steel_density, so.steel_shear_modulus, so.steel_poisson_ratio));
    table_.set_default_interaction(0.5, 0.5, 0.0);
    set_pair_coefficients(table_, soil_, soil_, so.restitution, so.static_friction, so.rolling_friction,
                          so.surface_energy);
    set_pair_coefficients(table_, soil_, steel_, so.steel_restitution, so.steel_static_friction,
                          so.steel_rolling_friction, so.steel_surface_energy);
    set_straw_pairs(table_, skin_, pulp_, soil_, steel_, sm, setup_.skin_soil, setup_.pulp_soil);
  }

  /// Families 0-2: the straw's (skin_skin, skin_pulp, pulp_pulp); 3: soil_soil. A rigid straw's
  /// members are one body, and no bond forms inside a body.
  [[nodiscard]] bond_table make_bonds() const {
    bond_table t(table_.size());
    set_straw_bond_families(t, skin_, pulp_, setup_.straw_bonds);
    t.set(soil_, soil_, soil_bond_family(setup_.soil));
    return t;
  }

  void set_stable_step() {
    sim_->set_time_step(1e-12);
    sim_->set_time_step(setup_.time_step_fraction * sim_->stable_time_step());
  }

  void check_runaway(const char* phase) const {
    const auto& p = sim_->particles();
    for (std::size_t i = 0; i < p.size(); ++i)
      if (!(p.velocity[i].squaredNorm() <= setup_.runaway_speed * setup_.runaway_speed))
        throw parameter_error("time step fraction", setup_.time_step_fraction,
                              "a smaller value: in the " + std::string(phase) + " a " + table_[p.material[i]].name +
                                  " sphere moves at " + detail::format_number(p.velocity[i].norm()) +
                                  " m/s (runaway speed " + detail::format_number(setup_.runaway_speed) + " m/s) at " +
                                  detail::format_vector(p.position[i]) + " m");
  }

  straw_soil_setup setup_;
  soil_particle_maker maker_;
  material_table table_;
  material_id skin_ = 0, pulp_ = 0, soil_ = 0, steel_ = 0;
  std::unique_ptr<simulation_type> sim_;
  std::size_t floor_surface_ = 0, soil_spheres_ = 0, straw_spheres_ = 0;
  double top_ = 0.0, consolidation_pressure_ = 0.0, bond_step_ = 0.0, soil_volume_ = 0.0, straw_mass_ = 0.0,
         settle_time_ = 0.0;
  bool straw_ = false;
};

}  // namespace tilth
