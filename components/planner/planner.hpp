#pragma once
/// @file
/// The next-best-view planner's core (paper IV.C, V.D): predicted observations per
/// candidate viewpoint and object hypothesis (visible database features, occlusion by the
/// other hypotheses and by occupied space, the measurement model), the expected Eq. 13
/// entropy after a virtual Bayes update, the Eq. 12 reward, and the policies greedy, random,
/// incremental and lookahead. No DDS: the node (planner_node.hpp) converts messages.
/// The model and its choices are in components/planner/README.md.
///
/// Planner::MakePlan drives the steps, each in its own header: belief.hpp (the belief planned
/// over), unknown_space.hpp (exploration's unknown space), prediction.hpp (predicted
/// observations, Table II's rows), evaluation.hpp and lookahead.hpp (the candidates
/// evaluated), policies.hpp (the choice), exploration_tour.hpp (the tour's search).

#include <Eigen/Geometry>
#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "common/config/config.hpp"
#include "common/estimation/config.hpp"
#include "common/estimation/scene.hpp"
#include "common/perception/measurement_model.hpp"
#include "common/perception/visibility.hpp"
#include "common/sim/database.hpp"
#include "components/planner/exploration_tour.hpp"
#include "components/planner/occupancy.hpp"
#include "components/planner/plan.hpp"
#include "components/planner/planner_config.hpp"
#include "components/planner/poses.hpp"

namespace nextview::planner {

/// The planner. Construct once (it keeps its worker threads and per-class tables).
/// Thread-safety: MakePlan() is called from one thread at a time.
class Planner {
 public:
  /// @throws config::ConfigError for a bad config, perception::ModelError for a bad model.
  Planner(PlannerConfig config, estimation::EstimationConfig estimation, perception::MeasurementModel model,
          const sim::ObjectDatabase& database);
  ~Planner();
  Planner(const Planner&) = delete;
  Planner& operator=(const Planner&) = delete;

  /// Evaluates every candidate and picks one by the configured strategy. Never throws for bad
  /// input: invalid objects are skipped (Plan::skipped_objects), a candidate that cannot be
  /// evaluated gets status kFailed with the reason; the others' scores do not change.
  /// @pre input.belief != nullptr.
  Plan MakePlan(const PlanInput& input);

  [[nodiscard]] const PlannerConfig& config() const;
  [[nodiscard]] const estimation::EstimationConfig& estimation_config() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace nextview::planner
