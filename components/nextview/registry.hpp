#pragma once
/// @file
/// Every component the `nextview` executable can run; the one place that knows them all.

#include "common/component/component.hpp"

namespace nextview::app {

/// The registry of all components, in the order `nextview run --list` shows them.
const component::Registry& AllComponents();

}  // namespace nextview::app
