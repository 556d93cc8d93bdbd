#include "components/scene_model/registration.hpp"

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <cmath>
#include <limits>

#include "common/estimation/gaussian.hpp"
#include "common/estimation/pose.hpp"

namespace nextview::scene_model {
namespace {

using estimation::ClassId;

/// Most probable class and that class's heaviest component's position.
bool MapPosition(const estimation::GaussianMixture& m, ClassId* class_id, Eigen::Vector3d* p, double* variance) {
  const auto histogram = estimation::ClassHistogram(m);
  double best = -1.0;
  for (const auto& c : histogram)
    if (c.probability > best) best = c.probability, *class_id = c.class_id;
  double weight = -1.0;
  for (const auto& c : m.components) {
    if (c.class_id == *class_id && c.weight > weight) {
      weight = c.weight;
      *p = c.gaussian.mean.head<3>();
      *variance = c.gaussian.covariance.topLeftCorner<3, 3>().trace() / 3.0;
    }
  }
  return weight >= 0.0;
}

struct Pair {
  Eigen::Vector3d detection, hypothesis;
};

void Fit(const std::vector<Pair>& pairs, bool with_yaw, Eigen::Vector3d* shift, double* yaw) {
  Eigen::Vector3d cd = Eigen::Vector3d::Zero(), ch = Eigen::Vector3d::Zero();
  for (const auto& p : pairs) cd += p.detection, ch += p.hypothesis;
  cd /= static_cast<double>(pairs.size());
  ch /= static_cast<double>(pairs.size());
  *yaw = 0.0;
  if (with_yaw) {
    double s = 0.0, c = 0.0;  // 2D Procrustes: maximise sum of cos / sin terms
    for (const auto& p : pairs) {
      const Eigen::Vector2d a = (p.detection - cd).head<2>(), b = (p.hypothesis - ch).head<2>();
      c += a.dot(b);
      s += a.x() * b.y() - a.y() * b.x();
    }
    *yaw = std::atan2(s, c);
  }
  const Eigen::Matrix3d R = Eigen::AngleAxisd(*yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  *shift = ch - R * cd;
}

}  // namespace

Registration RegisterToModel(const estimation::Scene& scene, std::vector<estimation::Detection>& detections,
                             const RegistrationConfig& config) {
  Registration result;
  // Pairs: each detection with its nearest hypothesis of the same most probable class, kept
  // only when that hypothesis' nearest such detection is this one (mutual).
  struct Map {
    ClassId class_id{0};
    Eigen::Vector3d p{Eigen::Vector3d::Zero()};
    double variance{0.0};
    bool valid{false};
  };
  std::vector<Map> d_map(detections.size()), h_map(scene.objects.size());
  for (std::size_t i = 0; i < detections.size(); ++i)
    d_map[i].valid = MapPosition(detections[i].likelihood, &d_map[i].class_id, &d_map[i].p, &d_map[i].variance);
  for (std::size_t j = 0; j < scene.objects.size(); ++j)
    h_map[j].valid = MapPosition(scene.objects[j].belief, &h_map[j].class_id, &h_map[j].p, &h_map[j].variance);
  const auto nearest = [&](const Map& from, const std::vector<Map>& to) {
    std::size_t best = to.size();
    double best_d = config.gate_m;
    for (std::size_t k = 0; k < to.size(); ++k) {
      if (!to[k].valid || to[k].class_id != from.class_id) continue;
      const double d = (to[k].p - from.p).norm();
      if (d < best_d) best_d = d, best = k;
    }
    return best;
  };
  std::vector<Pair> pairs;
  double variance = 0.0;
  for (std::size_t i = 0; i < detections.size(); ++i) {
    if (!d_map[i].valid) continue;
    const std::size_t j = nearest(d_map[i], h_map);
    if (j == h_map.size() || nearest(h_map[j], d_map) != i) continue;
    pairs.push_back({d_map[i].p, h_map[j].p});
    variance += d_map[i].variance + h_map[j].variance;
  }
  if (pairs.empty()) return result;
  Eigen::Vector3d shift;
  double yaw = 0.0;
  Fit(pairs, static_cast<int>(pairs.size()) >= config.min_pairs_for_yaw, &shift, &yaw);
  // One refit without the pairs the first fit does not explain (a wrong pairing).
  std::vector<Pair> inliers;
  const Eigen::Matrix3d R0 = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  for (const auto& p : pairs)
    if ((R0 * p.detection + shift - p.hypothesis).norm() <= config.inlier_m) inliers.push_back(p);
  if (inliers.empty()) return result;
  Fit(inliers, static_cast<int>(inliers.size()) >= config.min_pairs_for_yaw, &shift, &yaw);
  result.pairs = static_cast<int>(inliers.size());
  result.shift_m = shift;
  result.yaw_rad = yaw;
  if (shift.norm() > config.max_shift_m || std::abs(yaw) > config.max_yaw_rad) return result;

  // Apply: p' = R p + t, R_object' = R R_object; covariances rotated with it (the rotation
  // block re-expressed in the new mean's chart), plus the estimate's own spread.
  const Eigen::Matrix3d R = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const double added_variance = variance / static_cast<double>(pairs.size()) / static_cast<double>(inliers.size());
  for (auto& detection : detections) {
    for (auto& component : detection.likelihood.components) {
      auto& g = component.gaussian;
      const Eigen::Vector3d r = g.mean.tail<3>();
      const Eigen::Matrix3d R_object = estimation::RotationMatrixFromRotationVector(r);
      const Eigen::Vector3d r_new = estimation::RotationVectorFromRotationMatrix(R * R_object);
      estimation::Matrix6d A = estimation::Matrix6d::Zero();
      A.topLeftCorner<3, 3>() = R;
      A.bottomRightCorner<3, 3>() =
          estimation::LeftJacobianInverse(r_new) * R * estimation::LeftJacobianInverse(r).inverse();
      g.mean.head<3>() = R * g.mean.head<3>() + shift;
      g.mean.tail<3>() = r_new;
      estimation::Matrix6d cov = A * g.covariance * A.transpose();
      cov.diagonal().head<3>().array() += added_variance;
      g.covariance = 0.5 * (cov + cov.transpose());
    }
  }
  result.applied = true;
  return result;
}

}  // namespace nextview::scene_model
