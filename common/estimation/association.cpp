#include "common/estimation/association.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <numeric>

#include "common/estimation/assignment.hpp"
#include "common/estimation/check.hpp"
#include "common/estimation/entropy.hpp"

namespace nextview::estimation {

double MahalanobisSquared(const GaussianMixture& hypothesis, const GaussianMixture& detection,
                          const ShapeLookup& shapes, double cutoff) {
  double best = std::numeric_limits<double>::infinity();
  for (const MixtureComponent& h : hypothesis.components) {
    if (!(h.weight > 0.0)) continue;
    bool symmetry_known = false;
    Symmetry symmetry;
    for (const MixtureComponent& d : detection.components) {
      if (d.class_id != h.class_id || !(d.weight > 0.0)) continue;
      // The marginal (translation) distance bounds the full one from below and needs no
      // alignment (flips and symmetries leave the translation alone): most pairs in a
      // scene stop here.
      const Eigen::Vector3d dt = d.gaussian.mean.head<3>() - h.gaussian.mean.head<3>();
      const Eigen::Matrix3d st =
          h.gaussian.covariance.topLeftCorner<3, 3>() + d.gaussian.covariance.topLeftCorner<3, 3>();
      const Eigen::LLT<Eigen::Matrix3d> llt_t(st);
      NEXTVIEW_EST_CHECK(llt_t.info() == Eigen::Success, "sum of valid covariances is not positive definite");
      if (llt_t.matrixL().solve(dt).squaredNorm() >= std::min(best, cutoff)) continue;
      if (!symmetry_known) {
        symmetry = SymmetryOf(shapes, h.class_id);
        symmetry_known = true;
      }
      const Gaussian6 aligned = AlignToWorkingPoint(d.gaussian, h.gaussian.mean.tail<3>(), symmetry);
      const Eigen::LLT<Matrix6d> llt(h.gaussian.covariance + aligned.covariance);
      NEXTVIEW_EST_CHECK(llt.info() == Eigen::Success, "sum of valid covariances is not positive definite");
      best = std::min(best, llt.matrixL().solve(aligned.mean - h.gaussian.mean).squaredNorm());
    }
  }
  return best < cutoff ? best : std::numeric_limits<double>::infinity();
}

namespace {

using Index = Eigen::Index;

/// The detections that nearest-neighbour association left to the geometry test.
struct DistanceAssociation {
  std::vector<bool> hypothesis_taken;
  std::vector<std::size_t> unassigned_detections;
};

/// 1. GNN over all detections and hypotheses, one dummy "new instance" column per detection.
DistanceAssociation AssociateByDistance(std::span<const ObjectHypothesis> hypotheses,
                                        std::span<const Detection> detections, const ShapeLookup& shapes,
                                        const EstimationConfig& config, std::vector<DetectionAssociation>& result) {
  const std::size_t nd = detections.size();
  const std::size_t nh = hypotheses.size();
  const double inf = std::numeric_limits<double>::infinity();
  const double gate = config.GateMahalanobisSquared();
  Eigen::MatrixXd cost = Eigen::MatrixXd::Constant(static_cast<Index>(nd), static_cast<Index>(nh + nd), inf);
  for (std::size_t d = 0; d < nd; ++d) {
    for (std::size_t h = 0; h < nh; ++h) {
      const double m = MahalanobisSquared(hypotheses[h].belief, detections[d].likelihood, shapes, gate);
      if (m < gate) cost(static_cast<Index>(d), static_cast<Index>(h)) = m;
    }
    cost(static_cast<Index>(d), static_cast<Index>(nh + d)) = gate;
  }
  const std::optional<std::vector<int>> gnn = SolveAssignment(cost);
  NEXTVIEW_EST_CHECK(gnn.has_value(), "GNN table with dummy columns is always feasible");
  DistanceAssociation out{std::vector<bool>(nh, false), {}};
  for (std::size_t d = 0; d < nd; ++d) {
    const auto column = static_cast<std::size_t>((*gnn)[d]);
    if (column < nh) {
      result[d].kind = AssociationKind::kExisting;
      result[d].hypothesis_index = column;
      result[d].mahalanobis_sq = cost(static_cast<Index>(d), static_cast<Index>(column));
      out.hypothesis_taken[column] = true;
    } else {
      out.unassigned_detections.push_back(d);
    }
  }
  return out;
}

/// 2. The unassigned detections against the hypotheses no detection took, by the
/// probability that their shapes intersect; 3a. one colliding with a taken hypothesis is
/// rejected. Returns the detections that stay new instances.
std::vector<std::size_t> AssociateByGeometry(std::span<const ObjectHypothesis> hypotheses,
                                             std::span<const Detection> detections, const ShapeLookup& shapes,
                                             const EstimationConfig& config, const DistanceAssociation& by_distance,
                                             std::mt19937_64& rng, std::vector<DetectionAssociation>& result) {
  const std::size_t nh = hypotheses.size();
  const std::vector<std::size_t>& unassigned = by_distance.unassigned_detections;
  const double inf = std::numeric_limits<double>::infinity();
  const double p_gate = config.intersection_probability_gate;
  Eigen::MatrixXd p_intersect = Eigen::MatrixXd::Zero(static_cast<Index>(unassigned.size()), static_cast<Index>(nh));
  for (std::size_t u = 0; u < unassigned.size(); ++u) {
    for (std::size_t h = 0; h < nh; ++h) {
      p_intersect(static_cast<Index>(u), static_cast<Index>(h)) =
          IntersectionProbability(hypotheses[h].belief, detections[unassigned[u]].likelihood, shapes,
                                  config.geometry_samples, config.intersection_tolerance_m, rng);
    }
  }
  std::vector<std::size_t> free_hypotheses;
  for (std::size_t h = 0; h < nh; ++h) {
    if (!by_distance.hypothesis_taken[h]) free_hypotheses.push_back(h);
  }
  const std::size_t nu = unassigned.size();
  const std::size_t nf = free_hypotheses.size();
  Eigen::MatrixXd geometric_cost = Eigen::MatrixXd::Constant(static_cast<Index>(nu), static_cast<Index>(nf + nu), inf);
  for (std::size_t u = 0; u < nu; ++u) {
    for (std::size_t f = 0; f < nf; ++f) {
      const double p = p_intersect(static_cast<Index>(u), static_cast<Index>(free_hypotheses[f]));
      if (p >= p_gate) geometric_cost(static_cast<Index>(u), static_cast<Index>(f)) = 1.0 - p;
    }
    // Slightly above 1 - gate, so that a pair exactly at the gate is associated.
    geometric_cost(static_cast<Index>(u), static_cast<Index>(nf + u)) = 1.0 - p_gate + 1e-12;
  }
  const std::optional<std::vector<int>> geometric = SolveAssignment(geometric_cost);
  NEXTVIEW_EST_CHECK(geometric.has_value(), "geometry table with dummy columns is always feasible");
  std::vector<std::size_t> still_new;
  for (std::size_t u = 0; u < nu; ++u) {
    const std::size_t d = unassigned[u];
    const auto column = static_cast<std::size_t>((*geometric)[u]);
    if (column < nf) {
      const std::size_t h = free_hypotheses[column];
      result[d].kind = AssociationKind::kExisting;
      result[d].hypothesis_index = h;
      result[d].by_geometry = true;
      result[d].intersection_probability = p_intersect(static_cast<Index>(u), static_cast<Index>(h));
      continue;
    }
    Index worst = 0;
    const double p_max = nh > 0 ? p_intersect.row(static_cast<Index>(u)).maxCoeff(&worst) : 0.0;
    if (p_max >= p_gate) {
      result[d].kind = AssociationKind::kRejected;
      result[d].hypothesis_index = static_cast<std::size_t>(worst);
      result[d].intersection_probability = p_max;
    } else {
      still_new.push_back(d);
    }
  }
  return still_new;
}

/// 3b. New instances must not collide with each other: the more certain ones win.
void RejectCollidingNewInstances(std::span<const Detection> detections, const std::vector<std::size_t>& still_new,
                                 const ShapeLookup& shapes, const EstimationConfig& config, std::mt19937_64& rng,
                                 std::vector<DetectionAssociation>& result) {
  std::vector<double> bound(still_new.size());
  for (std::size_t k = 0; k < still_new.size(); ++k) bound[k] = EntropyUpperBound(detections[still_new[k]].likelihood);
  std::vector<std::size_t> order(still_new.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return bound[a] < bound[b]; });
  std::vector<std::size_t> accepted;
  for (std::size_t k : order) {
    const std::size_t d = still_new[k];
    for (std::size_t a : accepted) {
      const double p = IntersectionProbability(detections[a].likelihood, detections[d].likelihood, shapes,
                                               config.geometry_samples, config.intersection_tolerance_m, rng);
      if (p >= config.intersection_probability_gate) {
        result[d].kind = AssociationKind::kRejected;
        result[d].colliding_detection_index = a;
        result[d].intersection_probability = p;
        break;
      }
    }
    if (result[d].kind == AssociationKind::kNewInstance) accepted.push_back(d);
  }
}

}  // namespace

std::vector<DetectionAssociation> Associate(std::span<const ObjectHypothesis> hypotheses,
                                            std::span<const Detection> detections, const ShapeLookup& shapes,
                                            const EstimationConfig& config, std::mt19937_64& rng) {
  std::vector<DetectionAssociation> result(detections.size());
  if (detections.empty()) return result;
  const DistanceAssociation by_distance = AssociateByDistance(hypotheses, detections, shapes, config, result);
  if (config.geometry_samples <= 0 || !shapes || by_distance.unassigned_detections.empty()) return result;
  const std::vector<std::size_t> still_new =
      AssociateByGeometry(hypotheses, detections, shapes, config, by_distance, rng, result);
  RejectCollidingNewInstances(detections, still_new, shapes, config, rng, result);
  return result;
}

}  // namespace nextview::estimation
