// common/transform: chains composed by hand, interpolation, static and dynamic links mixed,
// stamps outside the data with and without tolerance, and the inputs the buffer refuses.
#include "common/transform/transform_buffer.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "common/estimation/errors.hpp"

namespace nextview::transform {
namespace {

constexpr std::int64_t kS = 1'000'000'000;  // nanoseconds per second
constexpr double kPi = 3.14159265358979323846;

Eigen::Isometry3d Pose(double x, double y, double z, double angle_rad, const Eigen::Vector3d& axis) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = Eigen::AngleAxisd(angle_rad, axis.normalized()).toRotationMatrix();
  X.translation() = Eigen::Vector3d(x, y, z);
  return X;
}

void ExpectNear(const Eigen::Isometry3d& actual, const Eigen::Isometry3d& expected, double tolerance = 1e-9) {
  EXPECT_LT((actual.matrix() - expected.matrix()).cwiseAbs().maxCoeff(), tolerance) << "actual\n"
                                                                                    << actual.matrix() << "\nexpected\n"
                                                                                    << expected.matrix();
}

/// world -> base and base -> flange dynamic at 100 s and 101 s, flange -> camera static: the
/// arm of a robot carrying the camera.
struct Arm {
  Eigen::Isometry3d X_world_base_100 = Pose(0.5, -0.2, 0.1, 0.3, {0, 0, 1});
  Eigen::Isometry3d X_world_base_101 = Pose(0.7, -0.1, 0.1, 0.5, {0, 0, 1});
  Eigen::Isometry3d X_base_flange_100 = Pose(0.1, 0.2, 0.8, 1.1, {1, 2, 3});
  Eigen::Isometry3d X_base_flange_101 = Pose(0.2, 0.2, 0.7, 1.3, {1, 2, 3});
  Eigen::Isometry3d X_flange_camera = Pose(0.0, 0.05, 0.12, -kPi / 2, {1, 0, 0});

  void AddTo(TransformBuffer& buffer) const {
    buffer.Add("world", "base", 100 * kS, X_world_base_100, false, "t0");
    buffer.Add("base", "flange", 100 * kS, X_base_flange_100, false, "t1");
    buffer.Add("world", "base", 101 * kS, X_world_base_101, false, "t2");
    buffer.Add("base", "flange", 101 * kS, X_base_flange_101, false, "t3");
    buffer.Add("flange", "camera_left_optical", 0, X_flange_camera, true, "t4");
  }
};

TEST(TransformBuffer, ComposesADynamicDynamicStaticChain) {
  TransformBuffer buffer;
  const Arm arm;
  arm.AddTo(buffer);
  std::string why;

  const auto X_world_camera = buffer.Lookup("world", "camera_left_optical", 101 * kS, 0, &why);

  ASSERT_TRUE(X_world_camera) << why;
  ExpectNear(*X_world_camera, arm.X_world_base_101 * arm.X_base_flange_101 * arm.X_flange_camera);
  const auto X_camera_world = buffer.Lookup("camera_left_optical", "world", 100 * kS, 0, &why);
  ASSERT_TRUE(X_camera_world) << why;
  ExpectNear(*X_camera_world, (arm.X_world_base_100 * arm.X_base_flange_100 * arm.X_flange_camera).inverse());
  const auto X_flange_camera = buffer.Lookup("flange", "camera_left_optical", 100 * kS, 0, &why);
  ASSERT_TRUE(X_flange_camera) << why;
  ExpectNear(*X_flange_camera, arm.X_flange_camera);
}

TEST(TransformBuffer, InterpolatesTranslationLinearlyAndRotationBySlerp) {
  TransformBuffer buffer;
  buffer.Add("world", "base", 10 * kS, Pose(0, 0, 0, 0.0, {0, 0, 1}), false, "a");
  buffer.Add("world", "base", 12 * kS, Pose(2, -4, 6, kPi / 2, {0, 0, 1}), false, "b");
  std::string why;

  const auto halfway = buffer.Lookup("world", "base", 11 * kS, 0, &why);
  const auto quarter = buffer.Lookup("world", "base", 10 * kS + kS / 2, 0, &why);

  ASSERT_TRUE(halfway && quarter) << why;
  EXPECT_LT((halfway->translation() - Eigen::Vector3d(1, -2, 3)).norm(), 1e-9);
  const Eigen::AngleAxisd halfway_rotation(halfway->linear());
  EXPECT_NEAR(halfway_rotation.angle(), kPi / 4, 1e-9);
  EXPECT_NEAR(halfway_rotation.axis().z(), 1.0, 1e-9);
  EXPECT_LT((quarter->translation() - Eigen::Vector3d(0.5, -1, 1.5)).norm(), 1e-9);
  EXPECT_NEAR(Eigen::AngleAxisd(quarter->linear()).angle(), kPi / 8, 1e-9);
}

TEST(TransformBuffer, StaticChainHoldsAtEveryTimeAndItsLatestStampIsZero) {
  TransformBuffer buffer;
  const Eigen::Isometry3d X_base_camera = Pose(0.1, 0, 0.3, 0.2, {0, 1, 0});
  buffer.Add("base", "camera", 5 * kS, X_base_camera, true, "s");
  std::string why;
  std::int64_t stamp_ns = -1;

  const auto early = buffer.Lookup("base", "camera", 1, 0, &why);
  const auto late = buffer.Lookup("base", "camera", 4'000'000'000 * kS, 0, &why);
  const auto latest = buffer.LookupLatest("base", "camera", &why, &stamp_ns);

  ASSERT_TRUE(early && late && latest) << why;
  ExpectNear(*early, X_base_camera);
  ExpectNear(*late, X_base_camera);
  ExpectNear(*latest, X_base_camera);
  EXPECT_EQ(stamp_ns, 0);
}

TEST(TransformBuffer, LatestIsTheNewestTimeTheChainHasInCommon) {
  TransformBuffer buffer;
  const Arm arm;
  arm.AddTo(buffer);
  buffer.Add("world", "base", 102 * kS, arm.X_world_base_101, false, "newer base only");
  std::string why;
  std::int64_t stamp_ns = 0;

  const auto X_world_camera = buffer.LookupLatest("world", "camera_left_optical", &why, &stamp_ns);

  ASSERT_TRUE(X_world_camera) << why;
  EXPECT_EQ(stamp_ns, 101 * kS);  // base -> flange ends at 101 s
  ExpectNear(*X_world_camera, arm.X_world_base_101 * arm.X_base_flange_101 * arm.X_flange_camera);
}

TEST(TransformBuffer, StampsOlderThanTheCacheAreRejectedNamingTheFrames) {
  TransformBuffer buffer(10.0);
  buffer.Add("world", "base", 100 * kS, Pose(0, 0, 0, 0, {0, 0, 1}), false, "a");
  buffer.Add("world", "base", 112 * kS, Pose(1, 0, 0, 0, {0, 0, 1}), false, "b");
  buffer.Add("world", "base", 115 * kS, Pose(2, 0, 0, 0, {0, 0, 1}), false, "c");
  std::string why;

  const auto pruned = buffer.Lookup("world", "base", 101 * kS, 0, &why);

  EXPECT_FALSE(pruned);
  EXPECT_NE(why.find("past"), std::string::npos) << why;
  EXPECT_NE(why.find("[base]"), std::string::npos) << why;
  EXPECT_NE(why.find("[world]"), std::string::npos) << why;
  EXPECT_TRUE(buffer.Lookup("world", "base", 113 * kS, 0, &why)) << why;  // 112 s and 115 s are kept
}

TEST(TransformBuffer, FutureStampsBeyondTheToleranceAreRejectedNamingTheFrames) {
  TransformBuffer buffer;
  const Arm arm;
  arm.AddTo(buffer);
  std::string why;

  const auto beyond = buffer.Lookup("world", "camera_left_optical", 101 * kS + 60'000'000, 50'000'000, &why);

  EXPECT_FALSE(beyond);
  EXPECT_NE(why.find("future"), std::string::npos) << why;
  EXPECT_NE(why.find("[camera_left_optical]"), std::string::npos) << why;
  EXPECT_NE(why.find("[world]"), std::string::npos) << why;
}

TEST(TransformBuffer, StampsWithinTheToleranceGetTheNearestData) {
  TransformBuffer buffer;
  const Arm arm;
  arm.AddTo(buffer);
  const Eigen::Isometry3d first = arm.X_world_base_100 * arm.X_base_flange_100 * arm.X_flange_camera;
  const Eigen::Isometry3d last = arm.X_world_base_101 * arm.X_base_flange_101 * arm.X_flange_camera;
  std::string why;

  const auto after = buffer.Lookup("world", "camera_left_optical", 101 * kS + 40'000'000, 50'000'000, &why);
  const auto before = buffer.Lookup("world", "camera_left_optical", 100 * kS - 50'000'000, 50'000'000, &why);
  const auto too_early = buffer.Lookup("world", "camera_left_optical", 100 * kS - 50'000'001, 50'000'000, &why);

  ASSERT_TRUE(after && before) << why;
  ExpectNear(*after, last);
  ExpectNear(*before, first);
  EXPECT_FALSE(too_early);
  EXPECT_NE(why.find("past"), std::string::npos) << why;
}

TEST(TransformBuffer, ToleranceMeetsTheOldestTimeTheWholeChainHas) {
  TransformBuffer buffer;
  buffer.Add("world", "base", 100 * kS, Pose(0, 0, 0, 0, {0, 0, 1}), false, "a");
  buffer.Add("world", "base", 102 * kS, Pose(2, 0, 0, 0, {0, 0, 1}), false, "b");
  // base -> flange starts later: the chain's data begin at 100.5 s.
  buffer.Add("base", "flange", 100 * kS + kS / 2, Pose(0, 0, 1, 0, {0, 0, 1}), false, "c");
  buffer.Add("base", "flange", 102 * kS, Pose(0, 0, 1, 0, {0, 0, 1}), false, "d");
  std::string why;

  const auto X_world_flange = buffer.Lookup("world", "flange", 100 * kS + kS / 2 - 30'000'000, 50'000'000, &why);

  ASSERT_TRUE(X_world_flange) << why;
  EXPECT_LT((X_world_flange->translation() - Eigen::Vector3d(0.5, 0, 1)).norm(), 1e-9);
}

TEST(TransformBuffer, UnknownFramesAreNamed) {
  TransformBuffer buffer;
  buffer.Add("world", "base", 100 * kS, Pose(0, 0, 0, 0, {0, 0, 1}), false, "a");
  std::string why;

  EXPECT_FALSE(buffer.Lookup("world", "camera", 100 * kS, 0, &why));
  EXPECT_NE(why.find("\"camera\""), std::string::npos) << why;
  EXPECT_FALSE(buffer.Lookup("map", "map", 100 * kS, 0, &why));  // tf2 alone would say identity
  EXPECT_NE(why.find("\"map\""), std::string::npos) << why;
  EXPECT_FALSE(buffer.LookupLatest("map", "base", &why));
  EXPECT_NE(why.find("\"map\""), std::string::npos) << why;
  const auto same = buffer.Lookup("base", "base", 100 * kS, 0, &why);
  ASSERT_TRUE(same) << why;
  ExpectNear(*same, Eigen::Isometry3d::Identity());
}

TEST(TransformBuffer, DisconnectedTreesAreRejectedNamingBothFrames) {
  TransformBuffer buffer;
  buffer.Add("world", "base", 100 * kS, Pose(0, 0, 0, 0, {0, 0, 1}), false, "a");
  buffer.Add("odom", "camera", 100 * kS, Pose(0, 0, 0, 0, {0, 0, 1}), false, "b");
  std::string why;

  EXPECT_FALSE(buffer.Lookup("world", "camera", 100 * kS, 50'000'000, &why));
  EXPECT_NE(why.find("same tree"), std::string::npos) << why;
  EXPECT_NE(why.find("'world'"), std::string::npos) << why;
  EXPECT_NE(why.find("'camera'"), std::string::npos) << why;
  EXPECT_FALSE(buffer.LookupLatest("world", "camera", &why));
}

TEST(TransformBuffer, ANonPositiveStampIsNoLookupTime) {
  TransformBuffer buffer;
  buffer.Add("world", "base", 100 * kS, Pose(0, 0, 0, 0, {0, 0, 1}), false, "a");
  std::string why;
  EXPECT_FALSE(buffer.Lookup("world", "base", 0, 200 * kS, &why));  // tf2 would read 0 as "latest"
  EXPECT_NE(why.find("stamp"), std::string::npos);
  EXPECT_FALSE(buffer.Lookup("world", "base", -kS, 200 * kS, &why));
  EXPECT_THROW((void)buffer.Lookup("world", "base", 100 * kS, -1, &why), std::invalid_argument);
}

std::string AddError(const std::string& parent, const std::string& child, std::int64_t stamp_ns,
                     const Eigen::Isometry3d& X, bool is_static = false) {
  TransformBuffer buffer;
  try {
    buffer.Add(parent, child, stamp_ns, X, is_static, "tf.transforms[2]");
  } catch (const estimation::InvalidInput& e) {
    return e.what();
  }
  return "accepted";
}

TEST(TransformBuffer, BadTransformsAreRefusedNamingTheField) {
  const Eigen::Isometry3d ok = Pose(1, 2, 3, 0.4, {0, 1, 0});
  Eigen::Isometry3d nan = ok;
  nan.translation().x() = std::numeric_limits<double>::quiet_NaN();
  Eigen::Isometry3d scaled = ok;
  scaled.linear() *= 1.01;
  Eigen::Isometry3d mirrored = ok;
  mirrored.linear().col(0) *= -1.0;

  const std::string bad = "invalid_argument: tf.transforms[2].";
  EXPECT_EQ(AddError("", "base", kS, ok), bad + "header.frame_id: empty frame name");
  EXPECT_EQ(AddError("world", "/", kS, ok), bad + "child_frame_id: empty frame name");
  EXPECT_EQ(AddError("world", "/world", kS, ok), bad + "child_frame_id: \"/world\" is its own parent");
  EXPECT_EQ(AddError("world", "base", kS, nan), "non_finite: tf.transforms[2].transform: NaN or infinite value");
  EXPECT_EQ(AddError("world", "base", kS, scaled).rfind(bad + "transform.rotation: not a rotation", 0), 0u);
  EXPECT_EQ(AddError("world", "base", kS, mirrored).rfind(bad + "transform.rotation: not a rotation", 0), 0u);
  EXPECT_EQ(AddError("world", "base", 0, ok).rfind(bad + "header.stamp: 0 ns", 0), 0u);
  EXPECT_EQ(AddError("world", "base", 0, ok, true), "accepted");  // a static transform's stamp is not used
  EXPECT_THROW(TransformBuffer(0.0), std::invalid_argument);
  EXPECT_THROW(TransformBuffer(std::nan("")), std::invalid_argument);
}

TEST(TransformBuffer, ANearlyOrthonormalRotationIsStoredOrthonormal) {
  TransformBuffer buffer;
  Eigen::Isometry3d X = Pose(1, 2, 3, 0.4, {0, 1, 0});
  X.linear() *= 1.0004;  // within the 1e-3 tolerance
  ASSERT_TRUE(buffer.Add("world", "base", kS, X, false, "a"));
  std::string why;

  const auto stored = buffer.Lookup("world", "base", kS, 0, &why);

  ASSERT_TRUE(stored) << why;
  EXPECT_LT((stored->linear().transpose() * stored->linear() - Eigen::Matrix3d::Identity()).norm(), 1e-12);
  ExpectNear(*stored, Pose(1, 2, 3, 0.4, {0, 1, 0}), 1e-9);
}

TEST(TransformBuffer, RepeatedAndTooOldDataAreIgnored) {
  TransformBuffer buffer(10.0);
  EXPECT_TRUE(buffer.Add("world", "base", 100 * kS, Pose(0, 0, 0, 0, {0, 0, 1}), false, "a"));
  EXPECT_FALSE(buffer.Add("world", "base", 100 * kS, Pose(5, 0, 0, 0, {0, 0, 1}), false, "again"));
  EXPECT_FALSE(buffer.Add("world", "base", 89 * kS, Pose(5, 0, 0, 0, {0, 0, 1}), false, "too old"));
  EXPECT_TRUE(buffer.Add("world", "camera", 0, Pose(1, 0, 0, 0, {0, 0, 1}), true, "static"));
  EXPECT_TRUE(buffer.Add("world", "camera", 0, Pose(2, 0, 0, 0, {0, 0, 1}), true, "static, replaced"));
  std::string why;

  const auto kept = buffer.Lookup("world", "base", 100 * kS, 0, &why);
  const auto replaced = buffer.Lookup("world", "camera", 100 * kS, 0, &why);

  ASSERT_TRUE(kept && replaced) << why;
  EXPECT_NEAR(kept->translation().x(), 0.0, 1e-12);
  EXPECT_NEAR(replaced->translation().x(), 2.0, 1e-12);
}

TEST(TransformBuffer, ClearForgetsDynamicTransformsAndKeepsStaticOnes) {
  TransformBuffer buffer;
  const Arm arm;
  arm.AddTo(buffer);
  std::string why;

  buffer.Clear();

  EXPECT_FALSE(buffer.Lookup("world", "base", 100 * kS, 0, &why));
  EXPECT_TRUE(buffer.Lookup("flange", "camera_left_optical", 100 * kS, 0, &why)) << why;
  // An episode that starts with older stamps is no longer "too old".
  EXPECT_TRUE(buffer.Add("world", "base", 50 * kS, arm.X_world_base_100, false, "a"));
}

}  // namespace
}  // namespace nextview::transform
