#pragma once
// The direct shear test of the study's soil (docs/soil-model.md, "Direct shear"): a ring of
// `ring_diameter` and `ring_height` as a lower and an upper box of half the height each (analytic
// cylinder walls, with flat ring faces where they part), a floor and a lid (planes, steel). The
// soil particles are placed at random in a column above the lower box (the upper ring extended to
// hold them), rained in under gravity and settled; the lid comes down under a servo to the normal
// stress and holds it; the bonds form once the lid has held it for `hold_time` (consolidated);
// then the lower box (ring, face and floor) moves at `shear_speed` while the lid's servo keeps the
// normal stress. The shear force is the force the particles put on the upper box (ring, face and
// lid) along the shear direction; the stresses are over the nominal area pi D^2 / 4 (the lab's
// convention; the overlap of the boxes shrinks as they part, by 2 x displacement / (pi R) to
// first order: 6 % at 6 mm in the 61.8 mm ring).
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <limits>
#include <memory>
#include <numbers>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "tilth/bond/parallel_bonds.hpp"
#include "tilth/contact/hertz_mindlin_jkr.hpp"
#include "tilth/core/errors.hpp"
#include "tilth/core/parameter_checks.hpp"
#include "tilth/factory/fill.hpp"
#include "tilth/geometry/annulus_wall.hpp"
#include "tilth/geometry/cylinder_wall.hpp"
#include "tilth/geometry/servo.hpp"
#include "tilth/io/checkpoint.hpp"
#include "tilth/neighbour/linked_cell.hpp"
#include "tilth/neighbour/verlet_list.hpp"
#include "tilth/scenario/straw_soil_setup.hpp"
#include "tilth/simulation.hpp"
#include "tilth/soil/shear_strength.hpp"
#include "tilth/soil/soil_model.hpp"

namespace tilth {

/// Straw pieces mixed into the sample: the composite direct shear (docs/direct-shear.md). Each
/// piece is a segment of the bonded two-material straw model (straw/straw_segment.hpp; one
/// layout for all), placed at random among the soil particles with a random orientation, clear
/// of the other pieces' contact radii, and bonded where it is placed,
/// before the raining in; the soil's bonds form later, once consolidated; no bond joins straw
/// and soil. The study gives the straw in the box as 550 bonds, not its pieces: the default piece
/// is the smallest of the model's cross-section whose pulp packs at the model's solid fraction
/// (11 mm across, 6 mm long: about 710 bonds), one piece.
struct shear_box_straw {
  straw_geometry piece = [] {
    straw_geometry g;
    g.outer_diameter = 11e-3;
    g.length = 6e-3;
    return g;
  }();
  straw_bond_parameters bonds;
  straw_material_parameters materials;
  /// The study's chosen straw-soil values (restitution 0.2, static 0.25, rolling 0.1; Xu et al.
  /// 2024, §5); tilth-calibrate-contact's when a pipeline passes them on.
  straw_soil_contact skin_soil{0.2, 0.25, 0.1, 0.0};
  std::optional<straw_soil_contact> pulp_soil;  ///< none: the skin-soil values
  int pieces = 1;
  /// Where the pieces go in the loose column the sample rains in from: at random points and
  /// orientations (`random`), or lying flat at half its height, axis at a random angle in the
  /// horizontal (`across_shear_plane`): the column settles evenly, so half the material below
  /// them puts them at about half the sample's height, where the boxes part (docs/direct-shear.md).
  enum class placement { random, across_shear_plane };
  placement where = placement::random;
  /// The step: at most the stiffest bond's period over this (the straw compression's converged
  /// resolution, docs/straw-model.md).
  double steps_per_bond_period = 40.0;

  void validate() const {
    piece.validate();
    skin_soil.validate("skin-soil");
    if (pulp_soil) pulp_soil->validate("pulp-soil");
    if (pieces < 1 || pieces > 1000) throw parameter_error("straw pieces", pieces, "[1, 1000]");
    if (!(steps_per_bond_period >= 10.0 && steps_per_bond_period <= 1e4))
      throw parameter_error("steps per bond period", steps_per_bond_period, "[10, 1e4]");
  }
};

struct soil_shear_setup {
  soil_parameters soil;
  soil_particle_parameters particles;
  double ring_diameter = 61.8e-3;    ///< m (the standard ring)
  double ring_height = 20e-3;        ///< m, the two boxes together
  double normal_stress = 100e3;      ///< Pa
  double shear_speed = 0.05;         ///< m/s (scaled from the lab's 0.8 mm/min; inertial number ~3e-3 at 100 kPa)
  double shear_displacement = 6e-3;  ///< m, the lower box's travel (about 10 % of the diameter)
  /// The sample's solid fraction that sets the particle count (the volume of the ring times this,
  /// over the particles' mean volume); the sample is then as high as it settles.
  double solid_fraction = 0.55;
  double time_step = 0.0;  ///< s; 0: time_step_fraction x the stable step
  /// Of the simulation's stable limit (Rayleigh, Hertz, JKR, bonds): the step of the raining in
  /// and the longest step of the loaded phases. JKR's EDEM form keeps a packed sample stirring at
  /// half the limit; at a tenth it settles (docs/soil-model.md).
  double time_step_fraction = 0.1;
  /// The loaded phases (the lid's approach, the hold, the shear) run at this fraction of the
  /// critical step of the contacts' stiffest mode (simulation::stiffest_mode, docs/physics.md §6),
  /// found again every mode_interval: a packed bed under load is several times stiffer than one
  /// impact, and its dashpots (damping ratio 2-3 in the loaded soil) halve the critical step
  /// again. At a quarter of the stable limit the 200 kPa bed ran at 1.6 times its critical step
  /// and boiled. Half: with implicit rolling moments (below) halving it again moves the strength
  /// by 0.4-0.5 %; with explicit ones by 5-6 %, and 2.2-2.8 % at a quarter (docs/soil-model.md,
  /// "Step convergence").
  double critical_step_fraction = 0.5;
  /// Type A rolling friction's moments: left to the integrator (implicit, the default: a body
  /// whose torque is below the resistance stays at rest) or explicit torques (EDEM's form, which
  /// chatters at rest and lets a loaded body creep in time: the shear strength then fell 4.5 % and
  /// 9.4 % at each halving of the speed, where implicit gave 1.9 % and 2.9 %; docs/soil-model.md,
  /// "Rate dependence"). Both are the same law; explicit converges to implicit only as dt -> 0.
  constant_torque::scheme rolling_integration = constant_torque::scheme::implicit;
  double mode_interval = 1e-3;  ///< s between searches for the stiffest mode in the loaded phases
  /// The run stops with a diagnosis when a sphere moves faster than this (m/s). A clump pinched
  /// where the boxes part can be shot out at 2-3 m/s (reported: fastest_speed); a bed that
  /// boils at too long a step reached 3-11 m/s, and the mode search catches that first.
  double runaway_speed = 10.0;
  /// The shear runs at this times the step of the preparation (0.5 for a convergence check in the
  /// step on the very sample the default shears: the preparation does not change).
  double shear_time_step_factor = 1.0;
  /// The rained-in soil is at rest when its rms speed is below this (a tenth of the default shear
  /// speed; fixed, so a run at another shear speed shears the very same sample).
  double rest_speed = 5e-3;             ///< m/s
  double hold_time = 0.02;              ///< s the lid must hold the stress (within 2 %) before the bonds form
  double servo_time_constant = 2e-3;    ///< s
  double servo_max_speed = 0.2;         ///< m/s
  double max_settle_time = 1.0;         ///< s, refusal limit for raining in
  double max_consolidation_time = 0.2;  ///< s under the lid at most: then sheared as it stands (reported)
  double record_interval = 1e-4;        ///< s of shear between curve points
  /// The shear strength is the highest mean over `smoothing_displacement` of travel up to
  /// `strength_displacement`: the peak where the curve has one before it, the stress there where
  /// the curve still rises (GB/T 50123, the Chinese standard of the study's ZJ apparatus: the peak,
  /// or without one the stress at 4 mm, of a 6 mm travel in the 61.8 mm ring).
  double strength_displacement = 4e-3;      ///< m
  double smoothing_displacement = 0.25e-3;  ///< m (the raw stress carries the particles' rattle)
  std::optional<shear_box_straw> straw;     ///< none: the soil alone
  int threads = 1;
  std::uint64_t seed = 1;

  void validate() const {
    soil.validate();
    particles.validate();
    if (straw) {
      straw->validate();
      if (straw->piece.contact_radius_multiplier != soil.contact_radius_multiplier)
        throw parameter_error(
            "straw contact radius multiplier", straw->piece.contact_radius_multiplier,
            "the soil's (" + detail::format_number(soil.contact_radius_multiplier) + "): one bond model forms both");
      const double across = std::hypot(straw->piece.outer_diameter, straw->piece.length);
      if (!(across < 0.5 * ring_diameter))
        throw parameter_error("straw piece size", across,
                              "(0, " + detail::format_number(0.5 * ring_diameter) +
                                  ") m across (diameter and length): less than the ring's radius");
    }
    check::positive("ring diameter", ring_diameter);
    check::positive("ring height", ring_height);
    if (!(normal_stress > 0.0)) throw parameter_error("normal stress", normal_stress, "(0, inf) Pa");
    check::positive("shear speed", shear_speed);
    check::positive("shear displacement", shear_displacement);
    if (!(solid_fraction > 0.1 && solid_fraction < 0.7))
      throw parameter_error("solid fraction", solid_fraction, "(0.1, 0.7)");
    check::non_negative("time step", time_step);
    if (!(time_step_fraction > 0.0 && time_step_fraction <= 1.0))
      throw parameter_error("time step fraction", time_step_fraction, "(0, 1]");
    if (!(critical_step_fraction > 0.0 && critical_step_fraction <= 1.0))
      throw parameter_error("critical step fraction", critical_step_fraction, "(0, 1]");
    check::positive("mode interval", mode_interval);
    if (!(shear_time_step_factor > 0.0 && shear_time_step_factor <= 1.0))
      throw parameter_error("shear time step factor", shear_time_step_factor, "(0, 1]");
    check::positive("rest speed", rest_speed);
    check::positive("runaway speed", runaway_speed);
    check::positive("hold time", hold_time);
    check::positive("servo time constant", servo_time_constant);
    check::positive("servo max speed", servo_max_speed);
    check::positive("max settle time", max_settle_time);
    check::positive("max consolidation time", max_consolidation_time);
    check::positive("record interval", record_interval);
    if (!(strength_displacement > 0.0 && strength_displacement <= shear_displacement))
      throw parameter_error("strength displacement", strength_displacement,
                            "(0, " + detail::format_number(shear_displacement) + "] m: within the travel");
    if (!(smoothing_displacement > 0.0 && smoothing_displacement <= 0.5 * strength_displacement))
      throw parameter_error(
          "smoothing displacement", smoothing_displacement,
          "(0, " + detail::format_number(0.5 * strength_displacement) + "] m: at most half the strength displacement");
    if (threads < 1) throw parameter_error("threads", threads, "[1, inf)");
    // The ring must hold several of the largest particles across and in each box.
    const double largest = 2.0 * soil_particle_maker(particles, soil.density).largest_reach();
    if (!(ring_diameter >= 4.0 * largest))
      throw parameter_error("ring diameter", ring_diameter,
                            "[" + detail::format_number(4.0 * largest) +
                                ", inf) m: at least 4 of the largest particles (" + detail::format_number(largest) +
                                " m across)");
    if (!(0.5 * ring_height >= largest))
      throw parameter_error(
          "ring height", ring_height,
          "[" + detail::format_number(2.0 * largest) + ", inf) m: each box at least one particle high");
    if (!(shear_displacement < 0.5 * ring_diameter))
      throw parameter_error("shear displacement", shear_displacement,
                            "(0, " + detail::format_number(0.5 * ring_diameter) + ") m: less than half the ring");
  }
};

/// The test, set up and run in phases (the program observes each, the tests run it reduced).
class soil_shear_rig {
 public:
  using law_type = hertz_mindlin_jkr;
  using simulation_type = simulation<law_type, parallel_bonds, velocity_verlet, verlet_list<linked_cell>>;

  explicit soil_shear_rig(const soil_shear_setup& s) : setup_(s), maker_(s.particles, s.soil.density) {
    s.validate();
    materials_ = make_soil_materials(s.soil);
    std::vector<straw_layout> pieces;  // the straw's, before the soil's count: their volume is taken from it
    if (s.straw) {
      const straw_material_parameters& sm = s.straw->materials;
      skin_ = materials_.table.add(
          material::from_shear_modulus("skin", sm.skin.density, sm.skin.shear_modulus, sm.skin.poisson_ratio));
      pulp_ = materials_.table.add(
          material::from_shear_modulus("pulp", sm.pulp.density, sm.pulp.shear_modulus, sm.pulp.poisson_ratio));
      set_straw_pairs(materials_.table, skin_, pulp_, materials_.soil, materials_.steel, sm, s.straw->skin_soil,
                      s.straw->pulp_soil);
      // One layout, turned at random for each piece: its pulp from the first of ten seeds from
      // piece.seed whose growth packs (a small cross-section can jam at the model's solid
      // fraction; a jammed packing throws).
      std::optional<straw_layout> layout;
      for (std::uint64_t attempt = 0; attempt < 10 && !layout; ++attempt) {
        straw_geometry g = s.straw->piece;
        g.seed += attempt;
        try {
          layout = build_straw_layout(g);
        } catch (const parameter_error&) {
          continue;
        }
        layout_seed_ = g.seed;
      }
      if (!layout)
        throw parameter_error("straw piece diameter", s.straw->piece.outer_diameter,
                              "a cross-section whose pulp packs at its solid fraction (ten seeds from " +
                                  std::to_string(s.straw->piece.seed) + " jammed): a larger diameter or length");
      for (int k = 0; k < s.straw->pieces; ++k) {
        pieces.push_back(*layout);
        for (const straw_sphere& x : pieces.back().spheres) {
          const double v = 4.0 / 3.0 * std::numbers::pi * std::pow(x.radius, 3);
          straw_volume_ += v;
          straw_mass_ += v * (x.kind == straw_sphere_kind::skin ? sm.skin.density : sm.pulp.density);
        }
      }
    }
    const double R = 0.5 * s.ring_diameter, H = s.ring_height;
    area_ = std::numbers::pi * R * R;
    // The particles: as many as fill the ring at the solid fraction.
    double mean_volume = 0.0;
    {
      const auto trial = maker_.draw(1000, s.seed);
      double volume = 0.0;
      for (const auto& p : trial) volume += maker_.make(p).mass.volume;
      mean_volume = volume / 1000.0;
    }
    const auto count =
        static_cast<std::size_t>(std::ceil(std::max(0.0, s.solid_fraction * area_ * H - straw_volume_) / mean_volume));
    if (count == 0)
      throw parameter_error("straw pieces", s.straw->pieces,
                            "fewer: the straw fills the ring's solid volume, and no soil is left");
    particles_ = maker_.draw(count, s.seed);
    std::vector<soil_clump_type> clumps;
    clumps.reserve(count);
    double largest_member = 0.0;
    for (const auto& p : particles_) {
      clumps.push_back(maker_.make(p));
      largest_member = std::max(largest_member, clumps.back().shape.members[0].radius);
      solid_volume_ += clumps.back().mass.volume;
    }
    solid_volume_ += straw_volume_;
    // A loose column to rain in from: random placement reaches about 0.2 for these shapes.
    const double reach = maker_.largest_reach();
    column_height_ = std::max(2.0 * H, s.solid_fraction / 0.2 * H);
    const fill_region column = fill_region::cylinder(vec3::Zero(), R - 1e-6, 0.0, column_height_);
    sphere_filler filler(column, std::max(largest_member, 0.5 * reach), s.seed + 1);

    simulation_settings settings;
    settings.gravity = vec3(0, 0, -9.81);
    settings.domain_lower = vec3(-2 * R, -2 * R, -0.5 * H);
    settings.domain_upper = vec3(2 * R, 2 * R, column_height_ + H);
    settings.threads = s.threads;
    settings.time_step = 1e-12;  // set below, from the stable limit
    bond_settings formation;
    formation.formation_time = 1e30;  // formed by consolidate(), once the lid holds the stress
    formation.contact_radius_multiplier = s.soil.contact_radius_multiplier;
    bond_table bond_families = make_soil_bonds(materials_, s.soil);                     // family 0: soil-soil
    if (s.straw) set_straw_bond_families(bond_families, skin_, pulp_, s.straw->bonds);  // 1-3: the straw's
    parallel_bonds bonds(std::move(bond_families), formation);
    law_type law;
    law.rolling().integration = s.rolling_integration;
    sim_ = std::make_unique<simulation_type>(materials_.table, settings, law,
                                             verlet_list<linked_cell>(0.2 * largest_member), std::move(bonds));
    // The straw first (the largest bodies find room more easily in an empty column), each
    // piece at a random point and orientation clear of the others: clear of their contact radii
    // too, so that no bond forms between two pieces.
    std::vector<std::pair<vec3, double>> straw_placed;  // centre, radius: added after the soil
    std::vector<straw_sphere_kind> straw_kind;
    const double multiplier = s.soil.contact_radius_multiplier;
    for (const straw_layout& piece : pieces) {
      vec3 com = vec3::Zero();
      double mass = 0.0;
      for (const straw_sphere& x : piece.spheres) {
        const double m = std::pow(x.radius, 3) * (x.kind == straw_sphere_kind::skin ? s.straw->materials.skin.density
                                                                                    : s.straw->materials.pulp.density);
        com += m * x.position;
        mass += m;
      }
      com /= mass;
      double extent = 0.0;
      for (const straw_sphere& x : piece.spheres) extent = std::max(extent, (x.position - com).norm() + x.radius);
      random_stream& random = filler.random();
      bool placed = false;
      for (int attempt = 0; attempt < 20000 && !placed; ++attempt) {
        Eigen::Quaterniond q = random_orientation(random);
        vec3 x;
        if (!column.sample(random, extent, x)) break;
        if (s.straw->where == shear_box_straw::placement::across_shear_plane) {
          // The axis (the layout's z) horizontal, at a random angle about the vertical.
          const double angle = random.uniform(0.0, 2.0 * std::numbers::pi);
          q = Eigen::AngleAxisd(angle, vec3::UnitZ()) * Eigen::AngleAxisd(0.5 * std::numbers::pi, vec3::UnitX());
          x.z() = 0.5 * column_height_;  // x, y as sampled: within the ring by the piece's extent
        }
        placed = std::all_of(piece.spheres.begin(), piece.spheres.end(), [&](const straw_sphere& b) {
          const vec3 at = x + q * (b.position - com);
          return filler.free_at(at, b.radius) &&
                 std::all_of(straw_placed.begin(), straw_placed.end(),
                             [&](const auto& o) { return (at - o.first).norm() > multiplier * (b.radius + o.second); });
        });
        if (!placed) continue;
        for (const straw_sphere& b : piece.spheres) {
          straw_placed.emplace_back(x + q * (b.position - com), b.radius);
          straw_kind.push_back(b.kind);
          filler.add(x + q * (b.position - com), b.radius);
        }
      }
      if (!placed)
        throw parameter_error("straw pieces", s.straw->pieces, "placeable in the loose column (fewer or smaller)");
    }
    straw_spheres_ = straw_placed.size();
    for (const soil_clump_type& c : clumps) {
      const auto placed = place_clump(c, column, filler, [](const vec3&, double) { return true; });
      if (!placed)
        throw parameter_error("soil particles", static_cast<double>(particles_.size()),
                              "placeable in the loose column: stopped at " + std::to_string(sim_->bodies().size()) +
                                  " (lower the solid fraction)");
      sim_->add_clump(c.shape, c.mass, materials_.soil, placed->first, placed->second);
    }
    floor_ = sim_->add_wall(plane::through(vec3::Zero(), vec3::UnitZ(), materials_.steel));
    lid_ = sim_->add_wall(plane::through(vec3(0, 0, column_height_ + 0.5 * H), -vec3::UnitZ(), materials_.steel));
    shear_start_ = std::make_shared<double>(std::numeric_limits<double>::infinity());
    const vec3 velocity(s.shear_speed, 0, 0);
    const auto moving = [start = shear_start_, velocity](double t) { return t >= *start ? velocity : vec3::Zero(); };
    sim_->set_wall_motion(floor_, moving);
    cylinder_wall lower;
    lower.radius = R;
    lower.length = 0.5 * H;
    wall_motion motion;
    motion.velocity = moving;
    lower_ring_ = sim_->add_cylinder(lower, materials_.steel, motion);
    cylinder_wall upper;
    upper.base = vec3(0, 0, 0.5 * H);
    upper.radius = R;
    upper.length = column_height_ + H;
    upper_ring_ = sim_->add_cylinder(upper, materials_.steel);
    // The boxes' faces where they part: the upper box's bottom face and the lower box's top face,
    // flat rings wide enough for the travel. Without them a grain the lower box carries past the
    // upper box's wall meets only the open end of a cylinder: inside it by less than its radius it
    // is shot out at metres per second; outside it, it leaves the ring.
    annulus_wall face;
    face.centre = vec3(0, 0, 0.5 * H);
    face.inner_radius = R;
    face.outer_radius = R + s.shear_displacement + 2.0 * reach;
    upper_face_ = sim_->add_annulus(face, materials_.steel);
    lower_face_ = sim_->add_annulus(face, materials_.steel, motion);
    // The step: time_step_fraction of the soil's stable limit (where its JKR contacts settle);
    // with straw, at most the stable limit of the contacts with it and its stiffest bond's
    // period over steps_per_bond_period (the straw compression's converged resolution): the
    // straw_soil_rig's rule. The straw's spheres come after the soil's, so that the soil's
    // limit is found alone.
    double preparation = s.time_step_fraction * sim_->stable_time_step();
    if (s.straw) {
      first_straw_id_ = sim_->particles().size();
      for (std::size_t k = 0; k < straw_placed.size(); ++k)
        sim_->add_sphere(
            {straw_placed[k].first, straw_placed[k].second, straw_kind[k] == straw_sphere_kind::skin ? skin_ : pulp_});
      preparation = std::min(preparation, sim_->stable_time_step());
      // The straw bonds where it lies, stress-free.
      sim_->bonds().form_now(*sim_, {1, 2, 3});
      preparation = std::min(preparation, sim_->bonds().shortest_period() / s.straw->steps_per_bond_period);
    }
    const double stable = sim_->stable_time_step();
    dt_ = s.time_step > 0.0 ? s.time_step : preparation;
    if (dt_ > stable)
      throw parameter_error("time step", dt_, "(0, " + detail::format_number(stable) + "] s: the stable limit");
    sim_->set_time_step(dt_);
  }

  /// Where the test stands: a checkpoint records it, and a loaded rig goes on from there.
  enum class stage : std::int32_t { placed, settled, consolidated, shearing };
  [[nodiscard]] stage current_stage() const noexcept { return stage_; }

  /// Saves the rig's and the simulation's whole state to `path` (written whole), under `key`
  /// (the caller's description of the set-up), with the caller's fields: extra(archive) names
  /// them, as io/checkpoint.hpp's checkpoint members do. At a stage's end or at a point of the
  /// shear (the `save` callback of shear()).
  template <class Extra>
  void save_checkpoint(const std::filesystem::path& path, const std::string& key, Extra&& extra) const {
    io::checkpoint_writer w;
    w.section("soil shear");
    std::string k = key;
    w(k);
    const_cast<soil_shear_rig&>(*this).state(w);  // the writer only reads
    extra(w);
    sim_->write_checkpoint(w);
    w.save(path);
  }
  /// Loads a checkpoint saved under `key` into this rig, freshly made from the same set-up.
  /// A file of another key, or damaged, throws io::checkpoint_error, and may leave this rig's
  /// own fields changed: make a new rig then.
  template <class Extra>
  void load_checkpoint(const std::filesystem::path& path, const std::string& key, Extra&& extra) {
    io::checkpoint_reader r(path);
    r.section("soil shear");
    r.expect("set-up", key);
    state(r);
    extra(r);
    sim_->load_checkpoint(r);
    r.finish();
  }

  /// Rains the particles in and lets them come to rest: their rms speed below rest_speed (the
  /// agitation the shear will not notice), checked every 200 steps after 0.05 s.
  void settle() {
    double mass = 0.0;
    for (const auto& b : sim_->bodies()) mass += b.mass;
    const double rest_speed = setup_.rest_speed;
    const double threshold = 0.5 * mass * rest_speed * rest_speed;
    const auto steps = static_cast<std::uint64_t>(setup_.max_settle_time / dt_);
    sim_->run(
        steps, [](const auto&) {}, 200,
        [&](const auto& s) { return s.time() > 0.05 && s.kinetic_energy() < threshold; });
    if (sim_->kinetic_energy() >= threshold)
      throw parameter_error("max settle time", setup_.max_settle_time,
                            "enough time for the rained-in soil to come to rest (rms speed " +
                                detail::format_number(std::sqrt(2.0 * sim_->kinetic_energy() / mass)) +
                                " m/s after it, rest below " + detail::format_number(rest_speed) + " m/s)");
    settled_height_ = top_of_particles();
    stage_ = stage::settled;
  }

  /// Brings the lid down onto the soil and holds the normal stress until, over hold_time, every
  /// 1 ms mean of the lid force is within 5 % of the target and the lid has crept by less than
  /// 0.5 % of its height (consolidated; the cohesive skeleton keeps collapsing in small events
  /// that the servo then follows), or max_consolidation_time has passed (consolidation_held()
  /// says which); then forms the bonds. Returns the lid's height.
  double consolidate() {
    return consolidate([](double, double, double) {});
  }
  /// The same, calling watch(time, lid force / target, lid height) every step.
  template <class Watch>
  double consolidate(Watch&& watch) {
    const double target = setup_.normal_stress * area_;
    sim_->set_wall_point(lid_, vec3(0, 0, top_of_particles() + 1e-4));
    const auto lid_force = [this](const simulation_type& s) { return -s.wall_force(lid_).dot(s.walls()[lid_].normal); };
    // The approach: the lid comes down at the servo's top speed (a gain far above any bed's) until
    // the force reaches 0.8 of the target. The bed's stiffness is the least-squares slope of the
    // force against the lid's travel between 0.3 and 0.8 of the target; the servo's gains follow
    // from it. (A guessed stiffness, too low by 25 times for this soil, drove the servo into a
    // saturated limit cycle that held 0.88 of the target on average.)
    sim_->set_servo(lid_, servo_control::for_stiffness(target, 1e-3 * target / setup_.servo_max_speed,
                                                       setup_.servo_time_constant, setup_.servo_max_speed));
    const double t_start = sim_->time();
    const auto no_step_limit = std::numeric_limits<std::uint64_t>::max();
    double n = 0.0, sz = 0.0, sf = 0.0, szz = 0.0, szf = 0.0;
    double next_search = t_start;
    const auto search_when_due = [&](double t) {  // the step from the stiffest mode, every mode_interval
      if (t < next_search) return;
      retune_step(1.0);
      next_search = t + setup_.mode_interval;
    };
    sim_->run(
        no_step_limit, [](const auto&) {}, 1,
        [&](const auto& s) {
          search_when_due(s.time());
          if (s.time() - t_start > setup_.max_consolidation_time) return true;
          const double f = lid_force(s), z = s.walls()[lid_].point.z();
          watch(s.time(), f / target, z);
          if (f > 0.3 * target) {
            n += 1.0;
            sz += z;
            sf += f;
            szz += z * z;
            szf += z * f;
          }
          return f > 0.8 * target;
        });
    const double variance = szz - sz * sz / n, covariance = szf - sz * sf / n;
    bed_stiffness_ = n >= 10.0 && variance > 0.0 ? -covariance / variance : 0.0;
    if (!(bed_stiffness_ > 0.0))
      throw parameter_error("max consolidation time", setup_.max_consolidation_time,
                            "enough time for the lid to bring the sample to the normal stress (lid force " +
                                detail::format_number(lid_force(*sim_)) + " N of " + detail::format_number(target) +
                                " N after it)");
    sim_->set_servo(
        lid_, servo_control::for_stiffness(target, bed_stiffness_, setup_.servo_time_constant, setup_.servo_max_speed));
    // The hold: 1 ms means of the lid force.
    const double t_hold = sim_->time();
    const auto blocks_needed = std::max<std::uint64_t>(1, static_cast<std::uint64_t>(setup_.hold_time / 1e-3));
    std::uint64_t in_block = 0, held = 0;
    double sum = 0.0, block_end = t_hold + 1e-3;
    std::vector<double> block_heights;  // the lid at the end of each block held so far
    bool done = false;
    sim_->run(
        no_step_limit, [](const auto&) {}, 1,
        [&](const auto& s) {
          search_when_due(s.time());
          if (s.time() - t_hold > setup_.max_consolidation_time) return true;
          const double f = lid_force(s);
          watch(s.time(), f / target, s.walls()[lid_].point.z());
          sum += f;
          ++in_block;
          if (s.time() < block_end) return false;
          block_end += 1e-3;
          const bool within = std::abs(sum / static_cast<double>(in_block) - target) < 0.05 * target;
          in_block = 0;
          sum = 0.0;
          if (!within) {
            held = 0;
            block_heights.clear();
            return false;
          }
          ++held;
          block_heights.push_back(s.walls()[lid_].point.z());
          if (held < blocks_needed) return false;
          const double z = block_heights.back(), z0 = block_heights[block_heights.size() - blocks_needed];
          done = std::abs(z - z0) < 5e-3 * z;
          return done;
        });
    consolidation_held_ = done;
    check_agitation("consolidation");
    sim_->bonds().form_now(*sim_);
    consolidated_mode_ = sim_->stiffest_mode(5000, 1e-7, &mode_shape_);
    consolidated_height_ = lid_height();
    if (!(consolidated_height_ > 0.5 * setup_.ring_height + maker_.largest_reach()))
      throw parameter_error("solid fraction", setup_.solid_fraction,
                            "a value that fills the upper box: the consolidated sample is " +
                                detail::format_number(consolidated_height_) + " m high, the boxes part at " +
                                detail::format_number(0.5 * setup_.ring_height) + " m");
    stage_ = stage::consolidated;
    return consolidated_height_;
  }

  /// Shears to the displacement, recording a point every record_interval; `progress(fraction)`,
  /// then `save(rig)` at every point (where a checkpoint may be saved). A rig loaded mid-shear
  /// goes on from its last point.
  template <class Progress, class Save = void (*)(const soil_shear_rig&)>
  std::vector<soil_shear_point> shear(
      Progress&& progress, Save&& save = [](const soil_shear_rig&) {}) {
    const double duration = setup_.shear_displacement / setup_.shear_speed;
    if (stage_ != stage::shearing) {
      *shear_start_ = sim_->time();
      // Points every record_interval of time; the step found again every mode_interval.
      shear_ = {sim_->time(), sim_->time() + setup_.record_interval, sim_->time(), {}};
      shear_steps_ = {std::numeric_limits<double>::infinity(), 0.0};
      stage_ = stage::shearing;
    }
    const double t0 = shear_.start;
    double& next_record = shear_.next_record;
    double& next_search = shear_.next_search;
    std::vector<soil_shear_point>& curve = shear_.curve;
    while (sim_->time() - t0 < duration - 0.5 * sim_->time_step()) {
      if (sim_->time() >= next_search - 0.5 * sim_->time_step()) {
        retune_step(setup_.shear_time_step_factor);
        next_search += setup_.mode_interval;
        shear_steps_.first = std::min(shear_steps_.first, sim_->time_step());
        shear_steps_.second = std::max(shear_steps_.second, sim_->time_step());
      }
      const double dt = sim_->time_step();
      const double until = std::min({next_record, next_search, t0 + duration});
      sim_->run(std::max<std::uint64_t>(1, static_cast<std::uint64_t>(std::llround((until - sim_->time()) / dt))));
      if (sim_->time() < next_record - 0.5 * dt) continue;
      next_record += setup_.record_interval;
      const simulation_type& s = *sim_;
      soil_shear_point p;
      p.time = s.time() - t0;
      p.displacement = setup_.shear_speed * p.time;
      p.shear_stress =
          (s.surface_force(upper_ring_).x() + s.surface_force(upper_face_).x() + s.wall_force(lid_).x()) / area_;
      p.normal_stress = -s.wall_force(lid_).dot(s.walls()[lid_].normal) / area_;
      p.lid_height = lid_height();
      p.intact_bonds = s.bonds().intact_count();
      p.straw_intact_bonds = straw_bonds_intact();
      if (setup_.straw)
        for (std::size_t f = 0; f < 3; ++f)
          straw_strength_used_[f] = std::max(straw_strength_used_[f], s.bonds().strength_used(straw_families[f]));
      curve.push_back(p);
      check_agitation("shear");
      progress(p.time / duration);
      save(std::as_const(*this));
    }
    sheared_mode_ = sim_->stiffest_mode(5000, 1e-7, &mode_shape_);
    return curve;
  }

  [[nodiscard]] simulation_type& sim() noexcept { return *sim_; }
  [[nodiscard]] const simulation_type& sim() const noexcept { return *sim_; }
  [[nodiscard]] const std::vector<soil_particle>& particles() const noexcept { return particles_; }
  [[nodiscard]] const soil_particle_maker& maker() const noexcept { return maker_; }
  /// The step of the preparation, the longest of the loaded phases.
  [[nodiscard]] double time_step() const noexcept { return dt_; }
  /// The shortest and longest step of the shear.
  [[nodiscard]] std::pair<double, double> shear_steps() const noexcept { return shear_steps_; }
  /// The largest ratio of the step that ran to the critical step found after it (at most 1:
  /// above, the run stops).
  [[nodiscard]] double largest_step_over_critical() const noexcept { return largest_step_over_critical_; }
  /// Searches for the stiffest mode and their power iterations.
  [[nodiscard]] std::uint64_t mode_searches() const noexcept { return mode_searches_; }
  [[nodiscard]] std::uint64_t mode_iterations() const noexcept { return mode_iterations_; }
  [[nodiscard]] double area() const noexcept { return area_; }
  /// The simulation's time when the shear began (s; meaningful once shear() has started).
  [[nodiscard]] double shear_start_time() const noexcept { return shear_.start; }
  [[nodiscard]] double settled_height() const noexcept { return settled_height_; }
  [[nodiscard]] double consolidated_height() const noexcept { return consolidated_height_; }
  /// The fastest sphere speed seen at the end of the consolidation and at the curve's points (m/s).
  [[nodiscard]] double fastest_speed() const noexcept { return fastest_speed_; }
  /// Where that sphere was.
  [[nodiscard]] const vec3& fastest_where() const noexcept { return fastest_where_; }
  /// The bed's stiffness (N/m) the lid measured on its approach; the servo's gains come from it.
  [[nodiscard]] double bed_stiffness() const noexcept { return bed_stiffness_; }
  /// The stiffest mode of the contacts (simulation::stiffest_mode) once consolidated and
  /// bonded, and at the end of the shear.
  [[nodiscard]] const engine::stiffest_mode& consolidated_mode() const noexcept { return consolidated_mode_; }
  [[nodiscard]] const engine::stiffest_mode& sheared_mode() const noexcept { return sheared_mode_; }
  /// Whether the lid held the stress by the criterion before max_consolidation_time.
  [[nodiscard]] bool consolidation_held() const noexcept { return consolidation_held_; }
  [[nodiscard]] double lid_height() const { return sim_->walls()[lid_].point.z(); }
  /// Solid volume of the particles over the ring's volume up to the lid.
  [[nodiscard]] double solid_fraction() const { return solid_volume_ / (area_ * lid_height()); }
  [[nodiscard]] double bulk_density() const {
    if (!setup_.straw) return solid_fraction() * setup_.soil.density;
    return ((solid_volume_ - straw_volume_) * setup_.soil.density + straw_mass_) / (area_ * lid_height());
  }

  // ---- the straw (a composite sample; none, zero or false for the soil alone) ----
  [[nodiscard]] bool has_straw() const noexcept { return setup_.straw.has_value(); }
  /// Bond families: 0 soil-soil, 1 skin-skin, 2 skin-pulp, 3 pulp-pulp.
  static constexpr int soil_family = 0;
  static constexpr std::array<int, 3> straw_families{1, 2, 3};
  [[nodiscard]] bool is_straw(material_id m) const noexcept { return setup_.straw && (m == skin_ || m == pulp_); }
  [[nodiscard]] material_id skin_material() const noexcept { return skin_; }
  [[nodiscard]] material_id pulp_material() const noexcept { return pulp_; }
  [[nodiscard]] std::size_t straw_spheres() const noexcept { return straw_spheres_; }
  /// The stable id of the first straw sphere: piece k holds the ids from first + k n to first +
  /// (k + 1) n - 1, n its spheres (they are added after the soil, piece by piece).
  [[nodiscard]] std::size_t first_straw_id() const noexcept { return first_straw_id_; }
  /// The seed of the pieces' pulp (the first of piece.seed, piece.seed + 1, ... that packed).
  [[nodiscard]] std::uint64_t straw_layout_seed() const noexcept { return layout_seed_; }
  [[nodiscard]] double straw_mass() const noexcept { return straw_mass_; }
  [[nodiscard]] double straw_volume() const noexcept { return straw_volume_; }
  [[nodiscard]] std::size_t straw_bonds_intact() const {
    std::size_t n = 0;
    if (setup_.straw)
      for (const int f : straw_families) n += sim_->bonds().intact_count(f);
    return n;
  }
  /// The largest share of its strength a straw bond of each family (skin-skin, skin-pulp,
  /// pulp-pulp) carried at the shear's curve points (1 breaks it; parallel_bonds::strength_used).
  [[nodiscard]] const std::array<double, 3>& straw_strength_used() const noexcept { return straw_strength_used_; }
  [[nodiscard]] std::size_t straw_bonds_formed() const {
    std::size_t n = 0;
    if (setup_.straw)
      for (const int f : straw_families) n += sim_->bonds().formed_count(f);
    return n;
  }

 private:
  /// The shear's loop state (a checkpoint carries it).
  struct shear_state {
    double start = 0.0, next_record = 0.0, next_search = 0.0;
    std::vector<soil_shear_point> curve;
  };

  /// The rig's own state through a checkpoint archive (the set-up is the constructor's).
  template <class Archive>
  void state(Archive& a) {
    a(stage_, dt_, settled_height_, consolidated_height_, bed_stiffness_, fastest_speed_, fastest_where_);
    a(consolidated_mode_, sheared_mode_, mode_shape_, shear_steps_, largest_step_over_critical_, mode_searches_);
    a(mode_iterations_, consolidation_held_, *shear_start_);
    a(shear_.start, shear_.next_record, shear_.next_search, shear_.curve, straw_strength_used_);
  }

  /// The step of the loaded phases from the stiffest mode as the contacts stand:
  /// critical_step_fraction of its critical step, at most the preparation's, times `factor`
  /// (the shear's step check). A step that ran above the critical one stops the run.
  void retune_step(double factor) {
    const engine::stiffest_mode mode = sim_->stiffest_mode(2000, 1e-5, &mode_shape_);
    ++mode_searches_;
    mode_iterations_ += static_cast<std::uint64_t>(mode.iterations);
    if (!std::isfinite(mode.critical_time_step)) {
      sim_->set_time_step(factor * dt_);
      return;
    }
    const double ratio = sim_->time_step() / mode.critical_time_step;
    largest_step_over_critical_ = std::max(largest_step_over_critical_, ratio);
    if (ratio > 1.0)
      throw parameter_error("critical step fraction", setup_.critical_step_fraction,
                            "a smaller value: the step that ran (" + detail::format_number(sim_->time_step()) +
                                " s) is " + detail::format_number(ratio) +
                                " times the critical step of the contacts' stiffest mode (damping ratio " +
                                detail::format_number(mode.damping_ratio) + "): the bed was unstable");
    sim_->set_time_step(factor * std::min(dt_, setup_.critical_step_fraction * mode.critical_time_step));
  }

  /// Stops the run when a sphere moves faster than runaway_speed: the packed bed is unstable at
  /// this step (it boils quietly rather than diverging) and the curve would not be the soil's.
  void check_agitation(const char* phase) {
    const auto& p = sim_->particles();
    double fastest = 0.0;
    std::size_t which = 0;
    for (std::size_t i = 0; i < p.size(); ++i)
      if (p.velocity[i].squaredNorm() > fastest) {
        fastest = p.velocity[i].squaredNorm();
        which = i;
      }
    fastest = std::sqrt(fastest);
    if (fastest > fastest_speed_) {
      fastest_speed_ = fastest;
      fastest_where_ = p.position[which];
    }
    if (fastest > setup_.runaway_speed) {
      // Where it happens and how close the step is to the critical step of the stiffest mode.
      const engine::stiffest_mode mode = sim_->stiffest_mode();
      const auto place = [&](const vec3& x) {
        return "r = " + detail::format_number(std::hypot(x.x(), x.y())) + " m, z = " + detail::format_number(x.z()) +
               " m";
      };
      throw parameter_error(
          "critical step fraction", setup_.critical_step_fraction,
          "a smaller value: in the " + std::string(phase) + " a sphere moves at " + detail::format_number(fastest) +
              " m/s at " + place(p.position[which]) + " (runaway speed " + detail::format_number(setup_.runaway_speed) +
              " m/s; the boxes part at z = " + detail::format_number(0.5 * setup_.ring_height) + " m, ring radius " +
              detail::format_number(0.5 * setup_.ring_diameter) + " m); the step is " +
              detail::format_number(sim_->time_step() / mode.critical_time_step) +
              " of the stiffest mode's critical step (damping ratio " + detail::format_number(mode.damping_ratio) +
              ", at " + place(mode.where) + ") (docs/soil-model.md)");
    }
  }

  [[nodiscard]] double top_of_particles() const {
    const auto& p = sim_->particles();
    double top = 0.0;
    for (std::size_t i = 0; i < p.size(); ++i) top = std::max(top, p.position[i].z() + p.radius[i]);
    return top;
  }

  soil_shear_setup setup_;
  soil_particle_maker maker_;
  soil_materials materials_;
  std::vector<soil_particle> particles_;
  std::unique_ptr<simulation_type> sim_;
  std::shared_ptr<double> shear_start_;
  std::size_t floor_ = 0, lid_ = 0, lower_ring_ = 0, upper_ring_ = 0, upper_face_ = 0, lower_face_ = 0;
  double area_ = 0.0, solid_volume_ = 0.0, column_height_ = 0.0, dt_ = 0.0;
  material_id skin_ = 0, pulp_ = 0;
  std::size_t straw_spheres_ = 0;
  std::uint64_t layout_seed_ = 0;
  std::size_t first_straw_id_ = 0;
  std::array<double, 3> straw_strength_used_{};
  double straw_volume_ = 0.0, straw_mass_ = 0.0;
  double settled_height_ = 0.0, consolidated_height_ = 0.0, bed_stiffness_ = 0.0, fastest_speed_ = 0.0;
  engine::stiffest_mode consolidated_mode_, sheared_mode_;
  engine::mode_shape mode_shape_;
  vec3 fastest_where_ = vec3::Zero();
  std::pair<double, double> shear_steps_{0.0, 0.0};
  double largest_step_over_critical_ = 0.0;
  std::uint64_t mode_searches_ = 0, mode_iterations_ = 0;
  bool consolidation_held_ = false;
  stage stage_ = stage::placed;
  shear_state shear_;
};

}  // namespace tilth
