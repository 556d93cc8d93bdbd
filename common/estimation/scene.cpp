#include "common/estimation/scene.hpp"

#include <utility>

namespace nextview::estimation {

SceneUpdateReport UpdateScene(Scene& scene, std::span<const Detection> detections, const ShapeLookup& shapes,
                              const EstimationConfig& config, std::mt19937_64& rng) {
  for (const Detection& d : detections) Validate(d);
  SceneUpdateReport report;
  report.associations = Associate(scene.objects, detections, shapes, config, rng);
  report.instance_of_detection.assign(detections.size(), 0);

  // Compute every new hypothesis first (this may throw), then commit with moves only, so
  // that a throw leaves the scene as it was without copying the untouched objects.
  std::vector<std::pair<std::size_t, ObjectHypothesis>> updated;
  std::vector<ObjectHypothesis> created;
  InstanceId next_id = scene.next_instance_id;
  for (std::size_t d = 0; d < detections.size(); ++d) {
    const DetectionAssociation& a = report.associations[d];
    if (a.kind == AssociationKind::kExisting) {
      const ObjectHypothesis& prior = scene.objects[a.hypothesis_index];
      updated.emplace_back(a.hypothesis_index, UpdateHypothesis(prior, detections[d], config, shapes));
      report.instance_of_detection[d] = prior.instance_id;
    } else if (a.kind == AssociationKind::kNewInstance) {
      created.push_back(NewHypothesis(next_id, detections[d], config));
      report.instance_of_detection[d] = next_id++;
    }
  }
  scene.objects.reserve(scene.objects.size() + created.size());  // the last step that may throw
  for (auto& [index, hypothesis] : updated) scene.objects[index] = std::move(hypothesis);
  for (ObjectHypothesis& hypothesis : created) scene.objects.push_back(std::move(hypothesis));
  scene.next_instance_id = next_id;
  return report;
}

void ApplyTransition(Scene& scene, const TransitionModel& model) {
  Validate(model);
  for (ObjectHypothesis& o : scene.objects) o.belief = TransitionUpdate(o.belief, model);
}

}  // namespace nextview::estimation
