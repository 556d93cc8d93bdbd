#include "common/estimation/association.hpp"

#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <cstdio>
#include <map>
#include <random>

#include "common/estimation/errors.hpp"
#include "common/estimation/scene.hpp"
#include "test_util.hpp"

namespace nextview::estimation {
namespace {

using testing::DiagonalCovariance;
using testing::SingleComponent;

// Eight classes: boxes and cylinders, a look-alike pair (1, 2: same size, same print), a
// four-fold symmetric box (3) and a rotationally symmetric can (5).
std::vector<ObjectShape> EightClasses() {
  return {
      ObjectShape::Box({0.05, 0.03, 0.08}), ObjectShape::Box({0.04, 0.02, 0.06}),
      ObjectShape::Box({0.04, 0.02, 0.06}), ObjectShape::Box({0.03, 0.03, 0.05}, Symmetry::DiscreteZ(4)),
      ObjectShape::Cylinder(0.035, 0.10),   ObjectShape::Cylinder(0.04, 0.08, Symmetry::ContinuousZ()),
      ObjectShape::Box({0.06, 0.04, 0.03}), ObjectShape::Cylinder(0.03, 0.12),
  };
}

ShapeLookup LookupFor(const std::vector<ObjectShape>& shapes) {
  return [&shapes](ClassId id) -> const ObjectShape* { return id < shapes.size() ? &shapes[id] : nullptr; };
}

double FootprintRadius(const ObjectShape& s) {
  return s.kind == ObjectShape::Kind::kBox ? std::hypot(s.half_extents_m.x(), s.half_extents_m.y()) : s.radius_m;
}
double HalfHeight(const ObjectShape& s) {
  return s.kind == ObjectShape::Kind::kBox ? s.half_extents_m.z() : 0.5 * s.height_m;
}

struct TrueObject {
  ClassId class_id;
  Vector6d X_world_object;
};

// Upright objects on a 1.4 m x 1.0 m table, footprints at least 5 cm apart.
std::vector<TrueObject> PlaceObjects(const std::vector<ObjectShape>& shapes, int count, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> x(-0.7, 0.7);
  std::uniform_real_distribution<double> y(-0.5, 0.5);
  std::uniform_real_distribution<double> yaw(-kPi, kPi);
  std::vector<TrueObject> objects;
  while (static_cast<int>(objects.size()) < count) {
    const auto id = static_cast<ClassId>(objects.size() % shapes.size());
    Vector6d pose;
    pose << x(rng), y(rng), HalfHeight(shapes[id]), 0.0, 0.0, yaw(rng);
    bool free = true;
    for (const TrueObject& o : objects) {
      const double gap = std::hypot(pose(0) - o.X_world_object(0), pose(1) - o.X_world_object(1)) -
                         FootprintRadius(shapes[id]) - FootprintRadius(shapes[o.class_id]);
      free = free && gap > 0.05;
    }
    if (free) objects.push_back({id, pose});
  }
  return objects;
}

Eigen::Matrix3d Rz(double a) { return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()).toRotationMatrix(); }

TEST(AssociationTest, TwentyObjectsOfEightClassesFromSeveralViewsAreAssociatedCorrectly) {
  const std::vector<ObjectShape> shapes = EightClasses();
  const ShapeLookup lookup = LookupFor(shapes);
  const EstimationConfig config;
  const TransitionModel transition = TransitionModel::FromConfig(config);
  int correct = 0;
  int total = 0;
  int duplicates = 0;
  for (std::uint64_t seed = 0; seed < 10; ++seed) {
    std::mt19937_64 rng(1000 + seed);
    std::mt19937_64 filter_rng(2000 + seed);
    const std::vector<TrueObject> truth = PlaceObjects(shapes, 20, rng);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    std::normal_distribution<double> normal(0.0, 1.0);
    Scene scene;
    std::map<InstanceId, std::size_t> truth_of_instance;
    for (int view = 0; view < 5; ++view) {
      if (view > 0) ApplyTransition(scene, transition);
      // Robot localisation error of this view: shared by all of its detections.
      const Eigen::Vector3d offset_m(0.0168 * normal(rng), 0.0168 * normal(rng), 0.0);
      const double offset_yaw_rad = 0.019 * normal(rng);
      std::vector<Detection> detections;
      std::vector<std::size_t> source;
      for (std::size_t t = 0; t < truth.size(); ++t) {
        if (unit(rng) > 0.85) continue;  // missed (occluded, too far, ...)
        const TrueObject& o = truth[t];
        Eigen::Matrix3d R = Rz(offset_yaw_rad) * RotationMatrixFromRotationVector(o.X_world_object.tail<3>());
        if (o.class_id == 3) R = R * Rz(kPi / 2 * std::floor(4 * unit(rng)));  // any of the four faces
        if (o.class_id == 5) R = R * Rz(2 * kPi * unit(rng));                  // no visible yaw
        const Matrix6d noise = testing::RandomCovariance(rng, 0.006, 0.04);
        const Eigen::LLT<Matrix6d> llt(noise);
        Vector6d n;
        for (int i = 0; i < 6; ++i) n(i) = normal(rng);
        Gaussian6 z;
        z.mean << o.X_world_object.head<3>() + offset_m, RotationVectorFromRotationMatrix(R);
        z.mean += llt.matrixL() * n;
        z.covariance = noise;
        z = Canonicalize(z);
        Detection d;
        if (o.class_id == 1 || o.class_id == 2) {
          // Look-alikes: one pose component per plausible class, either way round.
          const double w = unit(rng) < 0.7 ? 0.6 : 0.4;
          d.likelihood.components = {{w, z, o.class_id}, {1.0 - w, z, static_cast<ClassId>(3 - o.class_id)}};
        } else if (unit(rng) < 0.03) {
          d.likelihood = SingleComponent(z, static_cast<ClassId>((o.class_id + 4) % 8));  // misclassified
        } else {
          d.likelihood = SingleComponent(z, o.class_id);
        }
        detections.push_back(d);
        source.push_back(t);
      }
      const std::vector<ObjectHypothesis> before = scene.objects;
      const SceneUpdateReport report = UpdateScene(scene, detections, lookup, config, filter_rng);
      for (std::size_t k = 0; k < detections.size(); ++k) {
        const std::size_t t = source[k];
        const DetectionAssociation& a = report.associations[k];
        bool ok = false;
        bool seen = false;
        for (const auto& [id, tt] : truth_of_instance) seen = seen || tt == t;
        if (a.kind == AssociationKind::kExisting) {
          ok = truth_of_instance.at(before[a.hypothesis_index].instance_id) == t;
        } else if (a.kind == AssociationKind::kNewInstance) {
          ok = !seen;
          duplicates += seen ? 1 : 0;
          truth_of_instance[report.instance_of_detection[k]] = t;
        }
        correct += ok ? 1 : 0;
        ++total;
      }
      // Physical plausibility: no two kept hypotheses intersect.
      std::mt19937_64 check_rng(3000 + seed);
      for (std::size_t i = 0; i < scene.objects.size(); ++i) {
        for (std::size_t j = i + 1; j < scene.objects.size(); ++j) {
          EXPECT_LT(IntersectionProbability(scene.objects[i].belief, scene.objects[j].belief, lookup, 64,
                                            config.intersection_tolerance_m, check_rng),
                    config.intersection_probability_gate);
        }
      }
    }
  }
  EXPECT_GE(correct, 0.99 * total) << correct << " of " << total << ", " << duplicates << " duplicates";
  // Duplicates come only from chi^2 gate misses (0.1% by construction) that also fail the
  // geometric check.
  EXPECT_LE(duplicates, 0.005 * total);
  std::printf("association: %d of %d correct, %d duplicate instances\n", correct, total, duplicates);
  EXPECT_GT(total, 700);
}

TEST(AssociationTest, MahalanobisCutoffSkipsOnlyPairsThatCannotBeatIt) {
  std::mt19937_64 rng(82);
  for (int i = 0; i < 500; ++i) {
    GaussianMixture h;
    GaussianMixture d;
    for (int k = 0; k < 3; ++k)
      h.components.push_back({1.0 / 3, testing::RandomGaussian(rng, 0.02, 0.1, 3.0), ClassId(k % 2)});
    for (int k = 0; k < 2; ++k) d.components.push_back({0.5, testing::RandomGaussian(rng, 0.02, 0.1, 3.0), ClassId(k)});
    const double exact = MahalanobisSquared(h, d);
    for (double cutoff : {5.0, 50.0, 500.0, 5000.0}) {
      const double cut = MahalanobisSquared(h, d, {}, cutoff);
      if (exact < cutoff) {
        EXPECT_DOUBLE_EQ(cut, exact);
      } else {
        EXPECT_EQ(cut, std::numeric_limits<double>::infinity());
      }
    }
  }
}

struct TwoBoxes : ::testing::Test {
  std::vector<ObjectShape> shapes{ObjectShape::Box({0.04, 0.04, 0.06}), ObjectShape::Cylinder(0.03, 0.1)};
  ShapeLookup lookup = LookupFor(shapes);
  EstimationConfig config;
  std::mt19937_64 rng{81};

  static Detection At(double x_m, double y_m, ClassId class_id) {
    Gaussian6 g;
    g.mean << x_m, y_m, 0.06, 0.0, 0.0, 0.3;
    g.covariance = DiagonalCovariance(0.005, 0.03);
    return Detection{SingleComponent(g, class_id)};
  }
};

TEST_F(TwoBoxes, DetectionOfAnotherClassInsideAHypothesisIsAssociatedByGeometry) {
  Scene scene;
  const std::vector<Detection> first{At(0.0, 0.0, 0)};
  UpdateScene(scene, first, lookup, config, rng);
  ASSERT_EQ(scene.objects.size(), 1u);
  const std::vector<Detection> second{At(0.005, 0.0, 1)};
  const SceneUpdateReport report = UpdateScene(scene, second, lookup, config, rng);
  EXPECT_EQ(report.associations[0].kind, AssociationKind::kExisting);
  EXPECT_TRUE(report.associations[0].by_geometry);
  ASSERT_EQ(scene.objects.size(), 1u);
  EXPECT_EQ(ClassHistogram(scene.objects[0].belief).size(), 2u);  // both classes now plausible
  EXPECT_EQ(scene.objects[0].observations, 2u);
}

TEST_F(TwoBoxes, TwoNewDetectionsInOnePlaceYieldOneInstance) {
  Scene scene;
  const std::vector<Detection> detections{At(0.0, 0.0, 1), At(0.01, 0.0, 0)};
  const SceneUpdateReport report = UpdateScene(scene, detections, lookup, config, rng);
  ASSERT_EQ(scene.objects.size(), 1u);
  const int rejected = (report.associations[0].kind == AssociationKind::kRejected) +
                       (report.associations[1].kind == AssociationKind::kRejected);
  EXPECT_EQ(rejected, 1);
}

TEST_F(TwoBoxes, DetectionCollidingWithAnAlreadyUpdatedHypothesisIsRejected) {
  Scene scene;
  const std::vector<Detection> first{At(0.0, 0.0, 0)};
  UpdateScene(scene, first, lookup, config, rng);
  const std::vector<Detection> second{At(0.002, 0.0, 0), At(0.01, 0.0, 1)};
  const SceneUpdateReport report = UpdateScene(scene, second, lookup, config, rng);
  EXPECT_EQ(report.associations[0].kind, AssociationKind::kExisting);
  EXPECT_FALSE(report.associations[0].by_geometry);
  EXPECT_EQ(report.associations[1].kind, AssociationKind::kRejected);
  EXPECT_EQ(report.associations[1].hypothesis_index, 0u);
  EXPECT_EQ(scene.objects.size(), 1u);
  EXPECT_EQ(report.instance_of_detection[1], 0u);
}

TEST_F(TwoBoxes, GnnChoosesTheGloballyBestPairingNotTheGreedyOne) {
  // 1D along x, S = 2 * (7.07 mm)^2 per axis so that d^2 = (dx / 1 cm)^2.
  Scene scene;
  for (double x : {0.0, 0.022}) {
    Gaussian6 g;
    g.mean << x, 0.0, 0.06, 0.0, 0.0, 0.3;
    g.covariance = DiagonalCovariance(0.0070710678, 0.03);
    scene.objects.push_back({scene.next_instance_id++, SingleComponent(g, 0), 1});
  }
  std::vector<Detection> detections{At(0.010, 0.0, 0), At(-0.003, 0.0, 0)};
  for (Detection& d : detections)
    d.likelihood.components[0].gaussian.covariance = DiagonalCovariance(0.0070710678, 0.03);
  // Greedy by detection: d0 -> h0 (1.0), then d1 -> h1 (6.25). Optimal: d0 -> h1 (1.44), d1 -> h0 (0.09).
  const auto associations = Associate(scene.objects, detections, lookup, config, rng);
  EXPECT_EQ(associations[0].hypothesis_index, 1u);
  EXPECT_EQ(associations[1].hypothesis_index, 0u);
  EXPECT_NEAR(associations[0].mahalanobis_sq, 1.44, 1e-6);
}

TEST_F(TwoBoxes, DetectionOutsideTheGateStartsANewInstance) {
  Scene scene;
  const std::vector<Detection> first{At(0.0, 0.0, 0)};
  UpdateScene(scene, first, lookup, config, rng);
  const std::vector<Detection> second{At(0.3, 0.0, 0)};
  const SceneUpdateReport report = UpdateScene(scene, second, lookup, config, rng);
  EXPECT_EQ(report.associations[0].kind, AssociationKind::kNewInstance);
  EXPECT_EQ(scene.objects.size(), 2u);
  EXPECT_EQ(report.instance_of_detection[0], 2u);
  EXPECT_EQ(scene.next_instance_id, 3u);
}

TEST_F(TwoBoxes, BadDetectionOrUnknownClassLeavesTheSceneUntouched) {
  Scene scene;
  const std::vector<Detection> first{At(0.0, 0.0, 0)};
  UpdateScene(scene, first, lookup, config, rng);
  const Scene before = scene;
  std::vector<Detection> bad{At(0.001, 0.0, 0), At(0.5, 0.0, 0)};
  bad[1].likelihood.components[0].gaussian.mean(0) = std::numeric_limits<double>::quiet_NaN();
  try {
    UpdateScene(scene, bad, lookup, config, rng);
    ADD_FAILURE() << "no throw";
  } catch (const InvalidInput& e) {
    EXPECT_EQ(e.kind(), InvalidInputKind::kNonFinite);
  }
  const std::vector<Detection> unknown{At(0.001, 0.0, 0), At(0.5, 0.0, 9)};
  try {
    UpdateScene(scene, unknown, lookup, config, rng);
    ADD_FAILURE() << "no throw";
  } catch (const InvalidInput& e) {
    EXPECT_EQ(e.kind(), InvalidInputKind::kUnknownClass);
  }
  ASSERT_EQ(scene.objects.size(), before.objects.size());
  EXPECT_EQ(scene.objects[0].observations, before.objects[0].observations);
  EXPECT_EQ(scene.objects[0].belief.components[0].gaussian.mean, before.objects[0].belief.components[0].gaussian.mean);
  EXPECT_EQ(scene.next_instance_id, before.next_instance_id);
}

}  // namespace
}  // namespace nextview::estimation
