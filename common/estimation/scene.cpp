#include "common/estimation/scene.hpp"

#include <utility>

namespace nextview::estimation {

SceneUpdateReport UpdateScene(Scene& scene, std::span<const Detection> detections, const ShapeLookup& shapes,
                              const EstimationConfig& config, std::mt19937_64& rng) {
  for (const Detection& d : detections) Validate(d);
  SceneUpdateReport report;
  report.associations = Associate(scene.objects, detections, shapes, config, rng);
  report.instance_of_detection.assign(detections.size(), 0);

  // Work on a copy so that a throw leaves the scene as it was.
  std::vector<ObjectHypothesis> objects = scene.objects;
  InstanceId next_id = scene.next_instance_id;
  for (std::size_t d = 0; d < detections.size(); ++d) {
    const DetectionAssociation& a = report.associations[d];
    if (a.kind == AssociationKind::kExisting) {
      objects[a.hypothesis_index] = UpdateHypothesis(scene.objects[a.hypothesis_index], detections[d], config, shapes);
      report.instance_of_detection[d] = objects[a.hypothesis_index].instance_id;
    } else if (a.kind == AssociationKind::kNewInstance) {
      objects.push_back(NewHypothesis(next_id, detections[d], config));
      report.instance_of_detection[d] = next_id++;
    }
  }
  scene.objects = std::move(objects);
  scene.next_instance_id = next_id;
  return report;
}

void ApplyTransition(Scene& scene, const TransitionModel& model) {
  Validate(model);
  for (ObjectHypothesis& o : scene.objects) o.belief = TransitionUpdate(o.belief, model);
}

}  // namespace nextview::estimation
