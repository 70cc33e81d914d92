// tilth-direct-shear: the study's validation (Xu et al. 2024, §6): the direct shear of the soil
// with bonded straw pieces in it, at each normal stress, beside the same soil alone; the
// Mohr-Coulomb lines of both, the straw's intact bonds against the study's, pictures of the
// straw before and after. Loads run in parallel and resume as tilth-soil-shear's do (the pure
// soil's loads are tilth-soil-shear's very runs). See examples/direct_shear/README.md and
// docs/direct-shear.md.
#include <array>
#include <utility>

#include "../soil_shear/shear_runs.hpp"
#include "program_entries.hpp"

namespace tilth_examples::direct_shear {

using namespace shear_runs;

namespace {

/// The study's straw in the box: 550 bonds, and those intact after the shear at 50, 100, 150
/// and 200 kPa (Xu et al. 2024, §6).
constexpr double study_bonds_formed = 550.0;
constexpr std::array<std::pair<double, double>, 4> study_bonds_after{
    {{50e3, 503.0}, {100e3, 465.0}, {150e3, 454.0}, {200e3, 390.0}}};

json study_after(double normal_stress) {
  for (const auto& [stress, intact] : study_bonds_after)
    if (std::abs(stress - normal_stress) < 1.0) return intact;
  return nullptr;
}

}  // namespace

int run(int argc, char** argv) {
  CLI::App app{
      "tilth-direct-shear: the study's composite direct shear (Xu et al. 2024, §6): the bonded soil with pieces of "
      "the bonded straw model in it, at each normal stress, beside the soil alone; Mohr-Coulomb lines of both and the "
      "straw's intact bonds against the study's"};
  shear_program_options o;
  o.out_dir = "direct-shear";
  add_shear_options(app, o);
  tilth::shear_box_straw straw;
  std::string soil_out;
  bool no_soil = false;
  app.add_option("--straw-pieces", straw.pieces, "straw pieces in the sample")
      ->capture_default_str()
      ->check(CLI::Range(1, 1000));
  app.add_option("--straw-diameter", straw.piece.outer_diameter,
                 "m, a piece's outer diameter (the straw model's cross-section; its pulp packs from 0.011 up)")
      ->capture_default_str();
  app.add_option("--straw-length", straw.piece.length, "m, a piece's length")->capture_default_str();
  const std::map<std::string, tilth::shear_box_straw::placement> placements{
      {"random", tilth::shear_box_straw::placement::random},
      {"across-plane", tilth::shear_box_straw::placement::across_shear_plane}};
  app.add_option("--straw-placement", straw.where,
                 "random (points and orientations in the loose column, default) or across-plane (lying flat at half "
                 "its height: the sample settles with them where the boxes part)")
      ->transform(CLI::CheckedTransformer(placements, CLI::ignore_case));
  app.add_option("--straw-seed", straw.piece.seed, "seed of the first piece's pulp (piece k: seed + k)")
      ->capture_default_str();
  app.add_option("--straw-soil-restitution", straw.skin_soil.restitution,
                 "straw-soil restitution (skin and pulp alike; the study's choice by default)")
      ->capture_default_str()
      ->check(CLI::Range(1e-3, 1.0));
  app.add_option("--straw-soil-static-friction", straw.skin_soil.static_friction, "straw-soil static friction")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 10.0));
  app.add_option("--straw-soil-rolling-friction", straw.skin_soil.rolling_friction, "straw-soil rolling friction")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 10.0));
  app.add_option("--soil-out", soil_out,
                 "folder of the soil-alone loads (default <out>/soil; a tilth-soil-shear folder of the same settings "
                 "is reused)");
  app.add_flag("--no-soil", no_soil, "no soil-alone comparison");
  tilth::study::add_plot_options(app);
  if (const int status = tilth::study::parse_command_line(app, argc, argv); status >= 0) return status;

  try {
    const std::vector<double>& stresses_kpa = o.stresses_kpa;
    const std::size_t loads = stresses_kpa.size();
    const fs::path dir(o.out_dir);
    const fs::path soil_dir = soil_out.empty() ? dir / "soil" : fs::path(soil_out);
    tilth::soil_shear_setup composite = o.setup;
    composite.straw = straw;
    const std::vector<shear_variant> variants = shear_variants(o);
    std::vector<tilth::soil_shear_setup> runs;
    std::vector<fs::path> dirs;
    add_runs(o, composite, variants, dir, runs, dirs);
    const std::size_t composite_runs = runs.size();
    if (!no_soil) add_runs(o, o.setup, {variants.front()}, soil_dir, runs, dirs);
    // Progress shares: a composite load runs at the straw bonds' step, about a third of the soil's.
    std::vector<double> weights(runs.size(), 1.0);
    for (std::size_t k = 0; k < composite_runs; ++k) weights[k] = 3.0;
    fs::create_directories(dir);
    const std::vector<json> results =
        run_loads("tilth-direct-shear", runs, dirs, o.vtk, o.checkpoint_every, o.jobs, o.quiet, weights);

    json summary;
    summary["ring_diameter_m"] = o.setup.ring_diameter;
    summary["ring_height_m"] = o.setup.ring_height;
    summary["shear_speed_m_s"] = o.setup.shear_speed;
    summary["radial_size_read_as"] = o.setup.particles.radial_size_is_diameter ? "diameter" : "radius";
    summary["straw"] = {{"pieces", straw.pieces},
                        {"placement", results[0]["straw"]["placement"]},
                        {"piece_diameter_m", straw.piece.outer_diameter},
                        {"piece_length_m", straw.piece.length},
                        {"straw_soil_restitution", straw.skin_soil.restitution},
                        {"straw_soil_static_friction", straw.skin_soil.static_friction},
                        {"straw_soil_rolling_friction", straw.skin_soil.rolling_friction},
                        {"bonds_formed", results[0]["straw"]["bonds_formed"]},
                        {"mass_fraction", results[0]["straw"]["mass_fraction"]}};
    std::vector<double> sigma, tau, soil_sigma, soil_tau;
    json composite_loads = json::array(), soil_loads = json::array(), bonds = json::array(), raise = json::array();
    bool fewer_at_higher = true, raises_everywhere = !no_soil;
    for (std::size_t k = 0; k < loads; ++k) {
      json r = results[k];
      r.erase("settings_key");
      composite_loads.push_back(r);
      sigma.push_back(r["mean_lid_stress_during_shear_Pa"].get<double>());
      tau.push_back(r["shear_strength_Pa"].get<double>());
      const json& w = r["straw"];
      const double formed = w["bonds_formed"].get<double>(), after = w["bonds_intact_after_shear"].get<double>();
      const json study = study_after(r["normal_stress_Pa"].get<double>());
      bonds.push_back({{"normal_stress_Pa", r["normal_stress_Pa"]},
                       {"formed", w["bonds_formed"]},
                       {"intact_before_shear", w["bonds_intact_before_shear"]},
                       {"intact_after_shear", w["bonds_intact_after_shear"]},
                       {"intact_fraction_after_shear", after / formed},
                       {"study_formed", study_bonds_formed},
                       {"study_intact_after_shear", study},
                       {"study_intact_fraction_after_shear",
                        study.is_null() ? json(nullptr) : json(study.get<double>() / study_bonds_formed)}});
      if (k > 0 && stresses_kpa[k] > stresses_kpa[k - 1] &&
          !(after < results[k - 1]["straw"]["bonds_intact_after_shear"].get<double>()))  // strictly, as the study
        fewer_at_higher = false;
      if (!no_soil) {
        const json& soil = results[composite_runs + k];
        soil_sigma.push_back(soil["mean_lid_stress_during_shear_Pa"].get<double>());
        soil_tau.push_back(soil["shear_strength_Pa"].get<double>());
        soil_loads.push_back({{"normal_stress_Pa", soil["normal_stress_Pa"]},
                              {"shear_strength_Pa", soil["shear_strength_Pa"]},
                              {"peak_shear_stress_Pa", soil["peak_shear_stress_Pa"]},
                              {"mean_lid_stress_during_shear_Pa", soil["mean_lid_stress_during_shear_Pa"]},
                              {"wall_time_s", soil["wall_time_s"]}});
        raise.push_back({{"normal_stress_Pa", r["normal_stress_Pa"]},
                         {"composite_strength_Pa", tau.back()},
                         {"soil_strength_Pa", soil_tau.back()},
                         {"ratio", tau.back() / soil_tau.back()}});
        raises_everywhere = raises_everywhere && tau.back() > soil_tau.back();
      }
    }
    bool increasing = true;
    for (std::size_t a = 0; a < loads; ++a)
      for (std::size_t b = 0; b < loads; ++b)
        if (stresses_kpa[a] < stresses_kpa[b] && !(tau[a] < tau[b])) increasing = false;
    summary["loads"] = std::move(composite_loads);
    summary["strength_increases_with_normal_stress"] = increasing;
    if (loads >= 2) summary["mohr_coulomb"] = mohr_coulomb(sigma, tau);
    summary["straw_bonds"] = std::move(bonds);
    summary["fewer_intact_straw_bonds_at_higher_load"] = fewer_at_higher;
    if (!no_soil) {
      summary["soil_loads"] = std::move(soil_loads);
      if (loads >= 2) summary["soil_mohr_coulomb"] = mohr_coulomb(soil_sigma, soil_tau);
      summary["straw_raises_strength"] = std::move(raise);
      summary["straw_raises_strength_at_every_load"] = raises_everywhere;
    }
    for (std::size_t v = 1; v < variants.size(); ++v) {  // the checks, as tilth-soil-shear's
      json check = json::array();
      std::vector<double> variant_sigma, variant_tau;
      for (std::size_t k = 0; k < loads; ++k) {
        const json& r = results[k + v * loads];
        variant_sigma.push_back(r["mean_lid_stress_during_shear_Pa"].get<double>());
        variant_tau.push_back(r["shear_strength_Pa"].get<double>());
        check.push_back({{"normal_stress_Pa", sigma[k]},
                         {"shear_strength_Pa", tau[k]},
                         {"shear_strength_checked_Pa", variant_tau[k]},
                         {"relative_change", (variant_tau[k] - tau[k]) / tau[k]},
                         {"within_3_percent", std::abs(variant_tau[k] - tau[k]) < 0.03 * tau[k]},
                         {"straw_bonds_after_shear", results[k]["straw"]["bonds_intact_after_shear"]},
                         {"straw_bonds_after_shear_checked", r["straw"]["bonds_intact_after_shear"]}});
      }
      if (loads >= 2) summary[variants[v].name + "_mohr_coulomb"] = mohr_coulomb(variant_sigma, variant_tau);
      summary[variants[v].name] = std::move(check);
    }
    tilth::io::write_file_atomically(dir / "summary.json", [&](std::ostream& out) { out << summary.dump(2) << '\n'; });

    // Plots: the curves (composite solid, soil dashed, one colour per load), both Mohr-Coulomb
    // lines, the straw's intact bonds against the displacement with the study's ends.
    static const char* colours[] = {"#440154", "#3b528b", "#21918c", "#5ec962", "#fde725", "#e66101"};
    const auto colour = [](std::size_t k) { return std::string(colours[k % 6]); };
    std::ostringstream curves;
    curves << "set datafile separator ','\nset xlabel 'shear displacement (mm)'\nset ylabel 'shear stress (kPa)'\n"
              "set grid\nset key top left\nset title 'direct shear: soil with straw (solid), soil alone (dashed)'\n"
              "plot ";
    for (std::size_t k = 0; k < loads; ++k) {
      curves << (k ? ", " : "") << tilth::study::gnuplot_string((dirs[k] / "curve.csv").string())
             << " every ::1 using ($2*1000):($3/1000) with lines lw 2 lc rgb '" << colour(k) << "' title '"
             << stresses_kpa[k] << " kPa, with straw'";
      if (!no_soil)
        curves << ", " << tilth::study::gnuplot_string((dirs[composite_runs + k] / "curve.csv").string())
               << " every ::1 using ($2*1000):($3/1000) with lines lw 1.5 dt 2 lc rgb '" << colour(k) << "' title '"
               << stresses_kpa[k] << " kPa, soil'";
    }
    tilth::study::plot_png(dir / "shear_curves.png", curves.str());
    if (summary.contains("mohr_coulomb")) {
      std::ostringstream mc;
      const auto line = [&](const json& fit) {
        return std::to_string(fit["cohesion_Pa"].get<double>() * 1e-3) + " + " +
               std::to_string(std::tan(fit["friction_angle_deg"].get<double>() * std::numbers::pi / 180)) + " * x";
      };
      const auto label = [](const json& fit) {
        std::ostringstream t;
        t.precision(3);
        t << "c = " << fit["cohesion_Pa"].get<double>() * 1e-3
          << " kPa, phi = " << fit["friction_angle_deg"].get<double>()
          << " deg, R2 = " << fit["r_squared"].get<double>();
        return t.str();
      };
      mc << "set xlabel 'normal stress (kPa)'\nset ylabel 'shear strength (kPa)'\nset grid\nset key top left\n"
         << "set xrange [0:*]\nset yrange [0:*]\nset title 'Mohr-Coulomb lines'\n$composite << EOD\n";
      for (std::size_t k = 0; k < loads; ++k) mc << sigma[k] * 1e-3 << ' ' << tau[k] * 1e-3 << '\n';
      mc << "EOD\n$soil << EOD\n";
      for (std::size_t k = 0; k < soil_sigma.size(); ++k)
        mc << soil_sigma[k] * 1e-3 << ' ' << soil_tau[k] * 1e-3 << '\n';
      if (soil_sigma.empty()) mc << "NaN NaN\n";
      mc << "EOD\nplot $composite using 1:2 with points pt 7 ps 1.5 lc rgb '#21918c' title 'with straw', "
         << line(summary["mohr_coulomb"]) << " with lines lw 2 lc rgb '#21918c' title '"
         << label(summary["mohr_coulomb"]) << "'";
      if (summary.contains("soil_mohr_coulomb"))
        mc << ", $soil using 1:2 with points pt 5 ps 1.3 lc rgb '#440154' title 'soil alone', "
           << line(summary["soil_mohr_coulomb"]) << " with lines lw 2 dt 2 lc rgb '#440154' title '"
           << label(summary["soil_mohr_coulomb"]) << "'";
      mc << '\n';
      tilth::study::plot_png(dir / "mohr_coulomb.png", mc.str());
    }
    std::ostringstream bp;
    bp << "set datafile separator ','\nset xlabel 'shear displacement (mm)'\n"
          "set ylabel 'intact straw bonds / bonds formed'\nset grid\nset key bottom left\nset yrange [0:1.05]\n"
          "set title 'straw bonds in the shear; points: the study (of 550) after its shear'\n$study << EOD\n";
    for (std::size_t k = 0; k < loads; ++k) {
      const json s = study_after(stresses_kpa[k] * 1e3);
      if (!s.is_null())
        bp << o.setup.shear_displacement * 1e3 << ' ' << s.get<double>() / study_bonds_formed << ' ' << k << '\n';
    }
    bp << "NaN NaN 0\nEOD\nplot ";
    for (std::size_t k = 0; k < loads; ++k) {
      const double formed = results[k]["straw"]["bonds_formed"].get<double>();
      bp << (k ? ", " : "") << tilth::study::gnuplot_string((dirs[k] / "straw_bonds.csv").string())
         << " every ::1 using ($1*1000):($5/" << formed << ") with steps lw 2 lc rgb '" << colour(k) << "' title '"
         << stresses_kpa[k] << " kPa'";
    }
    bp << ", $study using 1:2 with points pt 9 ps 2 lc rgb '#d62728' title 'study'\n";
    tilth::study::plot_png(dir / "straw_bonds.png", bp.str());
    std::cout << summary.dump(2) << '\n';
  } catch (const tilth::parameter_error& e) {
    std::fprintf(stderr, "tilth-direct-shear: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "tilth-direct-shear: %s\n", e.what());
    return 1;
  }
  return 0;
}

}  // namespace tilth_examples::direct_shear
