#include "components/nextview/eval_settings.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <fstream>
#include <iostream>
#include <iterator>
#include <vector>

#include "common/component/runner.hpp"
#include "components/nextview/eval_records.hpp"

namespace nextview::app {
namespace {

// 64-bit FNV-1a.
constexpr std::uint64_t kFnvOffsetBasis = 14695981039346656037ULL;
constexpr std::uint64_t kFnvPrime = 1099511628211ULL;
constexpr std::size_t kHashChunkBytes = std::size_t{1} << 16;

constexpr std::string_view kCodeKey = "eval.code=";

/// The settings as sorted "key=value" lines (nested keys joined by dots; a sequence in YAML's
/// flow style): the same settings give the same lines in any order they were given.
void FlattenSettings(const YAML::Node& node, const std::string& prefix, std::vector<std::string>& lines) {
  if (node.IsMap()) {
    for (const auto& entry : node)
      FlattenSettings(entry.second,
                      prefix.empty() ? entry.first.as<std::string>() : prefix + "." + entry.first.as<std::string>(),
                      lines);
    return;
  }
  YAML::Emitter value;
  value << YAML::Flow << node;
  lines.push_back(prefix + "=" + value.c_str());
}

std::string HashExecutable() {
  std::ifstream exe("/proc/self/exe", std::ios::binary);
  if (!exe) return "unknown";
  std::uint64_t hash = kFnvOffsetBasis;
  std::array<char, kHashChunkBytes> chunk{};
  while (exe.read(chunk.data(), chunk.size()) || exe.gcount() > 0) {
    for (std::streamsize i = 0; i < exe.gcount(); ++i) {
      hash ^= static_cast<unsigned char>(chunk[static_cast<std::size_t>(i)]);
      hash *= kFnvPrime;
    }
  }
  return fmt::format("{:016x}", hash);
}

/// What decides the runs of an evaluation (not where or how fast they run: DDS, logging,
/// jobs), sorted.
std::vector<std::string> EvalSettings(const EvalOptions& options) {
  std::vector<std::string> lines{
      std::string(kCodeKey) + ExecutableFingerprint(), fmt::format("eval.seed={}", options.seed),
      fmt::format("eval.max_objects={}", options.max_objects), fmt::format("eval.max_steps={}", options.max_steps),
      fmt::format("eval.profile={}", options.profile)};
  if (options.config_root.IsMap())
    for (const auto& entry : options.config_root) {
      const auto section = entry.first.as<std::string>();
      if (section != "dds" && section != "log") FlattenSettings(entry.second, section, lines);
    }
  std::sort(lines.begin(), lines.end());
  return lines;
}

void WriteSettings(const std::filesystem::path& path, const std::vector<std::string>& lines) {
  std::string text = "# nextview eval: the settings of the runs in runs/ (a resumed evaluation must have the same)\n";
  for (const auto& line : lines) text += line + "\n";
  WriteAtomically(path, text);
}

/// The lines of a settings file, comments left out.
std::vector<std::string> ReadSettings(std::ifstream& file) {
  std::vector<std::string> lines;
  for (std::string line; std::getline(file, line);)
    if (!line.empty() && line[0] != '#') lines.push_back(line);
  return lines;
}

/// "\n  was a=1\n  now a=2" for every line in one of the two and not the other.
std::string Differences(const std::vector<std::string>& before, const std::vector<std::string>& now) {
  std::vector<std::string> differ;
  std::set_symmetric_difference(before.begin(), before.end(), now.begin(), now.end(), std::back_inserter(differ));
  std::string list;
  for (const auto& line : differ) {
    const bool was = std::binary_search(before.begin(), before.end(), line);
    list += fmt::format("\n  {} {}", was ? "was" : "now", line);
  }
  return list;
}

}  // namespace

const std::string& ExecutableFingerprint() {
  // Read once: the settings check and the report name the same build.
  static const std::string fingerprint = HashExecutable();
  return fingerprint;
}

void KeepSettings(const std::filesystem::path& out, const EvalOptions& options) {
  const auto path = out / "settings.txt";
  const auto now = EvalSettings(options);
  std::ifstream file(path);
  if (!file) {
    bool runs_before = false;
    for (const auto& entry : std::filesystem::directory_iterator(out / "runs"))
      runs_before = runs_before || entry.path().extension() == ".csv";
    if (runs_before)
      std::cerr << "nextview eval: " << (out / "runs").string()
                << " holds runs from before their settings were recorded: taken as made with these\n";
    WriteSettings(path, now);
    return;
  }
  std::vector<std::string> before = ReadSettings(file);
  const auto is_code = [](const std::string& line) { return line.starts_with(kCodeKey); };
  const bool code_unrecorded = std::none_of(before.begin(), before.end(), is_code);
  if (code_unrecorded) before.push_back(*std::find_if(now.begin(), now.end(), is_code));
  std::sort(before.begin(), before.end());
  if (before == now) {
    if (code_unrecorded) {
      std::cerr << "nextview eval: " << path.string()
                << " was written before the code was recorded: its runs are taken as made by this build\n";
      WriteSettings(path, now);
    }
    return;
  }
  throw component::UsageError(fmt::format(
      "{}: its runs were made with other settings than these, and resuming would mix them (use another --out, or "
      "remove the folder):{}",
      path.string(), Differences(before, now)));
}

}  // namespace nextview::app
