#include "components/planner/prediction.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include "common/estimation/entropy.hpp"
#include "common/estimation/pose.hpp"
#include "components/planner/poses.hpp"

namespace nextview::planner {

using estimation::ClassId;
using estimation::Matrix6d;

namespace {

/// A predicted detection this unlikely or less is none at all.
constexpr double kNegligibleDetectionProbability = 1e-9;

/// Only hypotheses near the sight line from `eye` to the object at `centre` (of bounding
/// radius `radius_m`) can hide any of its features.
std::vector<const BeliefObject*> OccludersOf(const Belief& belief, std::size_t object_index, const Eigen::Vector3d& eye,
                                             const Eigen::Vector3d& centre, double radius_m) {
  std::vector<const BeliefObject*> occluders;
  for (std::size_t j = 0; j < belief.objects.size(); ++j) {
    if (j == object_index) continue;
    const BeliefObject& other = belief.objects[j];
    if (SegmentPointDistance(eye, centre, other.X_world_map.translation()) < other.bounding_radius_m + radius_m)
      occluders.push_back(&other);
  }
  return occluders;
}

/// Whether the sight line eye -> p (a feature) is hidden by an occluder's shape or by occupied
/// space (up to occupancy_end_margin_m before the feature: its own voxels).
bool SightLineHidden(const PlannerConfig& config, const Eigen::Vector3d& eye, const Eigen::Vector3d& p,
                     const std::vector<const BeliefObject*>& occluders, const OccupancyMap* occupancy) {
  for (const BeliefObject* other : occluders)
    if (perception::RayHitsShape(eye, p, *other->shape, other->X_world_map, config.occlusion_shrink_m)) return true;
  if (occupancy) {
    const Eigen::Vector3d d = p - eye;
    const double length = d.norm();
    const double end = length - config.occupancy_end_margin_m;
    if (end > 0 && occupancy->SegmentOccupied(eye, eye + d * (end / length))) return true;
  }
  return false;
}

}  // namespace

// ---------------------------------------------------------------------------------------
// Class discrimination

std::vector<float> FeatureDiscrimination(const sim::ObjectClass& truth, const sim::ObjectClass& other,
                                         double colour_discrimination) {
  // A feature of `truth` is shared with `other` when `other` has a feature at nearly the same
  // place on the object with a nearly equal descriptor (look-alikes: the same grey print).
  constexpr double kPlaceToleranceM = 0.004;
  constexpr double kDescriptorToleranceSq = 150.0 * 150.0;  // SIFT norms are about 512
  const bool colours_differ = truth.colour != other.colour;
  const double shared_value = colours_differ ? colour_discrimination : 0.0;
  std::vector<float> d(truth.features.size(), 1.0f);
  for (std::size_t i = 0; i < truth.features.size(); ++i) {
    const auto& f = truth.features[i];
    for (const auto& g : other.features) {
      if ((f.p_object_m - g.p_object_m).squaredNorm() > kPlaceToleranceM * kPlaceToleranceM) continue;
      double dist_sq = 0;
      for (std::size_t b = 0; b < f.descriptor.size(); ++b) {
        const double diff = static_cast<double>(f.descriptor[b]) - static_cast<double>(g.descriptor[b]);
        dist_sq += diff * diff;
      }
      if (dist_sq < kDescriptorToleranceSq) {
        d[i] = static_cast<float>(shared_value);
        break;
      }
    }
  }
  return d;
}

void DiscriminationTables::Ensure(const Belief& belief, const sim::ObjectDatabase& database,
                                  double colour_discrimination) {
  for (const auto& object : belief.objects) {
    for (ClassId a : object.classes) {
      for (ClassId b : object.classes) {
        if (a == b || tables_.count({a, b})) continue;
        const auto* ca = database.Find(a);
        const auto* cb = database.Find(b);
        tables_[{a, b}] = FeatureDiscrimination(*ca, *cb, colour_discrimination);
      }
    }
  }
}

const std::vector<float>& DiscriminationTables::Of(ClassId truth, ClassId other) const {
  return tables_.at({truth, other});
}

// ---------------------------------------------------------------------------------------
// Predicted observation

ObservationPredictor::ObservationPredictor(const PlannerConfig& config, const estimation::EstimationConfig& estimation,
                                           perception::MeasurementModel model, const sim::ObjectDatabase& database,
                                           const BeliefModel& beliefs, const sim::CameraIntrinsics& intrinsics)
    : config_(config),
      database_(database),
      beliefs_(beliefs),
      intrinsics_(intrinsics),
      model_(std::move(model)),
      update_config_(estimation),
      shapes_(database.Shapes()) {
  update_config_.geometry_samples = 0;  // "what if" updates fuse each object with its own prediction
}

void ObservationPredictor::EnsureDiscrimination(const Belief& belief) {
  discrimination_.Ensure(belief, database_, config_.colour_discrimination);
}

perception::ViewGeometry ObservationPredictor::ViewFrom(const Candidate& candidate) const {
  return perception::MakeViewGeometry(intrinsics_, candidate.X_world_camera, config_);
}

FeaturePrediction ObservationPredictor::PredictFeatures(const Belief& belief, std::size_t object_index,
                                                        const BeliefComponent& comp,
                                                        const perception::ViewGeometry& view,
                                                        const OccupancyMap* occupancy) const {
  const BeliefObject& object = belief.objects[object_index];
  FeaturePrediction out;
  out.discriminating.assign(object.classes.size(), 0.0);
  const sim::ObjectClass& cls = *comp.object_class;
  const auto visible = perception::VisibleFeatureIndices(cls, comp.X_world_object, view);
  out.visible = static_cast<double>(visible.size());
  if (visible.empty()) return out;

  const Eigen::Vector3d eye = view.X_world_camera.translation();
  const Eigen::Vector3d centre = comp.X_world_object.translation();
  const double radius = cls.shape.BoundingRadius();
  const std::vector<const BeliefObject*> occluders = OccludersOf(belief, object_index, eye, centre, radius);
  std::vector<const std::vector<float>*> tables(object.classes.size(), nullptr);
  for (std::size_t c = 0; c < object.classes.size(); ++c) {
    if (object.classes[c] == comp.class_id) continue;
    tables[c] = &discrimination_.Of(comp.class_id, object.classes[c]);
  }

  const std::size_t rays = static_cast<std::size_t>(config_.occlusion_rays);
  const std::size_t stride = (visible.size() + rays - 1) / rays;
  std::size_t sampled = 0;
  double unoccluded = 0;
  std::vector<double> discriminating(object.classes.size(), 0.0);
  for (std::size_t s = 0; s < visible.size(); s += stride) {
    ++sampled;
    const std::uint32_t f = visible[s];
    const Eigen::Vector3d p = comp.X_world_object * cls.features[f].p_object_m.cast<double>();
    if (SightLineHidden(config_, eye, p, occluders, occupancy)) continue;
    unoccluded += 1;
    for (std::size_t c = 0; c < tables.size(); ++c)
      if (tables[c]) discriminating[c] += (*tables[c])[f];
  }
  const double scale = static_cast<double>(visible.size()) / static_cast<double>(sampled);
  out.unoccluded = unoccluded * scale;
  for (std::size_t c = 0; c < discriminating.size(); ++c) out.discriminating[c] = discriminating[c] * scale;
  return out;
}

std::optional<estimation::Detection> ObservationPredictor::PredictDetection(const BeliefObject& object,
                                                                            const BeliefComponent& comp,
                                                                            const FeaturePrediction& features,
                                                                            const Eigen::Isometry3d& X_world_camera,
                                                                            double* detection_probability) const {
  *detection_probability = 0.0;
  const double matched = model_.ExpectedMatchedFeatures(features.unoccluded);
  if (matched < model_.min_matched_features) return std::nullopt;
  *detection_probability = model_.DetectionProbability(features.unoccluded);
  if (*detection_probability <= kNegligibleDetectionProbability) return std::nullopt;

  Matrix6d R = model_.CovarianceWorld(X_world_camera, comp.mean.head<3>(), comp.mean.tail<3>(), matched);
  R = 0.5 * (R + R.transpose());
  // Class likelihoods: the recognizer's evidence for the true class over another grows with
  // the matched features that tell them apart (see README, "Predicted class likelihood").
  const double match_share = features.unoccluded > 0 ? matched / features.unoccluded : 0.0;
  std::vector<double> likelihood(object.classes.size());
  double total = 0;
  for (std::size_t c = 0; c < object.classes.size(); ++c) {
    const double evidence = config_.class_evidence_per_feature * match_share * features.discriminating[c];
    likelihood[c] = std::exp(-evidence);
    total += likelihood[c];
  }
  const double floor = config_.class_likelihood_floor;
  const double n = static_cast<double>(object.classes.size());
  estimation::Detection detection;
  for (std::size_t c = 0; c < object.classes.size(); ++c) {
    estimation::MixtureComponent m;
    m.weight = (1.0 - floor * n) * likelihood[c] / total + floor;
    if (n == 1) m.weight = 1.0;
    m.class_id = object.classes[c];
    m.gaussian.mean = comp.mean;
    m.gaussian.covariance = R;
    detection.likelihood.components.push_back(m);
  }
  return detection;
}

ObjectPrediction ObservationPredictor::PredictObject(const Belief& belief, std::size_t i,
                                                     const perception::ViewGeometry& view, bool moves,
                                                     const OccupancyMap* occupancy,
                                                     std::vector<ComponentOutcome>* outcomes) const {
  const BeliefObject& object = belief.objects[i];
  const estimation::ObjectHypothesis& prior = moves ? object.moved : object.hypothesis;
  const double prior_entropy = moves ? object.entropy_moved : object.entropy_now;
  ObjectPrediction p;
  p.instance_id = object.hypothesis.instance_id;
  p.prior_entropy = prior_entropy;
  double expected = 0;
  double mass = 0;
  if (outcomes) outcomes->resize(object.components.size());
  for (std::size_t k = 0; k < object.components.size(); ++k) {
    const BeliefComponent& comp = object.components[k];
    if (!comp.enumerated) continue;
    const FeaturePrediction features = PredictFeatures(belief, i, comp, view, occupancy);
    double pd = 0;
    const auto detection = PredictDetection(object, comp, features, view.X_world_camera, &pd);
    double h_detected = prior_entropy;
    if (detection) {
      auto posterior = estimation::UpdateHypothesis(prior, *detection, update_config_, shapes_);
      h_detected = beliefs_.Counted(estimation::EntropyUpperBound(posterior.belief));
      if (outcomes) (*outcomes)[k].posterior = std::move(posterior);
    }
    if (outcomes) (*outcomes)[k].detection_probability = pd;
    expected += comp.weight * (pd * h_detected + (1.0 - pd) * prior_entropy);
    mass += comp.weight;
    p.visible_features += comp.weight * features.visible;
    p.unoccluded_features += comp.weight * features.unoccluded;
    p.detection_probability += comp.weight * pd;
  }
  expected += (1.0 - mass) * prior_entropy;  // components not enumerated: not observed
  p.expected_entropy = expected;
  if (!std::isfinite(expected))
    throw std::runtime_error("object " + std::to_string(p.instance_id) + ": expected entropy is not finite");
  return p;
}

CandidateEvaluation CandidateRow(const PlannerConfig& config, const Belief& belief, const Candidate& candidate,
                                 double cost, std::vector<ObjectPrediction> objects, double unknown_volume_m3) {
  CandidateEvaluation e;
  e.viewpoint_id = candidate.viewpoint_id;
  e.cost = cost;
  double expected_total = 0;
  for (const auto& p : objects) expected_total += p.expected_entropy;
  e.objects = std::move(objects);
  e.expected_entropy = expected_total;
  e.value = belief.entropy_now - expected_total;
  e.unknown_volume_m3 = unknown_volume_m3;
  const double exploration = config.exploration_weight * e.unknown_volume_m3;
  e.reward = -config.alpha * expected_total - e.cost + exploration;
  e.lookahead_value = config.alpha * e.value - e.cost + exploration;
  return e;
}

}  // namespace nextview::planner
