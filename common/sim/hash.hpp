#pragma once
/// @file
/// FNV-1a 64-bit hashing of bytes and files: the object database's cache key and content
/// hash. Not cryptographic; it detects stale or changed files, not tampering.

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>

namespace nextview::sim {

/// Incremental FNV-1a (64 bit).
class Hasher {
 public:
  void Add(const void* data, std::size_t size);
  void Add(std::string_view text) { Add(text.data(), text.size()); }
  /// Adds an integer as 8 little-endian bytes.
  void AddU64(std::uint64_t value);
  [[nodiscard]] std::uint64_t value() const { return h_; }

 private:
  std::uint64_t h_{0xCBF29CE484222325ull};
};

/// 16 lower-case hex digits.
std::string HexU64(std::uint64_t value);
/// Hash of a file's bytes. @throws std::runtime_error naming the file when it cannot be read.
std::uint64_t HashFile(const std::filesystem::path& path);

}  // namespace nextview::sim
