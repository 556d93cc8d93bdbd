#include "components/recognizer/recognizer.hpp"

#include <unistd.h>

#include <opencv2/core.hpp>
#include <opencv2/features2d.hpp>
#include <opencv2/flann.hpp>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <limits>
#include <map>
#include <numeric>
#include <optional>
#include <random>
#include <set>
#include <sstream>
#include <string>

#include "common/estimation/errors.hpp"
#include "common/estimation/geometry.hpp"
#include "common/estimation/pose.hpp"
#include "common/perception/visibility.hpp"
#include "common/sim/renderer.hpp"
#include "common/sim/scene.hpp"

namespace nextview::recognizer {
namespace {

using Clock = std::chrono::steady_clock;
double Ms(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double, std::milli>(b - a).count(); }

/// One left keypoint that found its right partner: pixel, disparity, 3D point (left optical).
struct StereoPoint {
  double u{0}, v{0}, d{0};
  bool has_depth{true};  ///< false: a left keypoint without a right partner (image position only)
  Eigen::Vector3d p_camera_m{Eigen::Vector3d::Zero()};
  int left_index{0};
};

/// Left keypoints without a stereo partner count as inliers by image position alone (raises
/// recall: about a third of the object keypoints find no right partner).
constexpr bool kUseFlatKeypoints = true;

/// A putative point <-> model feature correspondence of one class.
struct Correspondence {
  int point{0};
  int feature{0};
};

/// A RANSAC result of one class.
struct Candidate {
  int class_index{0};
  Eigen::Isometry3d X_camera_object{Eigen::Isometry3d::Identity()};
  std::vector<Correspondence> inliers;  // one per point
};

cv::Mat Wrap(const sim::ImageU8& image) {
  return cv::Mat(image.height, image.width, image.channels == 3 ? CV_8UC3 : CV_8UC1,
                 const_cast<std::uint8_t*>(image.data.data()));
}

/// Disparity (px, sub-pixel) of the left pixel (u, v) by normalised cross-correlation of its
/// (2 half + 1)^2 patch along the same row of the right image, or nothing when the best
/// correlation is below `min_ncc`, not `margin` above every one 2 px or more from it (a
/// repeated texture), at the search range's end, or the patch is flat.
std::optional<double> PatchDisparity(const cv::Mat& left, const cv::Mat& right, int u, int v, double min_d,
                                     double max_d, int half, double min_ncc, double margin) {
  if (v - half < 0 || v + half >= left.rows || u - half < 0 || u + half >= left.cols) return std::nullopt;
  const int d_lo = std::max(0, static_cast<int>(std::ceil(min_d)));
  const int d_hi = std::min(u - half, static_cast<int>(std::floor(max_d)));
  if (d_hi - d_lo < 2) return std::nullopt;
  const int side = 2 * half + 1, n = side * side;
  std::vector<double> l(static_cast<std::size_t>(n));
  double mean = 0;
  for (int y = 0; y < side; ++y)
    for (int x = 0; x < side; ++x) {
      const double a = left.at<std::uint8_t>(v - half + y, u - half + x);
      l[static_cast<std::size_t>(y * side + x)] = a;
      mean += a;
    }
  mean /= n;
  double l_norm = 0;
  for (double& a : l) {
    a -= mean;
    l_norm += a * a;
  }
  if (l_norm < n * 4.0) return std::nullopt;  // grey-level spread under 2: nothing to correlate
  std::vector<double> ncc(static_cast<std::size_t>(d_hi - d_lo + 1));
  for (int d = d_lo; d <= d_hi; ++d) {
    double sr = 0, srr = 0, slr = 0;
    for (int y = 0; y < side; ++y) {
      const std::uint8_t* row = right.ptr<std::uint8_t>(v - half + y) + (u - d - half);
      const double* lr = &l[static_cast<std::size_t>(y * side)];
      for (int x = 0; x < side; ++x) {
        const double r = row[x];
        sr += r;
        srr += r * r;
        slr += lr[x] * r;  // l has zero mean: sum l (r - mean r) = sum l r
      }
    }
    const double r_norm = srr - sr * sr / n;
    ncc[static_cast<std::size_t>(d - d_lo)] = r_norm > 1e-9 ? slr / std::sqrt(l_norm * r_norm) : -1.0;
  }
  const auto best_it = std::max_element(ncc.begin(), ncc.end());
  const int best = static_cast<int>(best_it - ncc.begin());
  if (*best_it < min_ncc || best == 0 || best + 1 == static_cast<int>(ncc.size())) return std::nullopt;
  for (int k = 0; k < static_cast<int>(ncc.size()); ++k)
    if (std::abs(k - best) >= 2 && ncc[static_cast<std::size_t>(k)] > *best_it - margin) return std::nullopt;
  // Parabola through the peak and its neighbours.
  const double a = ncc[static_cast<std::size_t>(best - 1)], b = *best_it, c = ncc[static_cast<std::size_t>(best + 1)];
  const double denominator = a - 2 * b + c;
  const double offset = denominator < 0 ? std::clamp(0.5 * (a - c) / denominator, -0.5, 0.5) : 0.0;
  return d_lo + best + offset;
}

/// Rigid transform taking `from` onto `to` in the least-squares sense (Kabsch/Umeyama, no scale).
Eigen::Isometry3d FitRigid(const std::vector<Eigen::Vector3d>& from, const std::vector<Eigen::Vector3d>& to) {
  const std::size_t n = from.size();
  Eigen::Vector3d mf = Eigen::Vector3d::Zero(), mt = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < n; ++i) {
    mf += from[i];
    mt += to[i];
  }
  mf /= static_cast<double>(n);
  mt /= static_cast<double>(n);
  Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
  for (std::size_t i = 0; i < n; ++i) H += (from[i] - mf) * (to[i] - mt).transpose();
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(H, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d D = Eigen::Matrix3d::Identity();
  if ((svd.matrixV() * svd.matrixU().transpose()).determinant() < 0) D(2, 2) = -1;
  const Eigen::Matrix3d R = svd.matrixV() * D * svd.matrixU().transpose();
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = R;
  X.translation() = mt - R * mf;
  return X;
}

Eigen::Matrix3d Skew(const Eigen::Vector3d& w) {
  Eigen::Matrix3d S;
  S << 0, -w.z(), w.y(), w.z(), 0, -w.x(), -w.y(), w.x(), 0;
  return S;
}

/// Chromaticity (r, g) / (r + g + b) of a small patch around (x, y); nullopt when too dark.
bool PatchChroma(const sim::ImageU8& rgb, double x, double y, Eigen::Vector2d& chroma) {
  const int cx = static_cast<int>(std::lround(x)), cy = static_cast<int>(std::lround(y));
  double s[3] = {0, 0, 0};
  int n = 0;
  for (int dy = -1; dy <= 1; ++dy)
    for (int dx = -1; dx <= 1; ++dx) {
      const int px = cx + dx, py = cy + dy;
      if (px < 0 || py < 0 || px >= rgb.width || py >= rgb.height) continue;
      for (int c = 0; c < 3; ++c) s[c] += rgb.at(px, py, c);
      ++n;
    }
  if (n == 0) return false;
  const double total = s[0] + s[1] + s[2];
  if (total < 60.0 * n) return false;  // too dark: chromaticity is mostly noise
  chroma = Eigen::Vector2d(s[0] / total, s[1] / total);
  return true;
}

/// Where one feature of the recognizer's model sits on its object, and its colour.
struct ModelPoint {
  Eigen::Vector3f p_object_m{0, 0, 0};
  Eigen::Vector3f n_object{0, 0, 1};
  Eigen::Vector2f chroma{-1, -1};  ///< (r, g) / (r + g + b) in the training view; < 0: too dark
};
/// One feature of the recognizer's model: learnt from a rendered training view, so it sees
/// the object as the camera does (scale, mipmapping, shading, noise). OpenCV's SIFT
/// descriptor entries are whole numbers 0-255, so a byte each holds them exactly (the cache
/// file is a quarter of the float size).
struct ModelFeature {
  ModelPoint point;
  std::array<std::uint8_t, 128> descriptor{};
};
static_assert(sizeof(ModelFeature) == 160, "written to the cache file as is");

/// Outward normal of the class's shape at a surface point (object frame).
Eigen::Vector3f NormalAt(const estimation::ObjectShape& shape, const Eigen::Vector3d& p) {
  if (shape.kind == estimation::ObjectShape::Kind::kBox) {
    int axis = 0;
    double best = -1;
    for (int i = 0; i < 3; ++i) {
      const double r = std::abs(p(i)) / std::max(shape.half_extents_m(i), 1e-6);
      if (r > best) {
        best = r;
        axis = i;
      }
    }
    Eigen::Vector3f n = Eigen::Vector3f::Zero();
    n(axis) = p(axis) >= 0 ? 1.f : -1.f;
    return n;
  }
  if (std::abs(p.z()) > shape.height_m / 2 - 0.003) return {0, 0, p.z() >= 0 ? 1.f : -1.f};
  const Eigen::Vector2d radial(p.x(), p.y());
  if (radial.norm() < 1e-6) return {0, 0, 1};
  return Eigen::Vector3f(static_cast<float>(p.x() / radial.norm()), static_cast<float>(p.y() / radial.norm()), 0.f);
}

/// Bumped whenever BuildViewModel changes what it produces (part of the cache file name).
constexpr int kViewModelVersion = 3;
constexpr char kViewModelMagic[8] = {'N', 'V', 'R', 'V', 'I', 'E', 'W', '2'};

/// Renders every class alone from `views` directions of a Fibonacci sphere (object rotated,
/// camera above the table), runs SIFT, and lifts each keypoint that lies well inside the
/// object's silhouette to the object frame through the rendered depth.
std::vector<std::vector<ModelFeature>> BuildViewModel(const sim::ObjectDatabase& db, int views, cv::SIFT& sift) {
  sim::Renderer renderer(db);
  const sim::StereoCameraConfig camera;
  const auto K = camera.Intrinsics();
  const auto& classes = db.classes();
  std::vector<std::vector<ModelFeature>> model(classes.size());
  const Eigen::Vector3d centre(0, 0, 0.35);
  for (std::size_t c = 0; c < classes.size(); ++c) {
    const auto& cls = classes[c];
    sim::Scene scene;
    sim::SceneObject object;
    object.class_name = cls.name;
    object.class_id = cls.id;
    scene.objects.push_back(object);
    for (int v = 0; v < views; ++v) {
      // Direction v of a Fibonacci sphere, seen from the camera: rotate the object so that
      // this object-frame direction points at a camera 45 degrees above it, rolled by v.
      const double golden = estimation::kPi * (3.0 - std::sqrt(5.0));
      const double z = 1.0 - 2.0 * (v + 0.5) / views, r = std::sqrt(std::max(0.0, 1 - z * z));
      const Eigen::Vector3d d_object(r * std::cos(golden * v), r * std::sin(golden * v), z);
      const double distance = (v % 3 == 0) ? 0.55 : (v % 3 == 1 ? 0.8 : 1.1);
      const Eigen::Vector3d to_camera = Eigen::Vector3d(1, 0, 1).normalized();
      const Eigen::Quaterniond align = Eigen::Quaterniond::FromTwoVectors(d_object, to_camera);
      const Eigen::AngleAxisd roll(1.3 * v, to_camera);
      scene.objects[0].X_world_object = Eigen::Translation3d(centre) * (roll * align);
      const Eigen::Isometry3d X_world_camera = sim::LookAt(centre + distance * to_camera, centre);
      const sim::RenderedView view =
          renderer.Render(scene, X_world_camera, camera, 77 + static_cast<std::uint64_t>(v) * 131 + cls.id);
      const sim::ImageU8 grey = ToGrey(view.rgb);
      // SIFT on the object's bounding box only (the table around it is never kept).
      int x0 = K.width, y0 = K.height, x1 = -1, y1 = -1;
      for (int y = 0; y < K.height; ++y)
        for (int x = 0; x < K.width; ++x)
          if (view.instance_id.at(x, y) == 1) {
            x0 = std::min(x0, x);
            y0 = std::min(y0, y);
            x1 = std::max(x1, x);
            y1 = std::max(y1, y);
          }
      if (x1 < 0) continue;
      const cv::Rect box =
          cv::Rect(cv::Point(x0 - 16, y0 - 16), cv::Point(x1 + 17, y1 + 17)) & cv::Rect(0, 0, K.width, K.height);
      std::vector<cv::KeyPoint> keypoints;
      cv::Mat descriptors;
      sift.detectAndCompute(Wrap(grey)(box), cv::noArray(), keypoints, descriptors);
      for (auto& kp : keypoints) kp.pt += cv::Point2f(static_cast<float>(box.x), static_cast<float>(box.y));
      const Eigen::Isometry3d X_object_camera = scene.objects[0].X_world_object.inverse() * X_world_camera;
      for (std::size_t k = 0; k < keypoints.size(); ++k) {
        const int x = static_cast<int>(std::lround(keypoints[k].pt.x)),
                  y = static_cast<int>(std::lround(keypoints[k].pt.y));
        // well inside the silhouette: the descriptor holds no background
        const int margin = std::max(2, static_cast<int>(keypoints[k].size * 0.5));
        bool inside = true;
        for (int dy = -margin; dy <= margin && inside; dy += margin)
          for (int dx = -margin; dx <= margin && inside; dx += margin) {
            const int px = x + dx, py = y + dy;
            inside = px >= 0 && py >= 0 && px < K.width && py < K.height && view.instance_id.at(px, py) == 1;
          }
        if (!inside) continue;
        const double depth = view.depth_m.at(x, y);
        if (!(depth > 0)) continue;
        const Eigen::Vector3d p_camera((keypoints[k].pt.x - K.cx) * depth / K.fx,
                                       (keypoints[k].pt.y - K.cy) * depth / K.fy, depth);
        const Eigen::Vector3d p_object = X_object_camera * p_camera;
        ModelFeature f;
        f.point.p_object_m = p_object.cast<float>();
        f.point.n_object = NormalAt(cls.shape, p_object);
        // keep features on surfaces facing the camera well: oblique ones are unstable
        const Eigen::Vector3d n_camera = X_object_camera.linear().transpose() * f.point.n_object.cast<double>();
        if (n_camera.dot(-p_camera.normalized()) < 0.3) continue;
        Eigen::Vector2d chroma;
        if (PatchChroma(view.rgb, keypoints[k].pt.x, keypoints[k].pt.y, chroma)) f.point.chroma = chroma.cast<float>();
        const float* row = descriptors.ptr<float>(static_cast<int>(k));
        for (int j = 0; j < 128; ++j)
          f.descriptor[static_cast<std::size_t>(j)] =
              static_cast<std::uint8_t>(std::clamp(std::lround(row[j]), 0L, 255L));
        model[c].push_back(f);
      }
    }
  }
  return model;
}

void SaveViewModel(const std::filesystem::path& path, const std::vector<std::vector<ModelFeature>>& model) {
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

bool LoadViewModel(const std::filesystem::path& path, std::size_t classes,
                   std::vector<std::vector<ModelFeature>>& model) {
  std::ifstream in(path, std::ios::binary);
  char magic[8];
  std::uint32_t count = 0;
  if (!in.read(magic, 8) || std::memcmp(magic, kViewModelMagic, 8) != 0) return false;
  if (!in.read(reinterpret_cast<char*>(&count), 4) || count != classes) return false;
  model.assign(classes, {});
  for (auto& features : model) {
    std::uint32_t n = 0;
    if (!in.read(reinterpret_cast<char*>(&n), 4) || n > 10'000'000) return false;
    features.resize(n);
    if (!in.read(reinterpret_cast<char*>(features.data()), static_cast<std::streamsize>(n * sizeof(ModelFeature))))
      return false;
  }
  return true;
}

/// What the feature model depends on: database content, views, SIFT threshold, builder.
std::string ViewModelKey(const sim::ObjectDatabase& db, const RecognizerConfig& config) {
  std::ostringstream key;
  key << std::hex << db.content_hash() << std::dec << "-v" << config.training_views << "-c"
      << config.sift_contrast_threshold << "-m" << kViewModelVersion;
  return key.str();
}

}  // namespace

std::filesystem::path ViewModelCachePath(const sim::ObjectDatabase& db, const RecognizerConfig& config) {
  return db.dir() / ("recognizer-views-" + ViewModelKey(db, config) + ".bin");
}

std::filesystem::path IndexCachePath(const sim::ObjectDatabase& db, const RecognizerConfig& config) {
  // The index belongs to one feature model: named by the model's key.
  return db.dir() / ("flann-" + ViewModelKey(db, config) + "-t" + std::to_string(config.flann_trees) + ".bin");
}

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
  cv::Mat descriptors;                          // all database features, float, one row each
  std::vector<int> row_class;                   // row -> class index
  std::vector<int> row_feature;                 // row -> feature index in that class
  std::vector<int> class_group;                 // class index -> print group (family, or the class alone)
  std::vector<std::vector<int>> group_members;  // print group -> class indices
  std::vector<std::vector<ModelPoint>> model;   // per class, learnt from rendered views (descriptors: rows above)
  std::unique_ptr<cv::flann::Index> index;
  bool cached{false};
};

Recognizer::Recognizer(const sim::ObjectDatabase& db, perception::MeasurementModel model, RecognizerConfig config)
    : db_(db), model_(std::move(model)), config_(config), impl_(std::make_unique<Impl>()) {
  config_.Validate();
  const auto& classes = db_.classes();
  std::map<std::string, int> family_group;
  impl_->class_group.resize(classes.size());
  for (std::size_t c = 0; c < classes.size(); ++c) {
    int group;
    if (classes[c].family.empty()) {
      group = static_cast<int>(impl_->group_members.size());
      impl_->group_members.emplace_back();
    } else {
      auto [it, inserted] = family_group.try_emplace(classes[c].family, static_cast<int>(impl_->group_members.size()));
      if (inserted) impl_->group_members.emplace_back();
      group = it->second;
    }
    impl_->class_group[c] = group;
    impl_->group_members[static_cast<std::size_t>(group)].push_back(static_cast<int>(c));
  }
  // The feature model, learnt from rendered views of every class and cached by the
  // database's content hash (the database's own atlas features match rendered views poorly:
  // at table distances the camera sees the prints at a third of the atlas resolution).
  impl_->sift = cv::SIFT::create(0, 3, config_.sift_contrast_threshold);
  const std::filesystem::path model_cache = ViewModelCachePath(db_, config_);
  std::vector<std::vector<ModelFeature>> features_by_class;
  if (!LoadViewModel(model_cache, classes.size(), features_by_class)) {
    features_by_class = BuildViewModel(db_, config_.training_views, *impl_->sift);
    SaveViewModel(model_cache, features_by_class);
  }

  std::size_t rows = 0;
  for (const auto& features : features_by_class) rows += features.size();
  if (rows < 2) throw sim::DatabaseError(db_.dir().string() + ": the object database has no features");
  impl_->descriptors.create(static_cast<int>(rows), 128, CV_32F);
  impl_->row_class.reserve(rows);
  impl_->row_feature.reserve(rows);
  int row = 0;
  for (std::size_t c = 0; c < classes.size(); ++c)
    for (std::size_t f = 0; f < features_by_class[c].size(); ++f, ++row) {
      std::copy(features_by_class[c][f].descriptor.begin(), features_by_class[c][f].descriptor.end(),
                impl_->descriptors.ptr<float>(row));
      impl_->row_class.push_back(static_cast<int>(c));
      impl_->row_feature.push_back(static_cast<int>(f));
    }
  impl_->model.resize(classes.size());
  for (std::size_t c = 0; c < classes.size(); ++c) {
    impl_->model[c].reserve(features_by_class[c].size());
    for (const auto& f : features_by_class[c]) impl_->model[c].push_back(f.point);
  }
  features_by_class = {};  // the descriptors live on in the matrix above

  const cv::flann::KDTreeIndexParams params(config_.flann_trees);
  const std::filesystem::path cache = IndexCachePath(db_, config_);
  if (config_.cache_index && std::filesystem::exists(cache)) {
    try {
      impl_->index = std::make_unique<cv::flann::Index>();
      if (impl_->index->load(impl_->descriptors, cache.string())) impl_->cached = true;
    } catch (const cv::Exception&) {
      impl_->cached = false;
    }
  }
  if (!impl_->cached) {
    // FLANN's randomised trees draw from rand(): seed it so every build is the same index.
    std::srand(2010);
    impl_->index = std::make_unique<cv::flann::Index>(impl_->descriptors, params, cvflann::FLANN_DIST_L2);
    if (config_.cache_index) {
      // Written aside and renamed: a reader never sees half a file, concurrent writers agree.
      const std::filesystem::path temp = cache.string() + ".tmp" + std::to_string(::getpid());
      try {
        impl_->index->save(temp.string());
        std::error_code ec;
        std::filesystem::rename(temp, cache, ec);
        if (ec) std::filesystem::remove(temp, ec);
      } catch (const cv::Exception&) {
        std::error_code ec;
        std::filesystem::remove(temp, ec);  // a read-only database folder: work without the cache
      }
    }
  }
}

Recognizer::~Recognizer() = default;

bool Recognizer::index_was_cached() const { return impl_->cached; }

std::vector<RecognizedObject> Recognizer::Recognize(const sim::ImageU8& left_grey, const sim::ImageU8& right_grey,
                                                    const sim::ImageU8* left_rgb, const StereoCalibration& calibration,
                                                    const Eigen::Isometry3d& X_world_camera, RecognizeTiming* timing) {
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

  RecognizeTiming t;
  const auto t0 = Clock::now();
  // --- features
  std::vector<cv::KeyPoint> kl, kr;
  cv::Mat dl, dr;
  impl_->sift->detectAndCompute(Wrap(left_grey), cv::noArray(), kl, dl);
  impl_->sift->detectAndCompute(Wrap(right_grey), cv::noArray(), kr, dr);
  t.left_keypoints = static_cast<int>(kl.size());
  t.right_keypoints = static_cast<int>(kr.size());
  const auto t1 = Clock::now();

  // --- stereo: per left keypoint the best right keypoint on the same row, ratio-tested
  const double fb = K.fx * calibration.baseline_m;
  // The point of a left pixel (u, v) at disparity d, camera frame.
  const auto Triangulate = [&](StereoPoint& p) {
    const double Z = fb / p.d;
    p.p_camera_m = Eigen::Vector3d((p.u - K.cx) * Z / K.fx, (p.v - K.cy) * Z / K.fy, Z);
  };
  std::vector<std::vector<int>> rows(static_cast<std::size_t>(K.height));
  for (std::size_t j = 0; j < kr.size(); ++j) {
    const int r = std::clamp(static_cast<int>(std::lround(kr[j].pt.y)), 0, K.height - 1);
    rows[static_cast<std::size_t>(r)].push_back(static_cast<int>(j));
  }
  std::vector<StereoPoint> points;
  points.reserve(kl.size());
  const int row_span = static_cast<int>(std::ceil(config_.stereo_row_tolerance_px)) + 1;
  for (std::size_t i = 0; i < kl.size(); ++i) {
    const double ul = kl[i].pt.x, vl = kl[i].pt.y;
    const int r0 = static_cast<int>(std::lround(vl));
    double best = std::numeric_limits<double>::infinity(), second = best;
    int best_j = -1;
    const float* a = dl.ptr<float>(static_cast<int>(i));
    for (int r = std::max(0, r0 - row_span); r <= std::min(K.height - 1, r0 + row_span); ++r)
      for (int j : rows[static_cast<std::size_t>(r)]) {
        const double d = ul - kr[static_cast<std::size_t>(j)].pt.x;
        if (d < config_.min_disparity_px || d > config_.max_disparity_px) continue;
        if (std::abs(kr[static_cast<std::size_t>(j)].pt.y - vl) > config_.stereo_row_tolerance_px) continue;
        const float* b = dr.ptr<float>(j);
        double dist = 0;
        for (int k = 0; k < 128; ++k) {
          const double e = a[k] - b[k];
          dist += e * e;
        }
        if (dist < best) {
          second = best;
          best = dist;
          best_j = j;
        } else if (dist < second) {
          second = dist;
        }
      }
    if (best_j < 0 || best >= config_.stereo_ratio * config_.stereo_ratio * second) continue;
    StereoPoint p;
    p.u = ul;
    p.v = (vl + kr[static_cast<std::size_t>(best_j)].pt.y) / 2;
    p.d = ul - kr[static_cast<std::size_t>(best_j)].pt.x;
    Triangulate(p);
    p.left_index = static_cast<int>(i);
    points.push_back(p);
  }
  t.triangulated = static_cast<int>(points.size());
  // Left keypoints without a right partner still count as inliers by their image position
  // (a pose is sampled from triangulated points only).
  if (kUseFlatKeypoints) {
    std::vector<char> paired(kl.size(), 0);
    for (const auto& p : points) paired[static_cast<std::size_t>(p.left_index)] = 1;
    for (std::size_t i = 0; i < kl.size(); ++i) {
      if (paired[i]) continue;
      StereoPoint p;
      p.u = kl[i].pt.x;
      p.v = kl[i].pt.y;
      p.has_depth = false;
      p.left_index = static_cast<int>(i);
      points.push_back(p);
    }
  }
  const auto t2 = Clock::now();

  // --- database matching: ratio test against the nearest feature of ANOTHER print group,
  // since look-alike family members (identical prints) and a symmetric object's repeated
  // print give several equally near features that are all right.
  const auto& classes = db_.classes();
  std::vector<std::vector<Correspondence>> by_class(classes.size());
  if (!points.empty()) {
    cv::Mat query(static_cast<int>(points.size()), 128, CV_32F);
    for (std::size_t i = 0; i < points.size(); ++i) dl.row(points[i].left_index).copyTo(query.row(static_cast<int>(i)));
    const int k = std::min(config_.knn, impl_->descriptors.rows);
    cv::Mat indices(query.rows, k, CV_32S), dists(query.rows, k, CV_32F);
    // Queries are independent: split them over OpenCV's threads (its FLANN keeps a search
    // heap per thread), the same neighbours whatever the split.
    const cv::flann::SearchParams search(config_.flann_checks);
    const int chunks = std::clamp(cv::getNumThreads(), 1, std::max(1, query.rows / 64));
    cv::parallel_for_(cv::Range(0, chunks), [&](const cv::Range& range) {
      for (int c = range.start; c < range.end; ++c) {
        const int row0 = query.rows * c / chunks, row1 = query.rows * (c + 1) / chunks;
        if (row1 <= row0) continue;
        cv::Mat chunk_indices = indices.rowRange(row0, row1), chunk_dists = dists.rowRange(row0, row1);
        impl_->index->knnSearch(query.rowRange(row0, row1), chunk_indices, chunk_dists, k, search);
      }
    });
    const double ratio2 = config_.match_ratio * config_.match_ratio;
    const double max_d2 = config_.max_descriptor_distance * config_.max_descriptor_distance;
    for (int i = 0; i < query.rows; ++i) {
      const int* idx = indices.ptr<int>(i);
      const float* dd = dists.ptr<float>(i);
      if (idx[0] < 0) continue;
      const int g0 = impl_->class_group[static_cast<std::size_t>(impl_->row_class[static_cast<std::size_t>(idx[0])])];
      double other = std::numeric_limits<double>::infinity();
      for (int j = 1; j < k; ++j) {
        if (idx[j] < 0) break;
        if (impl_->class_group[static_cast<std::size_t>(impl_->row_class[static_cast<std::size_t>(idx[j])])] != g0) {
          other = dd[j];
          break;
        }
      }
      // With the ratio test on (match_ratio < 1) a query whose nearest feature of another print
      // is about as near is ambiguous and dropped; either way only near features count.
      double limit = max_d2;
      if (config_.match_ratio < 1.0) {
        if (!(dd[0] < ratio2 * other)) continue;
        limit = std::min(limit, ratio2 * other);
      }
      bool any = false;
      for (int j = 0; j < k; ++j) {
        if (idx[j] < 0 || dd[j] > limit) break;
        const int c = impl_->row_class[static_cast<std::size_t>(idx[j])];
        by_class[static_cast<std::size_t>(c)].push_back({i, impl_->row_feature[static_cast<std::size_t>(idx[j])]});
        any = true;
      }
      t.database_matches += any;
    }
  }
  // --- depth for matched left keypoints without a right partner (SIFT often finds the
  // keypoint in one image only): patch correlation along the row.
  if (config_.patch_half_size_px > 0) {
    std::vector<char> matched(points.size(), 0);
    for (const auto& corr : by_class)
      for (const auto& c : corr) matched[static_cast<std::size_t>(c.point)] = 1;
    const cv::Mat left = Wrap(left_grey), right = Wrap(right_grey);
    for (std::size_t i = 0; i < points.size(); ++i) {
      StereoPoint& p = points[i];
      if (!matched[i] || p.has_depth) continue;
      const auto d = PatchDisparity(left, right, static_cast<int>(std::lround(p.u)), static_cast<int>(std::lround(p.v)),
                                    config_.min_disparity_px, config_.max_disparity_px, config_.patch_half_size_px,
                                    config_.patch_min_ncc, config_.patch_unique_margin);
      if (!d) continue;
      p.d = *d;
      p.has_depth = true;
      Triangulate(p);
      ++t.patch_depths;
    }
  }
  const auto t3 = Clock::now();

  // --- pose: RANSAC per class in pixel/disparity space, refined by Gauss-Newton on inliers
  auto residual_ok = [&](const Eigen::Isometry3d& X, const ModelPoint& f, const StereoPoint& p) {
    const Eigen::Vector3d q = X * f.p_object_m.cast<double>();
    if (q.z() <= 1e-3) return false;
    const Eigen::Vector3d n = X.linear() * f.n_object.cast<double>();
    if (n.dot(-q) <= 0) return false;  // the feature faces away: not what was seen
    const double u = K.fx * q.x() / q.z() + K.cx, v = K.fy * q.y() / q.z() + K.cy, d = fb / q.z();
    if (!p.has_depth) return std::abs(u - p.u) < config_.inlier_px && std::abs(v - p.v) < config_.inlier_px;
    return std::abs(u - p.u) < config_.inlier_px && std::abs(v - p.v) < config_.inlier_px &&
           std::abs(d - p.d) < config_.inlier_disparity_px;
  };
  auto collect_inliers = [&](const Eigen::Isometry3d& X, const std::vector<ModelPoint>& feats,
                             const std::vector<Correspondence>& corr) {
    std::vector<Correspondence> inl;
    std::vector<char> used(points.size(), 0);
    for (const auto& c : corr) {
      if (used[static_cast<std::size_t>(c.point)]) continue;
      if (residual_ok(X, feats[static_cast<std::size_t>(c.feature)], points[static_cast<std::size_t>(c.point)])) {
        used[static_cast<std::size_t>(c.point)] = 1;
        inl.push_back(c);
      }
    }
    return inl;
  };
  // With `turn_about`, the rotation is only about that camera-frame axis (4 dof: a fit resting
  // on a face keeps its axis vertical); without, 6 dof.
  auto refine = [&](Eigen::Isometry3d X, const std::vector<ModelPoint>& feats, const std::vector<Correspondence>& inl,
                    const Eigen::Vector3d* turn_about = nullptr) {
    // Gauss-Newton on (u, v, d) residuals: stereo depth is far noisier than the image
    // position, which a 3D least-squares fit would weigh equally.
    const double sd = 1.4;  // disparity = difference of two positions
    Eigen::Matrix<double, 6, 6> basis = Eigen::Matrix<double, 6, 6>::Identity();
    int dof = 6;
    if (turn_about) {
      basis.setZero();
      basis.topLeftCorner<3, 3>().setIdentity();
      basis.block<3, 1>(3, 3) = *turn_about;
      dof = 4;
    }
    for (int iteration = 0; iteration < 6; ++iteration) {
      Eigen::Matrix<double, 6, 6> H = Eigen::Matrix<double, 6, 6>::Zero();
      Eigen::Matrix<double, 6, 1> g = Eigen::Matrix<double, 6, 1>::Zero();
      for (const auto& c : inl) {
        const auto& f = feats[static_cast<std::size_t>(c.feature)];
        const auto& p = points[static_cast<std::size_t>(c.point)];
        const Eigen::Vector3d q = X * f.p_object_m.cast<double>();
        const double z = q.z();
        if (z <= 1e-3) continue;
        Eigen::Matrix3d J_proj;  // d(u, v, d)/dq
        J_proj << K.fx / z, 0, -K.fx * q.x() / (z * z), 0, K.fy / z, -K.fy * q.y() / (z * z), 0, 0, -fb / (z * z);
        Eigen::Matrix<double, 3, 6> J_q;  // dq / d(dt, dw), left perturbation exp(dw) q + dt
        J_q.leftCols<3>() = Eigen::Matrix3d::Identity();
        J_q.rightCols<3>() = -Skew(q);
        Eigen::Matrix<double, 3, 6> J = J_proj * J_q;
        Eigen::Vector3d r(K.fx * q.x() / z + K.cx - p.u, K.fy * q.y() / z + K.cy - p.v, fb / z - p.d);
        J.row(2) /= sd;
        r(2) /= sd;
        if (!p.has_depth) {  // image position only
          J.row(2).setZero();
          r(2) = 0;
        }
        if (turn_about) J = J * basis;  // the free fit's basis is the identity
        H += J.transpose() * J;
        g += J.transpose() * r;
      }
      Eigen::Matrix<double, 6, 1> delta = Eigen::Matrix<double, 6, 1>::Zero();
      delta.head(dof) =
          -(H.topLeftCorner(dof, dof) + 1e-9 * Eigen::MatrixXd::Identity(dof, dof)).ldlt().solve(g.head(dof));
      delta = basis * delta;
      if (!delta.allFinite()) break;
      Eigen::Isometry3d D = Eigen::Isometry3d::Identity();
      D.linear() = estimation::RotationMatrixFromRotationVector(delta.tail<3>());
      D.translation() = delta.head<3>();
      X = D * X;
      if (delta.norm() < 1e-9) break;
    }
    return X;
  };

  // Objects rest on a face (on the table or on another object), so one object axis is
  // vertical. A fit from few features can tilt (a jar's stripes, a bowl's rim: 0.3-0.8 rad,
  // 15-30 mm off, with a covariance that believes it); refitted with the axis nearest to the
  // vertical made vertical, it keeps the fit when it explains most of the same features.
  const Eigen::Vector3d up_camera = X_world_camera.linear().transpose() * Eigen::Vector3d::UnitZ();
  auto rest_on_a_face = [&](Eigen::Isometry3d& X, std::vector<Correspondence>& inl,
                            const std::vector<ModelPoint>& feats, const std::vector<Correspondence>& corr) {
    Eigen::Vector3d axis = X.linear().col(0);
    for (int k = 1; k < 3; ++k)
      if (std::abs(X.linear().col(k).dot(up_camera)) > std::abs(axis.dot(up_camera))) axis = X.linear().col(k);
    if (axis.dot(up_camera) < 0) axis = -axis;
    if (std::acos(std::min(1.0, axis.dot(up_camera))) > config_.resting_max_tilt_rad) return;
    // Turned about the seen features' centre, so the surface that was fitted stays in place.
    Eigen::Vector3d centre = Eigen::Vector3d::Zero();
    for (const auto& c : inl) centre += X * feats[static_cast<std::size_t>(c.feature)].p_object_m.cast<double>();
    centre /= static_cast<double>(inl.size());
    const Eigen::Quaterniond turn = Eigen::Quaterniond::FromTwoVectors(axis, up_camera);
    Eigen::Isometry3d rested = Eigen::Isometry3d::Identity();
    rested.linear() = turn.toRotationMatrix() * X.linear();
    rested.translation() = turn * (X.translation() - centre) + centre;
    std::vector<Correspondence> rested_inl = collect_inliers(rested, feats, corr);
    for (int round = 0; round < 3 && rested_inl.size() >= 3; ++round) {
      rested = refine(rested, feats, rested_inl, &up_camera);
      rested_inl = collect_inliers(rested, feats, corr);
    }
    if (static_cast<int>(rested_inl.size()) < config_.min_inliers ||
        static_cast<double>(rested_inl.size()) < config_.resting_min_inlier_share * static_cast<double>(inl.size()))
      return;
    X = rested;
    inl = std::move(rested_inl);
  };

  std::vector<Candidate> candidates;
  for (std::size_t ci = 0; ci < classes.size(); ++ci) {
    auto corr = by_class[ci];
    if (static_cast<int>(corr.size()) < config_.min_inliers) continue;
    const auto& cls = classes[ci];
    const auto& feats = impl_->model[ci];
    std::mt19937_64 rng(config_.ransac_seed * 0x9E3779B97F4A7C15ull + cls.id);
    for (int instance = 0; instance < config_.max_instances_per_class; ++instance) {
      std::set<int> distinct;
      for (const auto& c : corr) distinct.insert(c.point);
      if (static_cast<int>(distinct.size()) < config_.min_inliers) break;
      std::vector<std::size_t> with_depth;  // RANSAC samples from triangulated points only
      for (std::size_t j = 0; j < corr.size(); ++j)
        if (points[static_cast<std::size_t>(corr[j].point)].has_depth) with_depth.push_back(j);
      if (with_depth.size() < 3) break;
      std::uniform_int_distribution<std::size_t> pick(0, with_depth.size() - 1);
      std::size_t best_count = 0;
      Eigen::Isometry3d best_X = Eigen::Isometry3d::Identity();
      const int needed = config_.ransac_iterations;
      int last_improvement = 0;
      // Guided sampling: the 2nd and 3rd correspondence are drawn among those geometrically
      // compatible with the 1st (as far apart in the scene as in the model, within the
      // object's size), so even a class with few right matches among many is found.
      const double diameter = 2.0 * cls.shape.BoundingRadius() + 0.01;
      auto compatible = [&](const Correspondence& a, const Correspondence& b) {
        if (a.point == b.point || a.feature == b.feature) return false;
        if (!points[static_cast<std::size_t>(a.point)].has_depth ||
            !points[static_cast<std::size_t>(b.point)].has_depth)
          return false;
        const Eigen::Vector3d& pa = points[static_cast<std::size_t>(a.point)].p_camera_m;
        const Eigen::Vector3d& pb = points[static_cast<std::size_t>(b.point)].p_camera_m;
        const double ds = (pa - pb).norm();
        if (ds < 0.008 || ds > diameter) return false;
        const double dm = (feats[static_cast<std::size_t>(a.feature)].p_object_m -
                           feats[static_cast<std::size_t>(b.feature)].p_object_m)
                              .cast<double>()
                              .norm();
        const double z = std::max(pa.z(), pb.z());
        return std::abs(dm - ds) < 0.003 + 1.5 * z * z / fb;
      };
      std::vector<std::vector<int>> neighbours(corr.size());
      std::vector<char> neighbours_done(corr.size(), 0);
      for (int it = 0; it < needed; ++it) {
        const std::size_t ia = with_depth[pick(rng)];
        if (!neighbours_done[ia]) {
          neighbours_done[ia] = 1;
          for (std::size_t j = 0; j < corr.size(); ++j)
            if (compatible(corr[ia], corr[j])) neighbours[ia].push_back(static_cast<int>(j));
        }
        const auto& na = neighbours[ia];
        if (na.size() < 2) continue;
        std::uniform_int_distribution<std::size_t> pick_n(0, na.size() - 1);
        const std::size_t ib = static_cast<std::size_t>(na[pick_n(rng)]);
        std::size_t ic = ib;
        for (int tries = 0; tries < 8 && ic == ib; ++tries) {
          const std::size_t cand = static_cast<std::size_t>(na[pick_n(rng)]);
          if (cand != ib && compatible(corr[ib], corr[cand])) ic = cand;
        }
        if (ic == ib) continue;
        const Correspondence s[3] = {corr[ia], corr[ib], corr[ic]};
        std::vector<Eigen::Vector3d> from(3), to(3);
        for (int a = 0; a < 3; ++a) {
          from[static_cast<std::size_t>(a)] = feats[static_cast<std::size_t>(s[a].feature)].p_object_m.cast<double>();
          to[static_cast<std::size_t>(a)] = points[static_cast<std::size_t>(s[a].point)].p_camera_m;
        }
        const Eigen::Isometry3d X = FitRigid(from, to);
        std::size_t count = 0;
        std::vector<char> used(points.size(), 0);
        for (const auto& c : corr) {
          if (used[static_cast<std::size_t>(c.point)]) continue;
          if (residual_ok(X, feats[static_cast<std::size_t>(c.feature)], points[static_cast<std::size_t>(c.point)])) {
            used[static_cast<std::size_t>(c.point)] = 1;
            ++count;
          }
        }
        if (count > best_count) {
          best_count = count;
          best_X = X;
          last_improvement = it;
        }
        // Stop once more samples stop helping (guided samples find a present object fast).
        if (it - last_improvement > config_.ransac_stall_iterations) break;
      }
      if (static_cast<int>(best_count) < config_.min_inliers) break;
      Eigen::Isometry3d X = best_X;
      std::vector<Correspondence> inl = collect_inliers(X, feats, corr);
      for (int round = 0; round < 3; ++round) {
        if (static_cast<int>(inl.size()) < 3) break;
        X = refine(X, feats, inl);
        inl = collect_inliers(X, feats, corr);
      }
      if (static_cast<int>(inl.size()) < config_.min_inliers) break;
      if (config_.resting_max_tilt_rad > 0) rest_on_a_face(X, inl, feats, corr);
      std::set<int> taken;
      for (const auto& c : inl) taken.insert(c.point);
      candidates.push_back({static_cast<int>(ci), X, inl});
      std::erase_if(corr, [&](const Correspondence& c) { return taken.count(c.point) > 0; });
    }
  }

  // --- competition: the candidate with the most inliers keeps the matches it shares;
  // a look-alike member at the same place joins it (same print, colour decides later).
  std::stable_sort(candidates.begin(), candidates.end(), [&](const Candidate& a, const Candidate& b) {
    if (a.inliers.size() != b.inliers.size()) return a.inliers.size() > b.inliers.size();
    return a.class_index < b.class_index;
  });
  struct Group {
    std::size_t primary;
    std::set<int> points;
  };
  std::vector<Group> groups;
  for (std::size_t ci = 0; ci < candidates.size(); ++ci) {
    const auto& c = candidates[ci];
    std::set<int> pts;
    for (const auto& x : c.inliers) pts.insert(x.point);
    bool absorbed = false;
    for (auto& g : groups) {
      const auto& p = candidates[g.primary];
      std::size_t shared = 0;
      for (int x : pts) shared += g.points.count(x);
      const bool same_place = (p.X_camera_object.translation() - c.X_camera_object.translation()).norm() < 0.03;
      const bool same_print = impl_->class_group[static_cast<std::size_t>(p.class_index)] ==
                              impl_->class_group[static_cast<std::size_t>(c.class_index)];
      // Solid objects do not interpenetrate: a weaker fit whose shape overlaps a stronger
      // one's by more than the pose noise (1 cm on every side) is a wrong pose mode of it
      // (a second instance on the print's repeated patches) or a confusion with it.
      const auto& shape_p = classes[static_cast<std::size_t>(p.class_index)].shape;
      const auto& shape_c = classes[static_cast<std::size_t>(c.class_index)].shape;
      const bool overlaps =
          estimation::ShapesIntersect(shape_p, estimation::PoseFromIsometry(p.X_camera_object), shape_c,
                                      estimation::PoseFromIsometry(c.X_camera_object), config_.overlap_shrink_m);
      if ((same_print && same_place) || overlaps || shared * 10 >= 3 * std::min(pts.size(), g.points.size())) {
        absorbed = true;  // a look-alike of this group, it lost the shared matches, or overlaps
        break;
      }
    }
    if (!absorbed) groups.push_back({ci, std::move(pts)});
  }

  // --- detections
  std::vector<RecognizedObject> objects;
  const perception::ViewGeometry view = perception::MakeViewGeometry(K, X_world_camera, config_);
  for (const auto& g : groups) {
    const Candidate& c = candidates[g.primary];
    const auto& primary = classes[static_cast<std::size_t>(c.class_index)];
    const Eigen::Isometry3d X_world_object = X_world_camera * c.X_camera_object;
    const double matched = static_cast<double>(c.inliers.size());

    // Class likelihoods: look-alike members by the chromaticity at the inlier features
    // (the grey print, all SIFT sees, is the same for every member).
    std::vector<int> members =
        impl_->group_members[static_cast<std::size_t>(impl_->class_group[static_cast<std::size_t>(c.class_index)])];
    std::vector<double> log_likelihood(members.size(), 0.0);
    if (members.size() > 1) {
      std::vector<std::pair<int, Eigen::Vector2d>> observed;  // inlier index, chroma
      if (left_rgb) {
        for (std::size_t k = 0; k < c.inliers.size(); ++k) {
          const auto& p = points[static_cast<std::size_t>(c.inliers[k].point)];
          Eigen::Vector2d chroma;
          if (PatchChroma(*left_rgb, p.u, p.v, chroma)) observed.emplace_back(static_cast<int>(k), chroma);
        }
      }
      if (!observed.empty()) {
        for (std::size_t m = 0; m < members.size(); ++m) {
          // Each member's own training colour at the model point nearest the primary's inlier.
          const auto& member_features = impl_->model[static_cast<std::size_t>(members[m])];
          double sum = 0;
          int n = 0;
          for (const auto& [k, chroma] : observed) {
            const Eigen::Vector3f p =
                impl_
                    ->model[static_cast<std::size_t>(c.class_index)]
                           [static_cast<std::size_t>(c.inliers[static_cast<std::size_t>(k)].feature)]
                    .p_object_m;
            double best = 0.004 * 0.004;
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
            sum += std::min(e2, 9.0 * config_.colour_sigma * config_.colour_sigma);  // robust: cap outliers
            ++n;
          }
          if (n == 0) continue;
          const double mean = sum / n;
          const double n_eff = std::min<double>(n, config_.colour_max_points);
          log_likelihood[m] = -n_eff * mean / (2.0 * config_.colour_sigma * config_.colour_sigma);
        }
      }
    }
    const double max_ll = *std::max_element(log_likelihood.begin(), log_likelihood.end());
    std::vector<double> prob(members.size());
    double total = 0;
    for (std::size_t m = 0; m < members.size(); ++m) total += prob[m] = std::exp(log_likelihood[m] - max_ll);
    for (auto& p : prob) p /= total;
    // drop the implausible members, renormalise
    total = 0;
    for (auto& p : prob) {
      if (p < config_.min_class_probability) p = 0;
      total += p;
    }

    RecognizedObject object;
    const Eigen::Vector3d p_world = X_world_object.translation();
    const Eigen::Vector3d r_world = estimation::RotationVectorFromRotationMatrix(X_world_object.rotation());
    const estimation::Matrix6d covariance = model_.CovarianceWorld(X_world_camera, p_world, r_world, matched);
    std::size_t best_m = 0;
    for (std::size_t m = 0; m < members.size(); ++m) {
      if (prob[m] <= 0) continue;
      estimation::MixtureComponent component;
      component.weight = prob[m] / total;
      component.class_id = classes[static_cast<std::size_t>(members[m])].id;
      component.gaussian.mean = estimation::MakePose(p_world, r_world);
      component.gaussian.covariance = covariance;
      object.detection.likelihood.components.push_back(component);
      if (prob[m] > prob[best_m]) best_m = m;
    }
    object.top_class = classes[static_cast<std::size_t>(members[best_m])].id;
    object.matched_features = static_cast<std::uint32_t>(c.inliers.size());
    object.expected_features =
        static_cast<std::uint32_t>(perception::VisibleFeatureIndices(primary, X_world_object, view).size());
    object.X_world_object = X_world_object;
    objects.push_back(std::move(object));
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
