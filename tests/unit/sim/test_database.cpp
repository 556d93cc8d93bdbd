#include "tests/unit/sim/test_database.hpp"

#include <unistd.h>

#include <memory>

#include "common/sim/scene.hpp"

namespace nextview::sim::testing {

const ObjectDatabase& TestDatabase() {
  static const std::unique_ptr<ObjectDatabase> db = [] {
    DatabaseOptions options;
    options.only_classes = KitchenFig4ClassNames();
    for (const char* name : {"soup_box_red", "tea_fruit", "jam_tin_apricot", "water_bottle_still", "water_bottle_lemon",
                             "tissue_box_square", "cookie_tin", "spice_tin_triple", "rice_box", "coffee_tin"})
      options.only_classes.push_back(name);
    const std::filesystem::path dir = NEXTVIEW_SIM_TEST_CACHE;
    if (auto cached = LoadCachedDatabase(kTestSeed, dir, options))
      return std::make_unique<ObjectDatabase>(std::move(*cached));
    // ctest may run several test processes at once: build aside, then move into place.
    const std::filesystem::path temp = dir.string() + ".tmp" + std::to_string(::getpid());
    std::filesystem::remove_all(temp);
    BuildDatabase(kTestSeed, temp, options);
    std::error_code ec;
    if (!LoadCachedDatabase(kTestSeed, dir, options)) std::filesystem::remove_all(dir, ec);
    std::filesystem::rename(temp, dir, ec);
    if (ec) {  // another process won the race; use its build
      std::filesystem::remove_all(temp, ec);
    }
    if (auto cached = LoadCachedDatabase(kTestSeed, dir, options))
      return std::make_unique<ObjectDatabase>(std::move(*cached));
    return std::make_unique<ObjectDatabase>(BuildDatabase(kTestSeed, dir, options));
  }();
  return *db;
}

}  // namespace nextview::sim::testing
