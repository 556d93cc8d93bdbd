#pragma once
// The small database the sim tests share: kitchen-fig4's classes, a few look-alike
// families, symmetric classes and a bottle. Built once, cached in the build tree.

#include "common/sim/database.hpp"

namespace nextview::sim::testing {

inline constexpr std::uint64_t kTestSeed = 2010;

/// @return the shared test database (built on first use in this process or earlier runs).
const ObjectDatabase& TestDatabase();

}  // namespace nextview::sim::testing
