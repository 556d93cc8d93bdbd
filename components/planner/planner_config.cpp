#include "components/planner/planner_config.hpp"

#include <sstream>
#include <stdexcept>

namespace nextview::planner {

namespace {

/// Viewpoint ids are positive 32-bit integers (world::Viewpoint; the ring numbers them from 1).
constexpr long long kMaxViewpointId = 4'294'967'295;
/// A support test's step (exploration_ and unexplained_support_step_m) at least this (m), or
/// 0: a step near 0 would march a column of the box in billions of steps.
constexpr double kMinSupportStepM = 0.001;

}  // namespace

void PlannerConfig::Validate() const {
  camera.Validate();
  for (std::size_t i = 0; i < unreachable_viewpoints.size(); ++i) {
    const std::string& text = unreachable_viewpoints[i];
    std::size_t used = 0;
    long long id = -1;
    try {
      id = std::stoll(text, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != text.size() || id < 1 || id > kMaxViewpointId)
      throw config::ConfigError("unreachable_viewpoints[" + std::to_string(i) + "]",
                                "'" + text + "' is not a viewpoint id (an integer >= 1)");
  }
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
  for (const auto& text : unreachable_viewpoints) ids.push_back(static_cast<std::uint32_t>(std::stoul(text)));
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
