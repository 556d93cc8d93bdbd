#include "common/estimation/config.hpp"

#include <gtest/gtest.h>

#include <limits>
#include <stdexcept>
#include <string>

namespace nextview::estimation {
namespace {

std::string ErrorOf(const EstimationConfig& config) {
  try {
    config.Validate();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(ConfigTest, DefaultsAreValidAndFollowThePaper) {
  const EstimationConfig config;
  EXPECT_NO_THROW(config.Validate());
  EXPECT_DOUBLE_EQ(config.motion_sigma_xy_m, 0.0168);
  EXPECT_DOUBLE_EQ(config.motion_sigma_yaw_rad, 0.019);
  EXPECT_EQ(config.max_components, 5);
}

TEST(ConfigTest, ValidationNamesTheFieldAndItsRange) {
  EstimationConfig config;
  config.max_components = 0;
  EXPECT_EQ(ErrorOf(config), "estimation.max_components: 0 is outside [1, 64]");
  config = {};
  config.gate_probability = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NE(ErrorOf(config).find("estimation.gate_probability"), std::string::npos);
  config = {};
  config.geometry_samples = -1;
  EXPECT_NE(ErrorOf(config).find("estimation.geometry_samples: -1"), std::string::npos);
  config = {};
  config.workspace_volume_m3 = 0.0;
  EXPECT_NE(ErrorOf(config).find("estimation.workspace_volume_m3"), std::string::npos);
  config = {};
  config.motion_sigma_yaw_rad = -0.1;
  EXPECT_NE(ErrorOf(config).find("estimation.motion_sigma_yaw_rad"), std::string::npos);
}

TEST(ConfigTest, ChiSquareGateMatchesTheTable) {
  EXPECT_NEAR(ChiSquare6Quantile(0.95), 12.5916, 1e-4);
  EXPECT_NEAR(ChiSquare6Quantile(0.999), 22.4577, 1e-4);
  EXPECT_NEAR(ChiSquare6Cdf(ChiSquare6Quantile(0.99)), 0.99, 1e-12);
}

}  // namespace
}  // namespace nextview::estimation
