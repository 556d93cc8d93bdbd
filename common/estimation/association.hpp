#pragma once
/// @file
/// Data association (paper V.A): global nearest neighbour over all detections and
/// hypotheses at once, then geometry-based association across classes.
///
/// 1. GNN table: cost(d, h) = min over same-class component pairs of the squared
///    Mahalanobis distance (detection component aligned to the hypothesis component's
///    working point, symmetry included); pairs above the chi^2 (6 dof) gate are forbidden.
///    Each detection also has its own "new instance" column at cost = gate. An optimal
///    assignment (SolveAssignment) picks the pairing of least total cost.
/// 2. Geometry table, for detections GNN left unassigned: P(intersect) of detection and
///    hypothesis shapes from joint pose samples (any classes). Pairs at or above
///    intersection_probability_gate can only be the same physical object; among the
///    hypotheses GNN left free they are assigned optimally on cost 1 - P (cross-class
///    association, fused by the open-world Bayes update).
/// 3. A detection still unassigned that intersects a hypothesis already taken this round,
///    or another new instance accepted before it (more certain ones first: lower Eq. 13
///    bound), is rejected: keeping both would put two objects in one place.
/// 4. The rest become new instances.

#include <cstddef>
#include <limits>
#include <random>
#include <span>
#include <vector>

#include "common/estimation/config.hpp"
#include "common/estimation/geometry.hpp"
#include "common/estimation/hypothesis.hpp"

namespace nextview::estimation {

enum class AssociationKind { kExisting, kNewInstance, kRejected };

inline constexpr std::size_t kNoIndex = std::numeric_limits<std::size_t>::max();

/// What became of one detection.
struct DetectionAssociation {
  AssociationKind kind{AssociationKind::kNewInstance};
  /// kExisting: the hypothesis it is fused into. kRejected: the hypothesis it collides
  /// with, or kNoIndex when it collides with another new detection.
  std::size_t hypothesis_index{kNoIndex};
  /// kRejected by another new detection: that detection's index.
  std::size_t colliding_detection_index{kNoIndex};
  /// kExisting through the geometry table (possibly across classes), not GNN.
  bool by_geometry{false};
  /// GNN distance to the chosen hypothesis (infinity when not GNN-associated).
  double mahalanobis_sq{std::numeric_limits<double>::infinity()};
  /// Intersection probability behind a geometric association or a rejection.
  double intersection_probability{0.0};
};

/// Least squared Mahalanobis distance over same-class component pairs of the two
/// mixtures (detection components aligned to the hypothesis component's working point);
/// infinity when they share no class. Symmetries from `shapes` when given. Pairs whose
/// translational distance alone (a lower bound) reaches `cutoff` are skipped, so the
/// result is exact below `cutoff` and infinity otherwise.
/// @throws InvalidInput (kUnknownClass) when `shapes` does not know a class.
double MahalanobisSquared(const GaussianMixture& hypothesis, const GaussianMixture& detection,
                          const ShapeLookup& shapes = {}, double cutoff = std::numeric_limits<double>::infinity());

/// Associates all detections of one measurement at once (see the file comment). The
/// geometric stages run when config.geometry_samples > 0 and `shapes` is set.
/// Deterministic for a given rng state (single-threaded).
/// @pre hypotheses and detections valid, config valid.
/// @throws InvalidInput (kUnknownClass) when `shapes` does not know a class.
std::vector<DetectionAssociation> Associate(std::span<const ObjectHypothesis> hypotheses,
                                            std::span<const Detection> detections, const ShapeLookup& shapes,
                                            const EstimationConfig& config, std::mt19937_64& rng);

}  // namespace nextview::estimation
