// tilth-contact-curve: the force-overlap curve of a normal contact law (Hertz or JKR) in a
// quasi-static, displacement-controlled approach and retraction; with --bond, a bonded pair
// pulled apart until the bond breaks. CSV: separation_m,overlap_m,normal_force_N,phase.
#include "program_entries.hpp"

#include <CLI/CLI.hpp>
#include <cstdio>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "tilth/contact/normal/hertz.hpp"
#include "tilth/contact/normal/jkr.hpp"
#include "tilth/io/atomic_file.hpp"
#include "tilth/scenario/bond_rig.hpp"
#include "tilth/scenario/contact_curve.hpp"
#include "tilth/study/command_line.hpp"
#include "tilth/study/gnuplot.hpp"

namespace tilth_examples::contact_curve {

namespace {

void write_csv(std::ostream& out, const std::vector<tilth::contact_curve_point>& curve) {
  out << "separation_m,overlap_m,normal_force_N,phase\n";
  out.precision(10);
  for (const auto& p : curve)
    out << p.separation << ',' << p.overlap << ',' << p.normal_force << ',' << (p.approach ? "approach" : "retract")
        << '\n';
}

}  // namespace

int run(int argc, char** argv) {
  CLI::App app{
      "tilth-contact-curve: quasi-static force-overlap curve of a normal contact law (SI units); "
      "CSV separation_m,overlap_m,normal_force_N,phase (force positive = repulsive)"};
  std::string law = "hertz", target = "sphere", convention = "edem", out_path, plot_path;
  tilth::contact_curve_setup s;
  s.max_overlap = 0.0;
  bool bonded = false;
  tilth::bond_parameters bond;
  bond.family = "pair";
  bond.normal_stiffness_per_area = 1e10;
  bond.shear_stiffness_per_area = 5e9;
  bond.critical_normal_stress = 1e6;
  bond.critical_shear_stress = 1e6;
  double bond_radius = 0.0, multiplier = 1.2;
  app.add_option("--law", law, "hertz | jkr")->check(CLI::IsMember({"hertz", "jkr"}));
  app.add_option("--convention", convention,
                 "jkr: edem (default; attraction across the gap down to delta_c) | lammps (forms on touch, lets go at "
                 "the force minimum)")
      ->check(CLI::IsMember({"edem", "lammps"}));
  app.add_option("--target", target, "sphere | wall (rigid)")->check(CLI::IsMember({"sphere", "wall"}));
  app.add_option("--radius", s.radius, "radius of sphere 1 (m)")->required();
  app.add_option("--radius2", s.radius2, "radius of sphere 2 (m; default: the first)");
  app.add_option("--youngs-modulus", s.youngs_modulus, "Young's modulus of the spheres (Pa)")->required();
  app.add_option("--poisson", s.poisson_ratio, "Poisson ratio (default 0.3)");
  app.add_option("--surface-energy", s.surface_energy, "JKR surface energy gamma, EDEM convention (J/m^2; default 0)");
  app.add_option("--max-overlap", s.max_overlap, "deepest overlap of the approach (m; default: radius / 100)");
  app.add_option("--points", s.points, "points per phase (default 200)");
  app.add_flag("--bond", bonded,
               "pull a bonded sphere pair apart (tension) until the bond breaks; the contact law acts in parallel");
  app.add_option("--bond-normal-stiffness", bond.normal_stiffness_per_area,
                 "bond normal stiffness per unit area S_n (N/m^3; default 1e10)");
  app.add_option("--bond-shear-stiffness", bond.shear_stiffness_per_area,
                 "bond shear stiffness per unit area S_t (N/m^3; default 5e9)");
  app.add_option("--bond-normal-strength", bond.critical_normal_stress,
                 "critical normal stress sigma_c (Pa; default 1e6)");
  app.add_option("--bond-shear-strength", bond.critical_shear_stress, "critical shear stress tau_c (Pa; default 1e6)");
  app.add_option("--bond-radius", bond_radius, "bond radius R_B (m; default: contact-radius multiplier x mean radius)");
  app.add_option("--contact-radius-multiplier", multiplier, "contact radius / physical radius (default 1.2)");
  app.add_option("--out", out_path, "write the CSV to this file (default: stdout)");
  app.add_option("--plot", plot_path, "draw the curve to this PNG (gnuplot)");
  tilth::study::add_plot_options(app);
  if (const int status = tilth::study::parse_command_line(app, argc, argv); status >= 0) return status;

  try {
    s.wall = target == "wall";
    if (s.max_overlap == 0.0 && s.radius > 0.0) s.max_overlap = s.radius / 100.0;
    tilth::jkr jkr_law;
    jkr_law.form = convention == "lammps" ? tilth::jkr::convention::lammps : tilth::jkr::convention::edem;
    if (law == "hertz" && s.surface_energy != 0.0)
      throw tilth::parameter_error("surface-energy", s.surface_energy, "0 with --law hertz (use --law jkr)");
    std::vector<tilth::contact_curve_point> curve;
    if (!bonded) {
      curve = law == "jkr" ? tilth::contact_curve(s, jkr_law) : tilth::contact_curve(s, tilth::hertz{});
    } else {
      if (s.wall) throw tilth::parameter_error("target", "wall", "sphere with --bond (a bond joins two spheres)");
      if (s.radius2 != 0.0 && s.radius2 != s.radius)
        throw tilth::parameter_error("radius2", s.radius2, "equal to --radius with --bond");
      if (bond_radius > 0.0) {
        bond.radius_rule = tilth::bond_radius_rule::absolute;
        bond.radius_value = bond_radius;
      }
      // The pull: tension at a rate that breaks the bond in about `points` steps.
      const double break_gap = bond.critical_normal_stress / bond.normal_stiffness_per_area;
      const double dt = 1.0, rate = break_gap / s.points;
      const auto pull = tilth::pull_bonded_pair(s.radius, bond, tilth::bond_load::tension, rate, dt,
                                                static_cast<std::uint64_t>(4 * s.points), multiplier);
      // The contact law in parallel at the same overlaps (zero for Hertz once apart).
      const tilth::pair_parameters pp = [&] {
        tilth::material_table m;
        const auto id =
            m.add(tilth::material::from_youngs_modulus("sphere", 1000.0, s.youngs_modulus, s.poisson_ratio));
        m.set_default_interaction(1.0, 0.0, 0.0);
        m.set_default_cohesion(s.surface_energy);
        return m.resolve(id, id);
      }();
      tilth::contact_kinematics k{};
      k.effective_radius = 0.5 * s.radius;
      k.effective_mass = 1.0;
      typename tilth::jkr::history history{true};
      curve.push_back({0.0, 0.0, law == "jkr" ? jkr_law(k, pp, history).force : 0.0, false});
      for (const auto& p : pull) {
        k.overlap = -p.displacement;
        const double contact = law == "jkr" && k.overlap >= jkr_law.release_overlap(pp, k.effective_radius)
                                   ? jkr_law(k, pp, history).force
                                   : 0.0;
        curve.push_back({p.displacement, -p.displacement, -p.load * (p.intact ? 1.0 : 0.0) + contact, false});
      }
      std::fprintf(stderr, "tilth-contact-curve: bond broke at separation %.6g m (sigma_c / S_n = %.6g m)\n",
                   pull.back().displacement, break_gap);
    }
    if (out_path.empty())
      write_csv(std::cout, curve);
    else
      tilth::io::write_file_atomically(out_path, [&](std::ostream& out) { write_csv(out, curve); });
    if (!plot_path.empty()) {
      std::string data = out_path;
      if (data.empty()) {
        data = plot_path + ".csv";
        tilth::io::write_file_atomically(data, [&](std::ostream& out) { write_csv(out, curve); });
      }
      std::ostringstream script;
      script << "set datafile separator ','\nset key autotitle columnhead\nset xlabel 'overlap (m)'\nset ylabel "
                "'normal force (N)'\n"
             << "set grid\nset title "
             << tilth::study::gnuplot_string((bonded ? "bonded pair pulled apart" : law + " " + target)) << "\n"
             << "plot " << tilth::study::gnuplot_string(data)
             << " using 2:(strcol(4) eq \"approach\" ? $3 : 1/0) every ::1 with lines lw 2 title 'approach', "
             << "'' using 2:(strcol(4) eq \"retract\" ? $3 : 1/0) every ::1 with lines lw 2 dt 2 title 'retract'";
      if (!tilth::study::plot_png(plot_path, script.str()))
        std::fprintf(stderr, "tilth-contact-curve: gnuplot not available, no %s drawn%s\n", plot_path.c_str(),
                     tilth::study::keep_plot_scripts() ? " (its script kept as <png>.gp)" : "");
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "tilth-contact-curve: %s\n", e.what());
    return 2;
  }
  return 0;
}

}  // namespace tilth_examples::contact_curve
