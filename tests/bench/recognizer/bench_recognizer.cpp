// bench_recognizer [--frames N]: median time per 640x480 stereo frame against the 100-class
// database, broken into features (SIFT on both images), stereo matching, database matching,
// pose fitting and disparity (the point cloud), next to OpenCV's bare SIFT on the same two
// images in the same run. Frames: kitchen-fig4 from its 8 viewpoints, in turn.
#include <opencv2/core.hpp>
#include <opencv2/features2d.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "common/sim/renderer.hpp"
#include "common/sim/scene.hpp"
#include "components/recognizer/recognizer.hpp"
#include "components/recognizer/stereo_cloud.hpp"

using namespace nextview;

namespace {
double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0 : v[v.size() / 2];
}
double Ms(std::chrono::steady_clock::time_point a, std::chrono::steady_clock::time_point b) {
  return std::chrono::duration<double, std::milli>(b - a).count();
}
}  // namespace

int main(int argc, char** argv) {
  int frames = 24;
  for (int i = 1; i < argc; ++i)
    if (std::strcmp(argv[i], "--frames") == 0 && i + 1 < argc) frames = std::max(1, std::atoi(argv[++i]));
  const auto t_db = std::chrono::steady_clock::now();
  const auto db = sim::BuildDatabase(sim::kDefaultDatabaseSeed, sim::DefaultDatabaseDir());
  recognizer::Recognizer rec(db, std::filesystem::exists(recognizer::DefaultModelPath())
                                     ? perception::MeasurementModel::Load(recognizer::DefaultModelPath())
                                     : perception::MeasurementModel::Default());
  const auto t_ready = std::chrono::steady_clock::now();
  std::printf("database %zu classes; recognizer ready in %.1f s (index %s)\n", db.classes().size(),
              Ms(t_db, t_ready) / 1000, rec.index_was_cached() ? "cached" : "built");
  sim::Renderer renderer(db);
  const sim::StereoCameraConfig camera;
  const recognizer::StereoCalibration calibration{camera.Intrinsics(), camera.baseline_m};
  const auto scene = sim::KitchenFig4(db);
  const auto viewpoints = sim::MakeViewpoints({});
  auto sift = cv::SIFT::create();
  std::vector<double> bare, features, stereo, matching, pose, disparity, cloud, total;
  std::size_t detections = 0;
  for (int f = 0; f < frames; ++f) {
    const auto& vp = viewpoints[static_cast<std::size_t>(f) % viewpoints.size()];
    const auto frame =
        renderer.RenderStereo(scene, vp.X_world_camera, camera, 1 + static_cast<std::uint64_t>(f), false);
    const auto left = recognizer::ToGrey(frame.left.rgb), right = recognizer::ToGrey(frame.right.rgb);
    // bare OpenCV SIFT on the same two images, before the recognizer on even frames and
    // after it on odd ones (whichever runs first pays for cold caches)
    const auto bare_sift = [&] {
      const auto start = std::chrono::steady_clock::now();
      for (const auto* img : {&left, &right}) {
        cv::Mat m(img->height, img->width, CV_8UC1, const_cast<std::uint8_t*>(img->data.data()));
        std::vector<cv::KeyPoint> kp;
        cv::Mat d;
        sift->detectAndCompute(m, cv::noArray(), kp, d);
      }
      return Ms(start, std::chrono::steady_clock::now());
    };
    double bare_ms = f % 2 == 0 ? bare_sift() : 0.0;
    const auto r0 = std::chrono::steady_clock::now();
    recognizer::RecognizeTiming t;
    const auto objects = rec.Recognize(left, right, &frame.left.rgb, calibration, vp.X_world_camera, &t);
    const auto r1 = std::chrono::steady_clock::now();
    if (f % 2 == 1) bare_ms = bare_sift();
    const auto c0 = std::chrono::steady_clock::now();
    double disparity_ms = 0;
    recognizer::StereoCloud(left, right, calibration, vp.X_world_camera, {}, &disparity_ms);
    const auto c1 = std::chrono::steady_clock::now();
    detections += objects.size();
    bare.push_back(bare_ms);
    features.push_back(t.features_ms);
    stereo.push_back(t.stereo_ms);
    matching.push_back(t.matching_ms);
    pose.push_back(t.pose_ms);
    disparity.push_back(disparity_ms);
    cloud.push_back(Ms(c0, c1));
    total.push_back(Ms(r0, r1) + Ms(c0, c1));
  }
  std::printf("%d frames (640x480 stereo, kitchen-fig4, 8 viewpoints), %.1f detections per frame\n", frames,
              static_cast<double>(detections) / frames);
  std::printf("median ms per frame:\n");
  std::printf("  features (SIFT, both images)   %8.1f\n", Median(features));
  std::printf("  stereo matching + triangulation%8.1f\n", Median(stereo));
  std::printf("  database matching (FLANN)      %8.1f\n", Median(matching));
  std::printf("  pose fitting (RANSAC, classes) %8.1f\n", Median(pose));
  std::printf("  disparity (StereoSGBM)         %8.1f\n", Median(disparity));
  std::printf("  point cloud total (+ voxels)   %8.1f\n", Median(cloud));
  std::printf("  whole frame                    %8.1f\n", Median(total));
  std::printf("  bare OpenCV SIFT, both images  %8.1f\n", Median(bare));
  std::printf("  ratio whole frame / bare SIFT  %8.2f  (target <= 1.5)\n", Median(total) / Median(bare));
  return 0;
}
