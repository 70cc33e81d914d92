#pragma once
// The straw-soil contact calibration of the study (Xu et al. 2024, §5; docs/contact-calibration.md):
// the drop, tilting and inclined rolling tests on the straw and a bed of bonded soil
// (scenario/straw_soil_rig.hpp), each a sweep of one straw-soil coefficient with repeats on beds
// of different seeds, the value where the mean response meets the experiment
// (doe/sweep_crossing.hpp), its figure, and the three in order. Each run is stored in its own
// folder with the settings it ran with; a stored run with the same settings is reused, so a
// stopped sweep resumes.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <exception>
#include <filesystem>
#include <fstream>
#include <functional>
#include <mutex>
#include <nlohmann/json.hpp>
#include <numbers>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "tilth/doe/sweep_crossing.hpp"
#include "tilth/io/atomic_file.hpp"
#include "tilth/scenario/drop_test.hpp"
#include "tilth/scenario/rolling_test.hpp"
#include "tilth/scenario/straw_soil_rig.hpp"
#include "tilth/scenario/tilt_test.hpp"
#include "tilth/study/contact_test_kind.hpp"
#include "tilth/study/gnuplot.hpp"
#include "tilth/study/progress_meter.hpp"

namespace tilth::study {

/// What each test sweeps and meets (the study's §5 table).
struct contact_test_info {
  const char* name;            ///< drop, tilt, rolling
  const char* parameter;       ///< the swept straw-soil coefficient
  const char* response;        ///< the measured quantity
  const char* response_label;  ///< for figures, with its unit
  double experiment;           ///< the study's measurement (SI)
  double study_choice;         ///< the value the study chose
  double plot_scale;           ///< SI to the figure's unit
  std::vector<double> sweep;   ///< the study's sweep
};

inline const contact_test_info& info(contact_test t) {
  static const contact_test_info drop{"drop", "restitution", "restitution", "rebound restitution sqrt(h_r / h)",
                                      0.26,   0.2,           1.0,           {0.15, 0.20, 0.25, 0.30, 0.35}};
  static const contact_test_info tilt{"tilt",
                                      "static_friction",
                                      "tan_slip_angle",
                                      "tan of the slip angle",
                                      0.21,
                                      0.25,
                                      1.0,
                                      {0.15, 0.20, 0.25, 0.30, 0.35}};
  static const contact_test_info rolling{"rolling",  "rolling_friction",
                                         "distance", "distance on the flat (cm)",
                                         0.0838,     0.1,
                                         100.0,      {0.08, 0.10, 0.12, 0.14, 0.16}};
  switch (t) {
    case contact_test::drop:
      return drop;
    case contact_test::tilt:
      return tilt;
    case contact_test::rolling:
      return rolling;
  }
  return drop;
}

/// Everything a test run depends on besides the swept value and the bed's seed.
struct contact_test_options {
  straw_body_kind straw_body = straw_body_kind::bonded;
  double straw_length = 0.03;  ///< m (the compression specimen's)
  double margin = 0.01;        ///< m of bed beyond the straw on each side
  double bed_depth = 6e-3;     ///< m
  /// Pa of a plate that consolidates a level bed before it bonds (0: settled only, the study's
  /// "settled" bin); the rolling test's incline is never consolidated.
  double bed_pressure = 0.0;
  /// The coefficients held while one is swept (the study's: drop e = ?, mu_s = mu_r = 0;
  /// tilt e = 0.2, mu_r = 0; rolling e = 0.2, mu_s = 0.4). The programs set them per test.
  straw_soil_contact held;
  double drop_height = 0.2;          ///< m, the straw's lowest point above the bed's top
  double tilt_rate = 5.0;            ///< deg/s
  double tilt_approach_rate = 20.0;  ///< deg/s from level to the start angle
  double tilt_start_below = 6.0;     ///< deg: the tilt starts this far below atan(mu_s)
  double tilt_hold = 0.1;            ///< s at the start angle
  double slip_threshold = 0.5e-3;    ///< m of the straw's centre in the bin's frame
  double incline_angle = 30.0;       ///< deg
  double release_height = 0.07;      ///< m, the straw's lowest point above the flat bed's top
  double flat_length = 0.2;          ///< m of level bed past the foot
  double step_factor = 1.0;          ///< the step times this (the step check: 0.5)
  double max_time = 3.0;             ///< s of a run's test phase at most
  std::uint64_t seed = 1;            ///< the first bed's seed; repeat k has seed + k

  void validate() const {
    check::positive("straw length", straw_length);
    check::positive("margin", margin);
    check::positive("bed depth", bed_depth);
    check::non_negative("bed pressure", bed_pressure);
    held.validate("held straw-soil");
    check::positive("drop height", drop_height);
    if (!(tilt_rate > 0.0 && tilt_rate <= 30.0)) throw parameter_error("tilt rate", tilt_rate, "(0, 30] deg/s");
    if (!(tilt_approach_rate > 0.0 && tilt_approach_rate <= 90.0))
      throw parameter_error("tilt approach rate", tilt_approach_rate, "(0, 90] deg/s");
    if (!(tilt_start_below >= 0.0 && tilt_start_below <= 45.0))
      throw parameter_error("tilt start below", tilt_start_below, "[0, 45] deg");
    check::non_negative("tilt hold", tilt_hold);
    check::positive("slip threshold", slip_threshold);
    if (!(incline_angle > 5.0 && incline_angle < 60.0))
      throw parameter_error("incline angle", incline_angle, "(5, 60) deg");
    check::positive("release height", release_height);
    check::positive("flat length", flat_length);
    if (!(step_factor > 0.0 && step_factor <= 1.0)) throw parameter_error("step factor", step_factor, "(0, 1]");
    check::positive("max time", max_time);
  }
};

/// The settings of one run as text: a stored run is reused only when they match.
inline std::string run_key(contact_test t, double value, std::uint64_t seed, const contact_test_options& o) {
  std::ostringstream k;
  k.precision(17);
  k << "v1 " << info(t).name << ' ' << value << ' ' << seed << ' ' << static_cast<int>(o.straw_body) << ' '
    << o.straw_length << ' ' << o.margin << ' ' << o.bed_depth << ' ' << o.bed_pressure << ' ' << o.held.restitution
    << ' ' << o.held.static_friction << ' ' << o.held.rolling_friction << ' ' << o.held.surface_energy << ' ';
  switch (t) {
    case contact_test::drop:
      k << o.drop_height;
      break;
    case contact_test::tilt:
      k << o.tilt_rate << ' ' << o.tilt_approach_rate << ' ' << o.tilt_start_below << ' ' << o.tilt_hold << ' '
        << o.slip_threshold;
      break;
    case contact_test::rolling:
      k << o.incline_angle << ' ' << o.release_height << ' ' << o.flat_length;
      break;
  }
  k << ' ' << o.step_factor << ' ' << o.max_time;
  return k.str();
}

/// The scene's common settings: the straw and the bed's floor for the test.
inline straw_soil_setup scene(contact_test t, double value, std::uint64_t seed, const contact_test_options& o) {
  straw_soil_setup s;
  s.straw_body = o.straw_body;
  s.straw.length = o.straw_length;
  s.bed_depth = o.bed_depth;
  s.seed = seed;
  s.skin_soil = o.held;
  switch (t) {
    case contact_test::drop:
      s.skin_soil.restitution = value;
      break;
    case contact_test::tilt:
      s.skin_soil.static_friction = value;
      break;
    case contact_test::rolling:
      s.skin_soil.rolling_friction = value;
      break;
  }
  const double d = s.straw.outer_diameter, half_length = 0.5 * o.straw_length + o.margin;
  if (t == contact_test::rolling) {
    const double a = o.incline_angle * std::numbers::pi / 180.0;
    const double top = o.release_height + d + 2.0 * o.margin;  // the incline's floor rises this high
    s.floor = {{-top / std::tan(a), top}, {0.0, 0.0}, {o.flat_length, 0.0}};
    s.width = o.straw_length + 2.0 * o.margin;
    s.wall_height = d + 2.0 * o.margin;
  } else {
    s.floor = {{-half_length, 0.0}, {half_length, 0.0}};
    s.width = d + 2.0 * o.margin;
    s.wall_height = d + 2.0 * o.margin;
  }
  return s;
}

/// A number, or null.
inline nlohmann::ordered_json json_or_null(const std::optional<double>& x) {
  return x ? nlohmann::ordered_json(*x) : nlohmann::ordered_json(nullptr);
}

/// One run's result (SI), stored as result.json.
struct contact_run {
  double parameter = 0.0;
  std::uint64_t seed = 0;
  std::optional<double> response;  ///< none: the run has no response (reason says why)
  std::string reason;
  nlohmann::ordered_json details;  ///< the test's own figures
};

inline nlohmann::ordered_json to_json(const contact_run& r, const std::string& key) {
  nlohmann::ordered_json j;
  j["settings_key"] = key;
  j["parameter"] = r.parameter;
  j["seed"] = r.seed;
  j["response"] = json_or_null(r.response);
  j["reason"] = r.reason;
  j["details"] = r.details;
  return j;
}

/// An optional log of every look of a test (test, time, then its own two quantities: the tilt's
/// angle in degrees and displacement in m, the rolling straw's x in m and speed in m/s). Set it
/// before any run starts; runs on several threads call it at once.
inline std::function<void(const char*, double, double, double)>& watch_log() {
  static std::function<void(const char*, double, double, double)> log;
  return log;
}

/// Runs one test on a fresh bed; `progress(fraction)` now and then.
inline contact_run run_contact_test(contact_test t, double value, std::uint64_t seed, const contact_test_options& o,
                                    const std::function<void(double)>& progress = {}) {
  o.validate();
  const auto clock_start = std::chrono::steady_clock::now();
  const straw_soil_setup s = scene(t, value, seed, o);
  contact_run out;
  out.parameter = value;
  out.seed = seed;
  auto& d = out.details;
  const double g = 9.81, radius = 0.5 * s.straw.outer_diameter, degree = std::numbers::pi / 180.0;
  const auto report = [&](double f) {
    if (progress) progress(f);
  };

  if (t == contact_test::tilt) {
    // The whole bin turns about the y axis through the floor's centre; +x goes down.
    tilt_settings tilt;
    tilt.rate = o.tilt_rate * degree;
    tilt.approach_rate = o.tilt_approach_rate * degree;
    tilt.start_angle = std::max(0.0, std::atan(value) - o.tilt_start_below * degree);
    tilt.hold_time = o.tilt_hold;
    tilt.slip_threshold = o.slip_threshold;
    tilt.max_angle = std::min(0.5 * std::numbers::pi, std::atan(value) + 25.0 * degree);
    // The clock: the bed settles (at most max_settle_time), the straw lands (0.1 s), then the turn.
    const double land = 0.1;
    wall_motion motion;  // its start is set once the bed has settled (below)
    auto start = std::make_shared<double>(std::numeric_limits<double>::infinity());
    auto approach = std::make_shared<double>(tilt.approach_rate);
    motion.axis_point = vec3::Zero();
    motion.axis = vec3::UnitY();
    motion.angular_speed = [start, approach, a0 = tilt.start_angle, hold = tilt.hold_time,
                            rate = tilt.rate](double time) {
      const double approach_start = *start - (*approach > 0.0 ? a0 / *approach : 0.0);
      if (time < approach_start) return 0.0;
      if (time < *start) return *approach;
      return time < *start + hold ? 0.0 : rate;
    };
    straw_soil_rig rig(s, motion);
    rig.settle();
    if (o.bed_pressure > 0.0) d["bed_top_after_consolidation_m"] = rig.consolidate(o.bed_pressure);
    report(0.2);
    const double top = rig.bed_top(0.0, 0.5 * o.straw_length);
    const auto straw = rig.add_straw(vec3(0, 0, top + radius + 1e-3), vec3::UnitX());
    if (o.step_factor != 1.0) rig.sim().set_time_step(o.step_factor * rig.sim().time_step());
    tilt.start_time =
        rig.sim().time() + land + (tilt.approach_rate > 0.0 ? tilt.start_angle / tilt.approach_rate : 0.0);
    *start = tilt.start_time;
    const tilt_result r = run_tilt(rig.sim(), straw, vec3::Zero(), vec3::UnitY(), tilt, [&](const tilt_sample& x) {
      report(0.2 + 0.8 * std::clamp((x.angle - tilt.start_angle) / (tilt.max_angle - tilt.start_angle), 0.0, 1.0));
      if (watch_log()) watch_log()("tilt", x.time, x.angle / degree, x.displacement);
    });
    report(1.0);
    d["start_angle_deg"] = tilt.start_angle / degree;
    d["coulomb_angle_deg"] = std::atan(value) / degree;
    if (r.slip_angle) {
      d["slip_angle_deg"] = *r.slip_angle / degree;
      d["detection_lag_deg"] = r.detection_lag.value_or(0.0) / degree;
      if (*r.slip_angle < tilt.start_angle + 0.25 * degree) {
        out.reason = "slipped at the start angle " + detail::format_number(tilt.start_angle / degree) +
                     " deg: start lower (--tilt-start-below)";
      } else {
        out.response = *r.tan_slip;
      }
    } else {
      out.reason = "no slip up to " + detail::format_number(tilt.max_angle / degree) + " deg";
    }
    d["time_step_s"] = rig.sim().time_step();
    d["steps"] = rig.sim().step_count();
    d["soil_particles"] = rig.soil_particles();
    d["straw_spheres"] = rig.straw_spheres();
    d["straw_bonds_formed"] = rig.straw_bonds_formed();
    d["straw_bonds_intact"] = rig.straw_bonds_intact();
  } else {
    straw_soil_rig rig(s);
    rig.settle();
    if (o.bed_pressure > 0.0 && t == contact_test::drop)
      d["bed_top_after_consolidation_m"] = rig.consolidate(o.bed_pressure);
    report(0.2);
    if (t == contact_test::drop) {
      // Released from drop_height: started 2 mm above the bed at the speed of the fall (the same
      // drop; run_drop takes the release height from the start's height and speed).
      const double top = rig.bed_top(0.0, 0.5 * o.straw_length), gap = 2e-3;
      const double speed = std::sqrt(2.0 * g * std::max(0.0, o.drop_height - gap));
      const auto straw = rig.add_straw(vec3(0, 0, top + radius + gap), vec3::UnitX(), vec3(0, 0, -speed));
      if (o.step_factor != 1.0) rig.sim().set_time_step(o.step_factor * rig.sim().time_step());
      drop_settings ds;
      ds.max_time = o.max_time;
      const drop_result r = run_drop(rig.sim(), straw, ds);
      report(1.0);
      d["drop_height_m"] = r.drop_height;
      d["rebound_height_m"] = r.rebound_height;
      d["bed_top_m"] = top;
      if (r.apex_time) {
        out.response = r.restitution;
      } else {
        out.reason = r.touch_time ? "no rebound apex within max time" : "never touched the bed";
      }
      d["time_step_s"] = rig.sim().time_step();
    } else {
      // The straw across the incline (axis along y), its lowest point release_height above the
      // flat bed's top, just clear of the incline's bed.
      const double a = o.incline_angle * std::numbers::pi / 180.0;
      const double flat_top = rig.bed_top(0.5 * o.flat_length, 0.5 * o.flat_length - 2.0 * o.margin);
      // The incline's bed: its thickness normal to the floor over the middle of the incline.
      const vec3 n(std::sin(a), 0.0, std::cos(a));  // the incline's upward normal (it falls towards +x)
      const double x_top = s.floor.front().x;
      double thickness = 0.0;
      const auto& p = rig.sim().particles();
      for (std::size_t i = 0; i < p.size(); ++i) {
        const double x = p.position[i].x();
        if (x < 0.7 * x_top || x > 0.3 * x_top) continue;
        thickness = std::max(thickness, (p.position[i] - vec3(0, p.position[i].y(), 0)).dot(n) + p.radius[i]);
      }
      // The incline's surface: z = t / cos a - x tan a; the centre (R + gap) along n above it.
      const double gap = 1e-3;
      const double zs = flat_top + o.release_height + radius - (radius + gap) * std::cos(a);
      const double xs = (thickness / std::cos(a) - zs) / std::tan(a);
      const vec3 centre = vec3(xs, 0.0, zs) + (radius + gap) * n;
      const double foot = (thickness / std::cos(a) - flat_top) / std::tan(a);
      const auto straw = rig.add_straw(centre, vec3::UnitY());
      if (o.step_factor != 1.0) rig.sim().set_time_step(o.step_factor * rig.sim().time_step());
      rolling_settings rs;
      rs.foot = foot;
      rs.max_time = o.max_time;
      const double roll_start = rig.sim().time();
      const rolling_result r = run_rolling(rig.sim(), straw, rs, [&](double time, const tracked_state& x) {
        report(0.2 + 0.8 * std::min(1.0, (time - roll_start) / o.max_time));
        if (watch_log()) watch_log()("rolling", time, x.position.x(), x.velocity.norm());
      });
      report(1.0);
      const double reached = straw.measure(rig.sim()).position.x();
      d["foot_x_m"] = foot;
      d["release_centre_m"] = {centre.x(), centre.z()};
      d["flat_bed_top_m"] = flat_top;
      d["incline_bed_thickness_m"] = thickness;
      d["top_speed_m_per_s"] = r.top_speed;
      if (!r.distance)
        out.reason = "still moving after " + detail::format_number(o.max_time) + " s";
      else if (!r.crossed_foot)
        out.reason = "stopped on the incline";
      else if (reached > o.flat_length - radius - o.margin)
        out.reason =
            "reached the end of the flat (" + detail::format_number(o.flat_length) + " m): lengthen it (--flat-length)";
      else
        out.response = *r.distance;
      d["time_step_s"] = rig.sim().time_step();
    }
    d["steps"] = rig.sim().step_count();
    d["soil_particles"] = rig.soil_particles();
    d["straw_spheres"] = rig.straw_spheres();
    d["straw_bonds_formed"] = rig.straw_bonds_formed();
    d["straw_bonds_intact"] = rig.straw_bonds_intact();
  }
  d["wall_time_s"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - clock_start).count();
  return out;
}

/// A run, or its stored result when the settings match.
inline contact_run stored_or_run(contact_test t, double value, std::uint64_t seed, const contact_test_options& o,
                                 const std::filesystem::path& dir, const std::function<void(double)>& progress = {}) {
  const std::string key = run_key(t, value, seed, o);
  const auto file = dir / "result.json";
  if (std::filesystem::exists(file)) {
    try {
      std::ifstream in(file);
      const auto j = nlohmann::ordered_json::parse(in);
      if (j.value("settings_key", std::string()) == key) {
        contact_run r;
        r.parameter = j.at("parameter").get<double>();
        r.seed = j.at("seed").get<std::uint64_t>();
        if (!j.at("response").is_null()) r.response = j.at("response").get<double>();
        r.reason = j.value("reason", std::string());
        r.details = j.at("details");
        if (progress) progress(1.0);
        return r;
      }
    } catch (const std::exception&) {  // damaged: run again
    }
  }
  contact_run r = run_contact_test(t, value, seed, o, progress);
  std::filesystem::create_directories(dir);
  io::write_file_atomically(file, [&](std::ostream& out) { out << to_json(r, key).dump(2) << '\n'; });
  return r;
}

/// A job for the pool: a value, a seed, its folder.
struct contact_job {
  double value = 0.0;
  std::uint64_t seed = 0;
  contact_test_options options;
  std::filesystem::path dir;
};

/// Runs the jobs on `jobs` threads (one simulation thread each), in order of the list; the first
/// error stops the others and is rethrown. The results are in the order of the list.
inline std::vector<contact_run> run_jobs(contact_test t, const std::vector<contact_job>& list, int jobs,
                                         const std::string& label, bool quiet) {
  std::vector<contact_run> out(list.size());
  std::vector<double> done(list.size(), 0.0);
  std::mutex mutex;
  std::exception_ptr error;
  std::size_t next = 0;
  progress_meter meter(label, 1000, !quiet);
  const auto update = [&](std::size_t k, double f) {
    std::lock_guard lock(mutex);
    done[k] = f;
    double sum = 0.0;
    for (double x : done) sum += x;
    meter.update(static_cast<std::uint64_t>(1000.0 * sum / static_cast<double>(done.size())));
  };
  const auto work = [&] {
    for (;;) {
      std::size_t k;
      {
        std::lock_guard lock(mutex);
        if (error || next >= list.size()) return;
        k = next++;
      }
      try {
        out[k] = stored_or_run(t, list[k].value, list[k].seed, list[k].options, list[k].dir,
                               [&, k](double f) { update(k, f); });
        update(k, 1.0);
      } catch (...) {
        std::lock_guard lock(mutex);
        if (!error) error = std::current_exception();
      }
    }
  };
  std::vector<std::thread> pool;
  const int threads = std::min<int>(std::max(1, jobs), static_cast<int>(list.size()));
  for (int w = 1; w < threads; ++w) pool.emplace_back(work);
  work();
  for (auto& th : pool) th.join();
  if (error) std::rethrow_exception(error);
  meter.update(1000);
  return out;
}

/// A sweep with its crossing and its checks.
struct contact_sweep_result {
  contact_test test = contact_test::drop;
  std::vector<contact_run> runs;
  std::optional<doe::sweep_crossing> crossing;
  std::string crossing_error;  ///< why there is none
  std::vector<doe::sweep_summary> summaries;
  /// The checks at one sweep value (seed of the first repeat): the response at half the step,
  /// and for the tilt at half the rate, against the same run at the defaults.
  double check_value = 0.0;
  std::optional<double> check_base, half_step, half_rate;
};

struct contact_sweep_settings {
  std::vector<double> values;
  int repeats = 2;
  int jobs = 2;
  bool check_step = false, check_rate = false;
  bool quiet = false;
};

inline std::string folder_name(contact_test t, double value, std::uint64_t seed, const std::string& variant = {}) {
  std::ostringstream n;
  n << info(t).name << '_' << info(t).parameter << '_' << value << "_seed" << seed << variant;
  return n.str();
}

inline contact_sweep_result run_sweep(contact_test t, const contact_test_options& o, const contact_sweep_settings& ss,
                                      const std::filesystem::path& out_dir) {
  o.validate();
  if (ss.values.size() < 2) throw parameter_error("sweep values", ss.values.size(), "at least 2");
  if (ss.repeats < 1 || ss.repeats > 100) throw parameter_error("repeats", ss.repeats, "[1, 100]");
  if (ss.check_rate && t != contact_test::tilt)
    throw parameter_error("check rate", "on", "the tilting test only (the others have no rate)");
  for (double v : ss.values) scene(t, v, o.seed, o).validate();  // every value refused now, not mid-sweep
  std::vector<contact_job> list;
  for (double v : ss.values)
    for (int k = 0; k < ss.repeats; ++k) {
      const std::uint64_t seed = o.seed + static_cast<std::uint64_t>(k);
      list.push_back({v, seed, o, out_dir / "runs" / folder_name(t, v, seed)});
    }
  contact_sweep_result out;
  out.test = t;
  // The checks at the middle of the sweep, first seed.
  out.check_value = ss.values[ss.values.size() / 2];
  const std::size_t base_index = (ss.values.size() / 2) * static_cast<std::size_t>(ss.repeats);
  std::size_t step_index = 0, rate_index = 0;
  if (ss.check_step) {
    contact_test_options half = o;
    half.step_factor = 0.5 * o.step_factor;
    step_index = list.size();
    list.push_back(
        {out.check_value, o.seed, half, out_dir / "runs" / folder_name(t, out.check_value, o.seed, "_half_step")});
  }
  if (ss.check_rate) {
    contact_test_options half = o;
    half.tilt_rate = 0.5 * o.tilt_rate;
    rate_index = list.size();
    list.push_back(
        {out.check_value, o.seed, half, out_dir / "runs" / folder_name(t, out.check_value, o.seed, "_half_rate")});
  }
  std::vector<contact_run> all = run_jobs(t, list, ss.jobs, std::string("tilth ") + info(t).name + " test", ss.quiet);
  const std::size_t sweep_runs = ss.values.size() * static_cast<std::size_t>(ss.repeats);
  out.runs.assign(all.begin(), all.begin() + static_cast<std::ptrdiff_t>(sweep_runs));
  out.check_base = all[base_index].response;
  if (ss.check_step) out.half_step = all[step_index].response;
  if (ss.check_rate) out.half_rate = all[rate_index].response;
  std::vector<doe::sweep_point> points;
  for (std::size_t p = 0; p < ss.values.size(); ++p) {
    doe::sweep_point sp{ss.values[p], {}};
    for (int k = 0; k < ss.repeats; ++k) {
      const contact_run& r = out.runs[p * static_cast<std::size_t>(ss.repeats) + static_cast<std::size_t>(k)];
      if (r.response) sp.responses.push_back(*r.response);
    }
    if (!sp.responses.empty()) {
      points.push_back(sp);
      out.summaries.push_back(doe::summarise(sp));
    }
  }
  try {
    out.crossing = doe::find_crossing(points, info(t).experiment, info(t).response);
  } catch (const parameter_error& e) {
    out.crossing_error = e.what();
  }
  return out;
}

/// sweep.csv, summary.json and sweep.png (the study's Figure 12 form) in `dir`.
inline nlohmann::ordered_json write_sweep(const contact_sweep_result& r, const contact_test_options& o,
                                          const std::filesystem::path& dir) {
  const contact_test_info& in = info(r.test);
  std::filesystem::create_directories(dir);
  io::write_file_atomically(dir / "sweep.csv", [&](std::ostream& out) {
    out.precision(10);
    out << in.parameter << ",seed," << in.response << ",reason\n";
    for (const auto& run : r.runs) {
      out << run.parameter << ',' << run.seed << ',';
      if (run.response) out << *run.response;
      out << ',' << run.reason << '\n';
    }
  });
  nlohmann::ordered_json j;
  j["test"] = in.name;
  j["parameter"] = in.parameter;
  j["response"] = in.response;
  j["experiment"] = in.experiment;
  j["study_choice"] = in.study_choice;
  j["straw_body"] = o.straw_body == straw_body_kind::bonded ? "bonded" : "rigid";
  j["held"] = {{"restitution", o.held.restitution},
               {"static_friction", o.held.static_friction},
               {"rolling_friction", o.held.rolling_friction}};
  auto& points = j["points"] = nlohmann::ordered_json::array();
  for (const auto& s : r.summaries) {
    nlohmann::ordered_json p;
    p["parameter"] = s.parameter;
    p["mean"] = s.mean;
    p["standard_deviation"] = json_or_null(s.standard_deviation);
    p["repeats"] = s.repeats;
    points.push_back(p);
  }
  auto& failed = j["runs_without_response"] = nlohmann::ordered_json::array();
  for (const auto& run : r.runs)
    if (!run.response) failed.push_back({{"parameter", run.parameter}, {"seed", run.seed}, {"reason", run.reason}});
  if (r.crossing) {
    j["calibrated"] = r.crossing->parameter;
    j["uncertainty"] = json_or_null(r.crossing->uncertainty);
    j["crossings"] = r.crossing->crossings;
  } else {
    j["calibrated"] = nullptr;
    j["no_crossing"] = r.crossing_error;
  }
  const auto check = [&](const char* name, const std::optional<double>& half) {
    if (!half) return;
    nlohmann::ordered_json c;
    c["at"] = r.check_value;
    c["base"] = json_or_null(r.check_base);
    c["half"] = *half;
    if (r.check_base) {
      c["relative_change"] = *half / *r.check_base - 1.0;
      if (r.test == contact_test::tilt)
        c["angle_change_deg"] = (std::atan(*half) - std::atan(*r.check_base)) * 180.0 / std::numbers::pi;
    }
    j[name] = c;
  };
  check("step_check", r.half_step);
  check("rate_check", r.half_rate);
  io::write_file_atomically(dir / "summary.json", [&](std::ostream& out) { out << j.dump(2) << '\n'; });

  // The figure: the repeats, their means with standard deviations, the experiment as a line.
  std::ostringstream runs, means;
  for (const auto& run : r.runs)
    if (run.response) runs << run.parameter << ' ' << in.plot_scale * *run.response << '\n';
  for (const auto& s : r.summaries)
    means << s.parameter << ' ' << in.plot_scale * s.mean << ' ' << in.plot_scale * s.standard_deviation.value_or(0.0)
          << '\n';
  std::ostringstream gp;
  gp << gnuplot_datablock("$runs", runs.str()) << gnuplot_datablock("$means", means.str());
  gp << "set xlabel " << gnuplot_string(std::string("straw-soil ") + in.parameter + " (-)") << "\nset ylabel "
     << gnuplot_string(in.response_label)
     << "\nset grid\nset key outside right top vertical\nset offsets graph 0.04, graph 0.04, graph 0.08, graph "
        "0.08\nset title "
     << gnuplot_string(std::string(in.name) + " test: simulated response against the straw-soil " + in.parameter)
     << '\n';
  if (r.crossing)
    gp << "set arrow from " << r.crossing->parameter << ", graph 0 to " << r.crossing->parameter
       << ", graph 1 nohead dt 3 lc rgb '#21918c'\nset label 'calibrated "
       << detail::format_number(r.crossing->parameter) << "' at " << r.crossing->parameter
       << ", graph 0.06 offset 0.5,0\n";
  gp << "plot $runs using 1:2 with points pt 6 lc rgb '#888888' title 'repeats (bed seeds)', "
     << "$means using 1:2:3 with yerrorlines pt 7 lc rgb '#3b528b' title 'mean +- s.d.', "
     << in.plot_scale * in.experiment << " with lines dt 2 lw 2 lc rgb '#d62728' title 'experiment "
     << detail::format_number(in.plot_scale * in.experiment) << "'\n";
  plot_png(dir / "sweep.png", gp.str());
  return j;
}

/// The sweep as a table for the terminal and the report.
inline std::vector<std::vector<std::string>> sweep_rows(const contact_sweep_result& r) {
  std::vector<std::vector<std::string>> rows;
  for (const auto& s : r.summaries)
    rows.push_back({detail::format_number(s.parameter), detail::format_number(s.mean),
                    s.standard_deviation ? detail::format_number(*s.standard_deviation) : "-",
                    std::to_string(s.repeats)});
  return rows;
}

}  // namespace tilth::study
