#pragma once
// Shared by the planner's unit tests and its benchmark: a small object database cached in
// the build tree, and beliefs built from ground-truth poses with chosen uncertainties.

#include <unistd.h>

#include <filesystem>
#include <string>
#include <vector>

#include "common/estimation/entropy.hpp"
#include "common/estimation/scene.hpp"
#include "common/sim/camera.hpp"
#include "common/sim/database.hpp"
#include "common/sim/scene.hpp"
#include "components/planner/planner.hpp"

namespace nextview::planner::testing {

using estimation::ClassId;

/// kitchen-fig4's classes plus tall occluders, built once into `dir` (parallel test processes
/// build aside and rename, as tests/component/camera_test.cpp does).
inline const sim::ObjectDatabase& TestDatabase(const std::filesystem::path& dir) {
  static const sim::ObjectDatabase db = [&] {
    sim::DatabaseOptions options;
    options.only_classes = sim::KitchenFig4ClassNames();
    for (const char* extra : {"cereal_corn", "juice_carton_orange", "soup_box_red"})
      options.only_classes.push_back(extra);
    options.threads = 1;
    if (auto cached = sim::LoadCachedDatabase(sim::kDefaultDatabaseSeed, dir, options)) return std::move(*cached);
    const std::filesystem::path temp = dir.string() + ".tmp" + std::to_string(::getpid());
    std::filesystem::remove_all(temp);
    sim::BuildDatabase(sim::kDefaultDatabaseSeed, temp, options);
    std::error_code ec;
    if (!sim::LoadCachedDatabase(sim::kDefaultDatabaseSeed, dir, options)) std::filesystem::remove_all(dir, ec);
    std::filesystem::rename(temp, dir, ec);
    if (ec) std::filesystem::remove_all(temp, ec);  // another process won the race
    if (auto cached = sim::LoadCachedDatabase(sim::kDefaultDatabaseSeed, dir, options)) return std::move(*cached);
    return sim::BuildDatabase(sim::kDefaultDatabaseSeed, dir, options);
  }();
  return db;
}

inline Eigen::Isometry3d Placed(const Eigen::Vector3d& p, double yaw_rad,
                                const Eigen::Vector3d& r = Eigen::Vector3d::Zero()) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix() *
               estimation::RotationMatrixFromRotationVector(r);
  X.translation() = p;
  return X;
}

/// One component per (class, weight) at the same pose, isotropic sigmas.
inline estimation::ObjectHypothesis Hypothesis(estimation::InstanceId id, const Eigen::Isometry3d& X,
                                               const std::vector<std::pair<ClassId, double>>& classes, double sigma_m,
                                               double sigma_rad) {
  estimation::ObjectHypothesis h;
  h.instance_id = id;
  h.observations = 1;
  for (const auto& [class_id, weight] : classes) {
    estimation::MixtureComponent c;
    c.weight = weight;
    c.class_id = class_id;
    c.gaussian.mean = estimation::PoseFromIsometry(X);
    c.gaussian.covariance.setZero();
    c.gaussian.covariance.diagonal() << sigma_m * sigma_m, sigma_m * sigma_m, sigma_m * sigma_m, sigma_rad * sigma_rad,
        sigma_rad * sigma_rad, sigma_rad * sigma_rad;
    h.belief.components.push_back(c);
  }
  return h;
}

/// A kitchen-fig4-like belief after a first look from viewpoint 6: every object at its true
/// pose, uncertainty growing with the distance from viewpoint 6's camera (1 cm / 0.05 rad at
/// 0.6 m, x (d / 0.6)^2), the lower soup box ambiguous blue/green (paper VI.A.3).
/// `objects` > 11 adds copies of the scene's objects shifted on a grid (bench scaling).
inline estimation::Scene KitchenBelief(const sim::ObjectDatabase& db, std::size_t objects = 11) {
  const sim::Scene scene = sim::KitchenFig4(db);
  const auto viewpoints = sim::MakeViewpoints(sim::ViewpointConfig{});
  const Eigen::Vector3d eye = viewpoints[5].X_world_camera.translation();
  estimation::Scene belief;
  for (std::size_t i = 0; i < objects; ++i) {
    const auto& o = scene.objects[i % scene.objects.size()];
    Eigen::Isometry3d X = o.X_world_object;
    const std::size_t copy = i / scene.objects.size();
    if (copy > 0) X.translation() += Eigen::Vector3d(0.0, 0.0, 0.2 * static_cast<double>(copy));  // stacked layers
    const double d = (X.translation() - eye).norm() / 0.6;
    std::vector<std::pair<ClassId, double>> classes = {{o.class_id, 1.0}};
    if (o.class_name == "soup_box_blue") classes = {{o.class_id, 0.55}, {db.Get("soup_box_green").id, 0.45}};
    belief.objects.push_back(
        Hypothesis(static_cast<estimation::InstanceId>(i + 1), X, classes, 0.01 * d * d, 0.05 * d * d));
  }
  belief.next_instance_id = static_cast<estimation::InstanceId>(objects + 1);
  return belief;
}

inline std::vector<Candidate> Candidates(const sim::ViewpointConfig& config = {}) {
  std::vector<Candidate> out;
  for (const auto& vp : sim::MakeViewpoints(config)) out.push_back({vp.id, vp.X_world_camera});
  return out;
}

}  // namespace nextview::planner::testing
