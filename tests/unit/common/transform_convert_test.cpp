// common/convert: geometry_msgs/Transform <-> Eigen, refusing what tf2 would refuse.
#include <gtest/gtest.h>

#include <limits>

#include "common/convert/msg_convert.hpp"

namespace nextview::convert {
namespace {

using estimation::InvalidInput;
using estimation::InvalidInputKind;

Eigen::Isometry3d SomePose() {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = Eigen::AngleAxisd(0.8, Eigen::Vector3d(1, -2, 0.5).normalized()).toRotationMatrix();
  X.translation() = Eigen::Vector3d(0.3, -1.2, 2.5);
  return X;
}

std::string Refusal(const geometry_msgs::msg::Transform& msg, InvalidInputKind expected_kind) {
  try {
    (void)FromTransformMsg(msg, "tf.transforms[2].transform");
  } catch (const InvalidInput& e) {
    EXPECT_EQ(e.kind(), expected_kind);
    return e.what();
  }
  return "accepted";
}

TEST(TransformMsg, RoundTripsAPose) {
  const Eigen::Isometry3d X = SomePose();
  const Eigen::Isometry3d back = FromTransformMsg(ToTransformMsg(X));
  EXPECT_LT((back.matrix() - X.matrix()).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(TransformMsg, NormalisesAQuaternionWithinTheTolerance) {
  auto msg = ToTransformMsg(SomePose());
  msg.rotation().w(msg.rotation().w() * 1.0009);
  const Eigen::Isometry3d X = FromTransformMsg(msg);
  EXPECT_LT((X.linear().transpose() * X.linear() - Eigen::Matrix3d::Identity()).norm(), 1e-12);
}

TEST(TransformMsg, RefusesNonFiniteValuesAndNonUnitQuaternionsNamingTheField) {
  auto nan = ToTransformMsg(SomePose());
  nan.translation().z(std::numeric_limits<double>::quiet_NaN());
  auto infinite = ToTransformMsg(SomePose());
  infinite.rotation().x(std::numeric_limits<double>::infinity());
  geometry_msgs::msg::Transform zero;  // all zeros: the quaternion too
  zero.rotation().w(0.0);
  auto long_quaternion = ToTransformMsg(SomePose());
  long_quaternion.rotation().w(long_quaternion.rotation().w() + 0.01);

  EXPECT_EQ(Refusal(nan, InvalidInputKind::kNonFinite),
            "non_finite: tf.transforms[2].transform: NaN or infinite value");
  EXPECT_EQ(Refusal(infinite, InvalidInputKind::kNonFinite),
            "non_finite: tf.transforms[2].transform: NaN or infinite value");
  EXPECT_EQ(Refusal(zero, InvalidInputKind::kInvalidArgument)
                .rfind("invalid_argument: tf.transforms[2].transform.rotation: quaternion norm 0", 0),
            0u);
  EXPECT_EQ(Refusal(long_quaternion, InvalidInputKind::kInvalidArgument)
                .rfind("invalid_argument: tf.transforms[2].transform.rotation: quaternion norm", 0),
            0u);
}

}  // namespace
}  // namespace nextview::convert
