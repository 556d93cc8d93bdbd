#include "components/planner/planner_config.hpp"

#include <sstream>
#include <stdexcept>

#include "common/config/viewpoint_id.hpp"

namespace nextview::planner {

namespace {

/// A support test's step (exploration_ and unexplained_support_step_m) at least this (m), or
/// 0: a step near 0 would march a column of the box in billions of steps.
constexpr double kMinSupportStepM = 0.001;

}  // namespace

void PlannerConfig::Validate() const {
  camera.Validate();
  for (std::size_t i = 0; i < unreachable_viewpoints.size(); ++i)
    config::ParseViewpointId(unreachable_viewpoints[i], "unreachable_viewpoints[" + std::to_string(i) + "]");
  if (incremental_direction == 0) throw config::ConfigError("incremental_direction", "must be +1 or -1");
  for (const auto& [name, step] : {std::pair{"exploration_support_step_m", exploration_support_step_m},
                                   std::pair{"unexplained_support_step_m", unexplained_support_step_m}})
    if (step > 0.0 && step < kMinSupportStepM)
      throw config::ConfigError(
          name, (std::ostringstream{} << "must be 0 (no test) or at least 0.001 m, not " << step).str());
  ParseStrategy(strategy);
}

std::vector<std::uint32_t> PlannerConfig::UnreachableIds() const {
  std::vector<std::uint32_t> ids;
  for (const auto& text : unreachable_viewpoints)
    ids.push_back(config::ParseViewpointId(text, "unreachable_viewpoints"));
  return ids;
}

Strategy ParseStrategy(const std::string& name) {
  if (name == "greedy") return Strategy::kGreedy;
  if (name == "random") return Strategy::kRandom;
  if (name == "incremental") return Strategy::kIncremental;
  if (name == "lookahead") return Strategy::kLookahead;
  throw config::ConfigError("strategy", "'" + name + "' is not one of greedy, random, incremental, lookahead");
}

}  // namespace nextview::planner
