// tilth-soil-shear: the direct shear test of the study's soil (soil/soil_shear.hpp) at each
// normal stress, then the Mohr-Coulomb line through the shear strengths. Writes per load a folder with
// curve.csv, result.json and VTK files of the particles and bonds before and after the shear;
// summary.json, shear_curves.png and mohr_coulomb.png. Loads run in parallel (--jobs); a load
// whose result.json matches the settings is reused, so a stopped run resumes.
// See examples/soil_shear/README.md.
#include "program_entries.hpp"

#include <CLI/CLI.hpp>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <map>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "tilth/io/atomic_file.hpp"
#include "tilth/io/vtk_bonds.hpp"
#include "tilth/io/vtk_particles.hpp"
#include "tilth/soil/soil_shear.hpp"
#include "tilth/study/command_line.hpp"
#include "tilth/study/gnuplot.hpp"
#include "tilth/study/progress_meter.hpp"
#include "tilth/study/stored_result.hpp"

namespace tilth_examples::soil_shear {

namespace {

namespace fs = std::filesystem;
using json = nlohmann::ordered_json;

/// Everything that changes a run's result, as text: a stored result is reused only when it matches.
std::string settings_key(const tilth::soil_shear_setup& s) {
  std::ostringstream k;
  k.precision(17);
  const auto& p = s.particles;
  const auto& m = s.soil;
  k << s.ring_diameter << ' ' << s.ring_height << ' ' << s.normal_stress << ' ' << s.shear_speed << ' '
    << s.shear_displacement << ' ' << s.solid_fraction << ' ' << s.time_step << ' ' << s.time_step_fraction << ' '
    << s.shear_time_step_factor << ' ' << s.critical_step_fraction << ' ' << s.mode_interval << ' ' << s.rest_speed
    << ' ' << s.runaway_speed << ' ' << s.hold_time << ' ' << s.max_consolidation_time << ' ' << s.servo_time_constant
    << ' ' << s.servo_max_speed << ' ' << s.record_interval << ' ' << s.strength_displacement << ' '
    << s.smoothing_displacement << ' ' << s.seed << ' ' << static_cast<int>(s.rolling_integration) << " | "
    << p.radial_size_min << ' ' << p.radial_size_max << ' ' << p.radial_size_is_diameter << ' ' << p.single_size << ' '
    << p.member_radius_fraction;
  for (double w : p.shape_shares) k << ' ' << w;
  k << " | " << m.density << ' ' << m.shear_modulus << ' ' << m.poisson_ratio << ' ' << m.restitution << ' '
    << m.static_friction << ' ' << m.rolling_friction << ' ' << m.surface_energy << ' '
    << m.bond_normal_stiffness_per_area << ' ' << m.bond_shear_stiffness_per_area << ' '
    << m.bond_critical_normal_stress << ' ' << m.bond_critical_shear_stress << ' ' << m.contact_radius_multiplier << ' '
    << m.steel_restitution << ' ' << m.steel_static_friction << ' ' << m.steel_rolling_friction << ' '
    << m.steel_surface_energy;
  return k.str();
}

/// The shape index of every sphere (its clump's shape), for the VTK files.
std::vector<int> sphere_shapes(tilth::soil_shear_rig& rig) {
  const auto& sim = rig.sim();
  std::vector<int> shape(sim.particles().size(), -1);
  for (std::size_t b = 0; b < sim.bodies().size(); ++b)
    for (std::uint32_t m : sim.bodies()[b].members) shape[m] = static_cast<int>(rig.particles()[b].shape);
  return shape;
}

/// Where the sample sheared: the particles' mean displacement along the shear over the travel,
/// by their height at the start of the shear (bins of 1 mm). 1 moves with the lower box, 0 stays
/// with the upper one; the lab's failure is a band at the plane where the boxes part.
struct shear_profile {
  std::vector<double> height, ratio;
  std::vector<std::size_t> count;
  double band_centre = 0.0, band_thickness = 0.0;  ///< m: where the ratio crosses 0.5; from 0.9 to 0.1
};

shear_profile profile_of(const std::vector<tilth::vec3>& before, const std::vector<tilth::vec3>& after, double top,
                         double travel) {
  shear_profile p;
  const double bin = 1e-3;
  const auto bins = static_cast<std::size_t>(std::ceil(top / bin));
  std::vector<double> sum(bins, 0.0);
  p.count.assign(bins, 0);
  for (std::size_t b = 0; b < before.size(); ++b) {
    const auto k = std::min(bins - 1, static_cast<std::size_t>(std::max(0.0, before[b].z()) / bin));
    sum[k] += (after[b].x() - before[b].x()) / travel;
    ++p.count[k];
  }
  for (std::size_t k = 0; k < bins; ++k) {
    if (!p.count[k]) continue;
    p.height.push_back((static_cast<double>(k) + 0.5) * bin);
    p.ratio.push_back(sum[k] / static_cast<double>(p.count[k]));
  }
  // The first crossings from below (the ratio falls with height); linear between bins.
  const auto crossing = [&](double level) {
    for (std::size_t k = 1; k < p.ratio.size(); ++k)
      if (p.ratio[k - 1] >= level && p.ratio[k] < level)
        return p.height[k - 1] +
               (p.ratio[k - 1] - level) / (p.ratio[k - 1] - p.ratio[k]) * (p.height[k] - p.height[k - 1]);
    return std::numeric_limits<double>::quiet_NaN();
  };
  p.band_centre = crossing(0.5);
  p.band_thickness = crossing(0.1) - crossing(0.9);
  return p;
}

/// What a load keeps between its stages besides the rig (a checkpoint saves it with the rig).
struct load_record {
  std::size_t bonds_before = 0;
  std::uint64_t steps_before = 0;
  double solid = 0.0, bulk = 0.0;
  double wall = 0.0;  ///< s of wall time of the runs before this one (a resumed load's)
  std::vector<tilth::vec3> positions_before;

  template <class Archive>
  void checkpoint(Archive& a) {
    a(bonds_before, steps_before, solid, bulk, wall, positions_before);
  }
};

/// One load: runs it (or reads its stored result) and returns its result. With checkpoint_every
/// > 0 the load saves its whole state to <dir>/checkpoint.ckp at the end of the settling and of
/// the consolidation, and every checkpoint_every seconds of wall time during the shear; started
/// again it goes on from there (docs/checkpoints.md).
json run_load(const tilth::soil_shear_setup& s, const fs::path& dir, bool vtk, double checkpoint_every,
              std::atomic<double>& progress) {
  const std::string key = settings_key(s);
  using member = tilth::study::stored_member;
  // A damaged or different file: run again. The members the summary reads must be there.
  if (auto stored = tilth::study::read_stored_result(dir / "result.json", "settings_key", key,
                                                     {{"normal_stress_Pa", member::kind::number},
                                                      {"shear_strength_Pa", member::kind::number},
                                                      {"mean_lid_stress_during_shear_Pa", member::kind::number}})) {
    progress = 1.0;
    return std::move(*stored);
  }
  fs::create_directories(dir);
  const auto start = std::chrono::steady_clock::now();
  auto made = std::make_unique<tilth::soil_shear_rig>(s);
  load_record kept;
  const fs::path checkpoint = dir / "checkpoint.ckp";
  const std::string checkpoint_key = key + " | threads " + std::to_string(s.threads);
  std::string resume_note;
  if (checkpoint_every > 0.0 && fs::exists(checkpoint)) {
    try {
      made->load_checkpoint(checkpoint, checkpoint_key, [&](auto& a) { a(kept); });
    } catch (const tilth::io::checkpoint_error& e) {  // another set-up's or damaged: start afresh
      resume_note = std::string("checkpoint not used: ") + e.what();
      made = std::make_unique<tilth::soil_shear_rig>(s);
      kept = {};
    }
  }
  tilth::soil_shear_rig& rig = *made;
  auto& sim = rig.sim();
  using stage = tilth::soil_shear_rig::stage;
  const stage resumed_at = rig.current_stage();
  const std::uint64_t resumed_step = sim.step_count();
  auto last_save = std::chrono::steady_clock::now();
  const auto save = [&](bool now) {
    if (!(checkpoint_every > 0.0)) return;
    const auto clock = std::chrono::steady_clock::now();
    if (!now && std::chrono::duration<double>(clock - last_save).count() < checkpoint_every) return;
    load_record saved = kept;  // with the wall time so far
    saved.wall += std::chrono::duration<double>(clock - start).count();
    rig.save_checkpoint(checkpoint, checkpoint_key, [&](auto& a) { a(saved); });
    last_save = clock;
  };
  // Progress weights: rain in 0.2, consolidate 0.2, shear 0.6 (rough shares of the steps).
  if (rig.current_stage() == stage::placed) {
    rig.settle();
    save(true);
  }
  progress = 0.2;
  const double settled_height = rig.settled_height();
  if (rig.current_stage() == stage::settled) {
    const double consolidation_start = sim.time();
    rig.consolidate([&](double t, double, double) {
      progress = 0.2 + 0.2 * std::min(1.0, (t - consolidation_start) / s.max_consolidation_time);
    });
    if (vtk) {
      tilth::io::write_vtk_particles(dir / "particles_before.vtp", sim.particles(), {{"shape", sphere_shapes(rig)}});
      tilth::io::write_vtk_bonds(dir / "bonds_before.vtp", sim.particles(), sim.bonds().bonds());
    }
    kept.bonds_before = sim.bonds().intact_count();
    kept.steps_before = sim.step_count();
    kept.solid = rig.solid_fraction();
    kept.bulk = rig.bulk_density();
    for (const auto& b : sim.bodies()) kept.positions_before.push_back(b.position);
    save(true);
  }
  progress = 0.4;
  const double height = rig.consolidated_height();
  const auto curve =
      rig.shear([&](double f) { progress = 0.4 + 0.6 * f; }, [&](const tilth::soil_shear_rig&) { save(false); });
  std::vector<tilth::vec3> positions_after;
  for (const auto& b : sim.bodies()) positions_after.push_back(b.position);
  const shear_profile profile = profile_of(kept.positions_before, positions_after, height, s.shear_displacement);
  tilth::io::write_file_atomically(dir / "displacement_profile.csv", [&](std::ostream& out) {
    out << "height_m,displacement_over_travel,particles\n";
    for (std::size_t k = 0; k < profile.height.size(); ++k)
      out << profile.height[k] << ',' << profile.ratio[k] << ',' << profile.count[k] << '\n';
  });
  if (vtk) {
    tilth::io::write_vtk_particles(dir / "particles_after.vtp", sim.particles(), {{"shape", sphere_shapes(rig)}});
    tilth::io::write_vtk_bonds(dir / "bonds_after.vtp", sim.particles(), sim.bonds().bonds());
  }
  const double wall = kept.wall + std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  tilth::io::write_file_atomically(dir / "curve.csv", [&](std::ostream& out) {
    out << "time_s,displacement_m,shear_stress_Pa,normal_stress_Pa,lid_height_m,intact_bonds\n";
    out.precision(10);
    for (const auto& p : curve)
      out << p.time << ',' << p.displacement << ',' << p.shear_stress << ',' << p.normal_stress << ',' << p.lid_height
          << ',' << p.intact_bonds << '\n';
  });
  const tilth::soil_shear_strength p = tilth::shear_strength(curve, s.smoothing_displacement, s.strength_displacement);
  double residual = 0.0, mean_normal = 0.0;
  std::size_t tail = 0;
  for (const auto& c : curve) {
    mean_normal += c.normal_stress / static_cast<double>(curve.size());
    if (c.displacement >= 0.8 * s.shear_displacement) {
      residual += c.shear_stress;
      ++tail;
    }
  }
  if (tail) residual /= static_cast<double>(tail);
  std::size_t spheres = sim.particles().size();
  json j;
  j["normal_stress_Pa"] = s.normal_stress;
  j["shear_strength_Pa"] = p.strength;
  j["shear_strength_displacement_m"] = p.strength_displacement;
  j["peak_shear_stress_Pa"] = p.peak;
  j["peak_displacement_m"] = p.peak_displacement;
  j["residual_shear_stress_Pa"] = residual;
  // NaN (no crossing) goes out as null.
  j["shear_band_centre_m"] = std::isfinite(profile.band_centre) ? json(profile.band_centre) : json(nullptr);
  j["shear_band_thickness_m"] = std::isfinite(profile.band_thickness) ? json(profile.band_thickness) : json(nullptr);
  j["mean_lid_stress_during_shear_Pa"] = mean_normal;
  j["particles"] = rig.particles().size();
  j["spheres"] = spheres;
  j["bonds_before_shear"] = kept.bonds_before;
  j["bonds_after_shear"] = sim.bonds().intact_count();
  j["settled_height_m"] = settled_height;
  j["consolidated_height_m"] = height;
  j["consolidation_held"] = rig.consolidation_held();
  j["solid_fraction"] = kept.solid;
  j["porosity"] = 1.0 - kept.solid;
  j["bulk_density_kg_m3"] = kept.bulk;
  j["time_step_s"] = rig.time_step();
  j["shear_time_step_range_s"] = {rig.shear_steps().first, rig.shear_steps().second};
  j["largest_step_over_critical"] = rig.largest_step_over_critical();
  j["mode_searches"] = rig.mode_searches();
  j["mode_iterations"] = rig.mode_iterations();
  j["fastest_sphere_where_m"] = {rig.fastest_where().x(), rig.fastest_where().y(), rig.fastest_where().z()};
  j["bed_stiffness_N_m"] = rig.bed_stiffness();
  j["fastest_sphere_speed_m_s"] = rig.fastest_speed();
  // The stiffest mode of the loaded bed (docs/physics.md §6) and the step against its critical one.
  const auto mode_json = [&](const tilth::engine::stiffest_mode& m, double step) {
    return nlohmann::json{{"angular_frequency_rad_s", m.angular_frequency},
                          {"damping_ratio", m.damping_ratio},
                          {"critical_time_step_s", m.critical_time_step},
                          {"given_step_over_critical", step / m.critical_time_step},
                          {"iterations", m.iterations},
                          {"where_m", {m.where.x(), m.where.y(), m.where.z()}}};
  };
  j["stiffest_mode_consolidated"] = mode_json(rig.consolidated_mode(), rig.time_step());
  j["stiffest_mode_sheared"] = mode_json(rig.sheared_mode(), rig.shear_steps().second);
  j["steps"] = sim.step_count();
  j["shear_steps"] = sim.step_count() - kept.steps_before;
  j["wall_time_s"] = wall;
  j["particle_steps_per_s"] =
      static_cast<double>(rig.particles().size()) * static_cast<double>(sim.step_count()) / wall;
  j["sphere_steps_per_s"] = static_cast<double>(spheres) * static_cast<double>(sim.step_count()) / wall;
  static const char* stage_names[] = {"start", "settled", "consolidated", "shearing"};
  j["resumed_from"] = {{"stage", stage_names[static_cast<int>(resumed_at)]}, {"step", resumed_step}};
  if (!resume_note.empty()) j["resume_note"] = resume_note;
  j["settings_key"] = key;
  tilth::io::write_file_atomically(dir / "result.json", [&](std::ostream& out) { out << j.dump(2) << '\n'; });
  std::error_code ignored;
  fs::remove(checkpoint, ignored);
  progress = 1.0;
  return j;
}

struct line_fit {
  double intercept = 0.0, slope = 0.0, r_squared = 0.0;
};

line_fit least_squares(const std::vector<double>& x, const std::vector<double>& y) {
  const double n = static_cast<double>(x.size());
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (std::size_t k = 0; k < x.size(); ++k) {
    sx += x[k];
    sy += y[k];
    sxx += x[k] * x[k];
    sxy += x[k] * y[k];
  }
  line_fit f;
  f.slope = (n * sxy - sx * sy) / (n * sxx - sx * sx);
  f.intercept = (sy - f.slope * sx) / n;
  double total = 0, residual = 0;
  for (std::size_t k = 0; k < x.size(); ++k) {
    total += (y[k] - sy / n) * (y[k] - sy / n);
    residual += std::pow(y[k] - f.intercept - f.slope * x[k], 2);
  }
  f.r_squared = total > 0.0 ? 1.0 - residual / total : 1.0;
  return f;
}

std::string load_name(double stress) {
  std::ostringstream n;
  n << "load_" << stress * 1e-3 << "kPa";
  return n.str();
}

}  // namespace

int run(int argc, char** argv) {
  CLI::App app{
      "tilth-soil-shear: the direct shear test of the study's bonded JKR soil (Xu et al. 2024, §4) at each normal "
      "stress, and the Mohr-Coulomb line through the shear strengths"};
  tilth::soil_shear_setup s;
  std::vector<double> stresses_kpa{50, 100, 150, 200};
  std::string out_dir = "soil-shear";
  int jobs = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  bool vtk = true, quiet = false, check_rate = false, check_step = false;
  app.add_option("--normal-stress", stresses_kpa, "normal stresses (kPa; default 50 100 150 200, the study's)")
      ->delimiter(',');
  app.add_option("--out", out_dir,
                 "output folder; loads kept there with the same settings are reused (default "
                 "soil-shear)");
  app.add_option("--jobs", jobs, "loads run at once (default: all cores)")->check(CLI::Range(1, 1024));
  app.add_option("--threads", s.threads, "threads per load (default 1)")->check(CLI::Range(1, 1024));
  app.add_option("--ring-diameter", s.ring_diameter, "ring diameter (m; default 0.0618, the standard ring)");
  app.add_option("--ring-height", s.ring_height, "height of the two boxes together (m; default 0.02)");
  app.add_option("--shear-speed", s.shear_speed, "lower box speed (m/s; default 0.05, scaled, see README)");
  app.add_option("--shear-displacement", s.shear_displacement, "lower box travel (m; default 6e-3)");
  app.add_option("--solid-fraction", s.solid_fraction,
                 "sets the particle count: the ring's volume times this over the mean particle volume (default 0.55)");
  app.add_option("--time-step-fraction", s.time_step_fraction,
                 "step of the raining in, and the longest of the loaded phases / the stable limit (default 0.1)");
  app.add_option("--critical-step-fraction", s.critical_step_fraction,
                 "step of the loaded phases / the critical step of the contacts' stiffest mode, found every ms "
                 "(default 0.5: converged within 1 %, docs/soil-model.md)");
  app.add_option("--dt", s.time_step, "step of the raining in (s; default: --time-step-fraction of the stable limit)");
  app.add_option("--hold-time", s.hold_time,
                 "time the lid must hold the stress before the bonds form (s; default 0.02)");
  app.add_option("--member-radius-fraction", s.particles.member_radius_fraction,
                 "clump member radius / radial size (default 0.4; 0.15-0.4)");
  app.add_flag("--radial-size-is-diameter", s.particles.radial_size_is_diameter,
               "read the study's radial size 2.2-3.0 mm as a diameter (default: a radius)");
  app.add_flag("--single-size", s.particles.single_size, "every particle at the middle size (default: uniform range)");
  app.add_option("--surface-energy", s.soil.surface_energy, "soil JKR surface energy (J/m^2; default 4.436)");
  app.add_option("--shear-modulus", s.soil.shear_modulus, "soil shear modulus (Pa; default 2.73e6)");
  app.add_option("--seed", s.seed, "seed of the particles and their placement (default 1)");
  const std::map<std::string, tilth::constant_torque::scheme> rolling_schemes{
      {"explicit", tilth::constant_torque::scheme::explicit_torque},
      {"implicit", tilth::constant_torque::scheme::implicit}};
  app.add_option("--rolling-integration", s.rolling_integration,
                 "type A rolling moments: implicit (default: no creep at rest) or explicit torques (EDEM's form; "
                 "the strength then depends on the shear speed, docs/soil-model.md)")
      ->transform(CLI::CheckedTransformer(rolling_schemes, CLI::ignore_case));
  app.add_flag(
      "--check-rate", check_rate,
      "rerun every load at half the shear speed and report the change of its shear strength (should be < 3 %)");
  app.add_flag("--check-step", check_step,
               "rerun every load's shear at half the time step, on the same sample, and report the change of its shear "
               "strength (should be < 3 %)");
  app.add_option("--strength-displacement", s.strength_displacement,
                 "shear strength: the highest smoothed stress up to this displacement (m; default 4e-3, GB/T 50123)");
  app.add_flag("!--no-vtk", vtk, "no VTK files");
  app.add_flag("--quiet", quiet, "no progress on stderr");
  double checkpoint_every = 60.0;
  app.add_option("--checkpoint-every", checkpoint_every,
                 "save each running load's whole state to its folder (checkpoint.ckp) at the end of the settling and "
                 "of the consolidation and every this many seconds of wall time in the shear (default 60; 0: never); "
                 "started again, a load goes on from its checkpoint to the same result")
      ->check(tilth::study::not_negative());
  tilth::study::add_plot_options(app);
  if (const int status = tilth::study::parse_command_line(app, argc, argv); status >= 0) return status;

  try {
    if (stresses_kpa.empty()) throw tilth::parameter_error("normal stress", "none", "at least one value in kPa");
    tilth::check::non_negative("checkpoint every", checkpoint_every);
    // The loads, then each check's variant of every load (the same sample up to the shear).
    struct variant {
      std::string prefix, name;
      void (*apply)(tilth::soil_shear_setup&);
    };
    std::vector<variant> variants{{"", "", [](tilth::soil_shear_setup&) {}}};
    if (check_rate)
      variants.push_back({"half_speed_", "rate_check", [](tilth::soil_shear_setup& r) { r.shear_speed *= 0.5; }});
    if (check_step)
      variants.push_back(
          {"half_step_", "step_check", [](tilth::soil_shear_setup& r) { r.shear_time_step_factor *= 0.5; }});
    std::vector<tilth::soil_shear_setup> runs;
    std::vector<fs::path> dirs;
    for (const variant& v : variants)
      for (double kpa : stresses_kpa) {
        tilth::soil_shear_setup r = s;
        r.normal_stress = kpa * 1e3;
        v.apply(r);
        r.validate();  // every load's errors before any run starts
        runs.push_back(r);
        dirs.push_back(fs::path(out_dir) / (v.prefix + load_name(r.normal_stress)));
      }
    fs::create_directories(out_dir);
    std::vector<std::atomic<double>> progress(runs.size());
    for (auto& p : progress) p = 0.0;
    std::vector<json> results(runs.size());
    std::vector<std::string> errors(runs.size());
    std::atomic<std::size_t> next{0};
    std::mutex report;
    std::vector<std::thread> pool;
    for (int t = 0; t < std::min<int>(jobs, static_cast<int>(runs.size())); ++t)
      pool.emplace_back([&] {
        for (std::size_t k; (k = next++) < runs.size();) {
          try {
            results[k] = run_load(runs[k], dirs[k], vtk, checkpoint_every, progress[k]);
          } catch (const std::exception& e) {
            errors[k] = e.what();
            {  // at once, not only at the end: the other loads go on
              const std::lock_guard<std::mutex> lock(report);
              std::fprintf(stderr, "\ntilth-soil-shear: %s: %s\n", dirs[k].filename().string().c_str(), e.what());
            }
            progress[k] = 1.0;
          }
        }
      });
    tilth::study::progress_meter meter("direct shear, " + std::to_string(runs.size()) + " loads", 1000, !quiet);
    for (;;) {
      double done = 0.0;
      for (const auto& p : progress) done += p / static_cast<double>(runs.size());
      meter.update(static_cast<std::uint64_t>(1000.0 * done));
      if (done >= 1.0 - 1e-12) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(500));
    }
    for (auto& t : pool) t.join();
    for (std::size_t k = 0; k < runs.size(); ++k)
      if (!errors[k].empty()) throw std::runtime_error(dirs[k].filename().string() + ": " + errors[k]);

    json summary;
    summary["ring_diameter_m"] = s.ring_diameter;
    summary["ring_height_m"] = s.ring_height;
    summary["shear_speed_m_s"] = s.shear_speed;
    summary["radial_size_read_as"] = s.particles.radial_size_is_diameter ? "diameter" : "radius";
    summary["loads"] = json::array();
    std::vector<double> sigma, tau;
    for (std::size_t k = 0; k < stresses_kpa.size(); ++k) {
      json r = results[k];
      r.erase("settings_key");
      summary["loads"].push_back(r);
      // The stress the lid held, on average, during the shear (the servo follows within a few %).
      sigma.push_back(results[k]["mean_lid_stress_during_shear_Pa"].get<double>());
      tau.push_back(results[k]["shear_strength_Pa"].get<double>());
    }
    bool increasing = true;
    for (std::size_t a = 0; a < sigma.size(); ++a)
      for (std::size_t b = 0; b < sigma.size(); ++b)
        if (stresses_kpa[a] < stresses_kpa[b] && !(tau[a] < tau[b])) increasing = false;
    summary["strength_increases_with_normal_stress"] = increasing;
    if (sigma.size() >= 2) {
      const line_fit f = least_squares(sigma, tau);
      summary["mohr_coulomb"] = {{"cohesion_Pa", f.intercept},
                                 {"friction_angle_deg", std::atan(f.slope) * 180.0 / std::numbers::pi},
                                 {"r_squared", f.r_squared}};
    }
    for (std::size_t v = 1; v < variants.size(); ++v) {
      // Built apart and moved in: summary is an ordered_json, whose insertions move its members.
      json check = json::array();
      std::vector<double> variant_sigma, variant_tau;
      for (std::size_t k = 0; k < stresses_kpa.size(); ++k) {
        const json& r = results[k + v * stresses_kpa.size()];
        variant_sigma.push_back(r["mean_lid_stress_during_shear_Pa"].get<double>());
        variant_tau.push_back(r["shear_strength_Pa"].get<double>());
      }
      if (variant_sigma.size() >= 2) {  // the check's own Mohr-Coulomb line
        const line_fit f = least_squares(variant_sigma, variant_tau);
        summary[variants[v].name + "_mohr_coulomb"] = {
            {"cohesion_Pa", f.intercept},
            {"friction_angle_deg", std::atan(f.slope) * 180.0 / std::numbers::pi},
            {"r_squared", f.r_squared}};
      }
      for (std::size_t k = 0; k < stresses_kpa.size(); ++k) {
        const double full = tau[k];
        const double other = variant_tau[k];
        check.push_back({{"normal_stress_Pa", sigma[k]},
                         {"shear_strength_Pa", full},
                         {"shear_strength_checked_Pa", other},
                         {"relative_change", (other - full) / full},
                         {"within_3_percent", std::abs(other - full) < 0.03 * full}});
      }
      summary[variants[v].name] = std::move(check);
    }
    const fs::path dir(out_dir);
    tilth::io::write_file_atomically(dir / "summary.json", [&](std::ostream& out) { out << summary.dump(2) << '\n'; });
    std::ostringstream curves;
    curves << "set datafile separator ','\nset xlabel 'shear displacement (mm)'\nset ylabel 'shear stress (kPa)'\n"
              "set grid\nset key top left\nset title 'soil direct shear'\nplot ";
    for (std::size_t k = 0; k < stresses_kpa.size(); ++k)
      curves << (k ? ", " : "") << tilth::study::gnuplot_string((dirs[k] / "curve.csv").string())
             << " every ::1 using ($2*1000):($3/1000) with lines lw 2 title '" << stresses_kpa[k] << " kPa'";
    curves << '\n';
    tilth::study::plot_png(dir / "shear_curves.png", curves.str());
    if (summary.contains("mohr_coulomb")) {
      std::ostringstream mc;
      const double c = summary["mohr_coulomb"]["cohesion_Pa"].get<double>() * 1e-3;
      const double t = std::tan(summary["mohr_coulomb"]["friction_angle_deg"].get<double>() * std::numbers::pi / 180);
      mc << "set xlabel 'normal stress (kPa)'\nset ylabel 'shear strength (kPa)'\nset grid\nset key top left\n"
         << "set xrange [0:*]\nset yrange [0:*]\nset title 'Mohr-Coulomb: c = " << c
         << " kPa, phi = " << summary["mohr_coulomb"]["friction_angle_deg"].get<double>() << " deg'\n$peaks << EOD\n";
      for (std::size_t k = 0; k < sigma.size(); ++k) mc << sigma[k] * 1e-3 << ' ' << tau[k] * 1e-3 << '\n';
      mc << "EOD\nplot $peaks using 1:2 with points pt 7 ps 1.5 title 'simulated strengths', " << c << " + " << t
         << " * x with lines lw 2 title 'fit'\n";
      tilth::study::plot_png(dir / "mohr_coulomb.png", mc.str());
    }
    std::cout << summary.dump(2) << '\n';
  } catch (const tilth::parameter_error& e) {
    std::fprintf(stderr, "tilth-soil-shear: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "tilth-soil-shear: %s\n", e.what());
    return 1;
  }
  return 0;
}

}  // namespace tilth_examples::soil_shear
