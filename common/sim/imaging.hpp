#pragma once
/// @file
/// Internal to nextview_sim: the one place that uses OpenCV (drawing prints, SIFT, PNG).
/// Plain types only, so that including it costs nothing.

#include <cstdint>
#include <filesystem>
#include <vector>

#include "common/sim/database.hpp"
#include "common/sim/image.hpp"

namespace nextview::sim::detail {

/// How a grey print is coloured: rgb = L + s * chroma, with chroma orthogonal to the BT.601
/// luminance weights, so that the grey image (what SIFT sees) is the print whatever the
/// colour; s is `saturation`, reduced where a channel would clip.
struct Colouring {
  double chroma[3]{0, 0, 0};
  double saturation{0};
};

/// Colouring for a named colour (red, green, blue, ...); unknown names give grey.
Colouring ColouringFor(const char* colour_name);

/// The class's texture atlas (RGB) for the print seeded by `print_seed`: every face gets a
/// panel of patterns, a logo, a brand name, small text (and barcodes); prints respect the
/// class's symmetry. @pre faces laid out (LayOutAtlas).
ImageU8 DrawAtlas(const ObjectClass& object_class, std::uint64_t print_seed, const Colouring& colouring);

/// SIFT features of every face of `atlas` mapped to the surface, in a deterministic order.
std::vector<Feature> ExtractFeatures(const ObjectClass& object_class, const ImageU8& atlas, int max_per_face);

/// A wood-grain table texture.
ImageU8 DrawTableTexture(std::uint64_t seed, int width_px, int height_px);

using sim::ReadPng;
using sim::WritePng;

}  // namespace nextview::sim::detail
