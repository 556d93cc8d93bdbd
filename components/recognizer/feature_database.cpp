#include "components/recognizer/feature_database.hpp"

#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <limits>
#include <map>
#include <string>

#include "components/recognizer/recognizer.hpp"

namespace nextview::recognizer {
namespace {

/// FLANN's randomised trees draw from rand(): seeded with this, every build is the same index.
constexpr unsigned kFlannBuildSeed = 2010;
/// The knn search is split into chunks of at least this many queries, one per OpenCV thread.
constexpr int kMinQueriesPerThread = 64;

/// Moves the model's points and descriptors into `database`, one descriptor row per feature.
/// @throws sim::DatabaseError when the model has fewer than two features.
void AddViewModel(const sim::ObjectDatabase& db, ViewModel features_by_class, FeatureDatabase& database) {
  const auto& classes = db.classes();
  std::size_t rows = 0;
  for (const auto& features : features_by_class) rows += features.size();
  if (rows < 2) throw sim::DatabaseError(db.dir().string() + ": the object database has no features");
  database.descriptors.create(static_cast<int>(rows), kSiftDescriptorSize, CV_32F);
  database.row_class.reserve(rows);
  database.row_feature.reserve(rows);
  int row = 0;
  for (std::size_t c = 0; c < classes.size(); ++c)
    for (std::size_t f = 0; f < features_by_class[c].size(); ++f, ++row) {
      std::copy(features_by_class[c][f].descriptor.begin(), features_by_class[c][f].descriptor.end(),
                database.descriptors.ptr<float>(row));
      database.row_class.push_back(static_cast<int>(c));
      database.row_feature.push_back(static_cast<int>(f));
    }
  database.model.resize(classes.size());
  for (std::size_t c = 0; c < classes.size(); ++c) {
    database.model[c].reserve(features_by_class[c].size());
    for (const auto& f : features_by_class[c]) database.model[c].push_back(f.point);
  }
  // features_by_class goes here: the descriptors live on in the matrix, as floats
}

/// Writes the index aside and renames it to `cache`: a reader never sees half a file,
/// concurrent writers agree. A read-only database folder leaves no file and no error.
void SaveIndex(cv::flann::Index& index, const std::filesystem::path& cache) {
  const std::filesystem::path temp = cache.string() + ".tmp" + std::to_string(::getpid());
  try {
    index.save(temp.string());
    std::error_code ec;
    std::filesystem::rename(temp, cache, ec);
    if (ec) std::filesystem::remove(temp, ec);
  } catch (const cv::Exception&) {
    std::error_code ec;
    std::filesystem::remove(temp, ec);  // a read-only database folder: work without the cache
  }
}

/// The FLANN index over `database.descriptors`: from its cache when there and readable, else built.
void LoadOrBuildIndex(const sim::ObjectDatabase& db, const RecognizerConfig& config, FeatureDatabase& database) {
  const cv::flann::KDTreeIndexParams params(config.flann_trees);
  const std::filesystem::path cache = IndexCachePath(db, config);
  if (config.cache_index && std::filesystem::exists(cache)) {
    try {
      database.index = std::make_unique<cv::flann::Index>();
      if (database.index->load(database.descriptors, cache.string())) database.index_was_cached = true;
    } catch (const cv::Exception&) {
      database.index_was_cached = false;
    }
  }
  if (database.index_was_cached) return;
  std::srand(kFlannBuildSeed);
  database.index = std::make_unique<cv::flann::Index>(database.descriptors, params, cvflann::FLANN_DIST_L2);
  if (config.cache_index) SaveIndex(*database.index, cache);
}

/// The left descriptors of `points`, one row each, in point order.
cv::Mat QueryDescriptors(const std::vector<StereoPoint>& points, const cv::Mat& left_descriptors) {
  cv::Mat query(static_cast<int>(points.size()), kSiftDescriptorSize, CV_32F);
  for (std::size_t i = 0; i < points.size(); ++i)
    left_descriptors.row(points[i].left_index).copyTo(query.row(static_cast<int>(i)));
  return query;
}

/// The k nearest database rows of every query row (indices, squared distances).
struct Neighbours {
  cv::Mat indices, distances2;
};
Neighbours SearchNeighbours(cv::flann::Index& index, const cv::Mat& query, int k, const RecognizerConfig& config) {
  Neighbours n{cv::Mat(query.rows, k, CV_32S), cv::Mat(query.rows, k, CV_32F)};
  // Queries are independent: split them over OpenCV's threads (its FLANN keeps a search
  // heap per thread), the same neighbours whatever the split.
  const cv::flann::SearchParams search(config.flann_checks);
  const int chunks = std::clamp(cv::getNumThreads(), 1, std::max(1, query.rows / kMinQueriesPerThread));
  cv::parallel_for_(cv::Range(0, chunks), [&](const cv::Range& range) {
    for (int c = range.start; c < range.end; ++c) {
      const int row0 = query.rows * c / chunks, row1 = query.rows * (c + 1) / chunks;
      if (row1 <= row0) continue;
      cv::Mat chunk_indices = n.indices.rowRange(row0, row1), chunk_dists = n.distances2.rowRange(row0, row1);
      index.knnSearch(query.rowRange(row0, row1), chunk_indices, chunk_dists, k, search);
    }
  });
  return n;
}

/// Adds the correspondences of query `i` (its k neighbours `idx`, squared distances `dd`) to
/// `by_class`. @return whether it had any.
bool AddQueryMatches(const FeatureDatabase& database, int i, const int* idx, const float* dd, int k,
                     const RecognizerConfig& config, ClassCorrespondences& by_class) {
  if (idx[0] < 0) return false;
  const auto group_of_row = [&](int row) {
    return database.groups.class_group[static_cast<std::size_t>(database.row_class[static_cast<std::size_t>(row)])];
  };
  const int g0 = group_of_row(idx[0]);
  double other = std::numeric_limits<double>::infinity();
  for (int j = 1; j < k; ++j) {
    if (idx[j] < 0) break;
    if (group_of_row(idx[j]) != g0) {
      other = dd[j];
      break;
    }
  }
  // With the ratio test on (match_ratio < 1) a query whose nearest feature of another print
  // is about as near is ambiguous and dropped; either way only near features count.
  const double ratio2 = config.match_ratio * config.match_ratio;
  double limit = config.max_descriptor_distance * config.max_descriptor_distance;
  if (config.match_ratio < 1.0) {
    if (!(dd[0] < ratio2 * other)) return false;
    limit = std::min(limit, ratio2 * other);
  }
  bool any = false;
  for (int j = 0; j < k; ++j) {
    if (idx[j] < 0 || dd[j] > limit) break;
    const int c = database.row_class[static_cast<std::size_t>(idx[j])];
    by_class[static_cast<std::size_t>(c)].push_back({i, database.row_feature[static_cast<std::size_t>(idx[j])]});
    any = true;
  }
  return any;
}

}  // namespace

std::filesystem::path IndexCachePath(const sim::ObjectDatabase& db, const RecognizerConfig& config) {
  // The index belongs to one feature model: named by the model's key.
  return db.dir() / ("flann-" + ViewModelKey(db, config) + "-t" + std::to_string(config.flann_trees) + ".bin");
}

PrintGroups MakePrintGroups(const std::vector<sim::ObjectClass>& classes) {
  PrintGroups groups;
  std::map<std::string, int> family_group;
  groups.class_group.resize(classes.size());
  for (std::size_t c = 0; c < classes.size(); ++c) {
    int group;
    if (classes[c].family.empty()) {
      group = static_cast<int>(groups.members.size());
      groups.members.emplace_back();
    } else {
      auto [it, inserted] = family_group.try_emplace(classes[c].family, static_cast<int>(groups.members.size()));
      if (inserted) groups.members.emplace_back();
      group = it->second;
    }
    groups.class_group[c] = group;
    groups.members[static_cast<std::size_t>(group)].push_back(static_cast<int>(c));
  }
  return groups;
}

FeatureDatabase LoadFeatureDatabase(const sim::ObjectDatabase& db, const RecognizerConfig& config, cv::SIFT& sift) {
  FeatureDatabase database;
  database.groups = MakePrintGroups(db.classes());
  // The feature model, learnt from rendered views of every class and cached by the
  // database's content hash (the database's own atlas features match rendered views poorly:
  // at table distances the camera sees the prints at a third of the atlas resolution).
  AddViewModel(db, LoadOrBuildViewModel(db, config, sift), database);
  LoadOrBuildIndex(db, config, database);
  return database;
}

DatabaseMatches MatchDatabase(const FeatureDatabase& database, const std::vector<StereoPoint>& points,
                              const cv::Mat& left_descriptors, const RecognizerConfig& config) {
  DatabaseMatches matches;
  matches.by_class.resize(database.model.size());
  if (points.empty()) return matches;
  const cv::Mat query = QueryDescriptors(points, left_descriptors);
  const int k = std::min(config.knn, database.descriptors.rows);
  const Neighbours neighbours = SearchNeighbours(*database.index, query, k, config);
  for (int i = 0; i < query.rows; ++i)
    matches.matched_points += AddQueryMatches(database, i, neighbours.indices.ptr<int>(i),
                                              neighbours.distances2.ptr<float>(i), k, config, matches.by_class);
  return matches;
}

std::vector<char> MatchedPoints(const ClassCorrespondences& correspondences, std::size_t points) {
  std::vector<char> matched(points, 0);
  for (const auto& corr : correspondences)
    for (const auto& c : corr) matched[static_cast<std::size_t>(c.point)] = 1;
  return matched;
}

}  // namespace nextview::recognizer
