// The planner node over a real DDS domain (in-process: one participant, the node's Run() on a
// thread): SceneModel in -> PlanResult + ViewpointCommand out, waits and repeats, bad input, the viewpoint markers.
// Domains 160-169 and 134 (the assigned 260-269 and 232-239 minus 100: Fast DDS computes ports only for ids up
// to 232).
#include "components/planner/planner_node.hpp"

#include <gtest/gtest.h>
#include <octomap/OcTree.h>

#include <chrono>
#include <limits>
#include <sstream>
#include <thread>

#include "common/convert/msg_convert.hpp"
#include "components/planner/poses.hpp"
#include "dds_test_util.hpp"
#include "planner_test_util.hpp"
#include "tf2_msgs/msg/TFMessage.h"

namespace nextview::planner {
namespace {

using namespace std::chrono_literals;
using nextview_msgs::msg::PlanResult;
using nextview_msgs::msg::SceneModel;
using nextview_msgs::msg::ViewpointCommand;

const sim::ObjectDatabase& Db() { return testing::TestDatabase(NEXTVIEW_PLANNER_TEST_DB); }

YAML::Node NodeConfig() {
  Db();  // built (or found) before the node looks for it
  YAML::Node root;
  root["planner"]["database_dir"] = NEXTVIEW_PLANNER_TEST_DB;
  std::vector<std::string> classes = sim::KitchenFig4ClassNames();
  for (const char* extra : {"cereal_corn", "juice_carton_orange", "soup_box_red"}) classes.push_back(extra);
  root["planner"]["database_classes"] = classes;
  root["planner"]["workers"] = 2;
  return root;
}

/// A planner node with its Run() on a thread, and the endpoints of its peers.
struct Rig {
  Rig(int domain, const YAML::Node& root)
      : participant(test::DomainConfig(domain), "planner_test"),
        root_(root),
        context{participant, root_},
        node(std::make_unique<PlannerNode>("planner", context)),
        scene(participant, "scene_model/objects", dds::Qos::Latched()),
        pose(participant, "camera/pose", dds::Qos::Latched()),
        octomap(participant, "scene_model/octomap", dds::Qos::Latched()),
        plans(participant, "planner/plan", dds::Qos::Default().KeepLast(10)),
        commands(participant, "camera/goto", dds::Qos::Default().KeepLast(10)),
        goals(participant, component::kGoalPoseTopic, dds::Qos::Default().KeepLast(10)),
        move_results(participant, component::kMoveResultTopic, dds::Qos::Default().KeepLast(10)),
        reset(participant, component::kResetTopic, dds::Qos::Default()) {
    EXPECT_TRUE(scene.WaitForMatched(1, 5s));
    EXPECT_TRUE(goals.WaitForMatched(1, 5s));
    EXPECT_TRUE(move_results.WaitForMatched(1, 5s));
    EXPECT_TRUE(reset.WaitForMatched(1, 5s));
    EXPECT_TRUE(pose.WaitForMatched(1, 5s));
    EXPECT_TRUE(plans.WaitForMatched(1, 5s));
    EXPECT_TRUE(commands.WaitForMatched(1, 5s));
    thread = std::thread([this] {
      try {
        node->Run();
      } catch (const std::exception& e) {
        ADD_FAILURE() << "planner failed: " << e.what();
      }
    });
  }
  ~Rig() {
    node->Stop();
    thread.join();
    node.reset();
  }
  std::uint64_t Count(const std::string& counter) { return node->status().Counter(counter).load(); }
  void SendPose(std::uint32_t viewpoint_id) {
    geometry_msgs::msg::PoseStamped msg;
    msg.header().frame_id("world");
    msg.pose(convert::ToPoseMsg(node->viewpoints().at(viewpoint_id - 1).X_world_camera));
    pose.Write(msg);
  }
  void SendPose(std::uint32_t viewpoint_id, std::int32_t stamp_s) {
    geometry_msgs::msg::PoseStamped msg;
    msg.header().frame_id("world");
    msg.header().stamp().sec(stamp_s);
    msg.pose(convert::ToPoseMsg(node->viewpoints().at(viewpoint_id - 1).X_world_camera));
    pose.Write(msg);
  }
  /// An empty 2 cm OctoMap stamped `stamp_s` (the scene model stamps with its newest cloud).
  void SendMap(std::int32_t stamp_s) {
    const octomap::OcTree tree(0.02);
    std::stringstream data;
    tree.writeBinaryData(data);
    const std::string bytes = data.str();
    octomap_msgs::msg::Octomap msg;
    msg.header().frame_id("world");
    msg.header().stamp().sec(stamp_s);
    msg.binary(true);
    msg.id("OcTree");
    msg.resolution(0.02);
    msg.data().assign(reinterpret_cast<const std::int8_t*>(bytes.data()),
                      reinterpret_cast<const std::int8_t*>(bytes.data()) + bytes.size());
    octomap.Write(msg);
  }
  /// The robot's answer to `command`, by its sequence number or (sequence 0) its stamp.
  void SendMoveResult(const ViewpointCommand& command, bool success, const std::string& message = {},
                      bool by_stamp = false) {
    nextview_msgs::msg::MoveResult msg;
    msg.goal_sequence(by_stamp ? 0 : command.sequence_number());
    msg.goal_stamp(command.header().stamp());
    msg.success(success);
    msg.message(message);
    move_results.Write(msg);
  }
  void SendScene(const estimation::Scene& belief, std::uint64_t sequence, std::uint64_t measurement) {
    SceneModel msg;
    convert::ToSceneModelMsg(belief, estimation::EstimationConfig{}, msg);
    msg.sequence_number(sequence);
    msg.measurement_sequence(measurement);
    scene.Write(msg);
  }

  dds::Participant participant;
  YAML::Node root_;
  component::Context context;
  std::unique_ptr<PlannerNode> node;
  dds::Writer<SceneModel> scene;
  dds::Writer<geometry_msgs::msg::PoseStamped> pose;
  dds::Writer<octomap_msgs::msg::Octomap> octomap;
  dds::Reader<PlanResult> plans;
  dds::Reader<ViewpointCommand> commands;
  dds::Reader<geometry_msgs::msg::PoseStamped> goals;
  dds::Writer<nextview_msgs::msg::MoveResult> move_results;
  dds::Writer<std_msgs::msg::Empty> reset;
  std::thread thread;
};

TEST(PlannerNodeTest, SceneModelInPlanAndCommandOut) {
  Rig rig(160, NodeConfig());
  rig.SendPose(6);
  rig.SendScene(testing::KitchenBelief(Db()), 1, 1);

  const auto plan = rig.plans.WaitTakeOne(20s);
  ASSERT_TRUE(plan);
  EXPECT_EQ(plan->scene_sequence(), 1u);
  EXPECT_EQ(plan->strategy(), "greedy");
  EXPECT_FALSE(plan->terminate());
  ASSERT_EQ(plan->candidates().size(), 8u);
  EXPECT_GT(plan->planning_ms(), 0.0);
  const auto& six = plan->candidates()[5];
  EXPECT_EQ(six.viewpoint_id(), 6u);
  EXPECT_EQ(six.status(), nextview_msgs::msg::ViewpointEvaluation_Constants::STATUS_UNREACHABLE);
  double best = -std::numeric_limits<double>::infinity();
  std::uint32_t best_id = 0;
  for (const auto& c : plan->candidates()) {
    if (c.status() != nextview_msgs::msg::ViewpointEvaluation_Constants::STATUS_OK) continue;
    EXPECT_NEAR(c.reward(), -2.0 * c.expected_entropy() - c.cost(), 1e-9);
    if (c.reward() > best) {
      best = c.reward();
      best_id = c.viewpoint_id();
    }
  }
  EXPECT_EQ(plan->chosen_viewpoint(), best_id);

  const auto command = rig.commands.WaitTakeOne(10s);
  ASSERT_TRUE(command);
  EXPECT_EQ(command->viewpoint_id(), plan->chosen_viewpoint());
  EXPECT_EQ(command->sequence_number(), 1u);
  const Eigen::Isometry3d target = convert::FromPoseMsg(command->target());
  EXPECT_TRUE(target.isApprox(rig.node->viewpoints().at(best_id - 1).X_world_camera, 1e-6));

  // The same measurement again (a re-published model) is not planned twice; a new one is,
  // from where the camera now stands.
  rig.SendScene(testing::KitchenBelief(Db()), 2, 1);
  rig.SendPose(best_id);
  rig.SendScene(testing::KitchenBelief(Db()), 3, 2);
  const auto second = rig.plans.WaitTakeOne(20s);
  ASSERT_TRUE(second);
  EXPECT_EQ(second->scene_sequence(), 3u);
  EXPECT_EQ(second->candidates()[best_id - 1].status(),
            nextview_msgs::msg::ViewpointEvaluation_Constants::STATUS_UNREACHABLE);
  EXPECT_EQ(rig.Count("plans"), 2u);
  const auto next_command = rig.commands.WaitTakeOne(10s);
  ASSERT_TRUE(next_command);
  EXPECT_EQ(next_command->sequence_number(), 2u);
}

// The plan for a view waits for the OctoMap that holds that view (map stamp reaches the
// camera pose's), so that it does not depend on which of the two arrives first; without it
// for octomap_wait_s, the plan goes ahead with the older map and says so.
TEST(PlannerNodeTest, PlanWaitsForTheMapOfTheViewJustMeasured) {
  YAML::Node root = NodeConfig();
  root["planner"]["octomap_wait_s"] = 1.5;
  Rig rig(163, root);
  ASSERT_TRUE(rig.octomap.WaitForMatched(1, 5s));
  rig.SendMap(0);  // the scene model's map before any cloud
  rig.SendPose(6, 50);
  rig.SendScene(testing::KitchenBelief(Db()), 1, 1);
  EXPECT_FALSE(rig.plans.WaitTakeOne(700ms));  // the map does not hold view 50 s yet
  rig.SendMap(50);
  const auto plan = rig.plans.WaitTakeOne(20s);
  ASSERT_TRUE(plan);
  EXPECT_EQ(plan->scene_sequence(), 1u);
  EXPECT_EQ(rig.Count("plans.older_map"), 0u);

  // The next view's cloud never comes: planned after the wait, with the map it has, counted.
  ASSERT_TRUE(rig.commands.WaitTakeOne(10s));
  const auto start = std::chrono::steady_clock::now();
  rig.SendPose(plan->chosen_viewpoint(), 60);
  rig.SendScene(testing::KitchenBelief(Db()), 2, 2);
  const auto late = rig.plans.WaitTakeOne(20s);
  ASSERT_TRUE(late);
  EXPECT_EQ(late->scene_sequence(), 2u);
  EXPECT_GE(std::chrono::steady_clock::now() - start, 1400ms);
  EXPECT_EQ(rig.Count("plans.older_map"), 1u);
}

// With exploration the node carries the views taken from plan to plan: back at viewpoint 6's
// neighbour, viewpoint 6 (taken first, on an empty map: it saw through all the unknown space
// in its sight) promises nothing, while views not taken still promise some.
TEST(PlannerNodeTest, ExplorationRemembersTheViewsTaken) {
  YAML::Node root = NodeConfig();
  root["planner"]["exploration_weight"] = 1000.0;
  Rig rig(165, root);
  ASSERT_TRUE(rig.octomap.WaitForMatched(1, 5s));
  const auto unknown_m3 = [](const nextview_msgs::msg::ViewpointEvaluation& c) {
    return (c.reward() + 2.0 * c.expected_entropy() + c.cost()) / 1000.0;  // Eq. 12 + exploration
  };
  rig.SendMap(10);
  rig.SendPose(6, 10);
  rig.SendScene(testing::KitchenBelief(Db()), 1, 1);
  const auto first = rig.plans.WaitTakeOne(20s);
  ASSERT_TRUE(first);
  ASSERT_TRUE(rig.commands.WaitTakeOne(10s));
  rig.SendPose(7, 20);
  rig.SendMap(20);
  rig.SendScene(testing::KitchenBelief(Db()), 2, 2);
  const auto second = rig.plans.WaitTakeOne(20s);
  ASSERT_TRUE(second);
  const auto& six = second->candidates()[5];
  ASSERT_EQ(six.status(), nextview_msgs::msg::ViewpointEvaluation_Constants::STATUS_OK);
  EXPECT_NEAR(unknown_m3(six), 0.0, 1e-9);
  EXPECT_GT(unknown_m3(first->candidates()[6]), 0.001);   // viewpoint 7 before it was taken
  EXPECT_GT(unknown_m3(second->candidates()[2]), 0.001);  // viewpoint 3: not taken
}

// A command whose view never comes back as a measurement (its images lost) is sent again,
// the same command, once the robot has arrived (never while it moves); a measurement that
// answers it stops the repeats.
TEST(PlannerNodeTest, UnansweredCommandIsSentAgain) {
  YAML::Node root = NodeConfig();
  root["planner"]["command_repeat_s"] = 1.0;
  Rig rig(164, root);
  rig.SendPose(6);
  rig.SendScene(testing::KitchenBelief(Db()), 1, 1);
  const auto first = rig.commands.WaitTakeOne(20s);
  ASSERT_TRUE(first);
  EXPECT_FALSE(rig.commands.WaitTakeOne(1500ms));  // the robot is still on its way
  rig.SendMoveResult(*first, true, {}, /*by_stamp=*/true);
  const auto again = rig.commands.WaitTakeOne(5s);
  ASSERT_TRUE(again);
  EXPECT_EQ(again->sequence_number(), first->sequence_number());
  EXPECT_EQ(again->viewpoint_id(), first->viewpoint_id());
  EXPECT_GE(rig.Count("commands.repeated"), 1u);
  EXPECT_EQ(rig.Count("commands"), 1u);
  rig.SendPose(first->viewpoint_id());
  rig.SendScene(testing::KitchenBelief(Db()), 2, 2);
  const auto next = rig.commands.WaitTakeOne(20s);
  ASSERT_TRUE(next);
  EXPECT_EQ(next->sequence_number(), first->sequence_number() + 1);
}

// The goal goes to the robot as a PoseStamped with the command's stamp and pose; a move the
// robot reports failed makes that viewpoint unreachable for the episode and the planner plans
// again from the same model, saying why; a move that never arrives does the same after
// move_timeout_s, with no repeated command meanwhile; a reset forgets both.
TEST(PlannerNodeTest, FailedAndLateMovesArePlannedAroundUntilAReset) {
  YAML::Node root = NodeConfig();
  root["planner"]["command_repeat_s"] = 0.3;
  root["planner"]["move_timeout_s"] = 2.0;
  Rig rig(166, root);
  rig.SendPose(6);
  rig.SendScene(testing::KitchenBelief(Db()), 1, 1);
  const auto first_plan = rig.plans.WaitTakeOne(20s);
  const auto first = rig.commands.WaitTakeOne(20s);
  const auto goal = rig.goals.WaitTakeOne(10s);
  ASSERT_TRUE(first_plan && first && goal);
  EXPECT_EQ(goal->header().stamp(), first->header().stamp());
  EXPECT_EQ(goal->header().frame_id(), "world");
  EXPECT_TRUE(convert::FromPoseMsg(goal->pose()).isApprox(convert::FromPoseMsg(first->target()), 1e-12));

  rig.SendMoveResult(*first, false, "blocked by a chair");
  const auto replan = rig.plans.WaitTakeOne(20s);
  ASSERT_TRUE(replan);
  EXPECT_EQ(replan->scene_sequence(), 1u);
  const auto& refused = replan->candidates()[first->viewpoint_id() - 1];
  EXPECT_EQ(refused.status(), nextview_msgs::msg::ViewpointEvaluation_Constants::STATUS_UNREACHABLE);
  EXPECT_EQ(refused.reason(), "move failed: blocked by a chair");
  EXPECT_NE(replan->chosen_viewpoint(), first->viewpoint_id());
  const auto second = rig.commands.WaitTakeOne(10s);
  ASSERT_TRUE(second);
  EXPECT_EQ(second->viewpoint_id(), replan->chosen_viewpoint());
  EXPECT_EQ(rig.Count("moves.failed"), 1u);

  // The second move never arrives: given up after move_timeout_s, never repeated meanwhile.
  const auto late_plan = rig.plans.WaitTakeOne(10s);
  ASSERT_TRUE(late_plan);
  EXPECT_EQ(late_plan->scene_sequence(), 1u);
  EXPECT_EQ(late_plan->candidates()[second->viewpoint_id() - 1].reason(), "no arrival within 2 s");
  EXPECT_EQ(rig.Count("moves.timed_out"), 1u);
  EXPECT_EQ(rig.Count("commands.repeated"), 0u);
  const auto third = rig.commands.WaitTakeOne(10s);
  ASSERT_TRUE(third);
  EXPECT_NE(third->viewpoint_id(), first->viewpoint_id());
  EXPECT_NE(third->viewpoint_id(), second->viewpoint_id());

  // A new episode: the same measurement numbers are news again and every viewpoint is back.
  rig.SendMoveResult(*third, true);
  rig.reset.Write(std_msgs::msg::Empty{});
  for (int i = 0; i < 100 && rig.Count("resets") == 0; ++i) std::this_thread::sleep_for(20ms);
  EXPECT_EQ(rig.Count("resets"), 1u);
  rig.SendPose(6);
  rig.SendScene(testing::KitchenBelief(Db()), 10, 1);
  const auto fresh = rig.plans.WaitTakeOne(20s);
  ASSERT_TRUE(fresh);
  EXPECT_EQ(fresh->scene_sequence(), 10u);
  EXPECT_EQ(fresh->candidates()[first->viewpoint_id() - 1].status(),
            nextview_msgs::msg::ViewpointEvaluation_Constants::STATUS_OK);
  EXPECT_EQ(fresh->chosen_viewpoint(), first_plan->chosen_viewpoint());
}

// With pose_source tf the plan made again after a failed move starts where the robot stopped
// (on /tf), not where the last capture was taken: its costs are from there.
TEST(PlannerNodeTest, APlanAfterAFailedMoveStartsWhereTheRobotStopped) {
  YAML::Node root = NodeConfig();
  root["planner"]["pose_source"] = "tf";
  Rig rig(167, root);
  dds::Writer<tf2_msgs::msg::TFMessage> tf(rig.participant, "tf", dds::Qos::Default().KeepLast(100));
  ASSERT_TRUE(tf.WaitForMatched(1, 5s));
  rig.SendPose(6);
  rig.SendScene(testing::KitchenBelief(Db()), 1, 1);
  const auto first_plan = rig.plans.WaitTakeOne(20s);
  const auto command = rig.commands.WaitTakeOne(20s);
  ASSERT_TRUE(first_plan && command);
  // The robot stopped halfway to the goal and says so.
  const Eigen::Isometry3d six = rig.node->viewpoints().at(5).X_world_camera;
  const Eigen::Isometry3d goal = convert::FromPoseMsg(command->target());
  Eigen::Isometry3d halfway = six;
  halfway.translation() = 0.5 * (six.translation() + goal.translation());
  geometry_msgs::msg::TransformStamped t;
  component::StampNow(t.header().stamp());
  t.header().frame_id("world");
  t.child_frame_id("camera_left_optical");
  t.transform() = convert::ToTransformMsg(halfway);
  tf2_msgs::msg::TFMessage msg;
  msg.transforms().push_back(t);
  tf.Write(msg);
  std::this_thread::sleep_for(300ms);
  rig.SendMoveResult(*command, false, "stopped by a person");
  const auto replan = rig.plans.WaitTakeOne(20s);
  ASSERT_TRUE(replan);
  PlannerConfig costs;
  for (const auto& c : replan->candidates()) {
    if (c.status() != nextview_msgs::msg::ViewpointEvaluation_Constants::STATUS_OK) continue;
    const Eigen::Isometry3d to = rig.node->viewpoints().at(c.viewpoint_id() - 1).X_world_camera;
    EXPECT_NEAR(c.cost(), MovementCost(costs, halfway, to), 1e-9) << "viewpoint " << c.viewpoint_id();
  }
}

TEST(PlannerNodeTest, SatisfiedModelTerminatesWithoutACommand) {
  Rig rig(161, NodeConfig());
  rig.SendPose(6);
  estimation::Scene belief;
  belief.objects.push_back(
      testing::Hypothesis(1, testing::Placed({0, 0, 0.07}, 0.0), {{Db().Get("salt_box").id, 1.0}}, 0.001, 0.005));
  rig.SendScene(belief, 1, 1);
  const auto plan = rig.plans.WaitTakeOne(20s);
  ASSERT_TRUE(plan);
  EXPECT_TRUE(plan->terminate());
  EXPECT_EQ(plan->chosen_viewpoint(), 0u);
  EXPECT_FALSE(rig.commands.WaitTakeOne(500ms));
  EXPECT_EQ(rig.Count("terminations"), 1u);
}

// After each plan every candidate is drawn as a frustum in the world's frame, the chosen one
// highlighted, the current viewpoint (not evaluated) grey. Domain 134: the assigned 232-239
// minus 100.
TEST(PlannerNodeTest, PlanIsShownAsViewpointFrustaInTheWorldFrame) {
  namespace marker = visualization_msgs::msg::Marker_Constants;
  YAML::Node root = NodeConfig();
  root["world"]["frame"] = "lab";
  Rig rig(134, root);
  dds::Reader<visualization_msgs::msg::MarkerArray> markers(rig.participant, "planner/viewpoint_markers",
                                                            dds::Qos::Default().KeepLast(1));
  ASSERT_TRUE(markers.WaitForMatched(1, 5s));
  rig.SendPose(6);
  rig.SendScene(testing::KitchenBelief(Db()), 1, 1);
  const auto plan = rig.plans.WaitTakeOne(20s);
  ASSERT_TRUE(plan);
  const auto array = markers.WaitTakeOne(10s);
  ASSERT_TRUE(array);
  ASSERT_EQ(array->markers().size(), 1u + 2u * 8u);
  EXPECT_EQ(array->markers()[0].action(), marker::DELETEALL);
  const PlannerConfig defaults;
  for (std::size_t i = 1; i < array->markers().size(); i += 2) {
    const auto& frustum = array->markers()[i];
    const auto& label = array->markers()[i + 1];
    const auto id = static_cast<std::uint32_t>(frustum.id());
    EXPECT_EQ(frustum.header().frame_id(), "lab");
    EXPECT_EQ(label.header().frame_id(), "lab");
    EXPECT_EQ(frustum.ns(), "frustum");
    EXPECT_EQ(frustum.type(), marker::LINE_LIST);
    EXPECT_EQ(label.type(), marker::TEXT_VIEW_FACING);
    EXPECT_EQ(label.id(), frustum.id());
    // The lines of the camera the planner predicts with, at the viewpoint's pose.
    const auto lines = FrustumLines(rig.node->viewpoints().at(id - 1).X_world_camera, defaults.camera.Intrinsics(),
                                    FrustumStyle{}.depth_m);
    ASSERT_EQ(frustum.points().size(), lines.size());
    EXPECT_NEAR(frustum.points()[1].x(), lines[1].x(), 1e-9);
    EXPECT_NEAR(frustum.points()[1].z(), lines[1].z(), 1e-9);
    if (id == plan->chosen_viewpoint()) {
      EXPECT_EQ(frustum.scale().x(), FrustumStyle{}.chosen_line_width_m);
      EXPECT_FLOAT_EQ(frustum.color().g(), static_cast<float>(kChosenColour.g));
    } else {
      EXPECT_EQ(frustum.scale().x(), FrustumStyle{}.line_width_m);
    }
    if (id == 6) {  // where the camera stands: not evaluated
      EXPECT_FLOAT_EQ(frustum.color().r(), static_cast<float>(kNotEvaluatedColour.r));
      EXPECT_EQ(label.text(), "6: unreachable");
    } else {
      EXPECT_EQ(label.text().rfind(std::to_string(id) + ": ", 0), 0u) << label.text();
    }
  }
}

TEST(PlannerNodeTest, BadInputGivesAClearStatusAndASanePlan) {
  YAML::Node root = NodeConfig();
  root["planner"]["unreachable_viewpoints"] = std::vector<std::string>{"5"};
  Rig rig(162, root);
  rig.SendPose(6);

  // 1. An empty scene model: a plan (the cheapest reachable move), counted.
  rig.SendScene(estimation::Scene{}, 1, 1);
  auto plan = rig.plans.WaitTakeOne(20s);
  ASSERT_TRUE(plan);
  EXPECT_FALSE(plan->terminate());
  EXPECT_EQ(plan->chosen_viewpoint(), 7u);  // 5 is as near, but unreachable
  EXPECT_EQ(plan->candidates()[4].status(), nextview_msgs::msg::ViewpointEvaluation_Constants::STATUS_UNREACHABLE);
  EXPECT_FALSE(plan->candidates()[4].reason().empty());
  EXPECT_EQ(rig.Count("plans.empty_scene"), 1u);
  EXPECT_GE(rig.Count("candidates.unreachable"), 2u);  // 5 and the current viewpoint 6

  // 2. A scene model with a NaN in one object: that object is rejected, the rest is planned.
  const estimation::Scene clean = testing::KitchenBelief(Db());
  SceneModel bad;
  convert::ToSceneModelMsg(clean, estimation::EstimationConfig{}, bad);
  bad.objects()[2].components()[0].mean()[0] = std::numeric_limits<double>::quiet_NaN();
  bad.sequence_number(2);
  bad.measurement_sequence(2);
  rig.scene.Write(bad);
  plan = rig.plans.WaitTakeOne(20s);
  ASSERT_TRUE(plan);
  EXPECT_FALSE(plan->terminate());
  EXPECT_NE(plan->chosen_viewpoint(), 0u);
  EXPECT_EQ(rig.Count("rejected.non_finite"), 1u);
  EXPECT_NE(rig.node->status().last_error().find("objects[2]"), std::string::npos) << rig.node->status().last_error();

  // 3. A broken OctoMap message: rejected, planning goes on without a map.
  octomap_msgs::msg::Octomap map;
  map.binary(true);
  map.id("ColorOcTree");
  map.resolution(0.01);
  rig.octomap.Write(map);
  const auto deadline = std::chrono::steady_clock::now() + 10s;
  while (rig.Count("rejected.bad_octomap") == 0 && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(5ms);
  EXPECT_EQ(rig.Count("rejected.bad_octomap"), 1u);
  rig.SendScene(clean, 3, 3);
  plan = rig.plans.WaitTakeOne(20s);
  ASSERT_TRUE(plan);
  EXPECT_NE(plan->chosen_viewpoint(), 0u);
  EXPECT_EQ(rig.Count("plans"), 3u);
}

TEST(PlannerNodeTest, BadConfigNamesTheField) {
  dds::Participant participant(test::DomainConfig(163), "planner_test");
  YAML::Node root = NodeConfig();
  root["planner"]["unreachable_viewpoints"] = std::vector<std::string>{"x"};
  component::Context context{participant, root};
  try {
    PlannerNode node("planner", context);
    FAIL() << "no error";
  } catch (const config::ConfigError& e) {
    EXPECT_EQ(e.field(), "planner.unreachable_viewpoints[0]");
  }
}

TEST(PlannerNodeTest, EveryOptionIsDescribedWithItsDefault) {
  const std::string help = config::Describe<PlannerNode::Config>("planner");
  for (const char* option :
       {"planner.strategy = \"greedy\"", "planner.alpha = 2", "planner.workers = 1", "planner.lookahead_horizon = 2",
        "planner.exploration_weight = 0", "planner.camera_fx = 525", "planner.entropy_threshold = -12"})
    EXPECT_NE(help.find(option), std::string::npos) << option << " in\n" << help;
}

}  // namespace
}  // namespace nextview::planner
