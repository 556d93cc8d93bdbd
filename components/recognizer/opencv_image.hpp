#pragma once
/// @file
/// A sim::ImageU8 seen as an OpenCV matrix, without a copy.

#include <opencv2/core.hpp>

#include <cstdint>

#include "common/sim/image.hpp"

namespace nextview::recognizer {

/// An 8-bit matrix (one or three channels, as `image`) over `image`'s pixels; valid while
/// `image` is. OpenCV only reads through it here.
inline cv::Mat WrapImage(const sim::ImageU8& image) {
  return cv::Mat(image.height, image.width, image.channels == 3 ? CV_8UC3 : CV_8UC1,
                 const_cast<std::uint8_t*>(image.data.data()));
}

}  // namespace nextview::recognizer
