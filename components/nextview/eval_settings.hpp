#pragma once
// What decides the runs of `nextview eval`, kept in <out>/settings.txt so that a resumed
// evaluation never mixes runs made with other settings or another build.

#include <filesystem>
#include <string>

#include "components/nextview/eval.hpp"

namespace nextview::app {

/// The build that makes the runs: FNV-1a of the running executable (which links every
/// component in; not the shared libraries, Fast DDS or OpenCV), read once.
const std::string& ExecutableFingerprint();

/// Writes <out>/settings.txt, or checks the one there: the code, the scenes' seed and size,
/// the step limit, the profile and every configuration value but DDS and logging.
/// @throws component::UsageError naming what differs when the folder's runs were made with
/// other settings.
void KeepSettings(const std::filesystem::path& out, const EvalOptions& options);

}  // namespace nextview::app
