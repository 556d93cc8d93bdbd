#pragma once
#include "common/config/config.hpp"

#include <string>

namespace nextview::app {

struct DemoOptions {
  YAML::Node config_root;
  std::string out_dir{"out/demo"};
  int pings{200};
};

/// The main job. Until the perception loop exists, it runs what exists: an echo component in
/// a second process, the ping component here, discovery of the domain and a clean stop of the
/// child; it prints and writes (out_dir/demo.txt) what it did. @return the exit status.
int RunDemo(const DemoOptions& options);

}  // namespace nextview::app
