#include "common/component/status.hpp"

#include <gtest/gtest.h>

namespace nextview::component {
namespace {

std::uint64_t CounterValue(const nextview_msgs::msg::ComponentStatus& status, const std::string& name) {
  for (const auto& c : status.counters())
    if (c.name() == name) return c.value();
  ADD_FAILURE() << "no counter " << name;
  return 0;
}

TEST(StatusReporter, RejectCountsPerKindAndKeepsLastError) {
  StatusReporter status("scene_model");
  status.Reject("nan_pose", "measurement 3: NaN in detection 0");
  status.Reject("nan_pose", "measurement 4: NaN in detection 1");
  status.Reject("not_spd", "measurement 5: covariance not positive definite");
  const auto snapshot = status.Snapshot(nextview_msgs::msg::ComponentStatus_Constants::STATE_RUNNING);
  EXPECT_EQ(snapshot.errors_total(), 3u);
  EXPECT_EQ(CounterValue(snapshot, "rejected.nan_pose"), 2u);
  EXPECT_EQ(CounterValue(snapshot, "rejected.not_spd"), 1u);
  EXPECT_EQ(snapshot.last_error(), "not_spd: measurement 5: covariance not positive definite");
  EXPECT_EQ(snapshot.component_name(), "scene_model");
}

TEST(StatusReporter, CountersAndGaugesAppearInHeartbeat) {
  StatusReporter status("camera");
  status.Counter("frames").fetch_add(5);
  std::uint64_t gauge = 42;
  status.Gauge("queue", [&] { return gauge; });
  const auto snapshot = status.Snapshot(nextview_msgs::msg::ComponentStatus_Constants::STATE_RUNNING);
  EXPECT_EQ(CounterValue(snapshot, "frames"), 5u);
  EXPECT_EQ(CounterValue(snapshot, "queue"), 42u);
  EXPECT_GT(snapshot.header().stamp().sec(), 1'600'000'000);
  EXPECT_GT(snapshot.pid(), 0u);
}

}  // namespace
}  // namespace nextview::component
