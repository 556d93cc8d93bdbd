// When a camera on a robot has arrived: near the goal and still for the settle time.
#include "components/camera/arrival.hpp"

#include <gtest/gtest.h>

namespace nextview::camera {
namespace {

constexpr std::int64_t kMs = 1'000'000;

Eigen::Isometry3d At(double x_m, double yaw_rad = 0.0) {
  return Eigen::Translation3d(x_m, 0.0, 0.5) * Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ());
}

TEST(ArrivalMonitorTest, ArrivesWhenNearTheGoalAndStillForTheSettleTime) {
  ArrivalConfig config;  // 5 cm, 0.1 rad, still 0.3 s within 2 mm / 0.005 rad
  ArrivalMonitor monitor(config);
  monitor.SetGoal(At(1.0));
  // On its way at 0.25 m/s, poses at 50 Hz: near the goal but moving is not arrived.
  std::int64_t t = 0;
  for (double x = 0.0; x < 1.0; x += 0.005, t += 20 * kMs) {
    monitor.AddPose(At(x), t);
    EXPECT_FALSE(monitor.Arrived()) << "x " << x;
  }
  // Stopped 2 cm short (within tolerance): arrived once 0.3 s of stillness have passed.
  const std::int64_t stopped = t;
  for (; t < stopped + 280 * kMs; t += 20 * kMs) {
    monitor.AddPose(At(0.98 + 1e-4), t);
    EXPECT_FALSE(monitor.Arrived());
  }
  monitor.AddPose(At(0.98), stopped + 300 * kMs);
  EXPECT_TRUE(monitor.Arrived());
  ASSERT_TRUE(monitor.DistanceToGoal());
  EXPECT_NEAR(monitor.DistanceToGoal()->first, 0.02, 1e-9);
}

TEST(ArrivalMonitorTest, StillButOutsideTheToleranceIsNotArrived) {
  ArrivalMonitor monitor(ArrivalConfig{});
  monitor.SetGoal(At(1.0));
  for (std::int64_t t = 0; t <= 1000 * kMs; t += 20 * kMs) monitor.AddPose(At(0.9), t);
  EXPECT_FALSE(monitor.Arrived());  // 10 cm off
  monitor.SetGoal(At(0.9, 0.3));
  EXPECT_FALSE(monitor.Arrived());  // turned 0.3 rad from the goal
  monitor.SetGoal(At(0.9, 0.05));
  EXPECT_TRUE(monitor.Arrived());
}

TEST(ArrivalMonitorTest, AJerkRestartsTheSettleTimeAndOldStampsAreIgnored) {
  ArrivalMonitor monitor(ArrivalConfig{});
  monitor.SetGoal(At(1.0));
  monitor.AddPose(At(1.0), 0);
  monitor.AddPose(At(1.0), 250 * kMs);
  monitor.AddPose(At(1.0, 0.01), 260 * kMs);  // turned 0.01 rad: moving again
  monitor.AddPose(At(1.0, 0.01), 400 * kMs);
  EXPECT_FALSE(monitor.Arrived());
  monitor.AddPose(At(0.5), 100 * kMs);  // older than the newest: ignored
  monitor.AddPose(At(1.0, 0.01), 560 * kMs);
  EXPECT_TRUE(monitor.Arrived());
  monitor.ClearGoal();
  EXPECT_FALSE(monitor.Arrived());
  EXPECT_FALSE(monitor.has_goal());
}

}  // namespace
}  // namespace nextview::camera
