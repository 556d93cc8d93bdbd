#pragma once
/// @file
/// `nextview demo`: the main job. One episode of the perception loop on a simulated scene
/// (kitchen-fig4 from viewpoint 6 by default), printed step by step as the paper's Tables I
/// and II, with a report folder: stereo images, Fig. 5-like covariance plots per step, the
/// plan tables, a machine-readable log (steps.jsonl) and an MCAP recording of the run.

#include <yaml-cpp/yaml.h>

#include <string>

namespace nextview::app {

struct DemoOptions {
  /// The whole configuration: the profile, then --config, then each --set (BuildConfig).
  YAML::Node config_root;
  std::string out_dir{"out/demo"};
  std::string scene{"kitchen-fig4"};
  std::string strategy{"greedy"};
  int max_steps{10};
  /// Each component in its own process instead of threads of this one.
  bool processes{false};
  /// The camera rides on the simulated robot (robot_sim): moves take time, poses come on /tf.
  bool robot{false};
  /// The Foxglove bridge beside the loop (ws://127.0.0.1:8765 unless configured); --no-view: none.
  bool view{true};
  /// The profile (deploy/config/) config_root was built on, for the report: explore, the
  /// paper's planner that also explores occluded space, unless another is named.
  std::string profile{"explore"};
  /// Start no components: observe (and start from the start viewpoint) a loop that runs
  /// elsewhere, e.g. started on several hosts by `nextview launch`.
  bool attach{false};
  /// In attach mode, how long to wait for the running components to be discovered.
  int attach_timeout_s{120};
  /// Record every topic into out_dir/demo.mcap.
  bool record{true};
};

/// @return 0 when the loop terminated with every object satisfied, 1 otherwise.
int RunDemo(const DemoOptions& options);

}  // namespace nextview::app
