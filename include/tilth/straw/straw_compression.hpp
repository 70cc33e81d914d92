#pragma once
// The study's axial compression test of the bonded straw segment (straw-soil-study.md §3): the
// segment stands between two steel plates along its axis, each touching the segment's end
// (the top plate starts at the top of the highest sphere); the lower plate is fixed, the upper
// moves down at the plate speed; the plate force is recorded against the displacement up to
// `max_displacement` (or, with `stop_after_yield`, until the critical load is found). The bonds
// form stress-free at t = 0.
//
// Critical load: the force-displacement curve is smoothed by a moving average over
// `smoothing` of displacement; the critical load is its first peak that is followed by a drop
// of at least `peak_drop` (5 %) of that peak - the yield the study reads - or, when the curve
// never drops so, its maximum. Peaks below `min_peak` (5 N) are ignored: the first contacts of
// the plates ring at a fraction of a newton. The displacement at that point is reported with it.
//
// Time step: automatic by default, the smaller of the contact limit (0.4 x Rayleigh of the
// smallest sphere, Hertz at the plate speed) and the stiffest bond's natural period /
// `steps_per_bond_period` (40). The elastic slope is right at period / 20, but the critical
// load - the skin shell buckling - is not: at the study optimum it read 121.4 N at period / 20
// (1.6 us), 170.0 N at period / 40 (0.8 us) and 173.2 N at 0.5 us (the study's step), so the
// default takes 40 (1.9 % from the study's step).
// The study's 2 mm/min cannot be simulated in real time: the default plate speed is scaled
// (quasi-static check: rerun at half the speed, `check_rate`).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <vector>

#include "tilth/bond/parallel_bonds.hpp"
#include "tilth/contact/hertz_mindlin.hpp"
#include "tilth/scenario/bond_rig.hpp"
#include "tilth/simulation.hpp"
#include "tilth/straw/straw_segment.hpp"

namespace tilth {

struct straw_compression_setup {
  straw_geometry geometry;
  straw_bond_parameters bonds;
  straw_material_parameters materials;
  double plate_speed = 0.05;         ///< m/s (scaled; the study: 2 mm/min)
  double max_displacement = 3e-3;    ///< m
  double time_step = 0.0;            ///< s; 0: automatic
  double steps_per_bond_period = 40; ///< automatic step: the stiffest bond's period over this
  double smoothing = 0.05e-3;        ///< m of displacement for the moving average
  double peak_drop = 0.05;           ///< relative drop after a peak that makes it the critical load
  double min_peak = 5.0;             ///< N; smaller peaks are contact noise, not yield
  /// Bond dashpots: 0.3 by default so the scaled plate speed is quasi-static (undamped, the
  /// critical load still falls from 184 to 144 N as the speed drops from 0.05 to 0.005 m/s on a
  /// 10 mm segment; damped, halving 0.05 m/s changes it by 1.1 %). EDEM has none: set 0 for parity.
  double bond_damping_ratio = 0.3;
  bool stop_after_yield = false;     ///< end the run once the critical load is found (the 5 % drop seen)
  int samples = 600;                 ///< points of the force-displacement curve
  int threads = 1;
  std::function<void(double fraction)> progress;  ///< called at every sample, if set

  void validate() const {
    geometry.validate();
    check::positive("plate speed", plate_speed);
    check::positive("max displacement", max_displacement);
    if (max_displacement >= geometry.length) throw parameter_error("max displacement", max_displacement, "(0, length)");
    check::non_negative("time step", time_step);
    if (!(steps_per_bond_period >= 10.0 && steps_per_bond_period <= 1e4))
      throw parameter_error("steps per bond period", steps_per_bond_period, "[10, 1e4]");
    check::positive("smoothing", smoothing);
    check::in_open("peak drop", peak_drop, 0.0, 1.0);
    check::non_negative("min peak", min_peak);
    check::non_negative("bond damping ratio", bond_damping_ratio);
    if (samples < 10 || samples > 1000000) throw parameter_error("samples", samples, "[10, 1e6]");
  }
};

struct straw_compression_point {
  double displacement, force;
  std::size_t intact_bonds;
};

struct straw_compression_result {
  std::vector<straw_compression_point> curve;
  double critical_load = 0.0, critical_displacement = 0.0;
  std::array<std::size_t, 3> bonds_before{}, bonds_after{};  ///< skin_skin, skin_pulp, pulp_pulp
  bool yielded = false;  ///< the curve dropped by peak_drop after the critical load (else: its maximum)
  std::size_t skin = 0, pulp_large = 0, pulp_small = 0;
  double pulp_solid_fraction = 0.0, height = 0.0;
  std::uint64_t steps = 0;
  double time_step = 0.0, wall_time = 0.0;
  std::vector<std::string> warnings;
  particle_store initial_state, final_state;  ///< after bond formation, and at the end
  std::vector<bond> initial_bonds, final_bonds;
};

struct critical_point {
  double load = 0.0, displacement = 0.0;
  bool yielded = false;  ///< a drop of peak_drop followed the peak
};

/// The critical load of a curve by the rule in the header.
inline critical_point critical_load(const std::vector<straw_compression_point>& curve, double smoothing, double peak_drop,
                                    double min_peak = 5.0) {
  if (curve.empty()) return {};
  std::vector<double> smooth(curve.size());
  std::size_t lo = 0, hi = 0;
  double sum = 0.0;
  for (std::size_t k = 0; k < curve.size(); ++k) {  // centred window of +-smoothing/2
    while (hi < curve.size() && curve[hi].displacement <= curve[k].displacement + 0.5 * smoothing) sum += curve[hi++].force;
    while (curve[lo].displacement < curve[k].displacement - 0.5 * smoothing) sum -= curve[lo++].force;
    smooth[k] = sum / static_cast<double>(hi - lo);
  }
  std::size_t best = 0;
  for (std::size_t k = 0; k < curve.size(); ++k) {
    if (smooth[k] > smooth[best]) best = k;
    // Only where the window is whole: the last points average over less.
    if (smooth[best] > min_peak && smooth[k] < (1.0 - peak_drop) * smooth[best] &&
        curve[k].displacement + 0.5 * smoothing <= curve.back().displacement)
      return {smooth[best], curve[best].displacement, true};
  }
  return {smooth[best], curve[best].displacement, false};
}

inline straw_compression_result run_straw_compression(const straw_compression_setup& s) {
  s.validate();
  const auto clock_start = std::chrono::steady_clock::now();
  straw_compression_result out;
  const straw_layout layout = build_straw_layout(s.geometry);
  out.skin = layout.skin;
  out.pulp_large = layout.pulp_large;
  out.pulp_small = layout.pulp_small;
  out.pulp_solid_fraction = layout.pulp_solid_fraction;
  out.height = layout.height;
  straw_materials m = make_straw_materials(s.materials);
  bond_table table = make_straw_bonds(m, s.bonds);
  if (s.bond_damping_ratio > 0.0)
    for (int f = 0; f < 3; ++f) {
      bond_parameters p = table.parameters(f);
      p.damping_ratio = s.bond_damping_ratio;
      table.set(f == 2 ? m.pulp : m.skin, f == 0 ? m.skin : m.pulp, p);
    }
  bond_settings bs;
  bs.contact_radius_multiplier = s.geometry.contact_radius_multiplier;
  auto material_of = [&](const straw_sphere& x) { return x.kind == straw_sphere_kind::skin ? m.skin : m.pulp; };

  // The bonds' natural periods, from a dry formation.
  double dt = s.time_step;
  {
    bond_settings dry = bs;
    dry.min_steps_per_period = dry.warn_steps_per_period = 1e-300;
    parallel_bonds probe(table, dry);
    bond_rig rig(1.0);
    for (const auto& x : layout.spheres) rig.particles().add_sphere({x.position, x.radius, material_of(x)}, m.table[material_of(x)].density);
    probe.form_now(rig);
    double shortest = std::numeric_limits<double>::infinity();
    for (const bond& b : probe.bonds()) shortest = std::min(shortest, probe.bond_period(rig.particles(), b));
    if (dt == 0.0) dt = shortest / s.steps_per_bond_period;
  }
  simulation_settings settings;
  settings.gravity = vec3(0, 0, -9.81);
  const double R = 0.5 * s.geometry.outer_diameter;
  settings.domain_lower = vec3(-2 * R, -2 * R, -0.5 * s.geometry.length);
  settings.domain_upper = vec3(2 * R, 2 * R, 1.5 * s.geometry.length);
  settings.threads = s.threads;
  settings.time_step = dt;
  if (s.time_step == 0.0) {
    // Contact limit: probe with a tiny step, then take the smaller.
    settings.time_step = 1e-12;
    simulation<hertz_mindlin> probe(m.table, settings, {}, verlet_list<linked_cell>(0.0));
    for (const auto& x : layout.spheres) probe.add_sphere({x.position, x.radius, material_of(x), vec3(0, 0, -s.plate_speed)});
    probe.add_wall(plane::through(vec3::Zero(), vec3::UnitZ(), m.steel));
    settings.time_step = dt = std::min(dt, probe.stable_time_step());
  }
  out.time_step = dt;
  using sim_type = simulation<hertz_mindlin, parallel_bonds, velocity_verlet, verlet_list<linked_cell>>;
  sim_type sim(m.table, settings, {}, verlet_list<linked_cell>(0.1 * s.geometry.pulp_small_radius), parallel_bonds(table, bs));
  for (const auto& x : layout.spheres) sim.add_sphere({x.position, x.radius, material_of(x)});
  sim.add_wall(plane::through(vec3::Zero(), vec3::UnitZ(), m.steel));
  const std::size_t top = sim.add_wall(plane::through(vec3(0, 0, layout.height), -vec3::UnitZ(), m.steel));
  sim.set_wall_motion(top, [v = s.plate_speed](double) { return vec3(0, 0, -v); });
  sim.bonds().form_now(sim);
  out.warnings = sim.bonds().warnings();
  out.initial_state = sim.particles();
  out.initial_bonds = sim.bonds().bonds();
  for (int f = 0; f < 3; ++f) out.bonds_before[static_cast<std::size_t>(f)] = sim.bonds().formed_count(f);

  const double duration = s.max_displacement / s.plate_speed;
  const auto total_steps = static_cast<std::uint64_t>(std::ceil(duration / dt));
  const std::uint64_t every = std::max<std::uint64_t>(1, total_steps / static_cast<std::uint64_t>(s.samples));
  sim.run(
      total_steps,
      [&](const auto& t) {
        out.curve.push_back({s.plate_speed * t.time(), t.wall_force(top).z(), t.bonds().intact_count()});
        if (s.progress) s.progress(static_cast<double>(t.step_count()) / static_cast<double>(total_steps));
      },
      every, [&](const auto&) { return s.stop_after_yield && critical_load(out.curve, s.smoothing, s.peak_drop, s.min_peak).yielded; });
  out.steps = sim.step_count();
  for (int f = 0; f < 3; ++f) out.bonds_after[static_cast<std::size_t>(f)] = sim.bonds().intact_count(f);
  const critical_point c = critical_load(out.curve, s.smoothing, s.peak_drop, s.min_peak);
  out.critical_load = c.load;
  out.critical_displacement = c.displacement;
  out.yielded = c.yielded;
  out.final_state = sim.particles();
  out.final_bonds = sim.bonds().bonds();
  out.wall_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - clock_start).count();
  return out;
}

}  // namespace tilth
