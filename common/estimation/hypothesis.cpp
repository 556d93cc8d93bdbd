#include "common/estimation/hypothesis.hpp"

namespace nextview::estimation {

void Validate(const Detection& detection) { Validate(detection.likelihood); }

}  // namespace nextview::estimation
