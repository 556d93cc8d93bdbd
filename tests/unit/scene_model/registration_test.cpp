// View registration: a view whose detections share one rigid error is brought back onto the
// model; implausible or unmatched views are left alone.
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "components/scene_model/registration.hpp"

namespace nextview::scene_model {
namespace {

estimation::MixtureComponent Component(estimation::ClassId class_id, const Eigen::Vector3d& p, double yaw) {
  estimation::MixtureComponent c;
  c.class_id = class_id;
  c.weight = 1.0;
  c.gaussian.mean << p, 0.0, 0.0, yaw;
  c.gaussian.covariance = estimation::Matrix6d::Identity() * 1e-6;
  return c;
}

/// Model objects 1..4 at fixed places; a view of them moved by (shift, yaw about world z).
struct World {
  estimation::Scene scene;
  std::vector<estimation::Detection> view;
};
World MakeWorld(const Eigen::Vector3d& shift, double yaw) {
  World w;
  const Eigen::Vector3d places[] = {{0.1, 0.0, 0.05}, {-0.12, 0.08, 0.04}, {0.02, -0.15, 0.06}, {-0.05, -0.02, 0.1}};
  const Eigen::Matrix3d R = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  for (int i = 0; i < 4; ++i) {
    estimation::ObjectHypothesis h;
    h.instance_id = static_cast<estimation::InstanceId>(i + 1);
    h.belief.components.push_back(Component(static_cast<estimation::ClassId>(i + 1), places[i], 0.3 * i));
    w.scene.objects.push_back(h);
    estimation::Detection d;
    // The view's error, inverted: registration must apply R, shift to get back.
    const Eigen::Vector3d seen = R.transpose() * (places[i] - shift);
    d.likelihood.components.push_back(Component(static_cast<estimation::ClassId>(i + 1), seen, 0.3 * i - yaw));
    w.view.push_back(d);
  }
  return w;
}

TEST(Registration, RemovesTheViewsCommonRigidError) {
  World w = MakeWorld({0.015, -0.012, 0.002}, 0.02);
  const Registration r = RegisterToModel(w.scene, w.view, RegistrationConfig{});
  ASSERT_TRUE(r.applied);
  EXPECT_EQ(r.pairs, 4);
  EXPECT_NEAR(r.yaw_rad, 0.02, 1e-9);
  for (std::size_t i = 0; i < 4; ++i) {
    const auto& got = w.view[i].likelihood.components[0].gaussian.mean;
    const auto& want = w.scene.objects[i].belief.components[0].gaussian.mean;
    EXPECT_LT((got.head<3>() - want.head<3>()).norm(), 1e-9) << i;
    EXPECT_NEAR(got(5), want(5), 1e-9) << "orientation turned with the view";
    EXPECT_GT(w.view[i].likelihood.components[0].gaussian.covariance(0, 0), 1e-6) << "its own spread is added";
  }
}

TEST(Registration, LeavesUnmatchedOrImplausibleViewsAlone) {
  World far = MakeWorld({0.2, 0.0, 0.0}, 0.0);  // beyond the pairing gate
  const auto before = far.view[0].likelihood.components[0].gaussian.mean;
  EXPECT_FALSE(RegisterToModel(far.scene, far.view, RegistrationConfig{}).applied);
  EXPECT_EQ(far.view[0].likelihood.components[0].gaussian.mean, before);

  World turned = MakeWorld({0.0, 0.0, 0.0}, 0.3);  // more yaw than is believed
  RegistrationConfig config;
  config.gate_m = 0.2;
  EXPECT_FALSE(RegisterToModel(turned.scene, turned.view, config).applied);

  World one = MakeWorld({0.01, 0.0, 0.0}, 0.0);
  one.view.resize(1);  // one pair: a shift only
  const Registration r = RegisterToModel(one.scene, one.view, RegistrationConfig{});
  EXPECT_TRUE(r.applied);
  EXPECT_EQ(r.yaw_rad, 0.0);
  EXPECT_NEAR(r.shift_m.x(), 0.01, 1e-9);
}

}  // namespace
}  // namespace nextview::scene_model
