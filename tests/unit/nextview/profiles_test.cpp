// The configuration profiles (deploy/config/*.yaml, compiled in) and the layers a command's
// configuration is built from: profile, then --config FILE, then each --set.
#include "components/nextview/profiles.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>

#include "common/config/config.hpp"

namespace nextview::app {
namespace {

// What the demo and the evaluation gave the planner before there were profiles (the keys it
// set where the configuration left them unset), as the --set texts it applied.
const std::map<std::string, std::string> kDemoPlannerValues = {{"exploration_weight", "2000"},
                                                               {"explore_until_m3", "0.003"},
                                                               {"exploration_reveal_depth_m", "0.04"},
                                                               {"value_below_threshold", "false"},
                                                               {"exploration_tour", "true"},
                                                               {"tour_deep_share", "0.5"},
                                                               {"tour_hedge", "true"}};

std::string TempFile(const std::string& name, const std::string& text) {
  const std::string path = ::testing::TempDir() + "/" + name;
  std::ofstream(path) << text;
  return path;
}

TEST(Profiles, ExploreAndPaperAreShippedWithASummary) {
  ASSERT_EQ(ProfileNames(), "explore, paper");
  for (const auto& profile : Profiles()) {
    EXPECT_EQ(profile.source, "deploy/config/" + profile.name + ".yaml");
    EXPECT_FALSE(profile.Summary().empty()) << profile.name;
    EXPECT_EQ(profile.Summary().find('#'), std::string::npos) << profile.Summary();
  }
}

TEST(Profiles, CompiledInTextIsTheShippedFile) {
  for (const auto& profile : Profiles()) {
    std::ifstream file(std::filesystem::path(NEXTVIEW_SOURCE_DIR) / profile.source);
    const std::string shipped((std::istreambuf_iterator<char>(file)), std::istreambuf_iterator<char>());
    EXPECT_EQ(profile.text, shipped) << profile.source;
  }
}

TEST(Profiles, ExploreGivesThePlannerExactlyTheDemosValues) {
  const YAML::Node planner = BuildConfig({"explore", "", {}})["planner"];
  ASSERT_TRUE(planner && planner.IsMap());
  EXPECT_EQ(planner.size(), kDemoPlannerValues.size());
  for (const auto& [key, text] : kDemoPlannerValues) {
    ASSERT_TRUE(planner[key]) << key;
    // The same YAML scalar as the --set text, so the planner parses the same value.
    EXPECT_EQ(planner[key].as<std::string>(), YAML::Load(text).as<std::string>()) << key;
  }
}

TEST(Profiles, PaperSetsTheSameKeysBackToThePapersPlanner) {
  const YAML::Node paper = BuildConfig({"paper", "", {}})["planner"];
  ASSERT_TRUE(paper && paper.IsMap());
  EXPECT_EQ(paper.size(), kDemoPlannerValues.size());
  for (const auto& [key, text] : kDemoPlannerValues) EXPECT_TRUE(paper[key]) << key;
  EXPECT_EQ(paper["exploration_weight"].as<double>(), 0.0);
  EXPECT_EQ(paper["explore_until_m3"].as<double>(), 0.0);
  EXPECT_TRUE(paper["value_below_threshold"].as<bool>());
  EXPECT_FALSE(paper["exploration_tour"].as<bool>());
}

TEST(Profiles, UnknownProfileIsRejectedNamingTheKnownOnes) {
  try {
    BuildConfig({"explor", "", {}});
    FAIL() << "no error";
  } catch (const config::ConfigError& e) {
    EXPECT_EQ(e.field(), "--profile");
    EXPECT_STREQ(e.what(), "--profile: unknown profile 'explor'; known profiles: explore, paper");
  }
}

TEST(Profiles, MalformedProfileIsRejectedNamingItsFile) {
  EXPECT_THROW(ParseProfile("planner: {exploration_weight: [1, 2\n", "deploy/config/x.yaml"), config::ConfigError);
  try {
    ParseProfile("- planner\n", "deploy/config/x.yaml");
    FAIL() << "no error";
  } catch (const config::ConfigError& e) {
    EXPECT_EQ(e.field(), "deploy/config/x.yaml");
    EXPECT_NE(std::string(e.what()).find("map of config sections"), std::string::npos) << e.what();
  }
  EXPECT_TRUE(ParseProfile("# only comments\n", "deploy/config/x.yaml").IsMap());
}

TEST(ConfigLayers, ConfigFileGoesOverTheProfileAndEachSetOverBoth) {
  const std::string file = TempFile("profiles_test_config.yaml",
                                    "planner: {exploration_weight: 100, alpha: 3}\ncamera: {scene: random:7:3}\n");
  const YAML::Node root = BuildConfig({"explore", file, {"planner.tour_hedge=false", "planner.alpha=4"}});
  EXPECT_EQ(root["planner"]["exploration_weight"].as<double>(), 100.0);  // the file's
  EXPECT_FALSE(root["planner"]["tour_hedge"].as<bool>());                // the --set's
  EXPECT_EQ(root["planner"]["alpha"].as<double>(), 4.0);                 // the last word
  EXPECT_EQ(root["planner"]["explore_until_m3"].as<double>(), 0.003);    // the profile's
  EXPECT_EQ(root["camera"]["scene"].as<std::string>(), "random:7:3");
}

TEST(ConfigLayers, WithoutAProfileTheFileAndSetsAreAll) {
  const std::string file = TempFile("profiles_test_plain.yaml", "planner: {alpha: 3}\n");
  const YAML::Node root = BuildConfig({"", file, {"dds.domain_id=7"}});
  EXPECT_EQ(root.size(), 2u);
  EXPECT_EQ(root["planner"].size(), 1u);
  EXPECT_EQ(root["planner"]["alpha"].as<int>(), 3);
  EXPECT_EQ(root["dds"]["domain_id"].as<int>(), 7);
  EXPECT_EQ(BuildConfig({}).size(), 0u);
}

TEST(ConfigLayers, ANullSectionOrValueLeavesTheProfilesValue) {
  const YAML::Node over = YAML::Load("planner:\n");
  EXPECT_EQ(MergedConfig(BuildConfig({"explore", "", {}}), over)["planner"]["exploration_weight"].as<double>(), 2000.0);
  const YAML::Node value = YAML::Load("planner: {exploration_weight: ~}");
  EXPECT_EQ(MergedConfig(BuildConfig({"explore", "", {}}), value)["planner"]["exploration_weight"].as<double>(),
            2000.0);
}

TEST(ConfigLayers, MergedReplacesListsAndScalarsWhole) {
  const YAML::Node merged =
      MergedConfig(YAML::Load("a: {list: [1, 2], x: 1, keep: 5}"), YAML::Load("a: {list: [3], x: {y: 2}}"));
  EXPECT_EQ(merged["a"]["list"].size(), 1u);
  EXPECT_EQ(merged["a"]["x"]["y"].as<int>(), 2);
  EXPECT_EQ(merged["a"]["keep"].as<int>(), 5);
}

}  // namespace
}  // namespace nextview::app
