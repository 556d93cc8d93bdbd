#pragma once
/// @file
/// The belief as the planner plans over it: each object hypothesis of the scene model with
/// what predictions need precomputed (its state after a move's transition noise, its Eq. 13
/// bound as the value counts it, its components as possible truths), and the belief after an
/// observation with a given outcome (lookahead).

#include <Eigen/Geometry>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "common/estimation/config.hpp"
#include "common/estimation/scene.hpp"
#include "common/estimation/update.hpp"
#include "common/sim/database.hpp"
#include "components/planner/planner_config.hpp"

namespace nextview::planner {

/// One component of an object hypothesis, as a possible truth.
struct BeliefComponent {
  double weight{0.0};
  estimation::ClassId class_id{0};
  const sim::ObjectClass* object_class{nullptr};
  estimation::Vector6d mean{estimation::Vector6d::Zero()};
  Eigen::Isometry3d X_world_object{Eigen::Isometry3d::Identity()};
  /// Heavy enough (PlannerConfig::min_outcome_weight) to be enumerated as the truth.
  bool enumerated{false};
};

/// One object of a belief, with what predictions need precomputed.
struct BeliefObject {
  estimation::ObjectHypothesis hypothesis;  ///< as believed now
  estimation::ObjectHypothesis moved;       ///< after one move's transition noise (Eq. 14)
  double entropy_now{0.0};
  double entropy_moved{0.0};
  bool satisfied{false};
  std::vector<BeliefComponent> components;
  std::vector<estimation::ClassId> classes;  ///< distinct, ascending
  // As an occluder: the heaviest component's shape at its mean.
  const estimation::ObjectShape* shape{nullptr};
  Eigen::Isometry3d X_world_map{Eigen::Isometry3d::Identity()};
  double bounding_radius_m{0.0};
};

struct Belief {
  std::vector<BeliefObject> objects;
  /// Sum of the objects' entropy_now, in object order.
  double entropy_now{0.0};
  /// Every object satisfied (false without objects).
  bool all_satisfied{false};
};

/// What observing an object from a candidate would give if one component were the truth.
struct ComponentOutcome {
  double detection_probability{0.0};
  /// The hypothesis after that detection; nullopt when it would not be detected at all.
  std::optional<estimation::ObjectHypothesis> posterior;
};
/// Per object, per component ([object][component]).
using BeliefOutcomes = std::vector<std::vector<ComponentOutcome>>;

/// Builds beliefs from the scene model's and predicts them after an observation.
/// Thread-safety: const calls are safe concurrently.
class BeliefModel {
 public:
  /// Keeps references to the three: they must outlive it.
  BeliefModel(const PlannerConfig& config, const estimation::EstimationConfig& estimation,
              const sim::ObjectDatabase& database);

  /// The objects of `scene` that can be planned over; invalid ones (the estimation core
  /// rejects them, or a class is not in the database) are reported in `skipped`.
  [[nodiscard]] Belief MakeBelief(const estimation::Scene& scene, std::vector<std::string>* skipped) const;

  /// The belief after observing with `outcomes`: the most likely outcome (the heaviest
  /// component is the truth, seen when likely) without `rng`, else one seeded sample per
  /// object of (true component, detected).
  [[nodiscard]] Belief NextBelief(const Belief& belief, const BeliefOutcomes& outcomes, std::mt19937_64* rng) const;

  /// An object's entropy as the value counts it: below the satisfaction threshold nothing
  /// is left to gain unless PlannerConfig::value_below_threshold.
  [[nodiscard]] double Counted(double entropy) const;

 private:
  /// @throws for a hypothesis the estimation core rejects.
  [[nodiscard]] BeliefObject MakeObject(const estimation::ObjectHypothesis& h) const;

  const PlannerConfig& config_;
  const estimation::EstimationConfig& estimation_;
  const sim::ObjectDatabase& database_;
  estimation::TransitionModel transition_;
};

}  // namespace nextview::planner
