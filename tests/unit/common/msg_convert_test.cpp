// common/convert: topic types <-> estimation values; the decoding side rejects what a
// network peer can get wrong, naming the field.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "common/convert/msg_convert.hpp"

namespace nextview::convert {
namespace {

using estimation::InvalidInput;
using estimation::InvalidInputKind;

estimation::Detection TwoClassDetection() {
  estimation::Detection d;
  for (int k = 0; k < 2; ++k) {
    estimation::MixtureComponent c;
    c.class_id = static_cast<estimation::ClassId>(3 + k);
    c.weight = k == 0 ? 0.7 : 0.3;
    c.gaussian.mean << 0.1, -0.2, 0.05, 0.0, 0.0, 1.0 + k;
    c.gaussian.covariance = estimation::Matrix6d::Identity() * 1e-2;  // 10 cm: far from satisfied
    c.gaussian.covariance(0, 1) = c.gaussian.covariance(1, 0) = 2e-3;
    d.likelihood.components.push_back(c);
  }
  return d;
}

InvalidInputKind KindOf(const nextview_msgs::msg::Detection& msg, std::string* what = nullptr) {
  try {
    (void)FromDetectionMsg(msg, "detections[2]");
  } catch (const InvalidInput& e) {
    if (what) *what = e.what();
    return e.kind();
  }
  ADD_FAILURE() << "accepted";
  return InvalidInputKind::kInvalidArgument;
}

TEST(MsgConvert, DetectionRoundTripIsExact) {
  const auto d = TwoClassDetection();
  const auto msg = ToDetectionMsg(d, 40, 90);
  EXPECT_EQ(msg.matched_features(), 40u);
  ASSERT_EQ(msg.classes().size(), 2u);
  EXPECT_FLOAT_EQ(msg.classes()[0].probability(), 0.7f);
  const auto back = FromDetectionMsg(msg);
  ASSERT_EQ(back.likelihood.components.size(), 2u);
  for (std::size_t k = 0; k < 2; ++k) {
    EXPECT_EQ(back.likelihood.components[k].class_id, d.likelihood.components[k].class_id);
    EXPECT_EQ(back.likelihood.components[k].gaussian.mean, d.likelihood.components[k].gaussian.mean);
    EXPECT_EQ(back.likelihood.components[k].gaussian.covariance, d.likelihood.components[k].gaussian.covariance);
  }
}

TEST(MsgConvert, BadDetectionsNameTheField) {
  const auto good = ToDetectionMsg(TwoClassDetection(), 1, 1);
  std::string what;

  auto nan = good;
  nan.components()[1].mean()[2] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(KindOf(nan, &what), InvalidInputKind::kNonFinite);
  EXPECT_NE(what.find("detections[2].components[1]"), std::string::npos) << what;

  auto not_pd = good;
  not_pd.components()[0].covariance()[0] = -1.0;
  EXPECT_EQ(KindOf(not_pd, &what), InvalidInputKind::kNotPositiveDefinite);
  EXPECT_NE(what.find("components[0]"), std::string::npos) << what;

  auto class_sum = good;
  class_sum.classes()[0].probability(0.9f);
  EXPECT_EQ(KindOf(class_sum, &what), InvalidInputKind::kWeightsNotNormalized);
  EXPECT_NE(what.find("detections[2].classes"), std::string::npos) << what;

  auto disagree = good;
  disagree.classes()[0].probability(0.3f);
  disagree.classes()[1].probability(0.7f);
  EXPECT_EQ(KindOf(disagree), InvalidInputKind::kIncompatible);

  auto weights = good;
  weights.components()[0].weight(0.2);
  EXPECT_EQ(KindOf(weights), InvalidInputKind::kWeightsNotNormalized);

  auto empty = good;
  empty.components().clear();
  EXPECT_EQ(KindOf(empty), InvalidInputKind::kEmptyMixture);

  auto twice = good;
  twice.classes()[1].class_id(twice.classes()[0].class_id());
  EXPECT_EQ(KindOf(twice), InvalidInputKind::kInvalidArgument);
}

TEST(MsgConvert, PoseRoundTripAndBadQuaternions) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = Eigen::AngleAxisd(2.0, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  X.translation() = Eigen::Vector3d(0.3, -0.1, 0.7);
  const Eigen::Isometry3d back = FromPoseMsg(ToPoseMsg(X));
  EXPECT_LT((back.matrix() - X.matrix()).cwiseAbs().maxCoeff(), 1e-12);

  auto zero = ToPoseMsg(X);
  zero.orientation().w(0);
  zero.orientation().x(0);
  zero.orientation().y(0);
  zero.orientation().z(0);
  EXPECT_THROW((void)FromPoseMsg(zero), InvalidInput);
  auto nan = ToPoseMsg(X);
  nan.position().y(std::nan(""));
  EXPECT_THROW((void)FromPoseMsg(nan, "camera_pose"), InvalidInput);
}

TEST(MsgConvert, SceneModelRoundTrip) {
  estimation::EstimationConfig config;
  estimation::Scene scene;
  for (estimation::InstanceId id : {4u, 9u}) {
    estimation::ObjectHypothesis h;
    h.instance_id = id;
    h.belief = TwoClassDetection().likelihood;
    h.observations = id;
    scene.objects.push_back(h);
  }
  nextview_msgs::msg::SceneModel msg;
  ToSceneModelMsg(scene, config, msg);
  EXPECT_FALSE(msg.all_satisfied());
  EXPECT_NEAR(msg.total_entropy(), msg.objects()[0].entropy_upper_bound() * 2, 1e-12);
  const auto back = FromSceneModelMsg(msg);
  ASSERT_EQ(back.objects.size(), 2u);
  EXPECT_EQ(back.next_instance_id, 10u);
  EXPECT_EQ(back.objects[1].observations, 9u);
  EXPECT_EQ(back.objects[1].belief.components[1].gaussian.covariance,
            scene.objects[1].belief.components[1].gaussian.covariance);

  msg.objects()[1].instance_id(4);
  EXPECT_THROW((void)FromSceneModelMsg(msg), InvalidInput);
  nextview_msgs::msg::SceneModel empty;
  ToSceneModelMsg({}, config, empty);
  EXPECT_FALSE(empty.all_satisfied()) << "nothing found is not done";
}

}  // namespace
}  // namespace nextview::convert
