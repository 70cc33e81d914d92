#pragma once
// What tilth-soil-shear and tilth-direct-shear share: one load of the direct shear test run (or
// its stored result read), the settings key of the run cache, the pool that runs the loads, and
// the Mohr-Coulomb fit. See examples/soil_shear/README.md and examples/direct_shear/README.md.
#include <CLI/CLI.hpp>
#include <algorithm>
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
#include <numbers>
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

namespace tilth_examples::shear_runs {

namespace fs = std::filesystem;
using json = nlohmann::ordered_json;

/// Everything that changes a run's result, as text: a stored result is reused only when it matches.
inline std::string settings_key(const tilth::soil_shear_setup& s) {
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
  if (s.straw) {  // a composite sample: its straw, whole
    const tilth::shear_box_straw& w = *s.straw;
    const auto& g = w.piece;
    const auto& b = w.bonds;
    const auto& sm = w.materials;
    k << " | straw " << w.pieces << ' ' << static_cast<int>(w.where) << ' ' << w.steps_per_bond_period << ' '
      << g.outer_diameter << ' ' << g.length << ' ' << g.skin_radius << ' ' << g.skin_spacing << ' '
      << g.staggered_rings << ' ' << g.pulp_large_radius << ' ' << g.pulp_small_radius << ' ' << g.pulp_solid_fraction
      << ' ' << g.pulp_large_share << ' ' << g.pulp_gap << ' ' << g.contact_radius_multiplier << ' ' << g.seed << " |";
    for (double x : {b.A1, b.B1, b.C1, b.D1, b.A2, b.B2, b.C2, b.D2, b.A3, b.B3, b.C3, b.D3}) k << ' ' << x;
    k << " |";
    for (const auto* x : {&sm.skin, &sm.pulp, &sm.steel})
      k << ' ' << x->density << ' ' << x->poisson_ratio << ' ' << x->shear_modulus;
    for (const auto* x : {&sm.skin_steel, &sm.pulp_steel, &sm.skin_skin, &sm.pulp_pulp, &sm.skin_pulp})
      k << ' ' << x->restitution << ' ' << x->static_friction << ' ' << x->rolling_friction;
    const auto contact = [&](const tilth::straw_soil_contact& c) {
      k << ' ' << c.restitution << ' ' << c.static_friction << ' ' << c.rolling_friction << ' ' << c.surface_energy;
    };
    k << " | skin-soil";
    contact(w.skin_soil);
    k << " pulp-soil";
    contact(w.pulp_soil ? *w.pulp_soil : w.skin_soil);
  }
  return k.str();
}

/// The shape index of every sphere (its clump's shape), for the VTK files.
inline std::vector<int> sphere_shapes(tilth::soil_shear_rig& rig) {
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

inline shear_profile profile_of(const std::vector<tilth::vec3>& before, const std::vector<tilth::vec3>& after,
                                double top, double travel) {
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
  // A composite sample's straw: its bonds intact once settled and once consolidated, and its
  // spheres (stable ids) where they were when the shear began.
  std::size_t straw_bonds_settled = 0, straw_bonds_before = 0;
  std::vector<std::uint32_t> straw_ids;
  std::vector<tilth::vec3> straw_before;

  template <class Archive>
  void checkpoint(Archive& a) {
    a(bonds_before, steps_before, solid, bulk, wall, positions_before);
    a(straw_bonds_settled, straw_bonds_before, straw_ids, straw_before);
  }
};

/// The straw's spheres of a composite sample: their indices now, in the order of `ids` (the
/// stable ids recorded before the shear), or every straw sphere in index order when ids is empty.
inline std::vector<std::size_t> straw_indices(const tilth::soil_shear_rig& rig, const std::vector<std::uint32_t>& ids) {
  const auto& p = rig.sim().particles();
  std::vector<std::size_t> out;
  if (ids.empty()) {
    for (std::size_t i = 0; i < p.size(); ++i)
      if (rig.is_straw(p.material[i])) out.push_back(i);
    return out;
  }
  std::map<std::uint32_t, std::size_t> where;
  for (std::size_t i = 0; i < p.size(); ++i)
    if (rig.is_straw(p.material[i])) where[p.id[i]] = i;
  for (std::uint32_t id : ids) out.push_back(where.at(id));
  return out;
}

/// The straw's bonds (families 1-3, intact or broken) for a VTK file of bonds.
inline std::vector<tilth::bond> straw_bonds(tilth::soil_shear_rig& rig) {
  std::vector<tilth::bond> out;
  for (const tilth::bond& b : rig.sim().bonds().bonds()) {
    const int family = b.family >= 0 ? b.family : -1 - b.family;
    if (family != tilth::soil_shear_rig::soil_family) out.push_back(b);
  }
  return out;
}

/// The straw's spheres as a VTK poly data file of points: radius, material (0 skin, 1 pulp),
/// displacement since the shear began (m) and intact bonds per sphere.
inline void write_straw_vtk(const fs::path& path, tilth::soil_shear_rig& rig, const std::vector<std::size_t>& spheres,
                            const std::vector<tilth::vec3>& before) {
  const auto& p = rig.sim().particles();
  std::vector<int> bonds_of(p.size(), 0);
  for (const tilth::bond& b : rig.sim().bonds().bonds())
    if (b.family > tilth::soil_shear_rig::soil_family) {
      ++bonds_of[b.i];
      ++bonds_of[b.j];
    }
  tilth::io::write_file_atomically(path, [&](std::ostream& out) {
    out.precision(9);
    out << "<?xml version=\"1.0\"?>\n<VTKFile type=\"PolyData\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
        << "<PolyData><Piece NumberOfPoints=\"" << spheres.size() << "\" NumberOfVerts=\"" << spheres.size() << "\">\n"
        << "<Points><DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">\n";
    for (std::size_t i : spheres)
      out << p.position[i].x() << ' ' << p.position[i].y() << ' ' << p.position[i].z() << '\n';
    out << "</DataArray></Points>\n<PointData Scalars=\"radius\">\n<DataArray type=\"Float64\" Name=\"radius\" "
           "format=\"ascii\">\n";
    for (std::size_t i : spheres) out << p.radius[i] << '\n';
    out << "</DataArray>\n<DataArray type=\"Int32\" Name=\"material\" format=\"ascii\">\n";
    for (std::size_t i : spheres) out << (p.material[i] == rig.skin_material() ? 0 : 1) << '\n';
    out << "</DataArray>\n<DataArray type=\"Float64\" Name=\"displacement\" format=\"ascii\">\n";
    for (std::size_t k = 0; k < spheres.size(); ++k)
      out << (before.empty() ? 0.0 : (p.position[spheres[k]] - before[k]).norm()) << '\n';
    out << "</DataArray>\n<DataArray type=\"Int32\" Name=\"intact_bonds\" format=\"ascii\">\n";
    for (std::size_t i : spheres) out << bonds_of[i] << '\n';
    out << "</DataArray>\n</PointData>\n<Verts><DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n";
    for (std::size_t k = 0; k < spheres.size(); ++k) out << k << '\n';
    out << "</DataArray><DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n";
    for (std::size_t k = 0; k < spheres.size(); ++k) out << k + 1 << '\n';
    out << "</DataArray></Verts>\n</Piece></PolyData></VTKFile>\n";
  });
}

/// The study's Figures 16-17 as one picture: the straw alone before the shear (coloured by
/// material) and after it (coloured by how far each sphere moved, viridis), the broken straw
/// bonds marked where they broke; the shear runs along x.
inline void plot_straw(const fs::path& png, tilth::soil_shear_rig& rig, const std::vector<std::size_t>& spheres,
                       const std::vector<tilth::vec3>& before, double normal_stress, std::size_t intact,
                       std::size_t formed) {
  const auto& p = rig.sim().particles();
  std::ostringstream pre, post, broken;
  for (std::size_t k = 0; k < spheres.size(); ++k) {
    const tilth::vec3& a = before[k];
    const tilth::vec3& b = p.position[spheres[k]];
    pre << a.x() * 1e3 << ' ' << a.y() * 1e3 << ' ' << a.z() * 1e3 << ' '
        << (p.material[spheres[k]] == rig.skin_material() ? 0 : 1) << '\n';
    post << b.x() * 1e3 << ' ' << b.y() * 1e3 << ' ' << b.z() * 1e3 << ' ' << (b - a).norm() * 1e3 << '\n';
  }
  for (const tilth::bond_break_event& e : rig.sim().bonds().break_events())
    if (e.family != tilth::soil_shear_rig::soil_family)
      broken << e.position.x() * 1e3 << ' ' << e.position.y() * 1e3 << ' ' << e.position.z() * 1e3 << '\n';
  if (broken.str().empty()) broken << "NaN NaN NaN\n";
  std::ostringstream g;
  g << tilth::study::gnuplot_datablock("$before", pre.str()) << tilth::study::gnuplot_datablock("$after", post.str())
    << tilth::study::gnuplot_datablock("$broken", broken.str())
    << "set terminal pngcairo size 1400,620 noenhanced\n"  // plot_png has set the output
    << "set multiplot layout 1,2 title 'straw in the direct shear at " << normal_stress * 1e-3 << " kPa: " << intact
    << " of " << formed << " straw bonds intact after the shear (shear along x)'\n"
    << "set view 65,30\nset view equal xyz\nset xlabel 'x (mm)'\nset ylabel 'y (mm)'\nset zlabel 'z (mm)' rotate\n"
    << "set ticslevel 0\nset key top left\n"
    << "set title 'before the shear (skin dark, pulp light)'\nset palette defined (0 '#3b528b', 1 '#fde725')\n"
    << "set cbrange [0:1]\nunset colorbox\n"
    << "splot $before using 1:2:3:4 with points pt 7 ps 0.8 lc palette notitle\n"
    << tilth::study::viridis_palette() << "set cbrange [*:*]\nset colorbox\nset cblabel 'displacement (mm)'\n"
    << "set title 'after the shear, by displacement; x: broken straw bonds'\n"
    << "splot $after using 1:2:3:4 with points pt 7 ps 0.8 lc palette notitle, "
    << "$broken using 1:2:3 with points pt 2 ps 1.2 lc rgb '#d62728' title 'broken bond'\nunset multiplot\n";
  tilth::study::plot_png(png, g.str());
}

/// One load: runs it (or reads its stored result) and returns its result. With checkpoint_every
/// > 0 the load saves its whole state to <dir>/checkpoint.ckp at the end of the settling and of
/// the consolidation, and every checkpoint_every seconds of wall time during the shear; started
/// again it goes on from there (docs/checkpoints.md).
inline json run_load(const tilth::soil_shear_setup& s, const fs::path& dir, bool vtk, double checkpoint_every,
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
    kept.straw_bonds_settled = rig.straw_bonds_intact();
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
    if (rig.has_straw()) {
      kept.straw_bonds_before = rig.straw_bonds_intact();
      const std::vector<std::size_t> spheres = straw_indices(rig, {});
      for (std::size_t i : spheres) {
        kept.straw_ids.push_back(sim.particles().id[i]);
        kept.straw_before.push_back(sim.particles().position[i]);
      }
      if (vtk) {
        write_straw_vtk(dir / "straw_before.vtp", rig, spheres, {});
        tilth::io::write_vtk_bonds(dir / "straw_bonds_before.vtp", sim.particles(), straw_bonds(rig));
      }
    }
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
  // The straw: where its spheres went, which bonds broke (by family), a picture of it.
  json straw;
  if (rig.has_straw()) {
    const std::vector<std::size_t> spheres = straw_indices(rig, kept.straw_ids);
    double largest = 0.0, mean = 0.0;
    std::size_t near_plane = 0;  // spheres within 2 mm of the plane where the boxes part, before the shear
    for (std::size_t k = 0; k < spheres.size(); ++k) {
      const double d = (sim.particles().position[spheres[k]] - kept.straw_before[k]).norm();
      largest = std::max(largest, d);
      mean += d / static_cast<double>(spheres.size());
      if (std::abs(kept.straw_before[k].z() - 0.5 * s.ring_height) < 2e-3) ++near_plane;
    }
    if (vtk) {
      write_straw_vtk(dir / "straw_after.vtp", rig, spheres, kept.straw_before);
      tilth::io::write_vtk_bonds(dir / "straw_bonds_after.vtp", sim.particles(), straw_bonds(rig));
    }
    plot_straw(dir / "straw_deformation.png", rig, spheres, kept.straw_before, s.normal_stress,
               rig.straw_bonds_intact(), rig.straw_bonds_formed());
    // Intact straw bonds by family against the displacement: a row at the start and at each break.
    {
      std::array<long, 3> intact{};
      for (std::size_t f = 0; f < 3; ++f)
        intact[f] = static_cast<long>(sim.bonds().intact_count(tilth::soil_shear_rig::straw_families[f]));
      std::vector<const tilth::bond_break_event*> during;
      for (const auto& e : sim.bonds().break_events())
        if (e.family != tilth::soil_shear_rig::soil_family && e.time >= rig.shear_start_time()) during.push_back(&e);
      for (const auto* e : during) ++intact[static_cast<std::size_t>(e->family - 1)];  // back to the start
      tilth::io::write_file_atomically(dir / "straw_bonds.csv", [&](std::ostream& out) {
        out << "displacement_m,skin_skin,skin_pulp,pulp_pulp,straw\n";
        const auto row = [&](double x) {
          out << x << ',' << intact[0] << ',' << intact[1] << ',' << intact[2] << ','
              << intact[0] + intact[1] + intact[2] << '\n';
        };
        row(0.0);
        for (const auto* e : during) {
          --intact[static_cast<std::size_t>(e->family - 1)];
          row(s.shear_speed * (e->time - rig.shear_start_time()));
        }
        row(s.shear_displacement);
      });
    }
    static const char* families[] = {"skin_skin", "skin_pulp", "pulp_pulp"};
    json formed, after, broken_modes;
    for (std::size_t f = 0; f < 3; ++f) {
      const int family = tilth::soil_shear_rig::straw_families[f];
      formed[families[f]] = sim.bonds().formed_count(family);
      after[families[f]] = sim.bonds().intact_count(family);
    }
    std::size_t tension = 0, shear_breaks = 0;
    for (const auto& e : sim.bonds().break_events())
      if (e.family != tilth::soil_shear_rig::soil_family)
        (e.mode == tilth::bond_failure::tension ? tension : shear_breaks)++;
    straw["pieces"] = s.straw->pieces;
    straw["placement"] =
        s.straw->where == tilth::shear_box_straw::placement::random ? "random" : "across the shear plane";
    straw["piece_diameter_m"] = s.straw->piece.outer_diameter;
    straw["piece_length_m"] = s.straw->piece.length;
    straw["spheres"] = rig.straw_spheres();
    straw["mass_kg"] = rig.straw_mass();
    straw["mass_fraction"] = rig.straw_mass() / (rig.bulk_density() * rig.area() * rig.lid_height());
    straw["bonds_formed"] = rig.straw_bonds_formed();
    straw["bonds_intact_settled"] = kept.straw_bonds_settled;
    straw["bonds_intact_before_shear"] = kept.straw_bonds_before;
    straw["bonds_intact_after_shear"] = rig.straw_bonds_intact();
    straw["intact_fraction_after_shear"] =
        static_cast<double>(rig.straw_bonds_intact()) / static_cast<double>(rig.straw_bonds_formed());
    straw["bonds_formed_by_family"] = formed;
    straw["bonds_intact_after_shear_by_family"] = after;
    straw["largest_strength_share_by_family"] = {{families[0], rig.straw_strength_used()[0]},
                                                 {families[1], rig.straw_strength_used()[1]},
                                                 {families[2], rig.straw_strength_used()[2]}};
    straw["breaks_in_tension"] = tension;
    straw["breaks_in_shear"] = shear_breaks;
    straw["spheres_within_2mm_of_shear_plane_before"] = near_plane;
    straw["largest_displacement_m"] = largest;
    straw["mean_displacement_m"] = mean;
    straw["skin_soil"] = {{"restitution", s.straw->skin_soil.restitution},
                          {"static_friction", s.straw->skin_soil.static_friction},
                          {"rolling_friction", s.straw->skin_soil.rolling_friction}};
  }
  const double wall = kept.wall + std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  tilth::io::write_file_atomically(dir / "curve.csv", [&](std::ostream& out) {
    out << "time_s,displacement_m,shear_stress_Pa,normal_stress_Pa,lid_height_m,intact_bonds"
        << (rig.has_straw() ? ",straw_intact_bonds\n" : "\n");
    out.precision(10);
    for (const auto& p : curve) {
      out << p.time << ',' << p.displacement << ',' << p.shear_stress << ',' << p.normal_stress << ',' << p.lid_height
          << ',' << p.intact_bonds;
      if (rig.has_straw()) out << ',' << p.straw_intact_bonds;
      out << '\n';
    }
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
  if (rig.has_straw()) j["straw"] = std::move(straw);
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

inline line_fit least_squares(const std::vector<double>& x, const std::vector<double>& y) {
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

inline std::string load_name(double stress) {
  std::ostringstream n;
  n << "load_" << stress * 1e-3 << "kPa";
  return n.str();
}

/// What both programs take from the command line.
struct shear_program_options {
  tilth::soil_shear_setup setup;
  std::vector<double> stresses_kpa{50, 100, 150, 200};
  std::string out_dir;
  int jobs = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  bool vtk = true, quiet = false, check_rate = false, check_step = false;
  double checkpoint_every = 60.0;
};

/// The options of the test, its soil and its checks (the straw's are tilth-direct-shear's own).
inline void add_shear_options(CLI::App& app, shear_program_options& o) {
  app.add_option("--normal-stress", o.stresses_kpa, "normal stresses (kPa; default 50 100 150 200, the study's)")
      ->delimiter(',');
  app.add_option("--out", o.out_dir, "output folder; loads kept there with the same settings are reused")
      ->capture_default_str();
  app.add_option("--jobs", o.jobs, "loads run at once (default: all cores)")->check(CLI::Range(1, 1024));
  app.add_option("--threads", o.setup.threads, "threads per load (default 1)")->check(CLI::Range(1, 1024));
  app.add_option("--ring-diameter", o.setup.ring_diameter, "ring diameter (m; default 0.0618, the standard ring)");
  app.add_option("--ring-height", o.setup.ring_height, "height of the two boxes together (m; default 0.02)");
  app.add_option("--shear-speed", o.setup.shear_speed, "lower box speed (m/s; default 0.05, scaled, see README)");
  app.add_option("--shear-displacement", o.setup.shear_displacement, "lower box travel (m; default 6e-3)");
  app.add_option("--solid-fraction", o.setup.solid_fraction,
                 "sets the particle count: the ring's volume times this over the mean particle volume (default 0.55)");
  app.add_option("--time-step-fraction", o.setup.time_step_fraction,
                 "step of the raining in, and the longest of the loaded phases / the stable limit (default 0.1)");
  app.add_option("--critical-step-fraction", o.setup.critical_step_fraction,
                 "step of the loaded phases / the critical step of the contacts' stiffest mode, found every ms "
                 "(default 0.5: converged within 1 %, docs/soil-model.md)");
  app.add_option("--dt", o.setup.time_step,
                 "step of the raining in (s; default: --time-step-fraction of the stable limit)");
  app.add_option("--hold-time", o.setup.hold_time,
                 "time the lid must hold the stress before the bonds form (s; default 0.02)");
  app.add_option("--member-radius-fraction", o.setup.particles.member_radius_fraction,
                 "clump member radius / radial size (default 0.4; 0.15-0.4)");
  app.add_flag("--radial-size-is-diameter", o.setup.particles.radial_size_is_diameter,
               "read the study's radial size 2.2-3.0 mm as a diameter (default: a radius)");
  app.add_flag("--single-size", o.setup.particles.single_size,
               "every particle at the middle size (default: uniform range)");
  app.add_option("--surface-energy", o.setup.soil.surface_energy, "soil JKR surface energy (J/m^2; default 4.436)");
  app.add_option("--shear-modulus", o.setup.soil.shear_modulus, "soil shear modulus (Pa; default 2.73e6)");
  app.add_option("--seed", o.setup.seed, "seed of the particles and their placement (default 1)");
  const std::map<std::string, tilth::constant_torque::scheme> rolling_schemes{
      {"explicit", tilth::constant_torque::scheme::explicit_torque},
      {"implicit", tilth::constant_torque::scheme::implicit}};
  app.add_option("--rolling-integration", o.setup.rolling_integration,
                 "type A rolling moments: implicit (default: no creep at rest) or explicit torques (EDEM's form; "
                 "the strength then depends on the shear speed, docs/soil-model.md)")
      ->transform(CLI::CheckedTransformer(rolling_schemes, CLI::ignore_case));
  app.add_flag(
      "--check-rate", o.check_rate,
      "rerun every load at half the shear speed and report the change of its shear strength (should be < 3 %)");
  app.add_flag("--check-step", o.check_step,
               "rerun every load's shear at half the time step, on the same sample, and report the change of its shear "
               "strength (should be < 3 %)");
  app.add_option("--strength-displacement", o.setup.strength_displacement,
                 "shear strength: the highest smoothed stress up to this displacement (m; default 4e-3, GB/T 50123)");
  app.add_flag("!--no-vtk", o.vtk, "no VTK files");
  app.add_flag("--quiet", o.quiet, "no progress on stderr");
  app.add_option("--checkpoint-every", o.checkpoint_every,
                 "save each running load's whole state to its folder (checkpoint.ckp) at the end of the settling and "
                 "of the consolidation and every this many seconds of wall time in the shear (default 60; 0: never); "
                 "started again, a load goes on from its checkpoint to the same result")
      ->check(tilth::study::not_negative());
}

/// A load's variants: the load itself, then each check's (the same sample up to the shear).
struct shear_variant {
  std::string prefix, name;
  void (*apply)(tilth::soil_shear_setup&);
};

inline std::vector<shear_variant> shear_variants(const shear_program_options& o) {
  std::vector<shear_variant> variants{{"", "", [](tilth::soil_shear_setup&) {}}};
  if (o.check_rate)
    variants.push_back({"half_speed_", "rate_check", [](tilth::soil_shear_setup& r) { r.shear_speed *= 0.5; }});
  if (o.check_step)
    variants.push_back(
        {"half_step_", "step_check", [](tilth::soil_shear_setup& r) { r.shear_time_step_factor *= 0.5; }});
  return variants;
}

/// Appends each variant of every load of `base` (in that order), folders under `dir`; every
/// load's errors before any run starts.
inline void add_runs(const shear_program_options& o, const tilth::soil_shear_setup& base,
                     const std::vector<shear_variant>& variants, const fs::path& dir,
                     std::vector<tilth::soil_shear_setup>& runs, std::vector<fs::path>& dirs) {
  if (o.stresses_kpa.empty()) throw tilth::parameter_error("normal stress", "none", "at least one value in kPa");
  tilth::check::non_negative("checkpoint every", o.checkpoint_every);
  for (const shear_variant& v : variants)
    for (double kpa : o.stresses_kpa) {
      tilth::soil_shear_setup r = base;
      r.normal_stress = kpa * 1e3;
      v.apply(r);
      r.validate();
      runs.push_back(r);
      dirs.push_back(dir / (v.prefix + load_name(r.normal_stress)));
    }
}

/// Runs the loads `jobs` at a time, one progress line and ETA for all (each load's share of it
/// `weights[k]`, equal by default: a load's expected cost), and returns their results. A load
/// that fails is reported at once while the others go on; then the first failure is thrown.
inline std::vector<json> run_loads(const std::string& program, const std::vector<tilth::soil_shear_setup>& runs,
                                   const std::vector<fs::path>& dirs, bool vtk, double checkpoint_every, int jobs,
                                   bool quiet, std::vector<double> weights = {}) {
  if (weights.size() != runs.size()) weights.assign(runs.size(), 1.0);
  double total_weight = 0.0;
  for (double w : weights) total_weight += w;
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
            std::fprintf(stderr, "\n%s: %s: %s\n", program.c_str(), dirs[k].filename().string().c_str(), e.what());
          }
          progress[k] = 1.0;
        }
      }
    });
  tilth::study::progress_meter meter("direct shear, " + std::to_string(runs.size()) + " loads", 1000, !quiet);
  for (;;) {
    double done = 0.0;
    for (std::size_t k = 0; k < runs.size(); ++k) done += progress[k] * weights[k] / total_weight;
    meter.update(static_cast<std::uint64_t>(1000.0 * std::min(1.0, done)));
    if (done >= 1.0 - 1e-12) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
  }
  for (auto& t : pool) t.join();
  for (std::size_t k = 0; k < runs.size(); ++k)
    if (!errors[k].empty()) throw std::runtime_error(dirs[k].filename().string() + ": " + errors[k]);
  return results;
}

/// The Mohr-Coulomb line through (normal stress, shear strength): cohesion, friction angle, R^2.
inline json mohr_coulomb(const std::vector<double>& sigma, const std::vector<double>& tau) {
  const line_fit f = least_squares(sigma, tau);
  return {{"cohesion_Pa", f.intercept},
          {"friction_angle_deg", std::atan(f.slope) * 180.0 / std::numbers::pi},
          {"r_squared", f.r_squared}};
}

}  // namespace tilth_examples::shear_runs
