#pragma once
/// @file
/// The recognizer's database side: every class's model features in one descriptor matrix
/// under a FLANN kd-tree index (built once, cached next to the database), the classes' print
/// groups (look-alike families), and the search of a view's keypoints in it. A stage of
/// Recognizer (uses OpenCV); each function can be called alone.

#include <opencv2/core.hpp>
#include <opencv2/features2d.hpp>
#include <opencv2/flann.hpp>

#include <memory>
#include <vector>

#include "common/sim/database.hpp"
#include "components/recognizer/recognizer_config.hpp"
#include "components/recognizer/stereo_matching.hpp"
#include "components/recognizer/view_model.hpp"

namespace nextview::recognizer {

/// A putative point <-> model feature correspondence of one class.
struct Correspondence {
  int point{0};    ///< index into the view's StereoPoints
  int feature{0};  ///< index into the class's model points
};
/// Per class (database order), its putative correspondences.
using ClassCorrespondences = std::vector<std::vector<Correspondence>>;

/// Look-alike family members carry the same grey print: a family is one print group, every
/// class outside a family a group of its own.
struct PrintGroups {
  std::vector<int> class_group;           ///< class index -> print group
  std::vector<std::vector<int>> members;  ///< print group -> class indices, in database order

  /// The classes of the print group of class `class_index` (itself among them).
  [[nodiscard]] const std::vector<int>& MembersOf(int class_index) const {
    return members[static_cast<std::size_t>(class_group[static_cast<std::size_t>(class_index)])];
  }
};
PrintGroups MakePrintGroups(const std::vector<sim::ObjectClass>& classes);

/// The feature model as the recognizer searches it.
struct FeatureDatabase {
  PrintGroups groups;
  std::vector<std::vector<ModelPoint>> model;  ///< per class; its descriptors are rows of `descriptors`
  cv::Mat descriptors;                         ///< all classes' features, float, one row each
  std::vector<int> row_class;                  ///< row -> class index
  std::vector<int> row_feature;                ///< row -> feature index in that class
  std::unique_ptr<cv::flann::Index> index;     ///< over `descriptors`
  bool index_was_cached{false};                ///< the index came from IndexCachePath
};

/// The feature model (LoadOrBuildViewModel, with `sift`) under its FLANN index, loaded from
/// IndexCachePath or built (seeded: the same index every time) and cached there when
/// `config.cache_index`.
/// @throws sim::DatabaseError when the model has fewer than two features.
FeatureDatabase LoadFeatureDatabase(const sim::ObjectDatabase& db, const RecognizerConfig& config, cv::SIFT& sift);

/// The correspondences of a view's points and how many points found any.
struct DatabaseMatches {
  ClassCorrespondences by_class;
  int matched_points{0};
};
/// The knn nearest model features of every point's left descriptor (`left_descriptors`, one
/// row per left keypoint), within max_descriptor_distance and, when match_ratio < 1, ratio-
/// tested against the nearest feature of another print group (look-alike members and a
/// symmetric object's repeated print give several equally near features that are all right).
/// Correspondences of one class in point order. Queries are split over OpenCV's threads; the
/// result does not depend on their number.
DatabaseMatches MatchDatabase(const FeatureDatabase& database, const std::vector<StereoPoint>& points,
                              const cv::Mat& left_descriptors, const RecognizerConfig& config);

/// One entry per point: whether some class has a correspondence of it.
std::vector<char> MatchedPoints(const ClassCorrespondences& correspondences, std::size_t points);

}  // namespace nextview::recognizer
