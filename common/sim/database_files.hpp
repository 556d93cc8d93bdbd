#pragma once
/// @file
/// The object database's files (internal to common/sim): each class's features file
/// (little-endian records) and the manifest `database.yaml` that names every class, its
/// shape and its files with their content hashes.

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "common/sim/database.hpp"

namespace nextview::sim::files {

/// Bump whenever anything that changes the generated files changes (catalogue, prints,
/// layout, SIFT handling): it is part of the cache key.
inline constexpr int kGeneratorVersion = 3;

void WriteFeatures(const std::filesystem::path& path, const std::vector<Feature>& features);
/// @throws DatabaseError naming the file when it is missing, truncated or not a features file.
std::vector<Feature> ReadFeatures(const std::filesystem::path& path, std::size_t face_count);

struct ClassFiles {
  std::uint64_t texture_hash{0}, features_hash{0};
};

/// What database.yaml holds.
struct Manifest {
  std::uint64_t seed{0}, build_key{0}, content_hash{0};
  std::vector<ObjectClass> classes;
  std::vector<ClassFiles> files;
};

std::string EmitManifest(const Manifest& m, double px_per_m);

/// Reads database.yaml. @throws DatabaseError naming the file and line.
Manifest ReadManifest(const std::filesystem::path& path);

}  // namespace nextview::sim::files
