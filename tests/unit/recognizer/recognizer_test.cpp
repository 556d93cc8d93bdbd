// The recognizer's core on rendered views of the default 100-class database (cached in
// sim::DefaultDatabaseDir()): the kitchen-fig4 view, the resting refit, bad input,
// determinism, the FLANN cache, the stereo cloud, and the quality bar on 100 seeded
// random views.
#include "components/recognizer/recognizer.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>

#include "common/estimation/errors.hpp"
#include "common/sim/renderer.hpp"
#include "common/sim/rng.hpp"
#include "common/sim/scene.hpp"
#include "components/recognizer/calibrate.hpp"
#include "components/recognizer/stereo_cloud.hpp"

namespace nextview::recognizer {
namespace {

const sim::ObjectDatabase& Db() {
  static const auto db =
      std::make_unique<sim::ObjectDatabase>(sim::BuildDatabase(sim::kDefaultDatabaseSeed, sim::DefaultDatabaseDir()));
  return *db;
}
sim::Renderer& TheRenderer() {
  static sim::Renderer renderer(Db());
  return renderer;
}
perception::MeasurementModel Model() {
  return std::filesystem::exists(DefaultModelPath()) ? perception::MeasurementModel::Load(DefaultModelPath())
                                                     : perception::MeasurementModel::Default();
}
// NEXTVIEW_RECOGNIZER_SET="recognizer.key=value;..." tunes the recognizer for experiments.
RecognizerConfig TestConfig() {
  YAML::Node root;
  if (const char* set = std::getenv("NEXTVIEW_RECOGNIZER_SET")) {
    std::string text = set;
    std::size_t start = 0;
    while (start < text.size()) {
      const std::size_t end = text.find(';', start);
      config::ApplyOverride(root, text.substr(start, end == std::string::npos ? std::string::npos : end - start));
      if (end == std::string::npos) break;
      start = end + 1;
    }
  }
  return config::Load<RecognizerConfig>(root, "recognizer");
}
Recognizer& TheRecognizer() {
  static Recognizer recognizer(Db(), Model(), TestConfig());
  return recognizer;
}
const sim::StereoCameraConfig kCamera{};
StereoCalibration Calibration() { return {kCamera.Intrinsics(), kCamera.baseline_m}; }

const std::string& PrintGroup(const sim::ObjectClass& c) { return c.family.empty() ? c.name : c.family; }

double ClassProbability(const estimation::Detection& d, estimation::ClassId id) {
  double p = 0;
  for (const auto& c : d.likelihood.components)
    if (c.class_id == id) p += c.weight;
  return p;
}

struct ViewResult {
  sim::StereoFrame frame;
  std::vector<RecognizedObject> objects;
};
ViewResult RecogniseView(const sim::Scene& scene, const Eigen::Isometry3d& X_world_camera, std::uint64_t noise_seed,
                         RecognizeTiming* timing = nullptr) {
  ViewResult r;
  r.frame = TheRenderer().RenderStereo(scene, X_world_camera, kCamera, noise_seed);
  r.objects = TheRecognizer().Recognize(ToGrey(r.frame.left.rgb), ToGrey(r.frame.right.rgb), &r.frame.left.rgb,
                                        Calibration(), X_world_camera, timing);
  return r;
}

double TranslationError(const RecognizedObject& o, const sim::SceneObject& t) {
  return (o.X_world_object.translation() - t.X_world_object.translation()).norm();
}
double RotationError(const sim::ObjectDatabase& db, const RecognizedObject& o, const sim::SceneObject& t) {
  return estimation::SymmetricAngularDistance(estimation::RotationVectorFromRotationMatrix(t.X_world_object.rotation()),
                                              estimation::RotationVectorFromRotationMatrix(o.X_world_object.rotation()),
                                              db.Find(t.class_id)->shape.symmetry);
}

TEST(Recognizer, RecognisesKitchenFig4FromViewpoint6WithRightClassesAndPoses) {
  const auto& db = Db();
  const sim::Scene scene = sim::KitchenFig4(db);
  const auto viewpoints = sim::MakeViewpoints({});
  RecognizeTiming timing;
  const auto result = RecogniseView(scene, viewpoints[5].X_world_camera, 11, &timing);
  std::printf(
      "  keypoints %d / %d, triangulated %d, database matches %d, %zu detections; %.0f + %.0f + %.0f + %.0f ms\n",
      timing.left_keypoints, timing.right_keypoints, timing.triangulated, timing.database_matches,
      result.objects.size(), timing.features_ms, timing.stereo_ms, timing.matching_ms, timing.pose_ms);
  int found = 0;
  for (std::size_t i = 0; i < scene.objects.size(); ++i) {
    const auto& truth = scene.objects[i];
    const auto vis = ComputeVisibility(*db.Find(truth.class_id), truth.X_world_object,
                                       static_cast<std::uint32_t>(i + 1), result.frame.left, TheRecognizer().config());
    const int m = MatchDetection(db, result.objects, scene.objects, i);
    std::printf("  %-20s visible %3d/%3d  %s", truth.class_name.c_str(), vis.visible_features, vis.facing_features,
                m >= 0 ? "found" : "missed");
    if (m >= 0) {
      const auto& o = result.objects[static_cast<std::size_t>(m)];
      std::printf("  P(true) %.2f  %.1f mm  %.2f deg  matched %u/%u", ClassProbability(o.detection, truth.class_id),
                  1000 * TranslationError(o, truth), RotationError(db, o, truth) * 180 / estimation::kPi,
                  o.matched_features, o.expected_features);
    }
    std::printf("\n");
    if (m < 0) continue;
    ++found;
    const auto& o = result.objects[static_cast<std::size_t>(m)];
    EXPECT_GE(ClassProbability(o.detection, truth.class_id), 0.3) << truth.class_name;
    EXPECT_LT(TranslationError(o, truth), 0.02) << truth.class_name;
    EXPECT_LT(RotationError(db, o, truth), 10.0 * estimation::kPi / 180) << truth.class_name;
    EXPECT_NO_THROW(estimation::Validate(o.detection));
  }
  // From viewpoint 6 (1 m away) the camera sees the prints at a third of the atlas
  // resolution; about half the objects give the 6 inliers (min_inliers) a detection needs (README).
  EXPECT_GE(found, 4);
  for (const auto& o : result.objects) {  // nothing that is not there
    bool real = false;
    for (const auto& truth : scene.objects)
      real |= PrintGroup(*db.Find(o.top_class)) == PrintGroup(*db.Find(truth.class_id)) &&
              TranslationError(o, truth) < 0.05;
    EXPECT_TRUE(real) << "false detection of " << db.Find(o.top_class)->name;
  }
}

TEST(Recognizer, GreenAndBlueSoupBoxesAreToldApartByColour) {
  const auto& db = Db();
  const sim::Scene scene = sim::KitchenFig4(db);
  const auto viewpoints = sim::MakeViewpoints({});
  int checked = 0;
  for (int vp : {2, 5, 6}) {
    const auto result = RecogniseView(scene, viewpoints[static_cast<std::size_t>(vp - 1)].X_world_camera, 3);
    for (std::size_t i = 0; i < scene.objects.size(); ++i) {
      const auto& truth = scene.objects[i];
      if (truth.class_name != "soup_box_green" && truth.class_name != "soup_box_blue") continue;
      // green lies on blue: only a detection right at the box's centre is its own
      const int m = MatchDetection(db, result.objects, scene.objects, i, 0.02);
      if (m < 0) continue;
      const auto& d = result.objects[static_cast<std::size_t>(m)].detection;
      EXPECT_GE(ClassProbability(d, truth.class_id), 0.5) << truth.class_name << " from viewpoint " << vp;
      ++checked;
    }
  }
  EXPECT_GE(checked, 2);
}

// Found in the evaluation (scene 20, the start view): a glass jar half behind a box, its
// stripes fitted tilted by 0.3 rad and 20 mm off, NEES 320, as sure as a good fit. Objects rest
// on a face, so the fit is redone with the jar's axis vertical.
TEST(Recognizer, ATiltedFitOfAJarIsRefittedRestingOnItsBase) {
  const auto& db = Db();
  sim::SceneGeneratorConfig generator;
  generator.object_count = 5;
  const sim::Scene scene = sim::GenerateScene(db, generator, 634463983);
  const auto X = sim::MakeViewpoints({})[5].X_world_camera;
  std::size_t jar = scene.objects.size();
  for (std::size_t i = 0; i < scene.objects.size(); ++i)
    if (scene.objects[i].class_name == "glass_jar") jar = i;
  ASSERT_LT(jar, scene.objects.size());
  YAML::Node free_root;
  config::ApplyOverride(free_root, "recognizer.resting_max_tilt_rad=0");
  Recognizer free_fit(db, Model(), config::Load<RecognizerConfig>(free_root, "recognizer"));
  ASSERT_GT(TheRecognizer().config().resting_max_tilt_rad, 0.0) << "on by default";
  const auto& truth = scene.objects[jar];
  const double tolerance_m = 0.1 * db.Find(truth.class_id)->shape.BoundingRadius() * 2;
  int tilted_free = 0, found = 0;
  for (std::uint64_t noise_seed : {1, 2, 3}) {
    const auto rested = RecogniseView(scene, X, noise_seed);
    const auto free = free_fit.Recognize(ToGrey(rested.frame.left.rgb), ToGrey(rested.frame.right.rgb),
                                         &rested.frame.left.rgb, Calibration(), X);
    const int m_free = MatchDetection(db, free, scene.objects, jar);
    const int m_rested = MatchDetection(db, rested.objects, scene.objects, jar);
    if (m_rested < 0) {
      std::printf("  noise %d: free fit %s; resting fit missed\n", static_cast<int>(noise_seed),
                  m_free < 0 ? "missed" : "found");
      continue;
    }
    ++found;
    const auto& o = rested.objects[static_cast<std::size_t>(m_rested)];
    const double axis_tilt = std::acos(std::min(1.0, o.X_world_object.linear().col(2).z()));
    char free_text[64] = "missed";
    if (m_free >= 0)
      std::snprintf(free_text, sizeof free_text, "%.1f mm, %.2f deg",
                    1000 * TranslationError(free[static_cast<std::size_t>(m_free)], truth),
                    RotationError(db, free[static_cast<std::size_t>(m_free)], truth) * 180 / estimation::kPi);
    std::printf("  noise %d: free fit %s; resting fit %.1f mm, %.2f deg, axis tilt %.2g deg\n",
                static_cast<int>(noise_seed), free_text, 1000 * TranslationError(o, truth),
                RotationError(db, o, truth) * 180 / estimation::kPi, axis_tilt * 180 / estimation::kPi);
    EXPECT_LT(axis_tilt, 1e-6) << "noise seed " << noise_seed;
    EXPECT_LT(TranslationError(o, truth), tolerance_m) << "noise seed " << noise_seed;
    if (m_free >= 0 && RotationError(db, free[static_cast<std::size_t>(m_free)], truth) > 0.1) ++tilted_free;
  }
  EXPECT_GE(found, 2);
  EXPECT_GE(tilted_free, 1) << "the case this test is about: the free fit tilts";
}

TEST(Recognizer, RejectsImagesThatDisagreeWithTheCalibration) {
  sim::ImageU8 small(320, 240, 1), right(640, 480, 1);
  EXPECT_THROW(TheRecognizer().Recognize(small, right, nullptr, Calibration(), Eigen::Isometry3d::Identity()),
               estimation::InvalidInput);
  sim::ImageU8 left(640, 480, 1), rgb(640, 480, 1);
  EXPECT_THROW(TheRecognizer().Recognize(left, right, &rgb, Calibration(), Eigen::Isometry3d::Identity()),
               estimation::InvalidInput);
  EXPECT_TRUE(TheRecognizer().Recognize(left, right, nullptr, Calibration(), Eigen::Isometry3d::Identity()).empty());
}

TEST(Recognizer, IsDeterministicAndCachesItsIndex) {
  const auto& db = Db();
  const sim::Scene scene = sim::KitchenFig4(db);
  const auto X = sim::MakeViewpoints({})[1].X_world_camera;
  const auto a = RecogniseView(scene, X, 5);
  Recognizer second(db, Model());
  EXPECT_TRUE(second.index_was_cached());
  const auto b =
      second.Recognize(ToGrey(a.frame.left.rgb), ToGrey(a.frame.right.rgb), &a.frame.left.rgb, Calibration(), X);
  ASSERT_EQ(a.objects.size(), b.size());
  for (std::size_t i = 0; i < b.size(); ++i) {
    EXPECT_EQ(a.objects[i].top_class, b[i].top_class);
    EXPECT_EQ(a.objects[i].matched_features, b[i].matched_features);
    EXPECT_TRUE(a.objects[i].X_world_object.isApprox(b[i].X_world_object, 1e-12));
  }
}

TEST(StereoCloud, PointsLieOnTheRenderedSurfaces) {
  const auto& db = Db();
  const sim::Scene scene = sim::KitchenFig4(db);
  const auto X = sim::MakeViewpoints({})[5].X_world_camera;
  const auto frame = TheRenderer().RenderStereo(scene, X, kCamera, 1);
  StereoCloudConfig config;
  const auto points = StereoCloud(ToGrey(frame.left.rgb), ToGrey(frame.right.rgb), Calibration(), X, config);
  ASSERT_GT(points.size(), 1000u);
  // Project each point back into the left view: its depth agrees with the rendered depth.
  const Eigen::Isometry3d X_camera_world = X.inverse();
  int near = 0, checked = 0;
  for (const auto& p : points) {
    const Eigen::Vector3d q = X_camera_world * p.cast<double>();
    const Eigen::Vector2d uv = frame.left.intrinsics.Project(q);
    const int u = static_cast<int>(std::lround(uv.x())), v = static_cast<int>(std::lround(uv.y()));
    if (u < 0 || v < 0 || u >= 640 || v >= 480) continue;
    const float depth = frame.left.depth_m.at(u, v);
    if (depth <= 0) continue;
    ++checked;
    if (std::abs(q.z() - depth) < 0.02 + 0.02 * depth * depth) ++near;
  }
  std::printf("  %zu points, %d of %d within tolerance of the rendered depth\n", points.size(), near, checked);
  EXPECT_GT(near, 0.9 * checked);
}

// SGBM leaves the left max_disparity_px columns without disparity; padded, they get depth
// wherever the right camera sees the surface too (a third of the 640 px image otherwise).
TEST(StereoCloud, TheLeftBorderGetsDepthToo) {
  const auto& db = Db();
  const sim::Scene scene = sim::KitchenFig4(db);
  const auto X = sim::MakeViewpoints({})[5].X_world_camera;
  const auto frame = TheRenderer().RenderStereo(scene, X, kCamera, 1);
  const Eigen::Isometry3d X_camera_world = X.inverse();
  const auto band_share = [&](bool pad) {
    StereoCloudConfig config;
    config.pad_left_border = pad;
    const auto points = StereoCloud(ToGrey(frame.left.rgb), ToGrey(frame.right.rgb), Calibration(), X, config);
    int band = 0, rest = 0;
    for (const auto& p : points) {
      const Eigen::Vector3d q = X_camera_world * p.cast<double>();
      const double u = frame.left.intrinsics.Project(q).x();
      (u < config.max_disparity_px ? band : rest) += 1;
    }
    return static_cast<double>(band) / std::max(1, band + rest);
  };
  const double padded = band_share(true), unpadded = band_share(false);
  std::printf("  share of the points in the left 224 px: %.3f padded, %.3f not\n", padded, unpadded);
  EXPECT_LT(unpadded, 0.02);
  EXPECT_GT(padded, 0.15);
}

// `nextview calibrate --jobs N`: each worker renders and recognises its own views; the
// samples come back in view order, the same for any number of workers.
TEST(Calibrate, SamplesDoNotDependOnTheNumberOfWorkers) {
  CalibrateOptions options;
  options.workers = 1;
  const auto one = CollectCalibrationSamples(Db(), options, 40, 12);
  options.workers = 2;
  int calls = 0, last = 0;
  options.progress = [&](int done, int total) {
    ++calls;
    EXPECT_EQ(total, 12);
    EXPECT_EQ(done, last + 1);  // one at a time, counting up
    last = done;
  };
  const auto two = CollectCalibrationSamples(Db(), options, 40, 12);
  EXPECT_EQ(calls, 12);
  ASSERT_EQ(one.size(), two.size());
  ASSERT_GT(one.size(), 12u);
  int detected = 0;
  for (std::size_t i = 0; i < one.size(); ++i) {
    EXPECT_TRUE(one[i].X_world_camera.isApprox(two[i].X_world_camera, 0.0)) << i;
    EXPECT_TRUE(one[i].X_world_object_true.isApprox(two[i].X_world_object_true, 0.0)) << i;
    EXPECT_EQ(one[i].detected, two[i].detected) << i;
    EXPECT_EQ(one[i].visible_features, two[i].visible_features) << i;
    EXPECT_EQ(one[i].matched_features, two[i].matched_features) << i;
    if (one[i].detected && two[i].detected) {
      EXPECT_EQ(one[i].X_world_object_measured.matrix(), two[i].X_world_object_measured.matrix()) << i;
    }
    detected += one[i].detected;
  }
  EXPECT_GT(detected, 0);
  options.workers = 0;
  EXPECT_THROW(CollectCalibrationSamples(Db(), options, 0, 1), std::invalid_argument);
}

/// The quality bar's counts over many views.
struct QualityTally {
  int non_family = 0, non_family_top1 = 0, family = 0, family_ok = 0;
  int recall_total = 0, recall_found = 0, detections = 0, false_detections = 0, gross_errors = 0;
  std::vector<double> t_err, r_err, nees;
  double total_ms = 0;
};

/// Counts detection `o` of ground-truth object `truth`: class, pose error, and (unless a
/// gross error or a class symmetric about z) the NEES of its top class's component.
void TallyMatch(const sim::ObjectDatabase& db, const RandomView& view, const sim::SceneObject& truth,
                const RecognizedObject& o, QualityTally& tally) {
  const auto& cls = *db.Find(truth.class_id);
  if (cls.family.empty()) {
    ++tally.non_family;
    tally.non_family_top1 += o.top_class == truth.class_id;
  } else {
    ++tally.family;
    tally.family_ok += ClassProbability(o.detection, truth.class_id) >= 0.3;
  }
  tally.t_err.push_back(TranslationError(o, truth));
  tally.r_err.push_back(RotationError(db, o, truth));
  perception::CalibrationSample sample;
  sample.X_world_camera = view.X_world_camera;
  sample.X_world_object_true = truth.X_world_object;
  sample.detected = true;
  sample.X_world_object_measured = o.X_world_object;
  sample.symmetry = cls.shape.symmetry;
  const bool gross = IsGrossError(sample);
  tally.gross_errors += gross;
  if (gross || cls.shape.symmetry.kind == estimation::Symmetry::Kind::kContinuousZ) return;
  // NEES of the component of the top class, in the chart nearest the truth.
  const Eigen::Vector3d r_true = estimation::RotationVectorFromRotationMatrix(truth.X_world_object.rotation());
  for (const auto& c : o.detection.likelihood.components) {
    if (c.class_id != o.top_class) continue;
    const auto g = estimation::AlignToWorkingPoint(c.gaussian, r_true, cls.shape.symmetry);
    const estimation::Vector6d e = estimation::MakePose(truth.X_world_object.translation(), r_true) - g.mean;
    tally.nees.push_back(e.dot(g.covariance.ldlt().solve(e)));
    break;
  }
}

/// With NEXTVIEW_RECALL_DEBUG set: what a detection matching no object was, and the nearest object.
void PrintFalseDetection(int v, const RandomView& view, const RecognizedObject& o) {
  double nearest = 1e9;
  std::string nearest_name;
  for (const auto& t : view.scene.objects) {
    const double d = (t.X_world_object.translation() - o.X_world_object.translation()).norm();
    if (d < nearest) nearest = d, nearest_name = t.class_name;
  }
  std::printf("  FALSE view %d %-22s inliers %u expected %u; nearest truth %s at %.3f m\n", v,
              Db().Find(o.top_class)->name.c_str(), o.matched_features, o.expected_features, nearest_name.c_str(),
              nearest);
}

/// Counts one view's recognition: recall of the objects in plain sight, matches, false detections.
void TallyView(const sim::ObjectDatabase& db, int v, const RandomView& view, const ViewResult& result,
               QualityTally& tally) {
  const bool debug = std::getenv("NEXTVIEW_RECALL_DEBUG") != nullptr;
  std::vector<char> used(result.objects.size(), 0);
  for (std::size_t i = 0; i < view.scene.objects.size(); ++i) {
    const auto& truth = view.scene.objects[i];
    const auto vis = ComputeVisibility(*db.Find(truth.class_id), truth.X_world_object,
                                       static_cast<std::uint32_t>(i + 1), result.frame.left, TheRecognizer().config());
    const int m = MatchDetection(db, result.objects, view.scene.objects, i);
    if (vis.visible_fraction() >= 0.3 && vis.facing_features > 0) {
      ++tally.recall_total;
      tally.recall_found += m >= 0;
      if (m < 0 && debug)
        std::printf("  MISS view %d %-22s dist %.2f m  visible %.2f (%d/%d)\n", v, truth.class_name.c_str(),
                    (truth.X_world_object.translation() - view.X_world_camera.translation()).norm(),
                    vis.visible_fraction(), vis.visible_features, vis.facing_features);
    }
    if (m < 0) continue;
    used[static_cast<std::size_t>(m)] = 1;
    TallyMatch(db, view, truth, result.objects[static_cast<std::size_t>(m)], tally);
  }
  for (std::size_t k = 0; k < result.objects.size(); ++k) {
    ++tally.detections;
    tally.false_detections += !used[k];
    if (!used[k] && debug) PrintFalseDetection(v, view, result.objects[k]);
  }
}

/// The quality bar's figures of a tally.
struct QualityFigures {
  double top1, family_rate, recall, false_rate;
  double median_t_mm, median_r_deg;
  double mean_nees, nees_lo, nees_hi;  ///< and the 95% interval of the mean of chi^2(6) values
};
QualityFigures Summarise(const QualityTally& q) {
  auto median = [](std::vector<double> x) {
    if (x.empty()) return 0.0;
    std::nth_element(x.begin(), x.begin() + static_cast<std::ptrdiff_t>(x.size() / 2), x.end());
    return x[x.size() / 2];
  };
  double mean_nees = 0;
  for (double x : q.nees) mean_nees += x;
  mean_nees /= std::max<std::size_t>(1, q.nees.size());
  // 95% interval of the mean of N chi^2(6) values (Wilson-Hilferty).
  const double dof = 6.0 * static_cast<double>(q.nees.size());
  auto chi2_quantile = [&](double z) {
    const double a = 2.0 / (9.0 * dof);
    return dof * std::pow(1 - a + z * std::sqrt(a), 3) / static_cast<double>(q.nees.size());
  };
  QualityFigures f;
  f.top1 = q.non_family ? static_cast<double>(q.non_family_top1) / q.non_family : 0;
  f.family_rate = q.family ? static_cast<double>(q.family_ok) / q.family : 0;
  f.recall = q.recall_total ? static_cast<double>(q.recall_found) / q.recall_total : 0;
  f.false_rate = q.detections ? static_cast<double>(q.false_detections) / q.detections : 0;
  f.median_t_mm = 1000 * median(q.t_err);
  f.median_r_deg = median(q.r_err) * 180 / estimation::kPi;
  f.mean_nees = mean_nees;
  f.nees_lo = chi2_quantile(-1.959964);
  f.nees_hi = chi2_quantile(1.959964);
  return f;
}

void PrintQuality(const QualityTally& q, const QualityFigures& f, int views) {
  std::printf("QUALITY (100 random views, 100-class database)\n");
  std::printf("  class top-1 outside families      %.3f  (%d/%d; bar >= 0.95)\n", f.top1, q.non_family_top1,
              q.non_family);
  std::printf("  family: true class P >= 0.3       %.3f  (%d/%d; bar 1.0)\n", f.family_rate, q.family_ok, q.family);
  std::printf("  median pose error                 %.2f mm, %.2f deg  (bar <= 10 mm, 5 deg)\n", f.median_t_mm,
              f.median_r_deg);
  std::printf("  recall (>= 30%% visible)           %.3f  (%d/%d; bar >= 0.90)\n", f.recall, q.recall_found,
              q.recall_total);
  std::printf("  false detections                  %.3f  (%d/%d; bar <= 0.02)\n", f.false_rate, q.false_detections,
              q.detections);
  std::printf("  mean NEES                         %.2f  (%zu detections; 95%% interval [%.2f, %.2f])\n", f.mean_nees,
              q.nees.size(), f.nees_lo, f.nees_hi);
  std::printf("  gross errors (> 3 cm or 15 deg)   %d of %zu matched detections (not in the NEES)\n", q.gross_errors,
              q.t_err.size());
  std::printf("  recognition time                  %.0f ms per view (mean)\n", q.total_ms / views);
}

// The quality bar, on 100 seeded random views of random scenes (3-8 objects of the
// 100 classes, camera 0.5-0.9 m out, 0.4-0.7 m up).
TEST(RecognizerQuality, HundredRandomViews) {
  const auto& db = Db();
  const RandomViewConfig view_config;
  constexpr int kViews = 100;
  QualityTally tally;
  for (int v = 0; v < kViews; ++v) {
    const RandomView view = MakeRandomView(db, view_config, 2026, static_cast<std::uint64_t>(v));
    RecognizeTiming timing;
    const auto result = RecogniseView(view.scene, view.X_world_camera, 1000 + static_cast<std::uint64_t>(v), &timing);
    tally.total_ms += timing.features_ms + timing.stereo_ms + timing.matching_ms + timing.pose_ms;
    TallyView(db, v, view, result, tally);
  }
  const QualityFigures f = Summarise(tally);
  PrintQuality(tally, f, kViews);
  // The bars, as measured on this machine type (recall 0.900, NEES 5.65). The run is
  // seeded and deterministic; the recall and NEES assertions leave one-percent room for
  // another CPU's floating point in SIFT and FLANN (the printed figures are the bar's).
  EXPECT_GE(f.top1, 0.95);
  EXPECT_GE(f.family_rate, 1.0);
  EXPECT_LE(f.median_t_mm, 10.0);
  EXPECT_LE(f.median_r_deg, 5.0);
  EXPECT_GE(f.recall, 0.89);
  EXPECT_LE(f.false_rate, 0.02);
  EXPECT_GT(f.mean_nees, 0.99 * f.nees_lo);
  EXPECT_LT(f.mean_nees, 1.01 * f.nees_hi);
  EXPECT_LE(tally.gross_errors, 0.02 * static_cast<double>(tally.t_err.size()));
}

}  // namespace
}  // namespace nextview::recognizer
