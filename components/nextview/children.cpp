#include "components/nextview/children.hpp"

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <iterator>
#include <mutex>
#include <set>
#include <stdexcept>
#include <thread>

namespace nextview::app {
namespace {

// How often a stop looks whether its children have exited.
constexpr std::chrono::milliseconds kExitPoll{20};

/// The children started and not yet reaped, for StopEveryChild.
std::mutex running_mutex;
std::set<pid_t> running;

}  // namespace

std::filesystem::path SelfExecutable() { return std::filesystem::read_symlink("/proc/self/exe"); }

ChildProcess::ChildProcess(std::string name, const std::vector<std::string>& argv) : name_(std::move(name)) {
  if (argv.empty()) throw std::runtime_error(name_ + ": no command");
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  pid_ = fork();
  if (pid_ < 0) throw std::runtime_error(name_ + ": fork failed");
  if (pid_ == 0) {
    // Its own process group, so that a stop reaches whatever it starts in turn (the
    // `fastdds` wrapper runs the discovery server as its child), and the parent's blocked
    // SIGINT/SIGTERM unblocked again (the mask survives exec).
    setpgid(0, 0);
    sigset_t set;
    sigemptyset(&set);
    sigprocmask(SIG_SETMASK, &set, nullptr);
    execvp(args[0], args.data());
    _exit(127);
  }
  setpgid(pid_, pid_);  // also here, so that a Stop right after the fork finds the group
  std::lock_guard lock(running_mutex);
  running.insert(pid_);
}

ChildProcess::~ChildProcess() { Stop(); }

void ChildProcess::Reaped(int status) {
  {
    std::lock_guard lock(running_mutex);
    running.erase(pid_);
  }
  exit_status_ = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  exit_text_ = WIFEXITED(status) ? "exited with status " + std::to_string(WEXITSTATUS(status))
                                 : "killed by signal " + std::to_string(WTERMSIG(status));
  pid_ = -1;
}

bool ChildProcess::Exited() {
  if (pid_ < 0) return true;
  int status = 0;
  if (waitpid(pid_, &status, WNOHANG) == pid_) {
    Reaped(status);
    return true;
  }
  return false;
}

void ChildProcess::Stop(std::chrono::milliseconds grace) {
  if (Exited()) return;
  kill(-pid_, SIGINT);
  const auto give_up = std::chrono::steady_clock::now() + grace;
  while (!Exited()) {
    if (std::chrono::steady_clock::now() > give_up) {
      kill(-pid_, SIGKILL);
      int status = 0;
      waitpid(pid_, &status, 0);
      Reaped(status);
      return;
    }
    std::this_thread::sleep_for(kExitPoll);
  }
}

void StopAll(std::vector<std::unique_ptr<ChildProcess>>& children) {
  for (auto it = children.rbegin(); it != children.rend(); ++it) {
    if (!(*it)->Exited()) kill(-(*it)->pid(), SIGINT);
  }
  for (auto it = children.rbegin(); it != children.rend(); ++it) (*it)->Stop();
}

void StopEveryChild(std::chrono::milliseconds grace) {
  std::set<pid_t> left;
  {
    std::lock_guard lock(running_mutex);
    left = running;
  }
  for (pid_t pid : left) kill(-pid, SIGINT);
  const auto give_up = std::chrono::steady_clock::now() + grace;
  while (!left.empty()) {
    for (auto it = left.begin(); it != left.end();) {
      int status = 0;
      it = waitpid(*it, &status, WNOHANG) != 0 ? left.erase(it) : std::next(it);  // exited, or not ours
    }
    if (left.empty()) break;
    if (std::chrono::steady_clock::now() > give_up) {
      for (pid_t pid : left) kill(-pid, SIGKILL);
      for (pid_t pid : left) waitpid(pid, nullptr, 0);
      break;
    }
    std::this_thread::sleep_for(kExitPoll);
  }
}

}  // namespace nextview::app
