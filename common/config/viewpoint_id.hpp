#pragma once
/// @file
/// Viewpoint ids in options (lists such as planner.unreachable_viewpoints), read one way.

#include <cstdint>
#include <string>

namespace nextview::config {

/// Viewpoint ids are positive 32-bit integers (the ring numbers them from 1).
inline constexpr std::uint64_t kMaxViewpointId = 4'294'967'295;

/// `text` (an option's list entry, e.g. "5") as a viewpoint id in [1, kMaxViewpointId].
/// @throws ConfigError naming `field` for anything else.
std::uint32_t ParseViewpointId(const std::string& text, const std::string& field);

}  // namespace nextview::config
