#pragma once
/// @file
/// Typed errors for bad input (error tier 3): a server catches InvalidInput, counts it per
/// kind() on its status topic and carries on; its state is untouched by a rejected call.

#include <cstdint>
#include <stdexcept>
#include <string>
#include <string_view>

namespace nextview::estimation {

/// What was wrong with an input. Stable numbering: servers use it as a counter index.
enum class InvalidInputKind : std::uint8_t {
  kNonFinite = 0,         ///< a NaN or infinite value
  kNotSymmetric,          ///< a covariance that is not symmetric
  kNotPositiveDefinite,   ///< a covariance that is not positive definite
  kNegativeWeight,        ///< a mixture weight below zero
  kWeightsNotNormalized,  ///< mixture weights that do not sum to one
  kEmptyMixture,          ///< a mixture with no component
  kUnknownClass,          ///< a class id the object database does not know
  kRotationOutOfRange,    ///< a rotation vector longer than 2*pi
  kIncompatible,          ///< inputs that cannot be combined (no common support)
  kInvalidArgument,       ///< any other argument outside its documented range
};
inline constexpr int kInvalidInputKindCount = 10;

/// Short stable name of a kind, e.g. "not_positive_definite" (for logs and counters).
std::string_view InvalidInputKindName(InvalidInputKind kind);

/// Bad input: thrown instead of undefined behaviour or a silent fix.
class InvalidInput : public std::invalid_argument {
 public:
  InvalidInput(InvalidInputKind kind, const std::string& what);
  [[nodiscard]] InvalidInputKind kind() const noexcept { return kind_; }

 private:
  InvalidInputKind kind_;
};

}  // namespace nextview::estimation
