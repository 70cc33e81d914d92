// tilth-soil-shear: the direct shear test of the study's soil (soil/soil_shear.hpp) at each
// normal stress, then the Mohr-Coulomb line through the shear strengths. Writes per load a folder with
// curve.csv, result.json and VTK files of the particles and bonds before and after the shear;
// summary.json, shear_curves.png and mohr_coulomb.png. Loads run in parallel (--jobs); a load
// whose result.json matches the settings is reused, so a stopped run resumes.
// See examples/soil_shear/README.md.
#include "program_entries.hpp"
#include "shear_runs.hpp"
#include "tilth/study/command_line.hpp"

namespace tilth_examples::soil_shear {

using namespace shear_runs;

int run(int argc, char** argv) {
  CLI::App app{
      "tilth-soil-shear: the direct shear test of the study's bonded JKR soil (Xu et al. 2024, §4) at each normal "
      "stress, and the Mohr-Coulomb line through the shear strengths"};
  shear_program_options o;
  o.out_dir = "soil-shear";
  add_shear_options(app, o);
  tilth::study::add_plot_options(app);
  if (const int status = tilth::study::parse_command_line(app, argc, argv); status >= 0) return status;

  try {
    const tilth::soil_shear_setup& s = o.setup;
    const std::vector<double>& stresses_kpa = o.stresses_kpa;
    const std::string& out_dir = o.out_dir;
    const std::vector<shear_variant> variants = shear_variants(o);
    std::vector<tilth::soil_shear_setup> runs;
    std::vector<fs::path> dirs;
    add_runs(o, s, variants, out_dir, runs, dirs);
    fs::create_directories(out_dir);
    const std::vector<json> results =
        run_loads("tilth-soil-shear", runs, dirs, o.vtk, o.checkpoint_every, o.jobs, o.quiet);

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
    if (sigma.size() >= 2) summary["mohr_coulomb"] = mohr_coulomb(sigma, tau);
    for (std::size_t v = 1; v < variants.size(); ++v) {
      // Built apart and moved in: summary is an ordered_json, whose insertions move its members.
      json check = json::array();
      std::vector<double> variant_sigma, variant_tau;
      for (std::size_t k = 0; k < stresses_kpa.size(); ++k) {
        const json& r = results[k + v * stresses_kpa.size()];
        variant_sigma.push_back(r["mean_lid_stress_during_shear_Pa"].get<double>());
        variant_tau.push_back(r["shear_strength_Pa"].get<double>());
      }
      if (variant_sigma.size() >= 2)  // the check's own Mohr-Coulomb line
        summary[variants[v].name + "_mohr_coulomb"] = mohr_coulomb(variant_sigma, variant_tau);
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
