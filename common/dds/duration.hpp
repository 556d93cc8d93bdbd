#pragma once
/// @file
/// std::chrono durations as Fast DDS durations (whole seconds and nanoseconds).

#include <fastdds/rtps/common/Time_t.h>
#include <chrono>
#include <cstdint>

namespace nextview::dds {

/// @pre duration >= 0 and under 2^31 s.
inline eprosima::fastrtps::Duration_t ToDdsDuration(std::chrono::nanoseconds duration) {
  const auto ns = duration.count();
  return eprosima::fastrtps::Duration_t(static_cast<std::int32_t>(ns / 1'000'000'000),
                                        static_cast<std::uint32_t>(ns % 1'000'000'000));
}

}  // namespace nextview::dds
