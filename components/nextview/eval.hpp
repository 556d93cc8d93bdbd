#pragma once
/// @file
/// `nextview eval`: the paper's comparison of strategies (VI.B, Figs. 6 and 7). N seeded random
/// scenes, each run with every strategy from the same start viewpoint through the full image
/// pipeline; several episodes at once on separate DDS domains; resumable (a finished run's
/// files in the output folder are kept and read back); CSV, plots, a paired Wilcoxon test and
/// a Markdown report beside the paper's figures.

#include <yaml-cpp/yaml.h>

#include <cstdint>
#include <string>
#include <vector>

namespace nextview::app {

/// The seed of the evaluation's scenes unless another is given (docs/eval's runs were made
/// with it); each scene's episode seeds are drawn from it too.
inline constexpr std::uint64_t kDefaultEvalSeed = 1;

struct EvalOptions {
  /// The whole configuration: the profile, then --config, then each --set (BuildConfig).
  YAML::Node config_root;
  /// Random scenes, each run with every strategy (the paper's 80).
  int scenes{80};
  int max_objects{10};
  std::uint64_t seed{kDefaultEvalSeed};
  std::vector<std::string> strategies{"greedy", "random", "incremental"};
  std::string out_dir{"out/eval"};
  /// Episodes at once, each on its own DDS domain (dds.domain_id + 1 + job).
  int jobs{2};
  int max_steps{10};
  /// The profile (deploy/config/) config_root was built on, for settings.txt and the report:
  /// explore, the paper's planner that also explores occluded space, unless another is named.
  std::string profile{"explore"};
};

/// @return 0 when every run finished (terminated or not), 1 when some run failed.
int RunEval(const EvalOptions& options);

/// The scene of evaluation run `index` (0-based): "random:<seed>:<objects>", objects in
/// [1, max_objects], both drawn from (seed, index).
std::string EvalScene(std::uint64_t seed, int index, int max_objects);

}  // namespace nextview::app
