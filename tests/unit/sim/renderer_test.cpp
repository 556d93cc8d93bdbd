#include "common/sim/renderer.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "tests/unit/sim/test_database.hpp"

namespace nextview::sim {
namespace {

Renderer& TestRenderer() {
  static Renderer renderer(testing::TestDatabase());
  return renderer;
}

StereoCameraConfig NoiseFreeCamera() {
  StereoCameraConfig camera;
  camera.noise_sigma = 0.0;
  return camera;
}

Scene OneObject(const std::string& class_name, const Eigen::Vector3d& position, double yaw_rad) {
  const ObjectDatabase& db = testing::TestDatabase();
  Scene scene;
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  X.translation() = position;
  scene.objects.push_back({class_name, db.Get(class_name).id, X, 0});
  return scene;
}

/// Ray through pixel (u, v) in the optical frame (z = 1).
Eigen::Vector3d Ray(const CameraIntrinsics& k, double u, double v) {
  return {(u - k.cx) / k.fx, (v - k.cy) / k.fy, 1.0};
}

/// Distance along a ray (origin o, direction d, object frame) to a box of half sizes h.
std::optional<double> HitBox(const Eigen::Vector3d& o, const Eigen::Vector3d& d, const Eigen::Vector3d& h) {
  double t0 = 0, t1 = 1e9;
  for (int i = 0; i < 3; ++i) {
    const double a = (-h[i] - o[i]) / d[i], b = (h[i] - o[i]) / d[i];
    t0 = std::max(t0, std::min(a, b));
    t1 = std::min(t1, std::max(a, b));
  }
  if (t0 > t1) return std::nullopt;
  return t0;
}

std::vector<Eigen::Vector2d> ConvexHull(std::vector<Eigen::Vector2d> p) {
  std::sort(p.begin(), p.end(),
            [](const auto& a, const auto& b) { return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y()); });
  std::vector<Eigen::Vector2d> hull(2 * p.size());
  std::size_t k = 0;
  const auto cross = [](const auto& o, const auto& a, const auto& b) {
    return (a - o).x() * (b - o).y() - (a - o).y() * (b - o).x();
  };
  for (std::size_t i = 0; i < p.size(); ++i) {
    while (k >= 2 && cross(hull[k - 2], hull[k - 1], p[i]) <= 0) --k;
    hull[k++] = p[i];
  }
  for (std::size_t i = p.size() - 1, t = k + 1; i > 0; --i) {
    while (k >= t && cross(hull[k - 2], hull[k - 1], p[i - 1]) <= 0) --k;
    hull[k++] = p[i - 1];
  }
  hull.resize(k - 1);
  return hull;
}

/// Signed distance of q to a convex polygon (counter-clockwise): negative inside.
double SignedDistance(const std::vector<Eigen::Vector2d>& poly, const Eigen::Vector2d& q) {
  double inside = -1e18, outside = 1e18;
  bool out = false;
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const Eigen::Vector2d a = poly[i], b = poly[(i + 1) % poly.size()];
    const Eigen::Vector2d e = (b - a).normalized();
    const double side = e.x() * (q - a).y() - e.y() * (q - a).x();  // > 0: left (inside)
    inside = std::max(inside, -side);
    if (side < 0) out = true;
    const double t = std::clamp((q - a).dot(e), 0.0, (b - a).norm());
    outside = std::min(outside, (a + t * e - q).norm());
  }
  return out ? outside : inside;
}

TEST(Renderer, ProjectionMatrixReproducesThePinholeModel) {
  const CameraIntrinsics k{640, 480, 520.5, 530.25, 322.3, 236.9};
  const Eigen::Matrix4d P = ProjectionFromIntrinsics(k, 0.1, 10.0);
  for (const Eigen::Vector3d& p :
       {Eigen::Vector3d(0.1, -0.2, 1.0), Eigen::Vector3d(-0.5, 0.3, 2.5), Eigen::Vector3d(0, 0, 0.1)}) {
    const Eigen::Vector4d clip = P * p.homogeneous();
    const Eigen::Vector2d ndc = clip.head<2>() / clip.w();
    const Eigen::Vector2d pixel((ndc.x() + 1) / 2 * k.width - 0.5, (ndc.y() + 1) / 2 * k.height - 0.5);
    EXPECT_LT((pixel - k.Project(p)).norm(), 1e-9);
  }
  EXPECT_NEAR((P * Eigen::Vector4d(0, 0, 0.1, 1)).hnormalized().z(), -1.0, 1e-12);
  EXPECT_NEAR((P * Eigen::Vector4d(0, 0, 10.0, 1)).hnormalized().z(), 1.0, 1e-12);
}

TEST(Renderer, BoxCornersLandWithinOnePixelOfTheirProjection) {
  const ObjectDatabase& db = testing::TestDatabase();
  const Scene scene = OneObject("salt_box", {0.02, -0.03, 0.07}, 0.4);
  const Eigen::Isometry3d X_world_camera = LookAt({0.5, 0.3, 0.45}, {0, 0, 0.05});
  const StereoCameraConfig camera = NoiseFreeCamera();
  const RenderedView view = TestRenderer().Render(scene, X_world_camera, camera, 1);
  const Eigen::Vector3d h = db.Get("salt_box").shape.half_extents_m;
  std::vector<Eigen::Vector2d> corners;
  for (int i = 0; i < 8; ++i) {
    const Eigen::Vector3d p_object((i & 1 ? 1 : -1) * h.x(), (i & 2 ? 1 : -1) * h.y(), (i & 4 ? 1 : -1) * h.z());
    corners.push_back(view.intrinsics.Project(X_world_camera.inverse() * scene.objects[0].X_world_object * p_object));
  }
  const auto hull = ConvexHull(corners);
  ASSERT_GE(hull.size(), 4u);
  int inside = 0;
  for (int y = 0; y < view.intrinsics.height; ++y)
    for (int x = 0; x < view.intrinsics.width; ++x) {
      const double d = SignedDistance(hull, Eigen::Vector2d(x, y));
      const bool is_box = view.instance_id.at(x, y) == 1;
      if (d < -1.0) {
        ASSERT_TRUE(is_box) << "pixel " << x << "," << y << " inside the silhouette by " << -d;
      }
      if (d > 1.0) {
        ASSERT_FALSE(is_box) << "pixel " << x << "," << y << " outside the silhouette by " << d;
      }
      inside += is_box;
    }
  EXPECT_GT(inside, 2000);
  // Every silhouette corner has a box pixel within 1 px (plus half a pixel's diagonal).
  for (const Eigen::Vector2d& c : hull) {
    double nearest = 1e9;
    for (int y = int(c.y()) - 3; y <= int(c.y()) + 3; ++y)
      for (int x = int(c.x()) - 3; x <= int(c.x()) + 3; ++x)
        if (view.instance_id.at(x, y) == 1) nearest = std::min(nearest, (Eigen::Vector2d(x, y) - c).norm());
    EXPECT_LE(nearest, 1.0 + 0.71) << "corner " << c.transpose();
  }
}

TEST(Renderer, DepthMatchesRayCastingWithinOneMillimetre) {
  const ObjectDatabase& db = testing::TestDatabase();
  const Scene scene = OneObject("salt_box", {0.02, -0.03, 0.07}, 0.4);
  const Eigen::Isometry3d X_world_camera = LookAt({0.6, 0.4, 0.5}, {0, 0, 0.0});
  const RenderedView view = TestRenderer().Render(scene, X_world_camera, NoiseFreeCamera(), 1);
  const Eigen::Isometry3d X_object_camera = scene.objects[0].X_world_object.inverse() * X_world_camera;
  const Eigen::Vector3d h = db.Get("salt_box").shape.half_extents_m;
  int table = 0, box = 0;
  double worst = 0;
  for (int y = 0; y < view.intrinsics.height; ++y)
    for (int x = 0; x < view.intrinsics.width; ++x) {
      const Eigen::Vector3d ray_camera = Ray(view.intrinsics, x, y);  // z = 1: distance along it is depth
      const std::uint32_t id = view.instance_id.at(x, y);
      double expected = 0;
      if (id == kTableInstance) {
        const Eigen::Vector3d o = X_world_camera.translation(), d = X_world_camera.linear() * ray_camera;
        expected = -o.z() / d.z();
        ++table;
      } else if (id == 1) {
        const auto t = HitBox(X_object_camera.translation(), X_object_camera.linear() * ray_camera, h);
        if (!t) continue;  // a silhouette pixel whose centre ray just misses
        expected = *t;
        ++box;
      } else {
        ASSERT_EQ(view.depth_m.at(x, y), 0.0f);
        continue;
      }
      worst = std::max(worst, std::abs(view.depth_m.at(x, y) - expected));
    }
  EXPECT_GT(table, 10000);
  EXPECT_GT(box, 2000);
  EXPECT_LT(worst, 0.001);
}

TEST(Renderer, ObjectBehindAnotherIsAbsentFromTheIdImage) {
  const ObjectDatabase& db = testing::TestDatabase();
  Scene scene = OneObject("rice_box", {0.3, 0, 0.095}, 1.5707963);
  const Scene hidden_alone = OneObject("salt_box", {-0.1, 0, 0.07}, 1.5707963);
  scene.objects.push_back(hidden_alone.objects[0]);
  ASSERT_TRUE(CheckScene(scene, db).empty());
  const Eigen::Isometry3d X_world_camera = LookAt({0.8, 0, 0.1}, {0, 0, 0.1});
  const auto count = [](const RenderedView& v, std::uint32_t id) {
    return std::count(v.instance_id.data.begin(), v.instance_id.data.end(), id);
  };
  const RenderedView alone = TestRenderer().Render(hidden_alone, X_world_camera, NoiseFreeCamera(), 1);
  EXPECT_GT(count(alone, 1), 500);  // visible on its own...
  const RenderedView both = TestRenderer().Render(scene, X_world_camera, NoiseFreeCamera(), 1);
  EXPECT_GT(count(both, 1), 5000);
  EXPECT_EQ(count(both, 2), 0);  // ...and hidden behind the rice box
}

TEST(Renderer, StereoDisparityOfAFrontoParallelPlaneIsFocalTimesBaselineOverDepth) {
  // The rice box's -y face (x in [-6, 6] cm, z in [0, 19] cm) faces the camera at Z = 0.6 m.
  const Scene scene = OneObject("rice_box", {0, 0, 0.095}, 0.0);
  StereoCameraConfig camera = NoiseFreeCamera();
  camera.baseline_m = 0.08;
  const double Z = 0.6, disparity = camera.fx * camera.baseline_m / Z;  // 70 px
  const Eigen::Vector3d eye(-0.04, -0.03 - Z, 0.095);
  const StereoFrame frame = TestRenderer().RenderStereo(scene, LookAt(eye, eye + Eigen::Vector3d::UnitY()), camera, 1);
  const auto grey = [](const ImageU8& im, int x, int y) {
    return GreyOf(im.at(x, y, 0), im.at(x, y, 1), im.at(x, y, 2));
  };
  const auto mean_difference = [&](int shift) {
    double sum = 0;
    int n = 0;
    for (int y = 0; y < camera.height; ++y)
      for (int x = 0; x < camera.width; ++x) {
        if (frame.left.instance_id.at(x, y) != 1 || x - shift < 0) continue;
        // Away from the face's edges in both images.
        bool interior = true;
        for (int dy = -3; dy <= 3 && interior; ++dy)
          for (int dx = -3; dx <= 3 && interior; ++dx)
            interior = frame.left.instance_id.at(std::clamp(x + dx, 0, camera.width - 1),
                                                 std::clamp(y + dy, 0, camera.height - 1)) == 1;
        if (!interior) continue;
        EXPECT_NEAR(frame.left.depth_m.at(x, y), Z, 0.001);
        sum += std::abs(grey(frame.left.rgb, x, y) - grey(frame.right.rgb, x - shift, y));
        ++n;
      }
    EXPECT_GT(n, 5000);
    return sum / n;
  };
  const int d = static_cast<int>(std::lround(disparity));
  ASSERT_NEAR(disparity, d, 1e-9);
  const double at_d = mean_difference(d);
  EXPECT_LT(at_d, 1.0);
  EXPECT_GT(mean_difference(d - 2), 3 * at_d + 2);
  EXPECT_GT(mean_difference(d + 2), 3 * at_d + 2);
  EXPECT_TRUE(frame.right.X_world_camera.translation().isApprox(eye + Eigen::Vector3d(camera.baseline_m, 0, 0)));
}

TEST(Renderer, SameSeedGivesTheSameImagesAndNoiseHasTheConfiguredSigma) {
  const ObjectDatabase& db = testing::TestDatabase();
  const Scene scene = KitchenFig4(db);
  const Eigen::Isometry3d X = MakeViewpoints({})[5].X_world_camera;  // viewpoint 6
  StereoCameraConfig camera;
  camera.noise_sigma = 4.0;
  const StereoFrame a = TestRenderer().RenderStereo(scene, X, camera, 42);
  const StereoFrame b = TestRenderer().RenderStereo(scene, X, camera, 42);
  const StereoFrame c = TestRenderer().RenderStereo(scene, X, camera, 43);
  EXPECT_EQ(a.left.rgb, b.left.rgb);
  EXPECT_EQ(a.right.rgb, b.right.rgb);
  EXPECT_EQ(a.left.depth_m, b.left.depth_m);
  EXPECT_NE(a.left.rgb, c.left.rgb);
  EXPECT_NE(a.left.rgb, a.right.rgb);
  const RenderedView clean = TestRenderer().Render(scene, X, NoiseFreeCamera(), 0);
  double sum = 0, sum2 = 0;
  for (std::size_t i = 0; i < clean.rgb.data.size(); ++i) {
    const double e = double(a.left.rgb.data[i]) - clean.rgb.data[i];
    sum += e;
    sum2 += e * e;
  }
  const double n = static_cast<double>(clean.rgb.data.size());
  EXPECT_NEAR(std::sqrt(sum2 / n - (sum / n) * (sum / n)), camera.noise_sigma, 0.3 * camera.noise_sigma);
  std::set<std::uint32_t> visible(clean.instance_id.data.begin(), clean.instance_id.data.end());
  EXPECT_TRUE(visible.count(kTableInstance));
  EXPECT_GE(visible.size(), 9u) << "objects of kitchen-fig4 visible from viewpoint 6";
}

TEST(Renderer, RenderersMadeAndDroppedInTwoThreadsAtOnceAllWork) {
  // Episodes run side by side in one process (nextview eval): one camera's renderer going
  // away must not terminate the EGL display another is being made on (it did, once in 240
  // episodes: "no EGL config for OpenGL ES 3 (EGL_NOT_INITIALIZED)").
  const ObjectDatabase& db = testing::TestDatabase();
  const Scene scene = OneObject(db.classes().front().name, {0.0, 0.0, 0.05}, 0.3);
  StereoCameraConfig camera = NoiseFreeCamera();
  camera.width = 64;
  camera.height = 48;
  std::atomic<int> failures{0}, renders{0};
  std::vector<std::string> errors(2);
  const auto work = [&](int thread) {
    for (int i = 0; i < 20; ++i) {
      try {
        Renderer renderer(db);
        const auto view = renderer.Render(scene, LookAt({0.6, 0.0, 0.4}, {0.0, 0.0, 0.05}), camera, 1, false);
        if (view.rgb.width == 64) ++renders;
      } catch (const std::exception& e) {
        ++failures;
        errors[static_cast<std::size_t>(thread)] = e.what();
      }
    }
  };
  std::thread a(work, 0), b(work, 1);
  a.join();
  b.join();
  EXPECT_EQ(failures.load(), 0) << errors[0] << " | " << errors[1];
  EXPECT_EQ(renders.load(), 40);
}

TEST(RendererDeathTest, MissingEglDriverNamesThePackageToInstall) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  EXPECT_EXIT(
      {
        // glvnd finds no vendor library: what a machine without libegl-mesa0 sees.
        setenv("__EGL_VENDOR_LIBRARY_FILENAMES", "/nonexistent/egl_vendor.json", 1);
        setenv("__EGL_VENDOR_LIBRARY_DIRS", "/nonexistent", 1);
        try {
          Renderer renderer(testing::TestDatabase());
        } catch (const RendererError& e) {
          std::fprintf(stderr, "%s\n", e.what());
          std::exit(std::string(e.what()).find("libegl-mesa0") != std::string::npos ? 0 : 1);
        }
        std::exit(2);
      },
      ::testing::ExitedWithCode(0), "libegl-mesa0");
}

}  // namespace
}  // namespace nextview::sim
