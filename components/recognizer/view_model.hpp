#pragma once
/// @file
/// The recognizer's feature model, learnt the way the camera sees: every database class
/// rendered alone from `training_views` directions, SIFT on each view, each keypoint well
/// inside the silhouette lifted to the object frame through the rendered depth. Cached on
/// disk (ViewModelCachePath) by what it depends on. A stage of Recognizer (uses OpenCV).

#include <opencv2/features2d.hpp>

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "common/sim/database.hpp"
#include "common/sim/image.hpp"
#include "components/recognizer/recognizer_config.hpp"

namespace nextview::recognizer {

/// Entries of one SIFT descriptor.
inline constexpr int kSiftDescriptorSize = 128;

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
  std::array<std::uint8_t, kSiftDescriptorSize> descriptor{};
};
static_assert(sizeof(ModelFeature) == 160, "written to the cache file as is");

/// The features of every class, in the database's class order.
using ViewModel = std::vector<std::vector<ModelFeature>>;

/// Renders every class of `db` alone from `views` directions of a Fibonacci sphere (object
/// rotated, camera above the table), runs `sift`, and keeps each keypoint that lies well
/// inside the object's silhouette on a surface facing the camera. Deterministic.
ViewModel BuildViewModel(const sim::ObjectDatabase& db, int views, cv::SIFT& sift);

/// Writes `model` aside and renames it to `path` (a reader never sees half a file); an
/// unwritable folder leaves no file and no error (the recognizer works without the cache).
void SaveViewModel(const std::filesystem::path& path, const ViewModel& model);
/// The model in `path`, or nothing when the file is missing, malformed or not of `classes` classes.
std::optional<ViewModel> LoadViewModel(const std::filesystem::path& path, std::size_t classes);
/// The model from its cache (ViewModelCachePath), or built with `sift` and cached.
ViewModel LoadOrBuildViewModel(const sim::ObjectDatabase& db, const RecognizerConfig& config, cv::SIFT& sift);

/// What the feature model depends on (database content, views, SIFT threshold, builder
/// version): part of its and the FLANN index's cache file names.
std::string ViewModelKey(const sim::ObjectDatabase& db, const RecognizerConfig& config);

/// Chromaticity (r, g) / (r + g + b) of the 3 x 3 patch around pixel (x, y) of `rgb`, or
/// nothing when it is too dark for the colour to be more than noise.
std::optional<Eigen::Vector2d> PatchChroma(const sim::ImageU8& rgb, double x, double y);

}  // namespace nextview::recognizer
