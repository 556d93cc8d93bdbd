#pragma once
/// @file
/// One full scene update: association plus Bayes updates plus new instances. What the
/// scene-model server runs per Measurement and the planner per "what if" observation.

#include <random>
#include <span>
#include <vector>

#include "common/estimation/association.hpp"
#include "common/estimation/config.hpp"
#include "common/estimation/hypothesis.hpp"
#include "common/estimation/update.hpp"

namespace nextview::estimation {

/// The scene model: mutually independent object hypotheses (paper III).
struct Scene {
  std::vector<ObjectHypothesis> objects;
  /// Id the next new instance gets.
  InstanceId next_instance_id{1};
};

struct SceneUpdateReport {
  std::vector<DetectionAssociation> associations;
  /// Per detection: the instance it updated or created, 0 when rejected.
  std::vector<InstanceId> instance_of_detection;
};

/// Validates every detection, associates them all at once (association.hpp), fuses each
/// associated detection (UpdateHypothesis), and appends new instances (NewHypothesis).
/// Strong guarantee: when it throws, `scene` is unchanged.
/// @pre config valid (config.Validate()); scene produced by this library.
/// @throws InvalidInput for a bad detection or a class `shapes` does not know.
/// Thread-safety: mutates `scene` and `rng` only; a planner runs one per worker on its own
/// copy of the scene and its own generator.
SceneUpdateReport UpdateScene(Scene& scene, std::span<const Detection> detections, const ShapeLookup& shapes,
                              const EstimationConfig& config, std::mt19937_64& rng);

/// Eq. 14 on every object (call when the camera moved).
/// @throws InvalidInput for a bad model (scene unchanged).
void ApplyTransition(Scene& scene, const TransitionModel& model);

}  // namespace nextview::estimation
