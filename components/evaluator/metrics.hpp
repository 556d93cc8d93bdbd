#pragma once
/// @file
/// How good a scene model is against the simulated ground truth (paper VI.B; DESIGN.md §5):
/// which true objects were found, with the right class, at an accurate pose. Pure C++ over the
/// estimation types; the evaluator node, `nextview demo` and `nextview eval` share it.

#include <Eigen/Geometry>
#include <cstdint>
#include <string>
#include <vector>

#include "common/estimation/scene.hpp"
#include "common/sim/database.hpp"

namespace nextview::evaluator {

struct TrueObject {
  std::uint32_t instance_id{0};
  estimation::ClassId class_id{0};
  std::string class_name;
  Eigen::Isometry3d X_world_object{Eigen::Isometry3d::Identity()};
};

struct MetricsConfig {
  /// A hypothesis is matched to a true object only when its most probable component's
  /// position is this close (m).
  double match_distance_m{0.10};
  /// Pose accurate: ADD-S below this fraction of the object's diameter (BOP convention).
  double add_s_fraction{0.10};
  /// Model points of a class used for ADD-S (evenly subsampled from its feature model).
  int model_points{200};
};

/// What became of one true object.
struct ObjectResult {
  std::uint32_t true_instance_id{0};
  std::string class_name;
  /// 0 when no hypothesis was matched.
  estimation::InstanceId hypothesis_id{0};
  /// Most probable class of the matched hypothesis (0 when unmatched).
  estimation::ClassId map_class_id{0};
  double map_class_probability{0.0};
  bool detected{false};       ///< matched to a hypothesis
  bool class_right{false};    ///< its most probable class is the true one
  bool pose_accurate{false};  ///< class right and ADD-S under the tolerance
  double position_error_m{0.0};
  double angle_error_rad{0.0};  ///< symmetry-aware
  double add_s_m{0.0};
  double diameter_m{0.0};
  /// Normalised estimation error squared of the most probable component (6 dof).
  double nees{0.0};
  int components{0};
};

struct SceneResult {
  std::vector<ObjectResult> objects;
  int true_objects{0};
  int hypotheses{0};
  int detected{0};
  int class_right{0};
  int recognized{0};        ///< class right and pose accurate
  int false_hypotheses{0};  ///< hypotheses matched to no true object
  [[nodiscard]] double DetectionRate() const { return true_objects ? double(detected) / true_objects : 0.0; }
  [[nodiscard]] double ClassDetectionRate() const { return true_objects ? double(class_right) / true_objects : 0.0; }
  [[nodiscard]] double RecognitionRate() const { return true_objects ? double(recognized) / true_objects : 0.0; }
};

/// The most probable class of a hypothesis and, of that class, the heaviest component.
struct MapEstimate {
  estimation::ClassId class_id{0};
  double class_probability{0.0};
  estimation::MixtureComponent component;
};
/// @pre a non-empty belief.
MapEstimate MostProbable(const estimation::GaussianMixture& belief);

/// Matches hypotheses to true objects (optimal assignment on MAP position distance within
/// match_distance_m) and scores each. @pre every true class is in `db`.
SceneResult Evaluate(const estimation::Scene& scene, const std::vector<TrueObject>& truth,
                     const sim::ObjectDatabase& db, const MetricsConfig& config = {});

/// ADD-S (mean distance from each model point at the estimated pose to the nearest model
/// point at the true pose) for `object_class`, the estimate first turned to the equivalent
/// under the class's symmetry nearest the truth.
double AddS(const sim::ObjectClass& object_class, const Eigen::Isometry3d& X_estimated, const Eigen::Isometry3d& X_true,
            int model_points);

}  // namespace nextview::evaluator
