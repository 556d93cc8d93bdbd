#pragma once
/// @file
/// A component is a library class with no `main`: a constructor taking its context (the
/// shared participant and the config tree), a loop that runs on a thread the runtime gives
/// it, and a status reporter. Several compose in one process (`nextview run a b`), each on
/// its own thread, sharing one participant, as ROS 2 composes nodes.

#include "common/component/robot_contract.hpp"
#include "common/component/status.hpp"
#include "common/config/config.hpp"
#include "common/dds/endpoint.hpp"
#include "common/dds/participant.hpp"
#include "common/dds/waitset_loop.hpp"
#include "std_msgs/msg/Empty.h"

#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace nextview::component {

/// What a component is built from.
struct Context {
  dds::Participant& participant;
  /// The whole config tree; a component loads its own section (config::Load<Config>(root, name)).
  const YAML::Node& config_root;
};

class Component {
 public:
  virtual ~Component() = default;
  Component(const Component&) = delete;
  Component& operator=(const Component&) = delete;

  const std::string& name() const { return name_; }
  StatusReporter& status() { return status_; }

  /// Runs until Stop() or until the component is done (returning ends the whole process's
  /// run, as a finished required node does). Default: the WaitSet loop.
  virtual void Run() { loop_.Run(); }
  /// Asks Run() to return soon (within one handler). Thread-safe.
  virtual void Stop() { loop_.Stop(); }

 protected:
  Component(std::string name, Context& context)
      : name_(std::move(name)), participant_(context.participant), status_(name_), log_(log::Get(name_)) {}

  dds::Participant& participant() { return participant_; }
  dds::WaitSetLoop& loop() { return loop_; }
  spdlog::logger& log() { return *log_; }
  /// Calls `handler` on this component's loop for each message on nextview/reset: the state
  /// of an episode goes, the component runs on (one table after another). Counted as "resets".
  void OnReset(std::function<void()> handler) {
    reset_ = std::make_unique<dds::Reader<std_msgs::msg::Empty>>(participant_, kResetTopic, dds::Qos::Default());
    WatchDecoding(*reset_, kResetTopic);
    auto& resets = status_.Counter("resets");
    loop_.OnData(*reset_, [this, &resets, handler = std::move(handler)] {
      const std::size_t n = reset_->TakeAll([](const std_msgs::msg::Empty&, const auto&) {});
      if (n == 0) return;
      resets.fetch_add(1);
      log_->info("{}: reset, a new episode", name_);
      handler();
    });
  }
  /// Reports this reader's rejected (undecodable) samples on the status topic.
  void WatchDecoding(const dds::ReaderBase& reader, const std::string& topic) {
    const auto* stats = &reader.decode_stats();
    status_.Gauge("rejected.undecodable." + topic, [stats] { return stats->rejected(); });
  }

 private:
  std::string name_;
  dds::Participant& participant_;
  StatusReporter status_;
  std::shared_ptr<spdlog::logger> log_;
  dds::WaitSetLoop loop_;
  std::unique_ptr<dds::Reader<std_msgs::msg::Empty>> reset_;
};

/// How `nextview run` finds a component.
struct ComponentInfo {
  std::string name;
  std::string summary;
  std::function<std::unique_ptr<Component>(Context&)> create;
  /// `--help` text of the component's config options.
  std::function<std::string()> describe_config;
};

/// The info of component class `C` (which has a nested `Config` with Visit()).
template <class C>
ComponentInfo MakeInfo(std::string name, std::string summary) {
  return {name, std::move(summary),
          [name](Context& context) -> std::unique_ptr<Component> { return std::make_unique<C>(name, context); },
          [name] { return config::Describe<typename C::Config>(name); }};
}

/// The known components, in the order they were added.
class Registry {
 public:
  void Add(ComponentInfo info) { infos_.push_back(std::move(info)); }
  const ComponentInfo* Find(const std::string& name) const {
    for (const auto& info : infos_)
      if (info.name == name) return &info;
    return nullptr;
  }
  const std::vector<ComponentInfo>& all() const { return infos_; }
  std::string Names() const {
    std::string names;
    for (const auto& info : infos_) names += (names.empty() ? "" : ", ") + info.name;
    return names;
  }

 private:
  std::vector<ComponentInfo> infos_;
};

}  // namespace nextview::component
