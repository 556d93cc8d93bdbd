#include "common/estimation/geometry.hpp"

#include <gtest/gtest.h>

#include <random>

#include "common/estimation/errors.hpp"
#include "test_util.hpp"

namespace nextview::estimation {
namespace {

// Reference: separating-axis test for two oriented boxes (15 axes). Returns the largest
// separation over the axes (> 0: apart, < 0: overlapping).
double SatSeparation(const Eigen::Vector3d& ha, const Vector6d& xa, const Eigen::Vector3d& hb, const Vector6d& xb) {
  const Eigen::Matrix3d Ra = RotationMatrixFromRotationVector(xa.tail<3>());
  const Eigen::Matrix3d Rb = RotationMatrixFromRotationVector(xb.tail<3>());
  const Eigen::Vector3d t = xb.head<3>() - xa.head<3>();
  std::vector<Eigen::Vector3d> axes;
  for (int i = 0; i < 3; ++i) {
    axes.push_back(Ra.col(i));
    axes.push_back(Rb.col(i));
    for (int j = 0; j < 3; ++j) {
      const Eigen::Vector3d c = Ra.col(i).cross(Rb.col(j));
      if (c.norm() > 1e-9) axes.push_back(c.normalized());
    }
  }
  double best = -1e300;
  for (const Eigen::Vector3d& n : axes) {
    double ra = 0.0;
    double rb = 0.0;
    for (int i = 0; i < 3; ++i) {
      ra += ha(i) * std::abs(Ra.col(i).dot(n));
      rb += hb(i) * std::abs(Rb.col(i).dot(n));
    }
    best = std::max(best, std::abs(t.dot(n)) - ra - rb);
  }
  return best;
}

TEST(GeometryTest, BoxIntersectionAgreesWithTheSeparatingAxisTest) {
  std::mt19937_64 rng(61);
  std::uniform_real_distribution<double> size(0.01, 0.1);
  std::uniform_real_distribution<double> position(-0.15, 0.15);
  int intersecting = 0;
  int checked = 0;
  for (int i = 0; i < 5000; ++i) {
    const Eigen::Vector3d ha(size(rng), size(rng), size(rng));
    const Eigen::Vector3d hb(size(rng), size(rng), size(rng));
    Vector6d xa;
    Vector6d xb;
    xa << position(rng), position(rng), position(rng), testing::RandomRotationVector(rng, 0.0, kPi);
    xb << position(rng), position(rng), position(rng), testing::RandomRotationVector(rng, 0.0, kPi);
    const double separation = SatSeparation(ha, xa, hb, xb);
    if (std::abs(separation) < 1e-6) continue;  // touching: either answer is right
    ++checked;
    const bool expected = separation < 0.0;
    intersecting += expected ? 1 : 0;
    EXPECT_EQ(ShapesIntersect(ObjectShape::Box(ha), xa, ObjectShape::Box(hb), xb), expected) << i;
  }
  EXPECT_GT(intersecting, checked / 5);  // both outcomes well represented
  EXPECT_LT(intersecting, checked * 4 / 5);
}

TEST(GeometryTest, UprightCylindersIntersectExactlyWhenDiscsAndHeightsOverlap) {
  std::mt19937_64 rng(62);
  std::uniform_real_distribution<double> size(0.02, 0.08);
  std::uniform_real_distribution<double> position(-0.15, 0.15);
  std::uniform_real_distribution<double> yaw(-kPi, kPi);
  for (int i = 0; i < 3000; ++i) {
    const double r1 = size(rng), h1 = 2 * size(rng), r2 = size(rng), h2 = 2 * size(rng);
    Vector6d x1;
    Vector6d x2;
    x1 << position(rng), position(rng), 0.5 * position(rng), 0, 0, yaw(rng);
    x2 << position(rng), position(rng), 0.5 * position(rng), 0, 0, yaw(rng);
    const double radial = std::hypot(x1(0) - x2(0), x1(1) - x2(1)) - r1 - r2;
    const double axial = std::abs(x1(2) - x2(2)) - 0.5 * (h1 + h2);
    if (std::abs(radial) < 1e-6 || std::abs(axial) < 1e-6) continue;
    const bool expected = radial < 0 && axial < 0;
    EXPECT_EQ(ShapesIntersect(ObjectShape::Cylinder(r1, h1), x1, ObjectShape::Cylinder(r2, h2), x2), expected) << i;
  }
}

TEST(GeometryTest, CylinderBesideABoxFaceIntersectsOnlyWhenItReachesIt) {
  const ObjectShape box = ObjectShape::Box(Eigen::Vector3d(0.05, 0.04, 0.1));
  const ObjectShape can = ObjectShape::Cylinder(0.03, 0.1);
  Vector6d xb = Vector6d::Zero();
  xb(5) = 0.3;  // yawed box
  const Eigen::Vector3d normal = RotationMatrixFromRotationVector(xb.tail<3>()).col(0);
  for (double gap : {-0.01, -0.001, 0.001, 0.01}) {
    Vector6d xc = Vector6d::Zero();
    xc.head<3>() = (0.05 + 0.03 + gap) * normal;
    EXPECT_EQ(ShapesIntersect(box, xb, can, xc), gap < 0) << gap;
  }
  // Lying cylinder (axis along world x) over the box top.
  Vector6d lying = Vector6d::Zero();
  lying(4) = kPi / 2;
  for (double gap : {-0.002, 0.002}) {
    lying(2) = 0.1 + 0.03 + gap;
    EXPECT_EQ(ShapesIntersect(box, Vector6d::Zero(), can, lying), gap < 0) << gap;
  }
}

TEST(GeometryTest, ShrinkingLetsStackedObjectsTouchWithoutIntersecting) {
  const ObjectShape box = ObjectShape::Box(Eigen::Vector3d(0.05, 0.05, 0.02));
  Vector6d lower = Vector6d::Zero();
  Vector6d upper = Vector6d::Zero();
  upper(2) = 0.04 - 0.0005;  // 0.5 mm overlap from pose noise
  EXPECT_TRUE(ShapesIntersect(box, lower, box, upper, 0.0));
  EXPECT_FALSE(ShapesIntersect(box, lower, box, upper, 0.001));
  upper(2) = 0.04 - 0.004;
  EXPECT_TRUE(ShapesIntersect(box, lower, box, upper, 0.001));
}

TEST(GeometryTest, IntersectionProbabilityIsZeroApartAndOneOnTopOfEachOther) {
  const ObjectShape box = ObjectShape::Box(Eigen::Vector3d(0.03, 0.03, 0.03));
  const ShapeLookup shapes = [&box](ClassId id) { return id == 1 ? &box : nullptr; };
  Gaussian6 a;
  a.covariance = testing::DiagonalCovariance(0.005, 0.05);
  Gaussian6 b = a;
  b.mean(0) = 0.5;
  std::mt19937_64 rng(63);
  EXPECT_EQ(
      IntersectionProbability(testing::SingleComponent(a, 1), testing::SingleComponent(b, 1), shapes, 64, 0.002, rng),
      0.0);
  EXPECT_EQ(
      IntersectionProbability(testing::SingleComponent(a, 1), testing::SingleComponent(a, 1), shapes, 64, 0.002, rng),
      1.0);
  try {
    IntersectionProbability(testing::SingleComponent(a, 1), testing::SingleComponent(a, 2), shapes, 64, 0.002, rng);
    ADD_FAILURE() << "no throw";
  } catch (const InvalidInput& e) {
    EXPECT_EQ(e.kind(), InvalidInputKind::kUnknownClass);
  }
}

TEST(GeometryTest, RejectsShapesWithoutVolume) {
  EXPECT_THROW(Validate(ObjectShape::Box(Eigen::Vector3d(0.1, 0.0, 0.1))), InvalidInput);
  EXPECT_THROW(Validate(ObjectShape::Cylinder(-0.1, 0.1)), InvalidInput);
  EXPECT_THROW(Validate(ObjectShape::Cylinder(std::numeric_limits<double>::quiet_NaN(), 0.1)), InvalidInput);
  EXPECT_NO_THROW(Validate(ObjectShape::Cylinder(0.03, 0.1, Symmetry::ContinuousZ())));
}

}  // namespace
}  // namespace nextview::estimation
