#pragma once
/// @file
/// Child processes of the nextview executable (`nextview run <name>` per component, a
/// discovery server): started in their own process group, watched, and stopped with SIGINT,
/// then SIGKILL after a grace period. Used by the episode runner (`--processes`) and by
/// `nextview launch`.

#include <sys/types.h>

#include <chrono>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

namespace nextview::app {

/// This executable (for `nextview run ...` children).
std::filesystem::path SelfExecutable();

class ChildProcess {
 public:
  /// Starts `argv` (argv[0] looked up on PATH when it has no '/'); `name` labels messages.
  /// @throws std::runtime_error when fork fails. An exec failure shows as exit status 127.
  ChildProcess(std::string name, const std::vector<std::string>& argv);
  ~ChildProcess();
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  const std::string& name() const { return name_; }
  pid_t pid() const { return pid_; }
  /// True once the child has exited (reaped); then exit_text() says how.
  bool Exited();
  /// "exited with status N" or "killed by signal N"; empty while it runs.
  const std::string& exit_text() const { return exit_text_; }
  /// Exit status (128 + signal when killed); -1 while it runs.
  int exit_status() const { return exit_status_; }
  /// SIGINT to its process group, then SIGKILL after `grace`; waits for it.
  void Stop(std::chrono::milliseconds grace = std::chrono::seconds(10));

 private:
  void Reaped(int status);

  std::string name_;
  pid_t pid_{-1};
  int exit_status_{-1};
  std::string exit_text_;
};

/// Stops `children` together: SIGINT to every one still running first, so that they shut
/// down in parallel, then waits for each (last first) as ChildProcess::Stop does.
void StopAll(std::vector<std::unique_ptr<ChildProcess>>& children);

/// Stops every child of this process still running, whoever owns it (SIGINT to each group,
/// SIGKILL after `grace`), and reaps them: for an exit on a signal, which runs no destructor.
/// Safe to call from any thread; the owners' ChildProcess objects must not be used after it.
void StopEveryChild(std::chrono::milliseconds grace = std::chrono::seconds(5));

}  // namespace nextview::app
