#pragma once
/// @file
/// Configuration of the scene-model server (`scene_model:` section): the estimation core's
/// options (prefix `estimation_`), when the camera counts as moved, negative information,
/// the OctoMap and the snapshot file. One struct, documented defaults, one Validate().

#include <Eigen/Core>
#include <cstdint>
#include <string>

#include "common/config/config.hpp"
#include "common/estimation/config.hpp"

namespace nextview::scene_model {

struct ServerConfig {
  /// The Bayes filter's options (visited as estimation_<field>).
  estimation::EstimationConfig estimation;
  /// Seed of the association's geometric check; mixed with each measurement's sequence
  /// number, so a replay (or a restart) gives the same model.
  std::uint64_t seed{6};

  // --- Transition update (Eq. 14) ---
  /// The camera moved (so the transition noise is applied) when its position changed by more
  /// than this since the last measurement...
  double moved_threshold_m{0.005};
  /// ... or its orientation by more than this.
  double moved_threshold_rad{0.01};

  // --- Negative information (beyond the paper; README, "Negative information") ---
  bool negative_information{false};
  /// Beyond the paper: remove each moved view's common pose error by registering its
  /// detections to the model (registration.hpp).
  bool register_views{true};
  /// P(detected | object exists and is visible): a visible instance not detected has its
  /// existence multiplied by (1 - p) (then renormalised against "does not exist").
  double detection_probability{0.8};
  /// P(a detection | no object there): how much one detection confirms an instance.
  double false_alarm_probability{0.05};
  /// Existence of a new instance before its first detection is fused.
  double initial_existence{0.5};
  /// Instances whose existence falls below this are removed from the model.
  double existence_threshold{0.2};
  /// Camera model for "in the frustum" (the sim camera's defaults).
  int image_width_px{640};
  int image_height_px{480};
  double fx_px{525.0};
  double fy_px{525.0};
  double cx_px{319.5};
  double cy_px{239.5};
  /// The object centre must project this far inside the image border.
  double frustum_margin_px{20.0};
  /// Detections are expected only between these distances from the camera.
  double min_range_m{0.2};
  double max_range_m{2.0};
  /// Other objects' shapes are shrunk by this before the occlusion ray test.
  double occlusion_shrink_m{0.005};

  // --- OctoMap ---
  /// Voxel edge length. 2 cm: the objects (5-30 cm) span several voxels, so the unknown space
  /// behind them is resolved, and one stereo cloud inserts in about 20 ms; 1 cm costs about
  /// 10x that (tests/bench/scene_model, README).
  double octomap_resolution_m{0.02};
  /// The OctoMap's bounds (only voxels inside them are updated) are the world's workspace box
  /// grown by these: below, so stereo's noise on the table top stays in the map; above, so
  /// what rises over the box (a tall object's top) is mapped too. x and y: no margin.
  double octomap_margin_below_m{0.02};
  double octomap_margin_above_m{0.2};
  /// The world's workspace box (world frame). Not options of the scene model's: the world's
  /// (world.workspace_*), which the node sets; the defaults are the default world's.
  Eigen::Vector3d workspace_min_world_m{-0.6, -0.4, 0.0};
  Eigen::Vector3d workspace_max_world_m{0.6, 0.4, 0.3};
  /// Rays longer than this are cut (points further away only clear free space up to it).
  double octomap_max_range_m{3.0};

  // --- Persistence and output ---
  /// Snapshot written after every update (atomically) and restored on start; empty: none.
  /// The OctoMap goes beside it as <snapshot_file>.ot.
  std::string snapshot_file;
  /// fsync the snapshot before the rename: survives a power loss too, not only a crash or
  /// SIGKILL (which the rename alone covers); costs a few ms per update on a disk.
  bool snapshot_fsync{false};
  bool publish_markers{true};
  /// One /tf frame per object (world.frame -> object_<instance_id>, the dominant component's
  /// mean; markers.hpp) with every model.
  bool publish_tf{true};
  /// scene_model/octomap_markers: occupied voxels and the workspace's unknown ones as cubes.
  bool publish_octomap_markers{true};
  /// Their cube edge: the map's resolution (2 cm: at most the workspace's 36,000 unknown cubes
  /// of the default world, before the first view; ~0.9 MB) or coarser (a cube is occupied when
  /// a map voxel in it is, unknown when most of its workspace voxels are; voxel_markers.hpp).
  double octomap_markers_resolution_m{0.02};
  /// They follow each map update, but at most once per this period (the last update of a
  /// burst goes out when the period is over).
  double octomap_markers_period_s{1.0};

  template <class V>
  void Visit(V& v) {
    using config::Range;
    auto& e = estimation;
    v("estimation_max_components", e.max_components, "most mixture components per object", Range<int>{1, 64});
    v("estimation_prune_weight", e.prune_weight, "components below this weight are pruned", Range<double>{0.0, 0.1});
    v("estimation_merge_cost_threshold", e.merge_cost_threshold,
      "same-class components closer than this (Runnalls bound) are merged", Range<double>{0.0, 1.0});
    v("estimation_unseen_class_prior", e.unseen_class_prior, "prior mass of a class an object never held",
      Range<double>{0.0, 1.0});
    v("estimation_class_confusion_probability", e.class_confusion_probability,
      "probability that a detection omits the true class", Range<double>{0.0, 1.0});
    v("estimation_pose_outlier_probability", e.pose_outlier_probability,
      "probability that a detection's or a hypothesis' pose is wrong (keeps both when they contradict; 0: Eq. 7)",
      Range<double>{0.0, 0.5});
    v("estimation_workspace_volume_m3", e.workspace_volume_m3, "volume of the uniform pose prior (m^3)",
      Range<double>{1e-9, 1000.0});
    v("estimation_gate_probability", e.gate_probability, "association gate (chi^2, 6 dof)",
      Range<double>{0.5, 0.999999});
    v("estimation_geometry_samples", e.geometry_samples, "samples of the geometric association check (0: off)",
      Range<int>{0, 4096});
    v("estimation_intersection_probability_gate", e.intersection_probability_gate,
      "a pairing is implausible when the shapes intersect this often", Range<double>{1e-9, 1.0});
    v("estimation_intersection_tolerance_m", e.intersection_tolerance_m, "shapes shrink by this in the test (m)",
      Range<double>{0.0, 0.1});
    v("estimation_motion_sigma_xy_m", e.motion_sigma_xy_m, "transition noise in world x and y per move (m)",
      Range<double>{0.0, 1.0});
    v("estimation_motion_sigma_yaw_rad", e.motion_sigma_yaw_rad, "transition noise about world z per move (rad)",
      Range<double>{0.0, 3.14159});
    v("estimation_entropy_threshold", e.entropy_threshold, "an object is satisfied below this entropy bound (nats)",
      Range<double>{-100.0, 100.0});
    v("seed", seed, "seed of the geometric association check (mixed with the measurement sequence)",
      Range<std::uint64_t>{0, ~std::uint64_t{0}});
    v("moved_threshold_m", moved_threshold_m, "camera moved (transition applied) above this shift (m)",
      Range<double>{0.0, 10.0});
    v("moved_threshold_rad", moved_threshold_rad, "camera moved above this rotation (rad)", Range<double>{0.0, 3.2});
    v("register_views", register_views,
      "after a move, estimate the view's common pose error from detections matching the model and remove it");
    v("negative_information", negative_information,
      "visible objects that were not detected lose existence and are removed below existence_threshold");
    v("detection_probability", detection_probability, "P(detected | exists, visible)", Range<double>{0.0, 0.999});
    v("false_alarm_probability", false_alarm_probability, "P(detection | nothing there)", Range<double>{1e-6, 1.0});
    v("initial_existence", initial_existence, "existence of a new instance before its detection",
      Range<double>{1e-6, 1.0});
    v("existence_threshold", existence_threshold, "instances below this existence are removed",
      Range<double>{0.0, 1.0});
    v("image_width_px", image_width_px, "frustum: image width (px)", Range<int>{16, 8192});
    v("image_height_px", image_height_px, "frustum: image height (px)", Range<int>{16, 8192});
    v("fx_px", fx_px, "frustum: focal length x (px)", Range<double>{1.0, 1e5});
    v("fy_px", fy_px, "frustum: focal length y (px)", Range<double>{1.0, 1e5});
    v("cx_px", cx_px, "frustum: principal point x (px)", Range<double>{-1e4, 1e4});
    v("cy_px", cy_px, "frustum: principal point y (px)", Range<double>{-1e4, 1e4});
    v("frustum_margin_px", frustum_margin_px, "frustum: centre at least this far inside the border (px)",
      Range<double>{0.0, 1000.0});
    v("min_range_m", min_range_m, "frustum: nearest expected detection (m)", Range<double>{0.0, 100.0});
    v("max_range_m", max_range_m, "frustum: farthest expected detection (m)", Range<double>{0.01, 100.0});
    v("occlusion_shrink_m", occlusion_shrink_m, "occluders shrink by this in the ray test (m)",
      Range<double>{0.0, 0.1});
    v("octomap_resolution_m", octomap_resolution_m, "OctoMap voxel edge (m)", Range<double>{0.001, 1.0});
    v("octomap_margin_below_m", octomap_margin_below_m,
      "OctoMap bounds: the world's workspace box grown this far below its bottom (the table top; m)",
      Range<double>{0.0, 10.0});
    v("octomap_margin_above_m", octomap_margin_above_m,
      "OctoMap bounds: the world's workspace box grown this far above its top (m)", Range<double>{0.0, 10.0});
    v("octomap_max_range_m", octomap_max_range_m, "OctoMap: rays are cut at this length (m)",
      Range<double>{0.1, 100.0});
    v("snapshot_file", snapshot_file, "model snapshot, written after each update and restored on start; empty: none");
    v("snapshot_fsync", snapshot_fsync,
      "fsync each snapshot before renaming it into place (power-loss safe; a crash is covered without)");
    v("publish_markers", publish_markers,
      "publish scene_model/markers (covariance ellipsoids, rotation axes, labels, class shapes)");
    v("publish_tf", publish_tf,
      "publish /tf: world.frame -> object_<instance_id> per object (its dominant component's mean) with every model");
    v("publish_octomap_markers", publish_octomap_markers,
      "publish scene_model/octomap_markers (occupied and unknown voxels as cubes) after map updates");
    v("octomap_markers_resolution_m", octomap_markers_resolution_m,
      "cube edge of scene_model/octomap_markers (m; at least octomap_resolution_m)", Range<double>{0.001, 1.0});
    v("octomap_markers_period_s", octomap_markers_period_s,
      "scene_model/octomap_markers at most once per this period (s; 0: after every map update)",
      Range<double>{0.0, 3600.0});
  }
  /// Cross-field rules (workspace min < max, ranges ordered, estimation.Validate()).
  /// @throws config::ConfigError naming the field.
  void Validate() const;
};

}  // namespace nextview::scene_model
