#pragma once
// Shared helpers of the scene-model tests (unit, component, bench): catalogue class ids,
// detections of a given class mix at a pose, cameras looking at the table.

#include <Eigen/Geometry>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "common/estimation/hypothesis.hpp"
#include "common/sim/camera.hpp"
#include "common/sim/database.hpp"

namespace nextview::scene_model::testing {

inline estimation::ClassId ClassIdOf(const std::string& name) {
  const auto names = sim::CatalogueClassNames();
  for (std::size_t i = 0; i < names.size(); ++i)
    if (names[i] == name) return static_cast<estimation::ClassId>(i + 1);
  throw std::invalid_argument("no catalogue class " + name);
}

/// A detection with one component per (class, weight) at the same pose; weights sum to one.
inline estimation::Detection MakeDetection(const std::vector<std::pair<estimation::ClassId, double>>& classes,
                                           const Eigen::Vector3d& p_world_m, const Eigen::Vector3d& r_world,
                                           double sigma_t_m = 0.01, double sigma_r_rad = 0.05) {
  estimation::Detection d;
  estimation::Vector6d variance;
  variance << sigma_t_m * sigma_t_m, sigma_t_m * sigma_t_m, sigma_t_m * sigma_t_m, sigma_r_rad * sigma_r_rad,
      sigma_r_rad * sigma_r_rad, sigma_r_rad * sigma_r_rad;
  for (const auto& [class_id, weight] : classes) {
    estimation::MixtureComponent c;
    c.class_id = class_id;
    c.weight = weight;
    c.gaussian.mean = estimation::MakePose(p_world_m, r_world);
    c.gaussian.covariance = variance.asDiagonal();
    d.likelihood.components.push_back(c);
  }
  return d;
}

/// The camera pose helper of the simulated world serves the tests too.
using sim::LookAt;

/// Points on the face of an axis-aligned box (world) that faces -x, spaced `step_m`: what a
/// camera on the -x side sees of it.
inline std::vector<Eigen::Vector3f> BoxFrontFace(const Eigen::Vector3d& min_m, const Eigen::Vector3d& max_m,
                                                 double step_m) {
  std::vector<Eigen::Vector3f> points;
  for (double y = min_m.y(); y <= max_m.y() + 1e-9; y += step_m)
    for (double z = min_m.z(); z <= max_m.z() + 1e-9; z += step_m)
      points.emplace_back(static_cast<float>(min_m.x()), static_cast<float>(y), static_cast<float>(z));
  return points;
}

}  // namespace nextview::scene_model::testing
