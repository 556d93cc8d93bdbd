#pragma once
/// @file
/// The recognizer's pose stage: per class a seeded, guided RANSAC of 3-point rigid fits of
/// model points to triangulated points, scored in pixel and disparity space; Gauss-Newton
/// refinement on the (u, v, d) residuals of the inliers; the refit of a fit resting on a
/// face; several instances per class. Each step can be called alone.

#include <Eigen/Geometry>
#include <cstdint>
#include <optional>
#include <random>
#include <vector>

#include "common/sim/database.hpp"
#include "components/recognizer/feature_database.hpp"
#include "components/recognizer/recognizer_config.hpp"
#include "components/recognizer/stereo_matching.hpp"
#include "components/recognizer/view_model.hpp"

namespace nextview::recognizer {

/// What a pose of one class is scored against (all referenced, none owned).
struct FitContext {
  const std::vector<ModelPoint>& model;    ///< the class's model points
  const std::vector<StereoPoint>& points;  ///< the view's points
  const RectifiedStereo& stereo;
  const RecognizerConfig& config;
};

/// A pose of one class and the correspondences it explains (at most one per point).
struct Fit {
  Eigen::Isometry3d X_camera_object{Eigen::Isometry3d::Identity()};
  std::vector<Correspondence> inliers;
};

/// A fitted instance of one class.
struct Candidate {
  int class_index{0};
  Eigen::Isometry3d X_camera_object{Eigen::Isometry3d::Identity()};
  std::vector<Correspondence> inliers;  ///< one per point
};

/// Rigid transform taking `from` onto `to` in the least-squares sense (Kabsch/Umeyama, no scale).
Eigen::Isometry3d FitRigid(const std::vector<Eigen::Vector3d>& from, const std::vector<Eigen::Vector3d>& to);

/// Whether `point` is where X_camera_object puts model point `feature`: in front of the
/// camera, facing it, within inlier_px in u and v and (with depth) inlier_disparity_px.
bool IsInlier(const FitContext& context, const Eigen::Isometry3d& X_camera_object, const ModelPoint& feature,
              const StereoPoint& point);
/// The correspondences X_camera_object explains, the first of each point in `correspondences` order.
std::vector<Correspondence> CollectInliers(const FitContext& context, const Eigen::Isometry3d& X_camera_object,
                                           const std::vector<Correspondence>& correspondences);
/// Gauss-Newton on the (u, v, d) residuals of `inliers` (d weighed down: stereo depth is far
/// noisier than the image position; points without depth by u and v only). With
/// `turn_about`, the rotation is only about that camera-frame axis (4 dof); without, 6 dof.
Eigen::Isometry3d RefinePose(const FitContext& context, Eigen::Isometry3d X_camera_object,
                             const std::vector<Correspondence>& inliers, const Eigen::Vector3d* turn_about = nullptr);
/// Refinement rounds: refine on the inliers, collect them again (while there are enough to fit).
Fit RefineFit(const FitContext& context, Fit fit, const std::vector<Correspondence>& correspondences,
              const Eigen::Vector3d* turn_about = nullptr);

/// The best 3-point rigid fit of ransac_iterations guided samples (or fewer: it stops after
/// ransac_stall_iterations without a better one) drawn with `rng` from the correspondences
/// of triangulated points, or nothing when it explains fewer than min_inliers. The 2nd and
/// 3rd correspondence of a sample are drawn among those as far apart in the scene as in the
/// model and within `diameter_m` of the 1st.
std::optional<Eigen::Isometry3d> RansacPose(const FitContext& context,
                                            const std::vector<Correspondence>& correspondences, double diameter_m,
                                            std::mt19937_64& rng);

/// Objects rest on a face, so one object axis is vertical: `fit` refitted with its object
/// axis nearest `up_camera` made vertical (turned about its inliers' centre, refined over
/// position and yaw), when that axis is within resting_max_tilt_rad of the vertical and the
/// refit keeps min_inliers and resting_min_inlier_share of the inliers; else `fit`.
Fit RestOnAFace(const FitContext& context, Fit fit, const std::vector<Correspondence>& correspondences,
                const Eigen::Vector3d& up_camera);

/// Up to max_instances_per_class instances of class `class_index` of `db`: each a RANSAC
/// pose, refined, rested on a face (resting_max_tilt_rad > 0), its inliers' points then
/// removed. `rng` is the class's own (ClassRng).
std::vector<Candidate> FitClassInstances(const FitContext& context, int class_index, const sim::ObjectClass& cls,
                                         std::vector<Correspondence> correspondences, const Eigen::Vector3d& up_camera,
                                         std::mt19937_64& rng);
/// The RANSAC generator of class `class_id`: from ransac_seed, the same for every view.
std::mt19937_64 ClassRng(const RecognizerConfig& config, estimation::ClassId class_id);

/// FitClassInstances of every class with at least min_inliers correspondences, in class order.
std::vector<Candidate> FitCandidates(const sim::ObjectDatabase& db, const FeatureDatabase& database,
                                     const ClassCorrespondences& by_class, const std::vector<StereoPoint>& points,
                                     const RectifiedStereo& stereo, const Eigen::Isometry3d& X_world_camera,
                                     const RecognizerConfig& config);

}  // namespace nextview::recognizer
