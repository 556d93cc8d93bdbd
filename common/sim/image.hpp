#pragma once
/// @file
/// Plain images for the simulated world: row-major, channels interleaved, no OpenCV in the
/// interface (the build machine is small; OpenCV stays in a few translation units).

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <vector>

namespace nextview::sim {

/// A row-major image of `channels` interleaved values per pixel; colour images are RGB.
template <class T>
struct Image {
  int width{0};
  int height{0};
  int channels{1};
  std::vector<T> data;

  Image() = default;
  Image(int w, int h, int c, T fill = T{})
      : width(w), height(h), channels(c), data(static_cast<std::size_t>(w) * h * c, fill) {}
  [[nodiscard]] bool empty() const { return data.empty(); }
  [[nodiscard]] std::size_t Index(int x, int y, int c = 0) const {
    return (static_cast<std::size_t>(y) * width + x) * channels + c;
  }
  T& at(int x, int y, int c = 0) { return data[Index(x, y, c)]; }
  const T& at(int x, int y, int c = 0) const { return data[Index(x, y, c)]; }
  bool operator==(const Image&) const = default;
};

using ImageU8 = Image<std::uint8_t>;    ///< RGB (3 channels) or grey (1)
using ImageF32 = Image<float>;          ///< depth in metres, 0 where nothing was hit
using ImageU32 = Image<std::uint32_t>;  ///< instance ids (see renderer.hpp)

/// Writes an RGB or grey image as PNG. @throws DatabaseError naming the file.
void WritePng(const std::filesystem::path& path, const ImageU8& image);
/// Reads an RGB (or grey) PNG as RGB. @throws DatabaseError naming the file.
ImageU8 ReadPng(const std::filesystem::path& path);

}  // namespace nextview::sim
