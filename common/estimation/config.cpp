#include "common/estimation/config.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

#include "common/estimation/check.hpp"
#include "common/estimation/pose.hpp"

namespace nextview::estimation {
namespace {

template <typename T>
void RequireInRange(const char* field, T value, T low, T high) {
  // Written so that NaN fails too.
  if (!(value >= low && value <= high)) {
    std::ostringstream message;
    message << "estimation." << field << ": " << value << " is outside [" << low << ", " << high << "]";
    throw std::invalid_argument(message.str());
  }
}

}  // namespace

void EstimationConfig::Validate() const {
  RequireInRange("max_components", max_components, 1, 64);
  RequireInRange("prune_weight", prune_weight, 0.0, 0.1);
  RequireInRange("merge_cost_threshold", merge_cost_threshold, 0.0, 1.0);
  RequireInRange("unseen_class_prior", unseen_class_prior, 0.0, 1.0);
  RequireInRange("class_confusion_probability", class_confusion_probability, 0.0, 1.0);
  RequireInRange("pose_outlier_probability", pose_outlier_probability, 0.0, 0.5);
  // Lower end written as a tiny positive number: the range is open at 0.
  RequireInRange("workspace_volume_m3", workspace_volume_m3, 1e-9, 1000.0);
  RequireInRange("gate_probability", gate_probability, 0.5, 0.999999);
  RequireInRange("geometry_samples", geometry_samples, 0, 4096);
  RequireInRange("intersection_probability_gate", intersection_probability_gate, 1e-9, 1.0);
  RequireInRange("intersection_tolerance_m", intersection_tolerance_m, 0.0, 0.1);
  RequireInRange("motion_sigma_xy_m", motion_sigma_xy_m, 0.0, 1.0);
  RequireInRange("motion_sigma_yaw_rad", motion_sigma_yaw_rad, 0.0, kPi);
  RequireInRange("entropy_threshold", entropy_threshold, -100.0, 100.0);
}

double EstimationConfig::GateMahalanobisSquared() const { return ChiSquare6Quantile(gate_probability); }

double EstimationConfig::UniformPoseDensity() const {
  const double rotation_volume = 4.0 / 3.0 * kPi * kPi * kPi * kPi;
  return 1.0 / (workspace_volume_m3 * rotation_volume);
}

double ChiSquare6Cdf(double x) {
  if (x <= 0.0) return 0.0;
  const double h = 0.5 * x;
  return 1.0 - std::exp(-h) * (1.0 + h + 0.5 * h * h);
}

double ChiSquare6Quantile(double p) {
  NEXTVIEW_EST_CHECK(p > 0.0 && p < 1.0, "chi^2 quantile needs 0 < p < 1");
  double low = 0.0;
  double high = 1.0;
  while (ChiSquare6Cdf(high) < p) high *= 2.0;
  for (int i = 0; i < 200 && high - low > 1e-12 * high; ++i) {
    const double mid = 0.5 * (low + high);
    (ChiSquare6Cdf(mid) < p ? low : high) = mid;
  }
  return 0.5 * (low + high);
}

}  // namespace nextview::estimation
