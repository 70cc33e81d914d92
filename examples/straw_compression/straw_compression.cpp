// tilth-straw-compression: the study's axial compression test of the bonded corn-straw
// segment. Writes force_displacement.csv, summary.json, force_displacement.png (gnuplot) and,
// with --vtk, VTK snapshots. See examples/straw_compression/README.md.
#include "program_entries.hpp"

#include <CLI/CLI.hpp>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "tilth/core/parameter_checks.hpp"
#include "tilth/io/atomic_file.hpp"
#include "tilth/io/vtk_bonds.hpp"
#include "tilth/io/vtk_particles.hpp"
#include "tilth/straw/straw_compression.hpp"
#include "tilth/study/command_line.hpp"
#include "tilth/study/gnuplot.hpp"
#include "tilth/study/progress_meter.hpp"

namespace tilth_examples::straw_compression {

namespace {

nlohmann::ordered_json families(const tilth::straw_bond_counts& n) {
  return {{"skin_skin", n[0]}, {"skin_pulp", n[1]}, {"pulp_pulp", n[2]}};
}

nlohmann::ordered_json run_json(const tilth::straw_compression_result& r, double plate_speed) {
  nlohmann::ordered_json j;
  j["critical_load_N"] = r.critical_load;
  j["critical_displacement_m"] = r.critical_displacement;
  j["yielded"] = r.yielded;
  j["bonds_before"] = families(r.bonds_before);
  j["bonds_broken_at_critical"] = families(r.broken_at_critical);
  j["bonds_broken_at_end"] = families(r.broken_at_end());
  j["bonds_after"] = families(r.bonds_after);
  j["bonds_per_sphere"] = r.bonds_per_sphere();
  j["spheres"] = {{"skin", r.skin}, {"pulp_large", r.pulp_large}, {"pulp_small", r.pulp_small}};
  j["pulp_solid_fraction"] = r.pulp_solid_fraction;
  j["segment_height_m"] = r.height;
  j["steps"] = r.steps;
  j["resumed_from_step"] = r.resumed_from_step;
  j["time_step_s"] = r.time_step;
  j["stiffest_bond_period_s"] = r.bond_period;
  j["plate_speed_m_s"] = plate_speed;
  j["wall_time_s"] = r.wall_time;
  return j;
}

/// The curve's force at a displacement (linear between samples).
double force_at(const std::vector<tilth::straw_compression_point>& curve, double x) {
  for (std::size_t k = 1; k < curve.size(); ++k)
    if (curve[k].displacement >= x) {
      const auto& a = curve[k - 1];
      const auto& b = curve[k];
      const double w = b.displacement > a.displacement ? (x - a.displacement) / (b.displacement - a.displacement) : 1.0;
      return a.force + w * (b.force - a.force);
    }
  return curve.empty() ? 0.0 : curve.back().force;
}

}  // namespace

int run(int argc, char** argv) {
  CLI::App app{
      "tilth-straw-compression: axial compression of the bonded two-material corn-straw segment between steel plates "
      "(straw-soil study §2-3); SI units"};
  tilth::straw_compression_setup s;
  std::string out_dir = "straw-compression-output";
  bool check_rate = false, check_convergence = false, vtk = false, quiet = false;
  int convergence_seeds = 5, jobs = 1;
  auto& g = s.geometry;
  auto& b = s.bonds;
  app.add_option("--out", out_dir, "output folder (default straw-compression-output)");
  app.add_option("--outer-diameter", g.outer_diameter, "segment outer diameter (m; default 0.015)");
  app.add_option("--length", g.length, "segment length (m; default 0.03)");
  app.add_option("--skin-radius", g.skin_radius, "skin sphere radius (m; default 0.75e-3)");
  app.add_option("--pulp-large-radius", g.pulp_large_radius, "large pulp sphere radius (m; default 1.0e-3)");
  app.add_option("--pulp-small-radius", g.pulp_small_radius, "small pulp sphere radius (m; default 0.5e-3)");
  app.add_option("--skin-spacing", g.skin_spacing,
                 "skin neighbour distance / skin diameter (default 1: touching; below 1 the skin overlaps and starts "
                 "pre-stressed)");
  bool explicit_rolling = false;
  app.add_flag("--explicit-rolling-friction", explicit_rolling,
               "type A rolling friction as an explicit torque (EDEM; chatters, the critical load then depends on the "
               "step) instead of implicitly");
  app.add_flag(
      "--rolling-friction-inside", s.rolling_friction_between_straw_spheres,
      "apply rolling friction between the straw's own (bonded) spheres too (Table 1), not only against the plates");
  app.add_flag("--staggered-rings", g.staggered_rings,
               "skin rings staggered by half a sphere (a hexagonal shell) instead of aligned columns");
  app.add_option("--pulp-solid-fraction", g.pulp_solid_fraction,
                 "pulp sphere volume / pulp cylinder volume (default 0.55; grown, see README)");
  app.add_option("--pulp-large-share", g.pulp_large_share,
                 "share of the pulp's solid volume in 1.0 mm spheres (default 0.6)");
  app.add_option("--pulp-gap", g.pulp_gap,
                 "least gap between pulp neighbours at formation, as a fraction of their radii (default 0.01)");
  app.add_option("--contact-radius-multiplier", g.contact_radius_multiplier,
                 "contact radius / physical radius (default 1.2)");
  app.add_option("--seed", g.seed, "seed of the pulp fill (default 1)");
  for (auto [name, value, help] : {std::tuple{"--A1", &b.A1, "skin-skin normal stiffness per area (N/m^3)"},
                                   std::tuple{"--B1", &b.B1, "skin-skin shear stiffness per area (N/m^3)"},
                                   std::tuple{"--C1", &b.C1, "skin-skin critical normal stress (Pa)"},
                                   std::tuple{"--D1", &b.D1, "skin-skin critical shear stress (Pa)"},
                                   std::tuple{"--A2", &b.A2, "skin-pulp normal stiffness per area (N/m^3)"},
                                   std::tuple{"--B2", &b.B2, "skin-pulp shear stiffness per area (N/m^3)"},
                                   std::tuple{"--C2", &b.C2, "skin-pulp critical normal stress (Pa)"},
                                   std::tuple{"--D2", &b.D2, "skin-pulp critical shear stress (Pa)"},
                                   std::tuple{"--A3", &b.A3, "pulp-pulp normal stiffness per area (N/m^3)"},
                                   std::tuple{"--B3", &b.B3, "pulp-pulp shear stiffness per area (N/m^3)"},
                                   std::tuple{"--C3", &b.C3, "pulp-pulp critical normal stress (Pa)"},
                                   std::tuple{"--D3", &b.D3, "pulp-pulp critical shear stress (Pa)"}}) {
    std::ostringstream text;
    text << help << " (default " << *value << ")";
    app.add_option(name, *value, text.str());
  }
  auto& mp = s.materials;
  for (auto [prefix, solid] :
       {std::pair{"skin", &mp.skin}, std::pair{"pulp", &mp.pulp}, std::pair{"steel", &mp.steel}}) {
    const std::string p = prefix;
    app.add_option("--" + p + "-density", solid->density, p + " density (kg/m^3; Table 1 default)");
    app.add_option("--" + p + "-poisson", solid->poisson_ratio, p + " Poisson ratio (Table 1 default)");
    app.add_option("--" + p + "-shear-modulus", solid->shear_modulus, p + " shear modulus (Pa; Table 1 default)");
  }
  for (auto [name, pair] : {std::pair{"skin-steel", &mp.skin_steel}, std::pair{"pulp-steel", &mp.pulp_steel},
                            std::pair{"skin-skin", &mp.skin_skin}, std::pair{"pulp-pulp", &mp.pulp_pulp},
                            std::pair{"skin-pulp", &mp.skin_pulp}}) {
    const std::string n = name;
    app.add_option("--restitution-" + n, pair->restitution, n + " restitution (Table 1 default)");
    app.add_option("--friction-" + n, pair->static_friction, n + " static friction (Table 1 default)");
    const bool inside = n.find("steel") == std::string::npos;
    app.add_option(
        "--rolling-friction-" + n, pair->rolling_friction,
        n + " rolling friction (Table 1 default" + (inside ? "; used with --rolling-friction-inside)" : ")"));
  }
  app.add_option("--plate-speed", s.plate_speed,
                 "upper plate speed (m/s; default 0.05, scaled from the study's 2 mm/min)");
  app.add_option("--max-displacement", s.max_displacement, "plate travel (m; default 3e-3)");
  app.add_option("--peak-drop", s.peak_drop,
                 "critical load: the first peak of the smoothed curve followed by this relative drop (default 0.01)");
  app.add_option("--smoothing", s.smoothing, "moving-average window of the curve (m of displacement; default 5e-5)");
  auto* time_step_option =
      app.add_option("--dt", s.time_step,
                     "time step (s; default: automatic, min of the contact limit and the stiffest bond period / 40)");
  app.add_option("--steps-per-bond-period", s.steps_per_bond_period,
                 "automatic time step: the stiffest bond period over this (default 40)");
  app.add_option("--min-steps-per-bond-period", s.min_steps_per_bond_period,
                 "refuse a coarser step than the stiffest bond period over this (default: the resolution at which "
                 "convergence was shown)");
  app.add_flag("--allow-unconverged-step", s.allow_unconverged_step,
               "run a step coarser than the converged one anyway");
  app.add_option("--bond-damping", s.bond_damping_ratio, "bond dashpot damping ratio (default 0: none, as EDEM)");
  app.add_option("--threads", s.threads, "threads (default 1)");
  app.add_flag("--stop-after-yield", s.stop_after_yield,
               "end the run once the critical load is found (the drop of --peak-drop seen)");
  app.add_flag("--check-rate", check_rate, "rerun at half the plate speed and report the change of the critical load");
  app.add_flag("--check-convergence", check_convergence,
               "rerun at half the time step, at half the plate speed and with other pulp seeds; report each change of "
               "the critical load");
  app.add_option("--convergence-seeds", convergence_seeds, "specimens (pulp seeds) of --check-convergence (default 5)")
      ->check(CLI::Range(2, 100));
  app.add_option("--jobs", jobs, "simulations at once for --check-rate and --check-convergence (default 1)")
      ->check(CLI::Range(1, 1024));
  app.add_flag("--vtk", vtk, "write VTK snapshots of the spheres and bonds, before and after");
  app.add_flag("--quiet", quiet, "no progress on stderr");
  app.add_option("--checkpoint-every", s.checkpoint_every,
                 "save the run's whole state to <out>/checkpoint.ckp every this many seconds of wall time (default "
                 "60; 0: never); started again with the same options, the run goes on from it to the same result")
      ->check(tilth::study::not_negative());
  tilth::study::add_plot_options(app);
  if (const int status = tilth::study::parse_command_line(app, argc, argv); status >= 0) return status;
  s.checkpoint_file = std::filesystem::path(out_dir) / "checkpoint.ckp";
  s.checkpoint_key = tilth::study::options_key(app, {"--out", "--quiet", "--checkpoint-every", "--vtk"});
  s.implicit_rolling_friction = !explicit_rolling;

  try {
    // --dt 0 is not "automatic" (the library's 0): a step given must be one.
    if (time_step_option->count()) tilth::check::positive("time step", s.time_step);
    std::filesystem::create_directories(out_dir);
    tilth::study::progress_meter meter("compression", 1000, !quiet);
    s.progress = [&](double f) { meter.update(static_cast<std::uint64_t>(1000.0 * f)); };
    tilth::straw_compression_result r;
    nlohmann::ordered_json j;
    if (check_convergence) {
      const auto c = tilth::check_straw_convergence(s, convergence_seeds, jobs, s.progress);
      r = c.base;
      j = run_json(r, s.plate_speed);
      nlohmann::ordered_json seeds = nlohmann::json::array();
      for (const auto& x : c.seeds)
        seeds.push_back({{"seed", s.geometry.seed + static_cast<std::uint64_t>(&x - c.seeds.data())},
                         {"critical_load_N", x.critical_load},
                         {"critical_displacement_m", x.critical_displacement}});
      j["convergence"] = {{"half_step",
                           {{"time_step_s", c.half_step.time_step},
                            {"critical_load_N", c.half_step.critical_load},
                            {"relative_change", c.step_change()}}},
                          {"half_speed",
                           {{"plate_speed_m_s", 0.5 * s.plate_speed},
                            {"critical_load_N", c.half_speed.critical_load},
                            {"relative_change", c.speed_change()}}},
                          {"seeds", seeds},
                          {"seed_mean_N", c.seed_mean()},
                          {"seed_standard_deviation_N", c.seed_standard_deviation()},
                          {"converged", std::abs(c.step_change()) < 0.02 && std::abs(c.speed_change()) < 0.02}};
      std::fprintf(
          stderr, "\nconvergence: half step %+.2f %%, half speed %+.2f %%, %d specimens %.2f +- %.2f N (%s)\n",
          100 * c.step_change(), 100 * c.speed_change(), convergence_seeds, c.seed_mean(), c.seed_standard_deviation(),
          std::abs(c.step_change()) < 0.02 && std::abs(c.speed_change()) < 0.02 ? "both within 2 %" : "NOT within 2 %");
    } else {
      r = tilth::run_straw_compression(s);
      meter.update(1000);
      j = run_json(r, s.plate_speed);
    }
    for (const auto& w : r.warnings) std::fprintf(stderr, "tilth-straw-compression: warning: %s\n", w.c_str());
    const std::filesystem::path dir(out_dir);
    tilth::io::write_file_atomically(dir / "force_displacement.csv", [&](std::ostream& out) {
      out << "displacement_m,force_N,intact_bonds\n";
      out.precision(10);
      for (const auto& p : r.curve) out << p.displacement << ',' << p.force << ',' << p.intact_bonds << '\n';
    });
    tilth::io::write_file_atomically(dir / "bond_breaks.csv", [&](std::ostream& out) {
      out << "time_s,displacement_m,force_N,family,mode,x_m,y_m,z_m,normal_stress_Pa,shear_stress_Pa\n";
      out.precision(10);
      static const char* names[] = {"skin_skin", "skin_pulp", "pulp_pulp"};
      for (const auto& e : r.breaks) {
        const double x = s.plate_speed * e.time;
        out << e.time << ',' << x << ',' << force_at(r.curve, x) << ',' << names[e.family] << ','
            << (e.mode == tilth::bond_failure::tension ? "tension" : "shear") << ',' << e.position.x() << ','
            << e.position.y() << ',' << e.position.z() << ',' << e.normal_stress << ',' << e.shear_stress << '\n';
      }
    });
    if (check_rate) {
      auto half = s;
      half.plate_speed *= 0.5;
      tilth::study::progress_meter meter2("half speed", 1000, !quiet);
      half.progress = [&](double f) { meter2.update(static_cast<std::uint64_t>(1000.0 * f)); };
      const auto h = tilth::run_straw_compression(half);
      meter2.update(1000);
      j["check_rate"] = {{"half_speed_critical_load_N", h.critical_load},
                         {"relative_change", (h.critical_load - r.critical_load) / r.critical_load},
                         {"wall_time_s", h.wall_time}};
    }
    tilth::io::write_file_atomically(dir / "summary.json", [&](std::ostream& out) { out << j.dump(2) << '\n'; });
    if (vtk) {
      tilth::io::write_vtk_particles(dir / "spheres_initial.vtp", r.initial_state);
      tilth::io::write_vtk_bonds(dir / "bonds_initial.vtp", r.initial_state, r.initial_bonds);
      tilth::io::write_vtk_particles(dir / "spheres_final.vtp", r.final_state);
      tilth::io::write_vtk_bonds(dir / "bonds_final.vtp", r.final_state, r.final_bonds);
    }
    std::ostringstream script;
    const std::string breaks = (dir / "bond_breaks.csv").string();
    script << "set datafile separator ','\nset xlabel 'plate displacement (mm)'\nset ylabel 'plate force (N)'\nset "
              "grid\nset key top left\n"
           << "set title 'straw axial compression: critical load " << r.critical_load << " N at "
           << r.critical_displacement * 1e3 << " mm (" << r.breaks.size() << " bonds broke)'\n"
           << "set arrow from " << r.critical_displacement * 1e3 << ",graph 0 to " << r.critical_displacement * 1e3
           << ",graph 1 nohead dashtype 2 lc rgb '#777777'\n"
           << "plot " << tilth::study::gnuplot_string((dir / "force_displacement.csv").string())
           << " every ::1 using ($1*1000):2 with lines lw 2 lc rgb '#3b528b' title 'force'";
    static const std::array<std::pair<const char*, const char*>, 3> family_style{
        {{"skin_skin", "#fde725"}, {"skin_pulp", "#21918c"}, {"pulp_pulp", "#440154"}}};
    for (const auto& [name, colour] : family_style) {
      bool any = false;
      for (const auto& e : r.breaks)
        any = any || std::string(family_style[static_cast<std::size_t>(e.family)].first) == name;
      if (any)
        script << ", " << tilth::study::gnuplot_string(breaks) << " every ::1 using (strcol(4) eq "
               << tilth::study::gnuplot_string(name) << " ? $2*1000 : 1/0):3 with points pt 7 ps 0.6 lc rgb '" << colour
               << "' title '" << name << " bond broke'";
    }
    script << '\n';
    tilth::study::plot_png(dir / "force_displacement.png", script.str());
    std::cout << j.dump(2) << '\n';
  } catch (const std::exception& e) {
    std::fprintf(stderr, "tilth-straw-compression: %s\n", e.what());
    return 2;
  }
  return 0;
}

}  // namespace tilth_examples::straw_compression
