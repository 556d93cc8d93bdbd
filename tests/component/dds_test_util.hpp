#pragma once
// Per-test DDS isolation: each test gets its own domain id and topic names (as Fast DDS's
// blackbox tests do), so tests can run in parallel.
#include "common/dds/participant.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

namespace nextview::test {

/// A domain id for this test: base + index, in [0, 232].
inline dds::DdsConfig DomainConfig(int domain_id) {
  dds::DdsConfig config;
  config.domain_id = domain_id;
  config.profiles_file.clear();
  return config;
}

/// A topic name unique to the running test and process.
inline std::string UniqueTopic(const std::string& stem) {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  std::string name = stem + "_" + info->test_suite_name() + "_" + info->name() + "_" + std::to_string(getpid());
  for (auto& c : name)
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '_' && c != '/') c = '_';
  return name;
}

}  // namespace nextview::test
