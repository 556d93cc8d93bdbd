#include "components/nextview/registry.hpp"

#include "components/camera/camera.hpp"
#include "components/diagnostics/link_check.hpp"

namespace nextview::app {

const component::Registry& AllComponents() {
  static const component::Registry registry = [] {
    component::Registry r;
    r.Add(component::MakeInfo<diagnostics::Ping>(
        "ping", "link check: times round trips of image-sized samples through an echo component"));
    r.Add(component::MakeInfo<diagnostics::Echo>("echo", "link check: sends every ping back"));
    r.Add(component::MakeInfo<camera::Camera>(
        "camera", "stereo camera: sim renderer, PNG files or V4L2; images, camera_info and pose on camera/goto"));
    return r;
  }();
  return registry;
}

}  // namespace nextview::app
