// The world section and viewpoints files: the default ring is today's ring, a file round
// trips, and every kind of bad file is rejected naming file, line and field.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "common/sim/camera.hpp"
#include "common/world/world.hpp"

namespace nextview::world {
namespace {

const std::filesystem::path kData = NEXTVIEW_WORLD_TEST_DATA;

/// A fresh folder per test process (tests run in parallel).
std::filesystem::path TempDir() {
  static const std::filesystem::path dir = [] {
    auto d = std::filesystem::temp_directory_path() / ("nextview_world_test_" + std::to_string(::getpid()));
    std::filesystem::create_directories(d);
    return d;
  }();
  return dir;
}

std::filesystem::path WriteText(const std::string& name, const std::string& text) {
  const auto path = TempDir() / name;
  std::ofstream(path) << text;
  return path;
}

/// The error ReadViewpointsFile gives for `text` (empty: none).
std::string ReadError(const std::string& name, const std::string& text) {
  const auto path = WriteText(name, text);
  try {
    ReadViewpointsFile(path);
  } catch (const ViewpointsFileError& e) {
    return e.what();
  }
  return {};
}

void ExpectSamePose(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b, double tolerance) {
  EXPECT_TRUE(a.matrix().isApprox(b.matrix(), tolerance)) << a.matrix() << "\nvs\n" << b.matrix();
  EXPECT_LE((a.matrix() - b.matrix()).cwiseAbs().maxCoeff(), tolerance);
}

// --- the world section and the ring --------------------------------------------------------

TEST(WorldConfig, DefaultsAreTodaysWorkspaceAndRing) {
  const WorldConfig world = LoadWorld(YAML::Load("{}"));
  EXPECT_EQ(world.frame, "world");
  EXPECT_EQ(world.start_viewpoint, 6u);
  EXPECT_TRUE(world.viewpoints_file.empty());
  // Exactly the numbers the scene model and the planner had as their own defaults.
  EXPECT_EQ(world.WorkspaceMin(), Eigen::Vector3d(-0.6, -0.4, 0.0));
  EXPECT_EQ(world.WorkspaceMax(), Eigen::Vector3d(0.6, 0.4, 0.3));
  EXPECT_EQ(world.TableTopCenter(), Eigen::Vector3d::Zero());
}

TEST(WorldConfig, RingOptionsAreVisitedWithTheirPrefix) {
  const WorldConfig world = LoadWorld(YAML::Load("{world: {ring_count: 12, ring_rings: 2}}"));
  EXPECT_EQ(world.ring.count, 12);
  EXPECT_EQ(LoadViewpoints(world).viewpoints.size(), 24u);
}

TEST(WorldConfig, UnknownOptionAndBadRangeNameTheField) {
  try {
    LoadWorld(YAML::Load("{world: {viewpoint_count: 8}}"));
    FAIL() << "no error";
  } catch (const config::ConfigError& e) {
    EXPECT_EQ(e.field(), "world.viewpoint_count");
  }
  try {
    LoadWorld(YAML::Load("{world: {workspace_size_z_m: 0}}"));
    FAIL() << "no error";
  } catch (const config::ConfigError& e) {
    EXPECT_EQ(e.field(), "world.workspace_size_z_m");
  }
}

TEST(WorldConfig, StartViewpointOutsideTheSetNamesTheField) {
  WorldConfig world;
  world.start_viewpoint = 9;
  try {
    LoadViewpoints(world);
    FAIL() << "no error";
  } catch (const config::ConfigError& e) {
    EXPECT_EQ(e.field(), "world.start_viewpoint");
    EXPECT_NE(std::string(e.what()).find("ids: 1, 2, 3, 4, 5, 6, 7, 8"), std::string::npos) << e.what();
  }
}

TEST(RingViewpoints, DefaultRingIsMakeViewpointsBitForBit) {
  const auto ring = sim::MakeViewpoints({});
  const ViewpointSet set = LoadViewpoints(WorldConfig{});
  ASSERT_EQ(set.viewpoints.size(), ring.size());
  for (std::size_t i = 0; i < ring.size(); ++i) {
    EXPECT_EQ(set.viewpoints[i].id, i + 1);
    EXPECT_EQ(set.viewpoints[i].name, "VP" + std::to_string(i + 1));
    EXPECT_TRUE(set.viewpoints[i].reachable);
    EXPECT_EQ(set.viewpoints[i].X_world_camera.matrix(), ring[i].X_world_camera.matrix());
  }
  EXPECT_FALSE(set.travel_cost);
}

TEST(RingViewpoints, FollowTheWorkspaceCentre) {
  WorldConfig world;
  world.workspace_center_x_m = 1.0;
  world.workspace_center_z_m = 0.9;  // table top at 0.75
  const ViewpointSet moved = LoadViewpoints(world);
  const auto ring = sim::MakeViewpoints({});
  for (std::size_t i = 0; i < ring.size(); ++i) {
    const Eigen::Vector3d shift =
        moved.viewpoints[i].X_world_camera.translation() - ring[i].X_world_camera.translation();
    EXPECT_TRUE(shift.isApprox(Eigen::Vector3d(1.0, 0.0, 0.75), 1e-12)) << shift.transpose();
    EXPECT_TRUE(moved.viewpoints[i].X_world_camera.linear().isApprox(ring[i].X_world_camera.linear(), 1e-15));
  }
}

TEST(ViewpointSet, FindIndexOfAndAtLookUpViewpoints) {
  const ViewpointSet set = RingViewpoints({});
  ASSERT_NE(set.Find(6), nullptr);
  EXPECT_EQ(set.Find(6)->name, "VP6");
  EXPECT_EQ(set.Find(9), nullptr);
  EXPECT_EQ(set.IndexOf(6), 5u);
  EXPECT_FALSE(set.IndexOf(0));
  Eigen::Isometry3d X = set.viewpoints[2].X_world_camera;
  X.translation().x() += 0.03;
  ASSERT_NE(set.At(X, 0.05, 0.1), nullptr);
  EXPECT_EQ(set.At(X, 0.05, 0.1)->id, 3u);
  EXPECT_EQ(set.At(X, 0.01, 0.1), nullptr);  // too far
  X = set.viewpoints[2].X_world_camera;
  X.rotate(Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitY()));
  EXPECT_EQ(set.At(X, 0.05, 0.1), nullptr);  // turned too far
}

// --- viewpoints files ------------------------------------------------------------------------

TEST(ViewpointsFile, RingRoundTripKeepsIdsNamesAndPoses) {
  sim::ViewpointConfig config;
  config.rings = 2;
  config.first_azimuth_rad = 0.3;
  const ViewpointSet ring = RingViewpoints(config, {0.1, -0.2, 0.7});
  const auto path = TempDir() / "ring.yaml";
  WriteViewpointsFile(path, ring);
  const ViewpointSet read = ReadViewpointsFile(path);
  ASSERT_EQ(read.viewpoints.size(), ring.viewpoints.size());
  for (std::size_t i = 0; i < ring.viewpoints.size(); ++i) {
    EXPECT_EQ(read.viewpoints[i].id, ring.viewpoints[i].id);
    EXPECT_EQ(read.viewpoints[i].name, ring.viewpoints[i].name);
    EXPECT_TRUE(read.viewpoints[i].reachable);
    ExpectSamePose(read.viewpoints[i].X_world_camera, ring.viewpoints[i].X_world_camera, 1e-12);
  }
  EXPECT_FALSE(read.travel_cost);
}

TEST(ViewpointsFile, UnreachableFlagNamesAndTravelCostsRoundTrip) {
  ViewpointSet set = RingViewpoints({});
  set.viewpoints[3].reachable = false;
  set.viewpoints[0].name = "home: by the door";  // needs quoting
  set.travel_cost = Eigen::MatrixXd::Constant(8, 8, 1.0 / 3.0);
  set.travel_cost->diagonal().setZero();
  const auto path = TempDir() / "flags.yaml";
  WriteViewpointsFile(path, set);
  const ViewpointSet read = ReadViewpointsFile(path);
  EXPECT_FALSE(read.viewpoints[3].reachable);
  EXPECT_TRUE(read.viewpoints[2].reachable);
  EXPECT_EQ(read.viewpoints[0].name, "home: by the door");
  ASSERT_TRUE(read.travel_cost);
  EXPECT_EQ(*read.travel_cost, *set.travel_cost);  // shortest round-trip text: exact
}

TEST(ViewpointsFile, ScatteredViewpointsWithTravelCostsAreRead) {
  const ViewpointSet set = ReadViewpointsFile(kData / "scattered_12.yaml");
  ASSERT_EQ(set.viewpoints.size(), 12u);
  EXPECT_EQ(set.viewpoints.front().id, 101u);
  EXPECT_EQ(set.viewpoints.front().name, "P1");
  EXPECT_FALSE(set.Find(105)->reachable);
  ASSERT_TRUE(set.travel_cost);
  EXPECT_EQ(set.travel_cost->rows(), 12);
  EXPECT_DOUBLE_EQ((*set.travel_cost)(0, 1), 3.23);
  for (const auto& vp : set.viewpoints) {
    // Every camera looks at the table centre (optical z towards it).
    const Eigen::Vector3d to_centre = (Eigen::Vector3d(0, 0, 0.05) - vp.X_world_camera.translation()).normalized();
    EXPECT_GT(vp.X_world_camera.linear().col(2).dot(to_centre), 0.999) << vp.name;
  }
}

TEST(ViewpointsFile, QuaternionNearUnitIsNormalised) {
  const auto path =
      WriteText("near_unit.yaml", "viewpoints:\n  - {id: 1, position: [1, 0, 0.5], orientation: [0, 0, 0, 1.0005]}\n");
  const ViewpointSet set = ReadViewpointsFile(path);
  EXPECT_EQ(set.viewpoints[0].name, "VP1");  // name defaults to VP<id>
  EXPECT_TRUE(set.viewpoints[0].X_world_camera.linear().isApprox(Eigen::Matrix3d::Identity(), 1e-15));
}

struct BadFile {
  const char* name;
  const char* text;
  const char* expected;  ///< what the error says after the file name
};

class BadViewpointsFile : public ::testing::TestWithParam<BadFile> {};

TEST_P(BadViewpointsFile, IsRejectedNamingFileLineAndField) {
  const BadFile& bad = GetParam();
  const std::string file = (TempDir() / (std::string(bad.name) + ".yaml")).string();
  const std::string error = ReadError(std::string(bad.name) + ".yaml", bad.text);
  EXPECT_EQ(error.rfind(file + bad.expected, 0), 0u) << "error: " << error << "\nexpected: " << file << bad.expected;
}

constexpr const char* kOne = "  - {id: 1, name: A, position: [1, 0, 0.5], orientation: [0, 0, 0, 1]}\n";

INSTANTIATE_TEST_SUITE_P(
    Kinds, BadViewpointsFile,
    ::testing::Values(
        BadFile{"unknown_key",
                "viewpoints:\n  - id: 1\n    position: [1, 0, 0.5]\n    orientation: [0, 0, 0, 1]\n"
                "    reachble: false\n",
                ":5: viewpoints[0].reachble: unknown key (known: id, name, position, orientation, reachable)"},
        BadFile{"unknown_top_key",
                "viewpoints:\n  - {id: 1, position: [1, 0, 0.5], orientation: [0, 0, 0, 1]}\n"
                "costs: []\n",
                ":3: costs: unknown key (known: viewpoints, travel_cost)"},
        BadFile{"missing_position", "viewpoints:\n  - id: 1\n    orientation: [0, 0, 0, 1]\n",
                ":2: viewpoints[0].position: missing"},
        BadFile{"missing_viewpoints", "travel_cost: []\n", ":1: viewpoints: missing"},
        BadFile{"no_viewpoints", "viewpoints: []\n", ":1: viewpoints: expected a list of at least one viewpoint"},
        BadFile{"nan_position", "viewpoints:\n  - id: 1\n    position: [1, .nan, 0.5]\n    orientation: [0, 0, 0, 1]\n",
                ":3: viewpoints[0].position[1]: .nan is not a finite number"},
        BadFile{"text_position", "viewpoints:\n  - id: 1\n    position: [1, far, 0.5]\n    orientation: [0, 0, 0, 1]\n",
                ":3: viewpoints[0].position[1]: expected a number, got 'far'"},
        BadFile{"short_position", "viewpoints:\n  - id: 1\n    position: [1, 0]\n    orientation: [0, 0, 0, 1]\n",
                ":3: viewpoints[0].position: expected [x, y, z] (m)"},
        BadFile{"quaternion_norm",
                "viewpoints:\n  - {id: 1, position: [1, 0, 0.5], orientation: [0, 0, 0, 1]}\n"
                "  - {id: 2, position: [1, 0, 0.5], orientation: [0, 0, 0, 1]}\n"
                "  - id: 3\n    position: [1, 0, 0.5]\n    orientation: [0, 0, 0.5, 0.66]\n",
                ":6: viewpoints[2].orientation: quaternion norm 0.828 is not 1 (within 0.001)"},
        BadFile{"duplicate_id",
                "viewpoints:\n  - {id: 4, position: [1, 0, 0.5], orientation: [0, 0, 0, 1]}\n"
                "  - {id: 4, position: [1, 1, 0.5], orientation: [0, 0, 0, 1]}\n",
                ":3: viewpoints[1].id: id 4 is already viewpoints[0]'s"},
        BadFile{"id_zero", "viewpoints:\n  - {id: 0, position: [1, 0, 0.5], orientation: [0, 0, 0, 1]}\n",
                ":2: viewpoints[0].id: 0 is not in [1, 4294967295] (0 is no viewpoint)"},
        BadFile{"id_text", "viewpoints:\n  - {id: one, position: [1, 0, 0.5], orientation: [0, 0, 0, 1]}\n",
                ":2: viewpoints[0].id: expected a positive integer, got 'one'"},
        BadFile{"reachable_text",
                "viewpoints:\n  - {id: 1, position: [1, 0, 0.5], orientation: [0, 0, 0, 1], "
                "reachable: maybe}\n",
                ":2: viewpoints[0].reachable: expected true or false, got 'maybe'"},
        BadFile{"cost_rows",
                "viewpoints:\n  - {id: 1, position: [1, 0, 0.5], orientation: [0, 0, 0, 1]}\n"
                "  - {id: 2, position: [1, 1, 0.5], orientation: [0, 0, 0, 1]}\n"
                "travel_cost:\n  - [0, 1]\n",
                ":5: travel_cost: expected a list of 2 rows of 2 numbers (one per viewpoint)"},
        BadFile{"cost_columns",
                "viewpoints:\n  - {id: 1, position: [1, 0, 0.5], orientation: [0, 0, 0, 1]}\n"
                "  - {id: 2, position: [1, 1, 0.5], orientation: [0, 0, 0, 1]}\n"
                "travel_cost:\n  - [0, 1]\n  - [1, 0, 2]\n",
                ":6: travel_cost[1]: expected a list of 2 rows of 2 numbers (one per viewpoint)"},
        BadFile{"cost_negative",
                "viewpoints:\n  - {id: 1, position: [1, 0, 0.5], orientation: [0, 0, 0, 1]}\n"
                "  - {id: 2, position: [1, 1, 0.5], orientation: [0, 0, 0, 1]}\n"
                "travel_cost:\n  - [0, 1]\n  - [-1, 0]\n",
                ":6: travel_cost[1][0]: -1 is negative"},
        BadFile{"cost_infinite",
                "viewpoints:\n  - {id: 1, position: [1, 0, 0.5], orientation: [0, 0, 0, 1]}\n"
                "  - {id: 2, position: [1, 1, 0.5], orientation: [0, 0, 0, 1]}\n"
                "travel_cost:\n  - [0, .inf]\n  - [1, 0]\n",
                ":5: travel_cost[0][1]: .inf is not a finite number"},
        BadFile{"cost_diagonal",
                "viewpoints:\n  - {id: 1, position: [1, 0, 0.5], orientation: [0, 0, 0, 1]}\n"
                "  - {id: 2, position: [1, 1, 0.5], orientation: [0, 0, 0, 1]}\n"
                "travel_cost:\n  - [0, 1]\n  - [1, 0.5]\n",
                ":6: travel_cost[1][1]: 0.5 is not 0 (staying where the camera is costs nothing)"},
        BadFile{"malformed", "viewpoints:\n  - {id: 1, position: [1, 0, 0.5]\n  - {id: 2}\n", ":3: malformed YAML: "},
        BadFile{"not_a_map", "- 1\n- 2\n", ":1: expected a map with viewpoints: (and optionally travel_cost:)"}),
    [](const ::testing::TestParamInfo<BadFile>& param_info) { return std::string(param_info.param.name); });

TEST(ViewpointsFile, MissingFileIsNamed) {
  const auto path = TempDir() / "nowhere.yaml";
  try {
    ReadViewpointsFile(path);
    FAIL() << "no error";
  } catch (const ViewpointsFileError& e) {
    EXPECT_EQ(std::string(e.what()), path.string() + ": no such file");
    EXPECT_EQ(e.line(), 0);
  }
}

TEST(ViewpointsFile, ErrorIsAConfigErrorThroughLoadViewpoints) {
  WorldConfig world;
  world.viewpoints_file = (TempDir() / "nowhere.yaml").string();
  EXPECT_THROW(LoadViewpoints(world), config::ConfigError);
}

TEST(ViewpointsFile, LoadViewpointsChecksTheStartAgainstTheFile) {
  WorldConfig world;
  world.viewpoints_file = (kData / "scattered_12.yaml").string();
  EXPECT_THROW(LoadViewpoints(world), config::ConfigError);  // 6 is none of 101..112
  world.start_viewpoint = 103;
  EXPECT_EQ(LoadViewpoints(world).viewpoints.size(), 12u);
}

}  // namespace
}  // namespace nextview::world
