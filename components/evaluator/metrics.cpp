#include "components/evaluator/metrics.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include "common/estimation/assignment.hpp"
#include "common/estimation/gaussian.hpp"
#include "common/estimation/pose.hpp"

namespace nextview::evaluator {
namespace {

std::vector<Eigen::Vector3d> ModelPoints(const sim::ObjectClass& c, int count) {
  std::vector<Eigen::Vector3d> points;
  if (c.features.empty()) {  // a class without features: its shape's corners / rim
    const auto& s = c.shape;
    const Eigen::Vector3d h = s.kind == estimation::ObjectShape::Kind::kBox
                                  ? s.half_extents_m
                                  : Eigen::Vector3d(s.radius_m, s.radius_m, 0.5 * s.height_m);
    for (int i = 0; i < 8; ++i)
      points.emplace_back(i & 1 ? h.x() : -h.x(), i & 2 ? h.y() : -h.y(), i & 4 ? h.z() : -h.z());
    return points;
  }
  const std::size_t n = c.features.size();
  const std::size_t step = std::max<std::size_t>(1, n / static_cast<std::size_t>(std::max(count, 1)));
  for (std::size_t i = 0; i < n; i += step) points.push_back(c.features[i].p_object_m.cast<double>());
  return points;
}

}  // namespace

MapEstimate MostProbable(const estimation::GaussianMixture& belief) {
  MapEstimate best;
  const auto histogram = estimation::ClassHistogram(belief);
  for (const auto& c : histogram) {
    if (c.probability > best.class_probability) {
      best.class_probability = c.probability;
      best.class_id = c.class_id;
    }
  }
  double best_weight = -1.0;
  for (const auto& component : belief.components) {
    if (component.class_id == best.class_id && component.weight > best_weight) {
      best_weight = component.weight;
      best.component = component;
    }
  }
  return best;
}

double AddS(const sim::ObjectClass& object_class, const Eigen::Isometry3d& X_estimated, const Eigen::Isometry3d& X_true,
            int model_points) {
  const auto points = ModelPoints(object_class, model_points);
  // The estimate turned to its symmetric equivalent nearest the truth first: the points are a
  // sparse sample of the surface, so a jar turned about its axis (which no view can tell)
  // would find its points' nearest neighbours up to half their spacing away (a bowl 1.6 mm
  // and 0 degrees off scored 17.8 mm, over its 10% tolerance).
  Eigen::Isometry3d X_equivalent = X_estimated;
  X_equivalent.linear() =
      estimation::NearestSymmetricEquivalent(X_true.linear(), X_estimated.linear(), object_class.shape.symmetry);
  std::vector<Eigen::Vector3d> truth;
  truth.reserve(points.size());
  for (const auto& p : points) truth.push_back(X_true * p);
  double sum = 0.0;
  for (const auto& p : points) {
    const Eigen::Vector3d q = X_equivalent * p;
    double nearest = std::numeric_limits<double>::infinity();
    for (const auto& t : truth) nearest = std::min(nearest, (q - t).squaredNorm());
    sum += std::sqrt(nearest);
  }
  return sum / static_cast<double>(points.size());
}

SceneResult Evaluate(const estimation::Scene& scene, const std::vector<TrueObject>& truth,
                     const sim::ObjectDatabase& db, const MetricsConfig& config) {
  SceneResult result;
  result.true_objects = static_cast<int>(truth.size());
  result.hypotheses = static_cast<int>(scene.objects.size());
  std::vector<MapEstimate> estimates;
  for (const auto& h : scene.objects) estimates.push_back(MostProbable(h.belief));

  // Optimal one-to-one matching on MAP position distance; pairs beyond the gate are forbidden.
  const std::size_t rows = truth.size(), cols = scene.objects.size();
  constexpr std::size_t kUnmatched = std::numeric_limits<std::size_t>::max();
  std::vector<std::size_t> match(rows, kUnmatched);
  if (rows > 0) {
    // One "unmatched" column per true object, dearer than any allowed pair.
    const double unmatched_cost = 2.0 * config.match_distance_m + 1.0;
    Eigen::MatrixXd cost =
        Eigen::MatrixXd::Constant(static_cast<Eigen::Index>(rows), static_cast<Eigen::Index>(cols + rows),
                                  std::numeric_limits<double>::infinity());
    for (std::size_t i = 0; i < rows; ++i) {
      for (std::size_t j = 0; j < cols; ++j) {
        const double d =
            (estimates[j].component.gaussian.mean.head<3>() - truth[i].X_world_object.translation()).norm();
        if (d <= config.match_distance_m) cost(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) = d;
      }
      cost(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(cols + i)) = unmatched_cost;
    }
    if (const auto assignment = estimation::SolveAssignment(cost)) {
      for (std::size_t i = 0; i < rows; ++i) {
        const auto j = static_cast<std::size_t>((*assignment)[i]);
        if (j < cols) match[i] = j;
      }
    }
  }
  std::vector<bool> used(cols, false);
  for (std::size_t i = 0; i < rows; ++i) {
    const auto& t = truth[i];
    ObjectResult r;
    r.true_instance_id = t.instance_id;
    r.class_name = t.class_name;
    const sim::ObjectClass& object_class = db.Get(t.class_name);
    r.diameter_m = 2.0 * object_class.shape.BoundingRadius();
    if (match[i] != kUnmatched) {
      const std::size_t j = match[i];
      used[j] = true;
      const auto& e = estimates[j];
      r.hypothesis_id = scene.objects[j].instance_id;
      r.map_class_id = e.class_id;
      r.map_class_probability = e.class_probability;
      r.components = static_cast<int>(scene.objects[j].belief.components.size());
      r.detected = true;
      r.class_right = e.class_id == t.class_id;
      const Eigen::Isometry3d X_estimated = estimation::IsometryFromPose(e.component.gaussian.mean);
      r.position_error_m = (X_estimated.translation() - t.X_world_object.translation()).norm();
      const Eigen::Vector3d r_true = estimation::RotationVectorFromRotationMatrix(t.X_world_object.rotation());
      r.angle_error_rad = estimation::SymmetricAngularDistance(r_true, e.component.gaussian.mean.tail<3>(),
                                                               object_class.shape.symmetry);
      r.add_s_m = AddS(object_class, X_estimated, t.X_world_object, config.model_points);
      r.pose_accurate = r.class_right && r.add_s_m < config.add_s_fraction * r.diameter_m;
      // NEES with the true pose written in the estimate's chart (symmetric equivalent, dual).
      estimation::Gaussian6 true_pose;
      true_pose.mean = estimation::MakePose(t.X_world_object.translation(), r_true);
      true_pose.covariance = e.component.gaussian.covariance;
      const auto aligned =
          estimation::AlignToWorkingPoint(true_pose, e.component.gaussian.mean.tail<3>(), object_class.shape.symmetry);
      const estimation::Vector6d error = aligned.mean - e.component.gaussian.mean;
      r.nees = error.dot(e.component.gaussian.covariance.ldlt().solve(error));
    }
    result.detected += r.detected;
    result.class_right += r.class_right;
    result.recognized += r.pose_accurate;
    result.objects.push_back(r);
  }
  result.false_hypotheses = static_cast<int>(std::count(used.begin(), used.end(), false));
  return result;
}

}  // namespace nextview::evaluator
