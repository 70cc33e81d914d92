#pragma once
// Force and torque on every wall as a time series: an observer for simulation::run that
// samples each plane (torque about its point) and each mesh or cylinder (torque about its
// motion axis point), and writes them as one CSV, whole (write then rename):
//   time_s,wall,kind,force_x_N,force_y_N,force_z_N,torque_x_Nm,torque_y_Nm,torque_z_Nm
#include <filesystem>
#include <string>
#include <vector>

#include "tilth/core/vec3.hpp"
#include "tilth/io/atomic_file.hpp"

namespace tilth::io {

class wall_recorder {
 public:
  struct sample {
    double time;
    std::size_t wall;
    bool surface;  ///< false: plane, true: mesh or cylinder
    vec3 force, torque;
  };

  template <class Simulation>
  void operator()(const Simulation& sim) {
    for (std::size_t w = 0; w < sim.walls().size(); ++w)
      samples_.push_back({sim.time(), w, false, sim.wall_force(w), sim.wall_torque(w)});
    for (std::size_t s = 0; s < sim.surface_count(); ++s)
      samples_.push_back({sim.time(), s, true, sim.surface_force(s), sim.surface_torque(s)});
  }

  [[nodiscard]] const std::vector<sample>& samples() const noexcept { return samples_; }

  void write_csv(const std::filesystem::path& path) const {
    write_file_atomically(path, [&](std::ostream& out) {
      out << "time_s,wall,kind,force_x_N,force_y_N,force_z_N,torque_x_Nm,torque_y_Nm,torque_z_Nm\n";
      out.precision(10);
      for (const sample& s : samples_)
        out << s.time << ',' << s.wall << ',' << (s.surface ? "surface" : "plane") << ',' << s.force.x() << ','
            << s.force.y() << ',' << s.force.z() << ',' << s.torque.x() << ',' << s.torque.y() << ',' << s.torque.z()
            << '\n';
    });
  }

 private:
  std::vector<sample> samples_;
};

}  // namespace tilth::io
