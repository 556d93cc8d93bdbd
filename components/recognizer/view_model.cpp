#include "components/recognizer/view_model.hpp"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>

#include "common/estimation/pose.hpp"
#include "common/sim/renderer.hpp"
#include "common/sim/scene.hpp"
#include "components/recognizer/opencv_image.hpp"
#include "components/recognizer/recognizer.hpp"

namespace nextview::recognizer {
namespace {

/// Bumped whenever BuildViewModel changes what it produces (part of the cache file name).
constexpr int kViewModelVersion = 3;
constexpr char kViewModelMagic[8] = {'N', 'V', 'R', 'V', 'I', 'E', 'W', '2'};
/// A cache file giving a class more features than this is corrupt.
constexpr std::uint32_t kMaxCachedFeaturesPerClass = 10'000'000;

/// The training object's centre: on the table, about where the camera's objects are (m).
constexpr double kTrainingCentreHeight_m = 0.35;
/// Camera distances of the training views, in turn: the table distances the camera sees from.
constexpr std::array<double, 3> kTrainingDistances_m = {0.55, 0.8, 1.1};
/// Each view rolls the object about the line of sight by this much more than the last.
constexpr double kTrainingRollPerView_rad = 1.3;
/// Render noise seed of view v of class id: kRenderSeedBase + v * kRenderSeedPerView + id.
constexpr std::uint64_t kRenderSeedBase = 77;
constexpr std::uint64_t kRenderSeedPerView = 131;
/// SIFT runs on the object's bounding box grown by this (room for its descriptor patches).
constexpr int kObjectBoxMargin_px = 16;
/// A kept keypoint's silhouette test reaches this share of its size from it (at least
/// kMinSilhouetteMargin_px): its descriptor holds no background.
constexpr double kSilhouetteMarginPerSize = 0.5;
constexpr int kMinSilhouetteMargin_px = 2;
/// Features on surfaces seen more obliquely than this cosine are unstable and not kept.
constexpr double kMinFacingCosine = 0.3;
/// A cylinder's surface point this close to its top or bottom lies on the cap (m).
constexpr double kCapBand_m = 0.003;
/// Below this (m, or a box's half extent) a length is taken as zero.
constexpr double kTinyLength_m = 1e-6;
/// The renderer's instance id of the training scene's only object.
constexpr std::uint32_t kTrainingInstance = 1;
/// PatchChroma: half size of the patch (px), and the least r + g + b per pixel whose
/// chromaticity is more than noise.
constexpr int kChromaPatchHalfSize_px = 1;
constexpr double kMinChromaBrightness = 60.0;

/// Outward normal of the class's shape at a surface point (object frame).
Eigen::Vector3f NormalAt(const estimation::ObjectShape& shape, const Eigen::Vector3d& p) {
  if (shape.kind == estimation::ObjectShape::Kind::kBox) {
    int axis = 0;
    double best = -1;
    for (int i = 0; i < 3; ++i) {
      const double r = std::abs(p(i)) / std::max(shape.half_extents_m(i), kTinyLength_m);
      if (r > best) {
        best = r;
        axis = i;
      }
    }
    Eigen::Vector3f n = Eigen::Vector3f::Zero();
    n(axis) = p(axis) >= 0 ? 1.f : -1.f;
    return n;
  }
  if (std::abs(p.z()) > shape.height_m / 2 - kCapBand_m) return {0, 0, p.z() >= 0 ? 1.f : -1.f};
  const Eigen::Vector2d radial(p.x(), p.y());
  if (radial.norm() < kTinyLength_m) return {0, 0, 1};
  return Eigen::Vector3f(static_cast<float>(p.x() / radial.norm()), static_cast<float>(p.y() / radial.norm()), 0.f);
}

/// Where training view `v` of `views` puts the object and the camera (world frame).
struct TrainingPose {
  Eigen::Isometry3d X_world_object{Eigen::Isometry3d::Identity()};
  Eigen::Isometry3d X_world_camera{Eigen::Isometry3d::Identity()};
};
TrainingPose TrainingViewPose(int v, int views) {
  const Eigen::Vector3d centre(0, 0, kTrainingCentreHeight_m);
  // Direction v of a Fibonacci sphere, seen from the camera: rotate the object so that
  // this object-frame direction points at a camera 45 degrees above it, rolled by v.
  const double golden = estimation::kPi * (3.0 - std::sqrt(5.0));
  const double z = 1.0 - 2.0 * (v + 0.5) / views, r = std::sqrt(std::max(0.0, 1 - z * z));
  const Eigen::Vector3d d_object(r * std::cos(golden * v), r * std::sin(golden * v), z);
  const double distance = kTrainingDistances_m[static_cast<std::size_t>(v % 3)];
  const Eigen::Vector3d to_camera = Eigen::Vector3d(1, 0, 1).normalized();
  const Eigen::Quaterniond align = Eigen::Quaterniond::FromTwoVectors(d_object, to_camera);
  const Eigen::AngleAxisd roll(kTrainingRollPerView_rad * v, to_camera);
  TrainingPose pose;
  pose.X_world_object = Eigen::Translation3d(centre) * (roll * align);
  pose.X_world_camera = sim::LookAt(centre + distance * to_camera, centre);
  return pose;
}

/// The object's bounding box in a rendered view, grown by kObjectBoxMargin_px and clipped
/// to the image; nothing when the object is out of sight.
std::optional<cv::Rect> ObjectBox(const sim::RenderedView& view, const sim::CameraIntrinsics& K) {
  int x0 = K.width, y0 = K.height, x1 = -1, y1 = -1;
  for (int y = 0; y < K.height; ++y)
    for (int x = 0; x < K.width; ++x)
      if (view.instance_id.at(x, y) == kTrainingInstance) {
        x0 = std::min(x0, x);
        y0 = std::min(y0, y);
        x1 = std::max(x1, x);
        y1 = std::max(y1, y);
      }
  if (x1 < 0) return std::nullopt;
  return cv::Rect(cv::Point(x0 - kObjectBoxMargin_px, y0 - kObjectBoxMargin_px),
                  cv::Point(x1 + kObjectBoxMargin_px + 1, y1 + kObjectBoxMargin_px + 1)) &
         cv::Rect(0, 0, K.width, K.height);
}

/// Whether the pixel (x, y) of a keypoint of diameter `size_px` lies well inside the
/// object's silhouette: its descriptor then holds no background.
bool WellInsideSilhouette(const sim::RenderedView& view, const sim::CameraIntrinsics& K, int x, int y, float size_px) {
  const int margin = std::max(kMinSilhouetteMargin_px, static_cast<int>(size_px * kSilhouetteMarginPerSize));
  bool inside = true;
  for (int dy = -margin; dy <= margin && inside; dy += margin)
    for (int dx = -margin; dx <= margin && inside; dx += margin) {
      const int px = x + dx, py = y + dy;
      inside = px >= 0 && py >= 0 && px < K.width && py < K.height && view.instance_id.at(px, py) == kTrainingInstance;
    }
  return inside;
}

/// The model feature of one keypoint of a training view, or nothing when it is not well
/// inside the silhouette, has no depth, or lies on a surface seen too obliquely.
std::optional<ModelFeature> LiftKeypoint(const cv::KeyPoint& keypoint, const float* descriptor,
                                         const sim::RenderedView& view, const sim::CameraIntrinsics& K,
                                         const Eigen::Isometry3d& X_object_camera,
                                         const estimation::ObjectShape& shape) {
  const int x = static_cast<int>(std::lround(keypoint.pt.x)), y = static_cast<int>(std::lround(keypoint.pt.y));
  if (!WellInsideSilhouette(view, K, x, y, keypoint.size)) return std::nullopt;
  const double depth = view.depth_m.at(x, y);
  if (!(depth > 0)) return std::nullopt;
  const Eigen::Vector3d p_camera((keypoint.pt.x - K.cx) * depth / K.fx, (keypoint.pt.y - K.cy) * depth / K.fy, depth);
  const Eigen::Vector3d p_object = X_object_camera * p_camera;
  ModelFeature f;
  f.point.p_object_m = p_object.cast<float>();
  f.point.n_object = NormalAt(shape, p_object);
  const Eigen::Vector3d n_camera = X_object_camera.linear().transpose() * f.point.n_object.cast<double>();
  if (n_camera.dot(-p_camera.normalized()) < kMinFacingCosine) return std::nullopt;
  if (const auto chroma = PatchChroma(view.rgb, keypoint.pt.x, keypoint.pt.y)) f.point.chroma = chroma->cast<float>();
  for (int j = 0; j < kSiftDescriptorSize; ++j)
    f.descriptor[static_cast<std::size_t>(j)] =
        static_cast<std::uint8_t>(std::clamp(std::lround(descriptor[j]), 0L, 255L));
  return f;
}

/// The model features one rendered training view of a class gives.
void AddTrainingViewFeatures(const sim::RenderedView& view, const sim::CameraIntrinsics& K, const TrainingPose& pose,
                             const estimation::ObjectShape& shape, cv::SIFT& sift,
                             std::vector<ModelFeature>& features) {
  const std::optional<cv::Rect> box = ObjectBox(view, K);
  if (!box) return;
  // SIFT on the object's bounding box only (the table around it is never kept).
  const sim::ImageU8 grey = ToGrey(view.rgb);
  std::vector<cv::KeyPoint> keypoints;
  cv::Mat descriptors;
  sift.detectAndCompute(WrapImage(grey)(*box), cv::noArray(), keypoints, descriptors);
  for (auto& kp : keypoints) kp.pt += cv::Point2f(static_cast<float>(box->x), static_cast<float>(box->y));
  const Eigen::Isometry3d X_object_camera = pose.X_world_object.inverse() * pose.X_world_camera;
  for (std::size_t k = 0; k < keypoints.size(); ++k)
    if (const auto f =
            LiftKeypoint(keypoints[k], descriptors.ptr<float>(static_cast<int>(k)), view, K, X_object_camera, shape))
      features.push_back(*f);
}

}  // namespace

ViewModel BuildViewModel(const sim::ObjectDatabase& db, int views, cv::SIFT& sift) {
  sim::Renderer renderer(db);
  const sim::StereoCameraConfig camera;
  const auto K = camera.Intrinsics();
  const auto& classes = db.classes();
  ViewModel model(classes.size());
  for (std::size_t c = 0; c < classes.size(); ++c) {
    const auto& cls = classes[c];
    sim::Scene scene;
    sim::SceneObject object;
    object.class_name = cls.name;
    object.class_id = cls.id;
    scene.objects.push_back(object);
    for (int v = 0; v < views; ++v) {
      const TrainingPose pose = TrainingViewPose(v, views);
      scene.objects[0].X_world_object = pose.X_world_object;
      const sim::RenderedView view =
          renderer.Render(scene, pose.X_world_camera, camera,
                          kRenderSeedBase + static_cast<std::uint64_t>(v) * kRenderSeedPerView + cls.id);
      AddTrainingViewFeatures(view, K, pose, cls.shape, sift, model[c]);
    }
  }
  return model;
}

void SaveViewModel(const std::filesystem::path& path, const ViewModel& model) {
  const std::filesystem::path temp = path.string() + ".tmp" + std::to_string(::getpid());
  {
    std::ofstream out(temp, std::ios::binary);
    out.write(kViewModelMagic, 8);
    const auto classes = static_cast<std::uint32_t>(model.size());
    out.write(reinterpret_cast<const char*>(&classes), 4);
    for (const auto& features : model) {
      const auto n = static_cast<std::uint32_t>(features.size());
      out.write(reinterpret_cast<const char*>(&n), 4);
      out.write(reinterpret_cast<const char*>(features.data()), static_cast<std::streamsize>(n * sizeof(ModelFeature)));
    }
    if (!out) {
      std::error_code ec;
      std::filesystem::remove(temp, ec);
      return;  // an unwritable folder: work without the cache
    }
  }
  std::error_code ec;
  std::filesystem::rename(temp, path, ec);
  if (ec) std::filesystem::remove(temp, ec);
}

std::optional<ViewModel> LoadViewModel(const std::filesystem::path& path, std::size_t classes) {
  std::ifstream in(path, std::ios::binary);
  char magic[8];
  std::uint32_t count = 0;
  if (!in.read(magic, 8) || std::memcmp(magic, kViewModelMagic, 8) != 0) return std::nullopt;
  if (!in.read(reinterpret_cast<char*>(&count), 4) || count != classes) return std::nullopt;
  ViewModel model(classes);
  for (auto& features : model) {
    std::uint32_t n = 0;
    if (!in.read(reinterpret_cast<char*>(&n), 4) || n > kMaxCachedFeaturesPerClass) return std::nullopt;
    features.resize(n);
    if (!in.read(reinterpret_cast<char*>(features.data()), static_cast<std::streamsize>(n * sizeof(ModelFeature))))
      return std::nullopt;
  }
  return model;
}

ViewModel LoadOrBuildViewModel(const sim::ObjectDatabase& db, const RecognizerConfig& config, cv::SIFT& sift) {
  const std::filesystem::path cache = ViewModelCachePath(db, config);
  if (auto cached = LoadViewModel(cache, db.classes().size())) return std::move(*cached);
  ViewModel model = BuildViewModel(db, config.training_views, sift);
  SaveViewModel(cache, model);
  return model;
}

std::string ViewModelKey(const sim::ObjectDatabase& db, const RecognizerConfig& config) {
  std::ostringstream key;
  key << std::hex << db.content_hash() << std::dec << "-v" << config.training_views << "-c"
      << config.sift_contrast_threshold << "-m" << kViewModelVersion;
  return key.str();
}

std::filesystem::path ViewModelCachePath(const sim::ObjectDatabase& db, const RecognizerConfig& config) {
  return db.dir() / ("recognizer-views-" + ViewModelKey(db, config) + ".bin");
}

std::optional<Eigen::Vector2d> PatchChroma(const sim::ImageU8& rgb, double x, double y) {
  const int cx = static_cast<int>(std::lround(x)), cy = static_cast<int>(std::lround(y));
  double s[3] = {0, 0, 0};
  int n = 0;
  for (int dy = -kChromaPatchHalfSize_px; dy <= kChromaPatchHalfSize_px; ++dy)
    for (int dx = -kChromaPatchHalfSize_px; dx <= kChromaPatchHalfSize_px; ++dx) {
      const int px = cx + dx, py = cy + dy;
      if (px < 0 || py < 0 || px >= rgb.width || py >= rgb.height) continue;
      for (int c = 0; c < 3; ++c) s[c] += rgb.at(px, py, c);
      ++n;
    }
  if (n == 0) return std::nullopt;
  const double total = s[0] + s[1] + s[2];
  if (total < kMinChromaBrightness * n) return std::nullopt;
  return Eigen::Vector2d(s[0] / total, s[1] / total);
}

}  // namespace nextview::recognizer
