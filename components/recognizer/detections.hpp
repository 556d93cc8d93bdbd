#pragma once
/// @file
/// The recognizer's last stages: the competition between fitted candidates (the strongest
/// keeps what it shares), look-alike family members told apart by colour, and each kept
/// candidate made a RecognizedObject with the measurement model's covariance. Each can be
/// called alone.

#include <Eigen/Geometry>
#include <vector>

#include "common/perception/measurement_model.hpp"
#include "common/sim/database.hpp"
#include "common/sim/image.hpp"
#include "components/recognizer/feature_database.hpp"
#include "components/recognizer/pose_fitting.hpp"
#include "components/recognizer/recognizer.hpp"
#include "components/recognizer/stereo_matching.hpp"

namespace nextview::recognizer {

/// Sorts `candidates` strongest first (most inliers, then class order) and keeps the ones no
/// stronger kept one absorbs: a weaker one is absorbed when it shares 30% of its points with
/// it, is a look-alike of it at the same place, or their shapes (shrunk by overlap_shrink_m)
/// overlap. @return indices into the sorted `candidates`, strongest first.
std::vector<std::size_t> ResolveCompetition(std::vector<Candidate>& candidates, const sim::ObjectDatabase& db,
                                            const PrintGroups& groups, const RecognizerConfig& config);

/// The class probabilities of a candidate's print group members (PrintGroups::members order).
struct MemberProbabilities {
  std::vector<double> probability;  ///< implausible members (< min_class_probability) at 0, not renormalised
  double total{0};                  ///< of `probability`
};
/// From the chromaticity of `left_rgb` at the candidate's inliers against each member's
/// training colour at the nearest model point; members share equally without `left_rgb`.
MemberProbabilities ClassProbabilities(const Candidate& candidate, const std::vector<int>& members,
                                       const FeatureDatabase& database, const std::vector<StereoPoint>& points,
                                       const sim::ImageU8* left_rgb, const RecognizerConfig& config);

/// The recognised object of a kept candidate: one likelihood component per plausible
/// member, sharing the pose and the measurement model's covariance; the features expected
/// visible of the candidate's class at its pose.
RecognizedObject MakeRecognizedObject(const Candidate& candidate, const std::vector<int>& members,
                                      const MemberProbabilities& probabilities, const sim::ObjectDatabase& db,
                                      const perception::MeasurementModel& model,
                                      const Eigen::Isometry3d& X_world_camera, const sim::CameraIntrinsics& intrinsics,
                                      const RecognizerConfig& config);

}  // namespace nextview::recognizer
