#pragma once
/// @file
/// Object hypotheses (paper Eq. 2) and detections, as plain values.

#include <cstdint>

#include "common/estimation/gaussian.hpp"

namespace nextview::estimation {

using InstanceId = std::uint32_t;

/// q^i = (C^i, phi^i): the joint class/pose mixture (see gaussian.hpp for how the class
/// histogram and the class-conditioned pose mixture are read from it).
struct ObjectHypothesis {
  InstanceId instance_id{0};
  GaussianMixture belief;
  /// Number of detections fused into it.
  std::uint32_t observations{0};
};

/// One detection of a measurement: the measurement likelihood P(O^i | C, phi) as a
/// class-labelled mixture (paper V.B: "the uncertainty of the object class recognition is
/// encoded in the mixture weight"). The class likelihood L(c) is the summed weight of the
/// class-c components; weights sum to one; pose means are X_world_object.
struct Detection {
  GaussianMixture likelihood;
};

/// Cheap check of a whole detection before any state is touched.
/// @throws InvalidInput (see Validate(const GaussianMixture&)).
void Validate(const Detection& detection);

}  // namespace nextview::estimation
