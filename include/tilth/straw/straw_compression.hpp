#pragma once
// The study's axial compression test of the bonded straw segment (Xu et al. 2024, §2.3;
// docs/straw-model.md): the segment stands between two steel plates along its axis, each
// touching the segment's end (the top plate starts at the top of the highest sphere); the lower
// plate is fixed, the upper moves down at the plate speed; the plate force is recorded against
// the displacement up to `max_displacement` (or, with `stop_after_yield`, until the critical
// load is found). The bonds form stress-free at t = 0, and nothing damps them (EDEM has no bond
// damping; `bond_damping_ratio` adds dashpots for studies of their effect only).
//
// Critical load: the force-displacement curve is smoothed by a moving average over
// `smoothing` of displacement; the critical load is its first peak that is followed by a drop
// of at least `peak_drop` of that peak - the yield - or, when the curve never drops so, its
// maximum (`yielded` false). Peaks below `min_peak` (5 N) are ignored: the first contacts of the
// plates ring at a fraction of a newton. The displacement at that point, and the bonds broken
// by family up to it and up to the end, are reported with it.
//
// Time step: automatic by default, the smaller of the contact limit (0.4 x Rayleigh of the
// smallest sphere, Hertz at the plate speed) and the stiffest bond's natural period /
// `steps_per_bond_period`; a step coarser than period / `min_steps_per_bond_period` - the
// resolution at which the critical load was shown converged (docs/validation.md) - is refused
// unless `allow_unconverged_step` is set. The study's 2 mm/min cannot be simulated in real
// time: the default plate speed is scaled, and `check_straw_convergence` shows what halving the
// step, halving the speed and changing the specimen do to the critical load.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <exception>
#include <filesystem>
#include <functional>
#include <limits>
#include <mutex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "tilth/bond/parallel_bonds.hpp"
#include "tilth/contact/hertz_mindlin.hpp"
#include "tilth/io/checkpoint.hpp"
#include "tilth/scenario/bond_rig.hpp"
#include "tilth/simulation.hpp"
#include "tilth/straw/straw_segment.hpp"

namespace tilth {

struct straw_compression_setup {
  straw_geometry geometry;
  straw_bond_parameters bonds;
  straw_material_parameters materials;
  double plate_speed = 0.05;              ///< m/s (scaled; the study: 2 mm/min)
  double max_displacement = 3e-3;         ///< m
  double time_step = 0.0;                 ///< s; 0: automatic
  double steps_per_bond_period = 40;      ///< automatic step: the stiffest bond's period over this
  double min_steps_per_bond_period = 40;  ///< coarser steps are refused: convergence was shown at this resolution
  bool allow_unconverged_step = false;    ///< run a coarser step anyway (smoke tests, convergence studies)
  double smoothing = 0.05e-3;             ///< m of displacement for the moving average
  double peak_drop = 0.01;                ///< relative drop after a peak that makes it the critical load
  double min_peak = 5.0;                  ///< N; smaller peaks are contact noise, not yield
  double bond_damping_ratio = 0.0;        ///< bond dashpots (EDEM has none; for studies of their effect)
  /// Type A rolling friction integrated implicitly (contact/rolling/constant_torque.hpp): the
  /// converged form for a quasi-static test; false gives EDEM's explicit torque, which chatters
  /// and makes the critical load depend on the time step.
  bool implicit_rolling_friction = true;
  /// Rolling friction between the straw's own spheres (skin-skin, skin-pulp, pulp-pulp; Table 1).
  /// Off by default: every touching pair of the specimen is bonded, and a bond's bending and
  /// twisting stiffness is its resistance to rolling (docs/straw-model.md); the plates keep theirs.
  bool rolling_friction_between_straw_spheres = false;
  bool rolling_friction_limiter = false;  ///< the explicit torque's anti-reversal limiter (a study option)
  double rolling_limiter_contacts =
      12.0;                       ///< the limiter's n: contacts whose limited torques together may not reverse a spin
  bool stop_after_yield = false;  ///< end the run once the critical load is found (the peak_drop seen)
  int samples = 600;              ///< points of the force-displacement curve
  int threads = 1;
  /// Checkpoints (docs/checkpoints.md): with a file, the run saves its whole state there every
  /// checkpoint_every seconds of wall time (at a curve sample) and, started again with the same
  /// file, set-up and key, goes on from the last one, to the same bytes; the file is removed
  /// when the run ends. A file written by another set-up is not used (the run starts afresh).
  std::filesystem::path checkpoint_file;
  double checkpoint_every = 60.0;  ///< s of wall time
  /// The caller's description of the set-up (the material pairs' coefficients are not part of
  /// the saved state): a checkpoint written under another key is not used.
  std::string checkpoint_key;
  std::function<void(double fraction)> progress;  ///< called at every sample, if set

  void validate() const {
    geometry.validate();
    check::positive("plate speed", plate_speed);
    check::positive("max displacement", max_displacement);
    if (max_displacement >= geometry.length) throw parameter_error("max displacement", max_displacement, "(0, length)");
    check::non_negative("time step", time_step);
    if (!(steps_per_bond_period >= 10.0 && steps_per_bond_period <= 1e4))
      throw parameter_error("steps per bond period", steps_per_bond_period, "[10, 1e4]");
    if (!(min_steps_per_bond_period >= 10.0 && min_steps_per_bond_period <= 1e4))
      throw parameter_error("min steps per bond period", min_steps_per_bond_period, "[10, 1e4]");
    check::positive("smoothing", smoothing);
    check::in_open("peak drop", peak_drop, 0.0, 1.0);
    check::non_negative("min peak", min_peak);
    check::non_negative("bond damping ratio", bond_damping_ratio);
    if (samples < 10 || samples > 1000000) throw parameter_error("samples", samples, "[10, 1e6]");
    check::non_negative("checkpoint every", checkpoint_every);
  }
};

struct straw_compression_point {
  double displacement, force;
  std::size_t intact_bonds;

  template <class Archive>
  void checkpoint(Archive& a) {
    a(displacement, force, intact_bonds);
  }
};

using straw_bond_counts = std::array<std::size_t, 3>;  ///< skin_skin, skin_pulp, pulp_pulp

struct straw_compression_result {
  std::vector<straw_compression_point> curve;
  double critical_load = 0.0, critical_displacement = 0.0;
  straw_bond_counts bonds_before{}, bonds_after{};
  straw_bond_counts broken_at_critical{};  ///< bonds broken up to the critical displacement
  std::vector<bond_break_event> breaks;    ///< every break, in time order
  double bond_period = 0.0;                ///< s, the stiffest bond's natural period
  bool yielded = false;  ///< the curve dropped by peak_drop after the critical load (else: its maximum)
  std::size_t skin = 0, pulp_large = 0, pulp_small = 0;
  double pulp_solid_fraction = 0.0, height = 0.0;
  std::uint64_t steps = 0;
  std::uint64_t resumed_from_step = 0;  ///< the checkpoint's step it went on from (0: from the start)
  double time_step = 0.0, wall_time = 0.0;
  std::vector<std::string> warnings;
  particle_store initial_state, final_state;  ///< after bond formation, and at the end
  std::vector<bond> initial_bonds, final_bonds;

  /// Bonds per sphere (each bond counted at both ends), at formation.
  [[nodiscard]] double bonds_per_sphere() const {
    const std::size_t n = skin + pulp_large + pulp_small;
    return n ? 2.0 * static_cast<double>(bonds_before[0] + bonds_before[1] + bonds_before[2]) / static_cast<double>(n)
             : 0.0;
  }
  [[nodiscard]] straw_bond_counts broken_at_end() const {
    return {bonds_before[0] - bonds_after[0], bonds_before[1] - bonds_after[1], bonds_before[2] - bonds_after[2]};
  }
};

struct critical_point {
  double load = 0.0, displacement = 0.0;
  bool yielded = false;  ///< a drop of peak_drop followed the peak
};

/// The critical load of a curve by the rule in the header.
inline critical_point critical_load(const std::vector<straw_compression_point>& curve, double smoothing,
                                    double peak_drop, double min_peak = 5.0) {
  if (curve.empty()) return {};
  std::vector<double> smooth(curve.size());
  std::size_t lo = 0, hi = 0;
  double sum = 0.0;
  for (std::size_t k = 0; k < curve.size(); ++k) {  // centred window of +-smoothing/2
    while (hi < curve.size() && curve[hi].displacement <= curve[k].displacement + 0.5 * smoothing)
      sum += curve[hi++].force;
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

/// The compression test, set up: the segment, bonded, between the plates, the top plate moving.
/// run_straw_compression runs it; tilth-bench-bonded times its steps.
struct straw_compression_rig {
  using simulation_type = simulation<hertz_mindlin, parallel_bonds, velocity_verlet, verlet_list<linked_cell>>;
  straw_layout layout;
  simulation_type sim;
  std::size_t top_plate = 0;  ///< the moving plate's wall index
  double bond_period = 0.0;   ///< s, the stiffest bond's natural period
};

inline straw_compression_rig make_straw_compression(const straw_compression_setup& s) {
  s.validate();
  straw_layout layout = build_straw_layout(s.geometry);
  straw_material_parameters material_values = s.materials;
  (void)make_straw_materials(material_values);  // every value given is checked, also those zeroed next
  if (!s.rolling_friction_between_straw_spheres)
    for (auto* pair : {&material_values.skin_skin, &material_values.skin_pulp, &material_values.pulp_pulp})
      pair->rolling_friction = 0.0;
  straw_materials m = make_straw_materials(material_values);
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
  double dt = s.time_step, bond_period = 0.0;
  {
    bond_settings dry = bs;
    dry.min_steps_per_period = dry.warn_steps_per_period = 1e-300;
    parallel_bonds probe(table, dry);
    bond_rig rig(1.0);
    for (const auto& x : layout.spheres)
      rig.particles().add_sphere({x.position, x.radius, material_of(x)}, m.table[material_of(x)].density);
    probe.form_now(rig);
    double shortest = std::numeric_limits<double>::infinity();
    for (const bond& b : probe.bonds()) shortest = std::min(shortest, probe.bond_period(rig.particles(), b));
    bond_period = shortest;
    if (dt == 0.0) dt = shortest / s.steps_per_bond_period;
    if (dt > shortest / s.min_steps_per_bond_period * (1.0 + 1e-12) && !s.allow_unconverged_step)
      throw parameter_error(
          "time step", dt,
          "(0, " + detail::format_number(shortest / s.min_steps_per_bond_period) + "] s: the stiffest bond's period " +
              detail::format_number(shortest) + " s / " + detail::format_number(s.min_steps_per_bond_period) +
              ", the resolution at which the critical load was shown converged (allow_unconverged_step to run anyway)");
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
    for (const auto& x : layout.spheres)
      probe.add_sphere({x.position, x.radius, material_of(x), vec3(0, 0, -s.plate_speed)});
    probe.add_wall(plane::through(vec3::Zero(), vec3::UnitZ(), m.steel));
    settings.time_step = dt = std::min(dt, probe.stable_time_step());
  }
  using sim_type = straw_compression_rig::simulation_type;
  constant_torque rolling;
  rolling.integration =
      s.implicit_rolling_friction ? constant_torque::scheme::implicit : constant_torque::scheme::explicit_torque;
  rolling.anti_reversal_limiter = s.rolling_friction_limiter;
  rolling.limiter_contacts = s.rolling_limiter_contacts;
  straw_compression_rig rig{
      std::move(layout),
      sim_type(m.table, settings, hertz_mindlin(hertz{}, mindlin{}, rolling),
               verlet_list<linked_cell>(0.1 * s.geometry.pulp_small_radius), parallel_bonds(table, bs)),
      0, bond_period};
  auto& sim = rig.sim;
  for (const auto& x : rig.layout.spheres) sim.add_sphere({x.position, x.radius, material_of(x)});
  sim.add_wall(plane::through(vec3::Zero(), vec3::UnitZ(), m.steel));
  rig.top_plate = sim.add_wall(plane::through(vec3(0, 0, rig.layout.height), -vec3::UnitZ(), m.steel));
  sim.set_wall_motion(rig.top_plate, [v = s.plate_speed](double) { return vec3(0, 0, -v); });
  sim.bonds().form_now(sim);
  return rig;
}

inline straw_compression_result run_straw_compression(const straw_compression_setup& s) {
  const auto clock_start = std::chrono::steady_clock::now();
  straw_compression_rig rig = make_straw_compression(s);
  auto& sim = rig.sim;
  const std::size_t top = rig.top_plate;
  const double dt = sim.time_step();
  straw_compression_result out;
  out.skin = rig.layout.skin;
  out.pulp_large = rig.layout.pulp_large;
  out.pulp_small = rig.layout.pulp_small;
  out.pulp_solid_fraction = rig.layout.pulp_solid_fraction;
  out.height = rig.layout.height;
  out.bond_period = rig.bond_period;
  out.time_step = dt;
  out.warnings = sim.bonds().warnings();
  out.initial_state = sim.particles();
  out.initial_bonds = sim.bonds().bonds();
  for (int f = 0; f < 3; ++f) out.bonds_before[static_cast<std::size_t>(f)] = sim.bonds().formed_count(f);

  const double duration = s.max_displacement / s.plate_speed;
  const auto total_steps = static_cast<std::uint64_t>(std::ceil(duration / dt));
  const std::uint64_t every = std::max<std::uint64_t>(1, total_steps / static_cast<std::uint64_t>(s.samples));
  // Checkpoints: the key covers the caller's description, the test's settings and the made
  // specimen's whole state (geometry, masses, bonds, step), so a file of another set-up is not used.
  std::string key;
  if (!s.checkpoint_file.empty()) {
    io::checkpoint_writer made;
    sim.write_checkpoint(made);
    std::ostringstream text;
    text.precision(17);
    text << s.checkpoint_key << " | state " << std::hex << io::detail::fnv1a(made.payload()) << std::dec << " | "
         << s.plate_speed << ' ' << s.max_displacement << ' ' << s.samples << ' ' << s.stop_after_yield << ' '
         << s.smoothing << ' ' << s.peak_drop << ' ' << s.min_peak << ' ' << s.threads;
    key = text.str();
    if (std::filesystem::exists(s.checkpoint_file)) {
      try {
        io::checkpoint_reader r(s.checkpoint_file);
        r.section("straw compression");
        r.expect("set-up", key);
        std::vector<straw_compression_point> curve;
        r(curve);
        sim.load_checkpoint(r);
        r.finish();
        out.curve = std::move(curve);
        out.resumed_from_step = sim.step_count();
      } catch (const io::checkpoint_error& e) {
        out.warnings.push_back(std::string("checkpoint not used, the run starts afresh: ") + e.what());
      }
    }
  }
  auto last_save = std::chrono::steady_clock::now();
  const auto save_if_due = [&](const straw_compression_rig::simulation_type& t) {
    if (s.checkpoint_file.empty() || !(s.checkpoint_every > 0.0)) return;
    const auto now = std::chrono::steady_clock::now();
    if (std::chrono::duration<double>(now - last_save).count() < s.checkpoint_every) return;
    io::checkpoint_writer w;
    w.section("straw compression");
    w(key, out.curve);
    t.write_checkpoint(w);
    w.save(s.checkpoint_file);
    last_save = now;
  };
  // Resumed at a sample: the same batches (samples every `every` steps from step 0) as unbroken.
  sim.run(
      total_steps - sim.step_count(),
      [&](const auto& t) {
        out.curve.push_back({s.plate_speed * t.time(), t.wall_force(top).z(), t.bonds().intact_count()});
        if (s.progress) s.progress(static_cast<double>(t.step_count()) / static_cast<double>(total_steps));
      },
      every,
      [&](const auto& t) {
        const bool stop = s.stop_after_yield && critical_load(out.curve, s.smoothing, s.peak_drop, s.min_peak).yielded;
        if (!stop) save_if_due(t);  // after the stop test: a resumed run makes the same decision
        return stop;
      });
  if (!s.checkpoint_file.empty()) {
    std::error_code ignored;
    std::filesystem::remove(s.checkpoint_file, ignored);
  }
  out.steps = sim.step_count();
  for (int f = 0; f < 3; ++f) out.bonds_after[static_cast<std::size_t>(f)] = sim.bonds().intact_count(f);
  const critical_point c = critical_load(out.curve, s.smoothing, s.peak_drop, s.min_peak);
  out.critical_load = c.load;
  out.critical_displacement = c.displacement;
  out.yielded = c.yielded;
  out.breaks = sim.bonds().break_events();
  for (const bond_break_event& e : out.breaks)
    if (s.plate_speed * e.time <= out.critical_displacement)
      ++out.broken_at_critical[static_cast<std::size_t>(e.family)];
  out.final_state = sim.particles();
  out.final_bonds = sim.bonds().bonds();
  out.wall_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - clock_start).count();
  return out;
}

/// Runs independent compression tests on `jobs` threads (one simulation per thread); results
/// in the order given; `progress`, if set, gets the mean fraction done over all of them. The
/// first error is rethrown once every thread has stopped.
inline std::vector<straw_compression_result> run_straw_compressions(const std::vector<straw_compression_setup>& given,
                                                                    int jobs,
                                                                    const std::function<void(double)>& progress = {}) {
  std::vector<straw_compression_setup> setups = given;
  std::vector<straw_compression_result> out(setups.size());
  std::vector<double> done(setups.size(), 0.0);
  std::size_t next = 0;
  std::mutex mutex;
  std::exception_ptr error;
  if (progress)
    for (std::size_t k = 0; k < setups.size(); ++k)
      setups[k].progress = [&, k](double f) {
        std::lock_guard lock(mutex);
        done[k] = f;
        double sum = 0.0;
        for (double d : done) sum += d;
        progress(sum / static_cast<double>(done.size()));
      };
  auto work = [&] {
    for (;;) {
      std::size_t k;
      {
        std::lock_guard lock(mutex);
        if (error || next >= setups.size()) return;
        k = next++;
      }
      try {
        out[k] = run_straw_compression(setups[k]);
      } catch (...) {
        std::lock_guard lock(mutex);
        if (!error) error = std::current_exception();
      }
    }
  };
  std::vector<std::thread> pool;
  for (int w = 1; w < std::min<int>(std::max(1, jobs), static_cast<int>(setups.size())); ++w) pool.emplace_back(work);
  work();
  for (auto& t : pool) t.join();
  if (error) std::rethrow_exception(error);
  return out;
}

/// What the critical load does when the numerics change: the step halved, the plate speed
/// halved, and other specimens (pulp seeds), each against the setup as given.
struct straw_convergence {
  straw_compression_result base, half_step, half_speed;
  std::vector<straw_compression_result> seeds;  ///< seed, seed + 1, ... (the first is the base)
  [[nodiscard]] double step_change() const { return half_step.critical_load / base.critical_load - 1.0; }
  [[nodiscard]] double speed_change() const { return half_speed.critical_load / base.critical_load - 1.0; }
  [[nodiscard]] double seed_mean() const {
    double sum = 0.0;
    for (const auto& r : seeds) sum += r.critical_load;
    return seeds.empty() ? 0.0 : sum / static_cast<double>(seeds.size());
  }
  [[nodiscard]] double seed_standard_deviation() const {
    if (seeds.size() < 2) return 0.0;
    const double mean = seed_mean();
    double sum = 0.0;
    for (const auto& r : seeds) sum += (r.critical_load - mean) * (r.critical_load - mean);
    return std::sqrt(sum / static_cast<double>(seeds.size() - 1));
  }
};

inline straw_convergence check_straw_convergence(const straw_compression_setup& s, int seeds = 5, int jobs = 1,
                                                 const std::function<void(double)>& progress = {}) {
  s.validate();
  if (seeds < 1 || seeds > 1000) throw parameter_error("convergence seeds", seeds, "[1, 1000]");
  straw_compression_setup base = s;
  base.progress = nullptr;
  // The base's step, resolved first, so "half" halves exactly the step the base ran with.
  if (base.time_step == 0.0) {
    straw_compression_setup probe = base;
    probe.max_displacement = std::min(base.max_displacement, 1e-6);
    probe.stop_after_yield = false;
    base.time_step = run_straw_compression(probe).time_step;
  }
  std::vector<straw_compression_setup> runs{base, base, base};
  runs[1].time_step = 0.5 * base.time_step;
  runs[2].plate_speed = 0.5 * base.plate_speed;
  for (int k = 1; k < seeds; ++k) {
    runs.push_back(base);
    runs.back().geometry.seed = base.geometry.seed + static_cast<std::uint64_t>(k);
  }
  auto results = run_straw_compressions(runs, jobs, progress);
  straw_convergence out;
  out.base = results[0];
  out.half_step = results[1];
  out.half_speed = results[2];
  out.seeds.push_back(results[0]);
  for (std::size_t k = 3; k < results.size(); ++k) out.seeds.push_back(results[k]);
  return out;
}

}  // namespace tilth
