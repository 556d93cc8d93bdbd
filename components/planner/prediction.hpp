#pragma once
/// @file
/// The predicted observation (paper IV.B, V.B): what a candidate viewpoint would see of each
/// object hypothesis (visible database features, occlusion by the other hypotheses and by
/// occupied space), the detection the measurement model expects of it, the expected Eq. 13
/// bound after a virtual Bayes update, and the row of Table II (Eq. 12) that sums it up.

#include <Eigen/Geometry>
#include <map>
#include <optional>
#include <utility>
#include <vector>

#include "common/estimation/config.hpp"
#include "common/estimation/hypothesis.hpp"
#include "common/perception/measurement_model.hpp"
#include "common/perception/visibility.hpp"
#include "common/sim/camera.hpp"
#include "common/sim/database.hpp"
#include "components/planner/belief.hpp"
#include "components/planner/occupancy.hpp"
#include "components/planner/plan.hpp"
#include "components/planner/planner_config.hpp"

namespace nextview::planner {

/// Per feature of `truth`, how much it tells `truth` from `other` apart (0..1): 1 for a
/// feature `other` lacks, `colour_discrimination` for one `other` shares (a feature at nearly
/// the same place with a nearly equal descriptor: the same grey print) when the colours
/// differ, else 0.
[[nodiscard]] std::vector<float> FeatureDiscrimination(const sim::ObjectClass& truth, const sim::ObjectClass& other,
                                                       double colour_discrimination);

/// FeatureDiscrimination per (true class, other class), computed once per pair.
/// Thread-safety: Ensure() alone, before concurrent Of() calls.
class DiscriminationTables {
 public:
  /// Computes the tables of the pairs of classes within each object of `belief` not seen yet.
  void Ensure(const Belief& belief, const sim::ObjectDatabase& database, double colour_discrimination);
  /// @pre Ensure() covered the pair. @throws std::out_of_range when it did not.
  [[nodiscard]] const std::vector<float>& Of(estimation::ClassId truth, estimation::ClassId other) const;

 private:
  std::map<std::pair<estimation::ClassId, estimation::ClassId>, std::vector<float>> tables_;
};

/// What one component (as the truth) shows of itself from a view.
struct FeaturePrediction {
  double visible{0.0};
  double unoccluded{0.0};
  /// Per class of the object (BeliefObject::classes order): summed discrimination of the
  /// unoccluded features against that class (0 for the true class).
  std::vector<double> discriminating;
};

/// Predicts observations from candidate viewpoints.
/// Thread-safety: EnsureDiscrimination() alone; the const calls concurrently.
class ObservationPredictor {
 public:
  /// Keeps references to config, estimation's derived update settings, database, beliefs and
  /// intrinsics: they must outlive it.
  ObservationPredictor(const PlannerConfig& config, const estimation::EstimationConfig& estimation,
                       perception::MeasurementModel model, const sim::ObjectDatabase& database,
                       const BeliefModel& beliefs, const sim::CameraIntrinsics& intrinsics);

  /// The class discrimination tables the objects of `belief` need (call before predicting).
  void EnsureDiscrimination(const Belief& belief);

  /// The view from a candidate with the configured visibility limits.
  [[nodiscard]] perception::ViewGeometry ViewFrom(const Candidate& candidate) const;

  /// Object `i`'s predicted observation from `view` (the candidate moves the camera or not).
  /// `outcomes`, when given, receives each component's outcome (look-ahead).
  /// @throws std::runtime_error when the expected entropy is not finite.
  [[nodiscard]] ObjectPrediction PredictObject(const Belief& belief, std::size_t i,
                                               const perception::ViewGeometry& view, bool moves,
                                               const OccupancyMap* occupancy,
                                               std::vector<ComponentOutcome>* outcomes) const;

  /// What `comp` of object `object_index`, as the truth, shows from `view`: its visible
  /// features, those not hidden by other hypotheses or occupied space (from a deterministic
  /// subsample of occlusion_rays sight lines), and how they tell its classes apart.
  [[nodiscard]] FeaturePrediction PredictFeatures(const Belief& belief, std::size_t object_index,
                                                  const BeliefComponent& comp, const perception::ViewGeometry& view,
                                                  const OccupancyMap* occupancy) const;

  /// The predicted detection of `comp` (as the truth) from the view, or nullopt when it
  /// would not be detected at all; `detection_probability` receives its probability.
  [[nodiscard]] std::optional<estimation::Detection> PredictDetection(const BeliefObject& object,
                                                                      const BeliefComponent& comp,
                                                                      const FeaturePrediction& features,
                                                                      const Eigen::Isometry3d& X_world_camera,
                                                                      double* detection_probability) const;

 private:
  const PlannerConfig& config_;
  const sim::ObjectDatabase& database_;
  const BeliefModel& beliefs_;
  const sim::CameraIntrinsics& intrinsics_;
  perception::MeasurementModel model_;
  /// The estimation config without geometric checks.
  estimation::EstimationConfig update_config_;
  estimation::ShapeLookup shapes_;
  DiscriminationTables discrimination_;
};

/// The row of Table II from the move's cost, the objects' predictions (summed in object
/// order: the same sum however the predictions were computed) and the unknown volume in view.
[[nodiscard]] CandidateEvaluation CandidateRow(const PlannerConfig& config, const Belief& belief,
                                               const Candidate& candidate, double cost,
                                               std::vector<ObjectPrediction> objects, double unknown_volume_m3);

}  // namespace nextview::planner
