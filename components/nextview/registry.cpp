#include "components/nextview/registry.hpp"

#include "components/camera/camera.hpp"
#include "components/diagnostics/link_check.hpp"
#include "components/planner/planner_node.hpp"
#include "components/recognizer/recognizer_node.hpp"
#include "components/scene_model/node.hpp"

namespace nextview::app {

const component::Registry& AllComponents() {
  static const component::Registry registry = [] {
    component::Registry r;
    r.Add(component::MakeInfo<diagnostics::Ping>(
        "ping", "link check: times round trips of image-sized samples through an echo component"));
    r.Add(component::MakeInfo<diagnostics::Echo>("echo", "link check: sends every ping back"));
    r.Add(component::MakeInfo<camera::Camera>(
        "camera", "stereo camera: sim renderer, PNG files or V4L2; images, camera_info and pose on camera/goto"));
    r.Add(component::MakeInfo<recognizer::RecognizerNode>(
        "recognizer", "SIFT stereo recognition: images -> measurements (class + 6D pose mixtures), point clouds"));
    r.Add(component::MakeInfo<scene_model::SceneModelNode>(
        "scene_model", "the Bayes filter: measurements -> scene model, OctoMap of occluded space, markers, snapshots"));
    r.Add(component::MakeInfo<planner::PlannerNode>(
        "planner", "next-best-view planner: expected entropy reduction against movement cost, parallel workers"));
    return r;
  }();
  return registry;
}

}  // namespace nextview::app
