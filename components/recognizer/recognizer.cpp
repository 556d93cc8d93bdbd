#include "components/recognizer/recognizer.hpp"

#include <chrono>
#include <string>

#include "common/estimation/errors.hpp"
#include "components/recognizer/detections.hpp"
#include "components/recognizer/feature_database.hpp"
#include "components/recognizer/pose_fitting.hpp"
#include "components/recognizer/stereo_matching.hpp"

namespace nextview::recognizer {
namespace {

using Clock = std::chrono::steady_clock;
double Ms(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double, std::milli>(b - a).count(); }

/// @throws estimation::InvalidInput (kInvalidArgument) for images of different or wrong sizes.
void CheckInputs(const sim::ImageU8& left_grey, const sim::ImageU8& right_grey, const sim::ImageU8* left_rgb,
                 const StereoCalibration& calibration) {
  using estimation::InvalidInput;
  using estimation::InvalidInputKind;
  const auto& K = calibration.intrinsics;
  if (left_grey.channels != 1 || right_grey.channels != 1)
    throw InvalidInput(InvalidInputKind::kInvalidArgument, "recognize: grey images must have one channel");
  if (left_grey.width != K.width || left_grey.height != K.height || right_grey.width != K.width ||
      right_grey.height != K.height || left_grey.empty() || right_grey.empty())
    throw InvalidInput(InvalidInputKind::kInvalidArgument,
                       "recognize: images are " + std::to_string(left_grey.width) + "x" +
                           std::to_string(left_grey.height) + " and " + std::to_string(right_grey.width) + "x" +
                           std::to_string(right_grey.height) + ", calibration says " + std::to_string(K.width) + "x" +
                           std::to_string(K.height));
  if (left_rgb && (left_rgb->channels != 3 || left_rgb->width != K.width || left_rgb->height != K.height))
    throw InvalidInput(InvalidInputKind::kInvalidArgument, "recognize: colour image does not match the grey one");
  if (!(calibration.baseline_m > 0) || !(K.fx > 0) || !(K.fy > 0))
    throw InvalidInput(InvalidInputKind::kInvalidArgument, "recognize: calibration needs fx, fy, baseline > 0");
}

}  // namespace

void PrepareCaches(const sim::ObjectDatabase& db, const RecognizerConfig& config) {
  if (std::filesystem::exists(ViewModelCachePath(db, config)) &&
      (!config.cache_index || std::filesystem::exists(IndexCachePath(db, config))))
    return;
  const Recognizer build(db, perception::MeasurementModel::Default(), config);  // builds and saves both
}

void RecognizerConfig::Validate() const {
  if (min_disparity_px >= max_disparity_px)
    throw config::ConfigError("min_disparity_px", "must be below max_disparity_px");
}

sim::ImageU8 ToGrey(const sim::ImageU8& rgb) {
  if (rgb.channels == 1) return rgb;
  sim::ImageU8 grey(rgb.width, rgb.height, 1);
  for (int y = 0; y < rgb.height; ++y)
    for (int x = 0; x < rgb.width; ++x) grey.at(x, y) = sim::GreyOf(rgb.at(x, y, 0), rgb.at(x, y, 1), rgb.at(x, y, 2));
  return grey;
}

std::filesystem::path DefaultModelPath() { return NEXTVIEW_RECOGNIZER_DEFAULT_MODEL; }

struct Recognizer::Impl {
  cv::Ptr<cv::SIFT> sift;
  FeatureDatabase database;
};

Recognizer::Recognizer(const sim::ObjectDatabase& db, perception::MeasurementModel model, RecognizerConfig config)
    : db_(db), model_(std::move(model)), config_(config), impl_(std::make_unique<Impl>()) {
  config_.Validate();
  impl_->sift = MakeSift(config_);
  impl_->database = LoadFeatureDatabase(db_, config_, *impl_->sift);
}

Recognizer::~Recognizer() = default;

bool Recognizer::index_was_cached() const { return impl_->database.index_was_cached; }

const FeatureDatabase& Recognizer::database() const { return impl_->database; }

std::vector<RecognizedObject> Recognizer::Recognize(const sim::ImageU8& left_grey, const sim::ImageU8& right_grey,
                                                    const sim::ImageU8* left_rgb, const StereoCalibration& calibration,
                                                    const Eigen::Isometry3d& X_world_camera, RecognizeTiming* timing) {
  CheckInputs(left_grey, right_grey, left_rgb, calibration);
  const RectifiedStereo stereo = MakeRectifiedStereo(calibration);
  const FeatureDatabase& database = impl_->database;
  RecognizeTiming t;
  const auto t0 = Clock::now();
  const ImageFeatures left = DetectFeatures(*impl_->sift, left_grey);
  const ImageFeatures right = DetectFeatures(*impl_->sift, right_grey);
  t.left_keypoints = static_cast<int>(left.keypoints.size());
  t.right_keypoints = static_cast<int>(right.keypoints.size());
  const auto t1 = Clock::now();

  std::vector<StereoPoint> points = MatchStereo(left, right, stereo, config_);
  t.triangulated = static_cast<int>(points.size());
  AppendUnpairedKeypoints(left.keypoints, points);
  const auto t2 = Clock::now();

  const DatabaseMatches matches = MatchDatabase(database, points, left.descriptors, config_);
  t.database_matches = matches.matched_points;
  t.patch_depths =
      AddPatchDepths(left_grey, right_grey, MatchedPoints(matches.by_class, points.size()), stereo, config_, points);
  const auto t3 = Clock::now();

  std::vector<Candidate> candidates =
      FitCandidates(db_, database, matches.by_class, points, stereo, X_world_camera, config_);
  std::vector<RecognizedObject> objects;
  for (const std::size_t primary : ResolveCompetition(candidates, db_, database.groups, config_)) {
    const Candidate& c = candidates[primary];
    const std::vector<int>& members = database.groups.MembersOf(c.class_index);
    const MemberProbabilities probabilities = ClassProbabilities(c, members, database, points, left_rgb, config_);
    objects.push_back(
        MakeRecognizedObject(c, members, probabilities, db_, model_, X_world_camera, calibration.intrinsics, config_));
  }
  const auto t4 = Clock::now();
  t.features_ms = Ms(t0, t1);
  t.stereo_ms = Ms(t1, t2);
  t.matching_ms = Ms(t2, t3);  // with the patch depths
  t.pose_ms = Ms(t3, t4);
  if (timing) *timing = t;
  return objects;
}

}  // namespace nextview::recognizer
