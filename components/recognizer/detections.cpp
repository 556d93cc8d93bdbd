#include "components/recognizer/detections.hpp"

#include <algorithm>
#include <cmath>
#include <set>
#include <utility>

#include "common/estimation/geometry.hpp"
#include "common/estimation/pose.hpp"
#include "common/perception/visibility.hpp"

namespace nextview::recognizer {
namespace {

/// Candidates this close (m) are at the same place: look-alikes of one print there are one object.
constexpr double kSamePlace_m = 0.03;
/// A weaker candidate sharing this share of its (or the stronger one's, when fewer) points
/// with a stronger one lost them to it: kSharedPointsTenths / 10.
constexpr std::size_t kSharedPointsTenths = 3;
/// A member's training colour counts at its model point nearest an inlier's when within this (m).
constexpr double kColourMatchRadius_m = 0.004;
/// Colour residuals are capped at this many squared sigmas (3 sigma): robust to outliers.
constexpr double kColourOutlierCap_sigma2 = 9.0;

/// A kept candidate and its points.
struct Group {
  std::size_t primary;
  std::set<int> points;
};

/// Whether a stronger kept candidate (with its points) absorbs a weaker one (with its points).
bool Absorbs(const Candidate& stronger, const std::set<int>& stronger_points, const Candidate& weaker,
             const std::set<int>& weaker_points, const sim::ObjectDatabase& db, const PrintGroups& groups,
             const RecognizerConfig& config) {
  const auto& classes = db.classes();
  std::size_t shared = 0;
  for (int x : weaker_points) shared += stronger_points.count(x);
  const bool same_place =
      (stronger.X_camera_object.translation() - weaker.X_camera_object.translation()).norm() < kSamePlace_m;
  const bool same_print = groups.class_group[static_cast<std::size_t>(stronger.class_index)] ==
                          groups.class_group[static_cast<std::size_t>(weaker.class_index)];
  // Solid objects do not interpenetrate: a weaker fit whose shape overlaps a stronger
  // one's by more than the pose noise (1 cm on every side) is a wrong pose mode of it
  // (a second instance on the print's repeated patches) or a confusion with it.
  const auto& shape_stronger = classes[static_cast<std::size_t>(stronger.class_index)].shape;
  const auto& shape_weaker = classes[static_cast<std::size_t>(weaker.class_index)].shape;
  const bool overlaps =
      estimation::ShapesIntersect(shape_stronger, estimation::PoseFromIsometry(stronger.X_camera_object), shape_weaker,
                                  estimation::PoseFromIsometry(weaker.X_camera_object), config.overlap_shrink_m);
  // a look-alike of it, it lost the shared matches, or overlaps
  return (same_print && same_place) || overlaps ||
         shared * 10 >= kSharedPointsTenths * std::min(weaker_points.size(), stronger_points.size());
}

/// The observed chromaticity at each inlier of `candidate` (inlier index, chroma) where not too dark.
std::vector<std::pair<int, Eigen::Vector2d>> ObservedColours(const Candidate& candidate,
                                                             const std::vector<StereoPoint>& points,
                                                             const sim::ImageU8& left_rgb) {
  std::vector<std::pair<int, Eigen::Vector2d>> observed;
  for (std::size_t k = 0; k < candidate.inliers.size(); ++k) {
    const auto& p = points[static_cast<std::size_t>(candidate.inliers[k].point)];
    if (const auto chroma = PatchChroma(left_rgb, p.u, p.v)) observed.emplace_back(static_cast<int>(k), *chroma);
  }
  return observed;
}

/// Log-likelihood of one member's colours given the `observed` ones at the candidate's
/// inliers: its own training colour at the model point nearest each inlier's (0 without any).
double MemberColourLogLikelihood(const Candidate& candidate, const std::vector<ModelPoint>& member_features,
                                 const std::vector<std::pair<int, Eigen::Vector2d>>& observed,
                                 const FeatureDatabase& database, const RecognizerConfig& config) {
  double sum = 0;
  int n = 0;
  for (const auto& [k, chroma] : observed) {
    const Eigen::Vector3f p =
        database
            .model[static_cast<std::size_t>(candidate.class_index)]
                  [static_cast<std::size_t>(candidate.inliers[static_cast<std::size_t>(k)].feature)]
            .p_object_m;
    double best = kColourMatchRadius_m * kColourMatchRadius_m;
    Eigen::Vector2f expected(-1, -1);
    for (const auto& f : member_features) {
      if (f.chroma.x() < 0) continue;
      const double d2 = (f.p_object_m - p).squaredNorm();
      if (d2 < best) {
        best = d2;
        expected = f.chroma;
      }
    }
    if (expected.x() < 0) continue;
    const double e2 = (chroma - expected.cast<double>()).squaredNorm();
    sum += std::min(e2, kColourOutlierCap_sigma2 * config.colour_sigma * config.colour_sigma);
    ++n;
  }
  if (n == 0) return 0.0;
  const double mean = sum / n;
  const double n_eff = std::min<double>(n, config.colour_max_points);
  return -n_eff * mean / (2.0 * config.colour_sigma * config.colour_sigma);
}

}  // namespace

std::vector<std::size_t> ResolveCompetition(std::vector<Candidate>& candidates, const sim::ObjectDatabase& db,
                                            const PrintGroups& groups, const RecognizerConfig& config) {
  // The candidate with the most inliers keeps the matches it shares; a look-alike member at
  // the same place joins it (same print, colour decides later).
  std::stable_sort(candidates.begin(), candidates.end(), [&](const Candidate& a, const Candidate& b) {
    if (a.inliers.size() != b.inliers.size()) return a.inliers.size() > b.inliers.size();
    return a.class_index < b.class_index;
  });
  std::vector<Group> kept;
  for (std::size_t ci = 0; ci < candidates.size(); ++ci) {
    const auto& c = candidates[ci];
    std::set<int> pts;
    for (const auto& x : c.inliers) pts.insert(x.point);
    const bool absorbed = std::any_of(kept.begin(), kept.end(), [&](const Group& g) {
      return Absorbs(candidates[g.primary], g.points, c, pts, db, groups, config);
    });
    if (!absorbed) kept.push_back({ci, std::move(pts)});
  }
  std::vector<std::size_t> primaries;
  primaries.reserve(kept.size());
  for (const auto& g : kept) primaries.push_back(g.primary);
  return primaries;
}

MemberProbabilities ClassProbabilities(const Candidate& candidate, const std::vector<int>& members,
                                       const FeatureDatabase& database, const std::vector<StereoPoint>& points,
                                       const sim::ImageU8* left_rgb, const RecognizerConfig& config) {
  // Look-alike members by the chromaticity at the inlier features (the grey print, all SIFT
  // sees, is the same for every member).
  std::vector<double> log_likelihood(members.size(), 0.0);
  if (members.size() > 1 && left_rgb) {
    const auto observed = ObservedColours(candidate, points, *left_rgb);
    if (!observed.empty())
      for (std::size_t m = 0; m < members.size(); ++m)
        log_likelihood[m] = MemberColourLogLikelihood(candidate, database.model[static_cast<std::size_t>(members[m])],
                                                      observed, database, config);
  }
  const double max_ll = *std::max_element(log_likelihood.begin(), log_likelihood.end());
  MemberProbabilities result;
  auto& prob = result.probability;
  prob.resize(members.size());
  double total = 0;
  for (std::size_t m = 0; m < members.size(); ++m) total += prob[m] = std::exp(log_likelihood[m] - max_ll);
  for (auto& p : prob) p /= total;
  // drop the implausible members
  for (auto& p : prob) {
    if (p < config.min_class_probability) p = 0;
    result.total += p;
  }
  return result;
}

RecognizedObject MakeRecognizedObject(const Candidate& candidate, const std::vector<int>& members,
                                      const MemberProbabilities& probabilities, const sim::ObjectDatabase& db,
                                      const perception::MeasurementModel& model,
                                      const Eigen::Isometry3d& X_world_camera, const sim::CameraIntrinsics& intrinsics,
                                      const RecognizerConfig& config) {
  const auto& classes = db.classes();
  const auto& prob = probabilities.probability;
  const Eigen::Isometry3d X_world_object = X_world_camera * candidate.X_camera_object;
  const double matched = static_cast<double>(candidate.inliers.size());
  RecognizedObject object;
  const Eigen::Vector3d p_world = X_world_object.translation();
  const Eigen::Vector3d r_world = estimation::RotationVectorFromRotationMatrix(X_world_object.rotation());
  const estimation::Matrix6d covariance = model.CovarianceWorld(X_world_camera, p_world, r_world, matched);
  std::size_t best_m = 0;
  for (std::size_t m = 0; m < members.size(); ++m) {
    if (prob[m] <= 0) continue;
    estimation::MixtureComponent component;
    component.weight = prob[m] / probabilities.total;
    component.class_id = classes[static_cast<std::size_t>(members[m])].id;
    component.gaussian.mean = estimation::MakePose(p_world, r_world);
    component.gaussian.covariance = covariance;
    object.detection.likelihood.components.push_back(component);
    if (prob[m] > prob[best_m]) best_m = m;
  }
  object.top_class = classes[static_cast<std::size_t>(members[best_m])].id;
  object.matched_features = static_cast<std::uint32_t>(candidate.inliers.size());
  const perception::ViewGeometry view = perception::MakeViewGeometry(intrinsics, X_world_camera, config);
  object.expected_features = static_cast<std::uint32_t>(
      perception::VisibleFeatureIndices(classes[static_cast<std::size_t>(candidate.class_index)], X_world_object, view)
          .size());
  object.X_world_object = X_world_object;
  return object;
}

}  // namespace nextview::recognizer
