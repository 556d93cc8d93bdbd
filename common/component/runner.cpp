#include "common/component/runner.hpp"

#include "common/dds/endpoint.hpp"

#include <signal.h>

#include <atomic>
#include <set>
#include <thread>

namespace nextview::component {

void BlockShutdownSignals() {
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &set, nullptr);
}

int WaitForShutdownSignal(std::chrono::milliseconds timeout) {
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGTERM);
  timespec ts{static_cast<time_t>(timeout.count() / 1000), static_cast<long>((timeout.count() % 1000) * 1'000'000)};
  const int signal = sigtimedwait(&set, nullptr, &ts);
  return signal > 0 ? signal : 0;
}

int RunComponents(const Registry& registry, const RunOptions& options) {
  auto log = log::Get("runner");
  if (options.components.empty()) throw UsageError("no component named; known components: " + registry.Names());
  std::set<std::string> seen;
  for (const auto& name : options.components) {
    if (!registry.Find(name))
      throw UsageError("unknown component '" + name + "'; known components: " + registry.Names());
    if (!seen.insert(name).second) throw UsageError("component '" + name + "' named twice");
  }
  const auto dds_config = config::Load<dds::DdsConfig>(options.config_root, "dds");
  std::string process_name = "nextview";
  for (const auto& name : options.components) process_name += "_" + name;
  dds::Participant participant(dds_config, process_name);
  Context context{participant, options.config_root};

  // Writers and readers are created here, on this thread, before any component runs.
  std::vector<std::unique_ptr<Component>> components;
  for (const auto& name : options.components) components.push_back(registry.Find(name)->create(context));
  dds::Writer<nextview_msgs::msg::ComponentStatus> status_writer(participant, "nextview/status", dds::Qos::Status());

  std::atomic<int> finished{0};
  std::atomic<bool> failed{false};
  std::vector<std::thread> threads;
  for (auto& component : components) {
    threads.emplace_back([&, c = component.get()] {
      try {
        c->Run();
      } catch (const std::exception& e) {
        log->error("component {} failed: {}", c->name(), e.what());
        failed = true;
      }
      finished.fetch_add(1);
    });
  }
  log->info("running {} on domain {} (pid {})", process_name.substr(9), dds_config.domain_id, getpid());

  const auto start = std::chrono::steady_clock::now();
  auto next_heartbeat = start;
  int signal = 0;
  while (finished.load() == 0) {
    const auto now = std::chrono::steady_clock::now();
    if (now >= next_heartbeat) {
      for (auto& component : components)
        status_writer.Write(component->status().Snapshot(nextview_msgs::msg::ComponentStatus_Constants::STATE_RUNNING));
      next_heartbeat += std::chrono::seconds(1);
    }
    if (options.duration && now - start >= *options.duration) break;
    signal = WaitForShutdownSignal(std::chrono::milliseconds(50));
    if (signal) {
      log->info("{} received, stopping", signal == SIGINT ? "SIGINT" : "SIGTERM");
      break;
    }
  }
  for (auto& component : components) component->Stop();
  for (auto& thread : threads) thread.join();
  const auto state = failed ? nextview_msgs::msg::ComponentStatus_Constants::STATE_FAILED
                            : nextview_msgs::msg::ComponentStatus_Constants::STATE_STOPPING;
  for (auto& component : components) status_writer.Write(component->status().Snapshot(state));
  components.clear();
  log->info("stopped");
  return failed ? 1 : 0;
}

}  // namespace nextview::component
