#include "components/planner/belief.hpp"

#include <algorithm>

#include "common/estimation/entropy.hpp"
#include "common/estimation/errors.hpp"
#include "common/estimation/pose.hpp"

namespace nextview::planner {

namespace {

/// A predicted detection at least this likely is taken to happen in the most likely outcome.
constexpr double kLikelyDetection = 0.5;

void FinishBelief(Belief& belief) {
  belief.entropy_now = 0;
  belief.all_satisfied = !belief.objects.empty();
  for (const auto& o : belief.objects) {
    belief.entropy_now += o.entropy_now;
    belief.all_satisfied = belief.all_satisfied && o.satisfied;
  }
}

/// The hypothesis object `o` has after one sampled outcome (true component, detected).
const estimation::ObjectHypothesis* SampledOutcome(const BeliefObject& o, const std::vector<ComponentOutcome>& outcomes,
                                                   std::mt19937_64& rng) {
  std::vector<double> weights;
  for (const auto& c : o.components) weights.push_back(c.weight);
  std::discrete_distribution<std::size_t> pick(weights.begin(), weights.end());
  const std::size_t k = pick(rng);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  if (outcomes[k].posterior && u(rng) < outcomes[k].detection_probability) return &*outcomes[k].posterior;
  return &o.moved;
}

/// The hypothesis object `o` has after the most likely outcome: the heaviest component is the
/// truth; seen when likely.
const estimation::ObjectHypothesis* MostLikelyOutcome(const BeliefObject& o,
                                                      const std::vector<ComponentOutcome>& outcomes) {
  std::size_t best = 0;
  for (std::size_t k = 1; k < o.components.size(); ++k)
    if (o.components[k].weight > o.components[best].weight) best = k;
  if (outcomes[best].posterior && outcomes[best].detection_probability >= kLikelyDetection)
    return &*outcomes[best].posterior;
  return &o.moved;
}

}  // namespace

BeliefModel::BeliefModel(const PlannerConfig& config, const estimation::EstimationConfig& estimation,
                         const sim::ObjectDatabase& database)
    : config_(config),
      estimation_(estimation),
      database_(database),
      transition_(estimation::TransitionModel::FromConfig(estimation)) {}

Belief BeliefModel::MakeBelief(const estimation::Scene& scene, std::vector<std::string>* skipped) const {
  Belief belief;
  for (std::size_t i = 0; i < scene.objects.size(); ++i) {
    const auto& h = scene.objects[i];
    try {
      estimation::Validate(h.belief);
      for (const auto& c : h.belief.components) {
        if (!database_.Find(c.class_id))
          throw estimation::InvalidInput(estimation::InvalidInputKind::kUnknownClass,
                                         "class " + std::to_string(c.class_id) + " is not in the object database");
      }
      belief.objects.push_back(MakeObject(h));
    } catch (const std::exception& e) {
      if (skipped)
        skipped->push_back("object " + std::to_string(i) + " (instance " + std::to_string(h.instance_id) +
                           "): " + e.what());
    }
  }
  FinishBelief(belief);
  return belief;
}

double BeliefModel::Counted(double entropy) const {
  return config_.value_below_threshold ? entropy : std::max(entropy, estimation_.entropy_threshold);
}

BeliefObject BeliefModel::MakeObject(const estimation::ObjectHypothesis& h) const {
  BeliefObject o;
  o.hypothesis = h;
  o.moved = h;
  o.moved.belief = estimation::TransitionUpdate(h.belief, transition_);
  o.entropy_now = Counted(estimation::EntropyUpperBound(h.belief));
  o.entropy_moved = Counted(estimation::EntropyUpperBound(o.moved.belief));
  o.satisfied = estimation::IsSatisfied(h, estimation_);
  std::size_t heaviest = 0;
  for (std::size_t k = 0; k < h.belief.components.size(); ++k) {
    const auto& c = h.belief.components[k];
    BeliefComponent comp;
    comp.weight = c.weight;
    comp.class_id = c.class_id;
    comp.object_class = database_.Find(c.class_id);
    comp.mean = c.gaussian.mean;
    comp.X_world_object = estimation::IsometryFromPose(c.gaussian.mean);
    comp.enumerated = c.weight >= config_.min_outcome_weight;
    o.components.push_back(comp);
    if (std::find(o.classes.begin(), o.classes.end(), c.class_id) == o.classes.end()) o.classes.push_back(c.class_id);
    if (c.weight > h.belief.components[heaviest].weight) heaviest = k;
  }
  std::sort(o.classes.begin(), o.classes.end());
  const auto& map = o.components[heaviest];
  o.shape = &map.object_class->shape;
  o.X_world_map = map.X_world_object;
  o.bounding_radius_m = o.shape->BoundingRadius();
  return o;
}

Belief BeliefModel::NextBelief(const Belief& belief, const BeliefOutcomes& outcomes, std::mt19937_64* rng) const {
  Belief next;
  for (std::size_t i = 0; i < belief.objects.size(); ++i) {
    const BeliefObject& o = belief.objects[i];
    const estimation::ObjectHypothesis* result =
        rng ? SampledOutcome(o, outcomes[i], *rng) : MostLikelyOutcome(o, outcomes[i]);
    next.objects.push_back(MakeObject(*result));
  }
  FinishBelief(next);
  return next;
}

}  // namespace nextview::planner
