#include "common/estimation/errors.hpp"

namespace nextview::estimation {

std::string_view InvalidInputKindName(InvalidInputKind kind) {
  switch (kind) {
    case InvalidInputKind::kNonFinite:
      return "non_finite";
    case InvalidInputKind::kNotSymmetric:
      return "not_symmetric";
    case InvalidInputKind::kNotPositiveDefinite:
      return "not_positive_definite";
    case InvalidInputKind::kNegativeWeight:
      return "negative_weight";
    case InvalidInputKind::kWeightsNotNormalized:
      return "weights_not_normalized";
    case InvalidInputKind::kEmptyMixture:
      return "empty_mixture";
    case InvalidInputKind::kUnknownClass:
      return "unknown_class";
    case InvalidInputKind::kRotationOutOfRange:
      return "rotation_out_of_range";
    case InvalidInputKind::kIncompatible:
      return "incompatible";
    case InvalidInputKind::kInvalidArgument:
      return "invalid_argument";
  }
  return "unknown";
}

InvalidInput::InvalidInput(InvalidInputKind kind, const std::string& what)
    : std::invalid_argument(std::string(InvalidInputKindName(kind)) + ": " + what), kind_(kind) {}

}  // namespace nextview::estimation
