#pragma once
/// @file
/// Generic helpers over every message type (through the generated ForEachField): fill with
/// seeded values, and print as JSON for the independent decoders.

#include "msg_fields.hpp"

#include <array>
#include <cstdint>
#include <cstdio>
#include <random>
#include <sstream>
#include <string>
#include <type_traits>
#include <vector>

namespace nextview::test {

template <class T, class = void>
struct IsMessage : std::false_type {};
template <class T>
struct IsMessage<T, std::void_t<decltype(ForEachField(std::declval<T&>(), [](const char*, auto&) {}))>>
    : std::true_type {};

/// Fills every field of `value` with values drawn from `rng` (strings, sequences of length 0..5).
template <class T>
void Fill(T& value, std::mt19937_64& rng) {
  if constexpr (std::is_same_v<T, bool>) {
    value = (rng() & 1) != 0;
  } else if constexpr (std::is_integral_v<T>) {
    value = static_cast<T>(rng());
  } else if constexpr (std::is_floating_point_v<T>) {
    value = static_cast<T>(std::uniform_real_distribution<double>(-1e3, 1e3)(rng));
  } else if constexpr (std::is_same_v<T, std::string>) {
    value.clear();
    const auto length = rng() % 12;
    for (std::uint64_t i = 0; i < length; ++i) value += static_cast<char>('a' + rng() % 26);
  } else if constexpr (IsMessage<T>::value) {
    ForEachField(value, [&](const char*, auto& field) { Fill(field, rng); });
  } else {  // std::vector or std::array
    if constexpr (requires { value.resize(0); }) value.resize(rng() % 6);
    for (auto& element : value) Fill(element, rng);
  }
}

template <class T>
void WriteJson(std::ostringstream& out, T& value) {
  if constexpr (std::is_same_v<T, bool>) {
    out << (value ? "true" : "false");
  } else if constexpr (std::is_integral_v<T> && sizeof(T) == 8) {
    out << '"' << value << '"';  // 64-bit: as text, JavaScript numbers cannot hold them
  } else if constexpr (std::is_integral_v<T>) {
    out << static_cast<std::int64_t>(value);
  } else if constexpr (std::is_floating_point_v<T>) {
    char buffer[32];
    std::snprintf(buffer, sizeof buffer, "%.17g", static_cast<double>(value));
    out << buffer;
  } else if constexpr (std::is_same_v<T, std::string>) {
    out << '"' << value << '"';  // Fill() uses only a-z
  } else if constexpr (IsMessage<T>::value) {
    out << '{';
    bool first = true;
    ForEachField(value, [&](const char* name, auto& field) {
      out << (first ? "" : ",") << '"' << name << "\":";
      first = false;
      WriteJson(out, field);
    });
    out << '}';
  } else {
    out << '[';
    bool first = true;
    for (auto& element : value) {
      out << (first ? "" : ",");
      first = false;
      WriteJson(out, element);
    }
    out << ']';
  }
}

/// `value` as JSON: fields by their ROS 2 names, 64-bit integers as strings.
template <class T>
std::string ToJson(T value) {
  std::ostringstream out;
  WriteJson(out, value);
  return out.str();
}

}  // namespace nextview::test
