#include "components/planner/planner_node.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "common/config/section.hpp"
#include "common/convert/marker_msgs.hpp"
#include "common/convert/msg_convert.hpp"
#include "common/estimation/errors.hpp"

namespace nextview::planner {
namespace {

/// How often the node looks whether a pending plan's map has come and whether a command went
/// unanswered: a plan that waits for its map starts at most this late after it came.
constexpr std::chrono::milliseconds kPollPeriod{20};
constexpr double kLitresPerM3 = 1000.0;

std::string KindOf(const std::exception& e) {
  if (const auto* invalid = dynamic_cast<const estimation::InvalidInput*>(&e))
    return std::string(estimation::InvalidInputKindName(invalid->kind()));
  return "invalid";
}

sim::ObjectDatabase OpenDatabase(const PlannerNode::Config& c) {
  sim::DatabaseOptions options;
  options.only_classes = c.database_classes;
  const std::filesystem::path dir =
      c.database_dir.empty() ? sim::DefaultDatabaseDir() : std::filesystem::path(c.database_dir);
  return sim::BuildDatabase(c.database_seed, dir, options);
}

nextview_msgs::msg::ViewpointEvaluation ToMsg(const CandidateEvaluation& e) {
  nextview_msgs::msg::ViewpointEvaluation m;
  m.viewpoint_id(e.viewpoint_id);
  m.status(static_cast<std::uint8_t>(e.status));
  m.reason(e.reason);
  m.cost(e.cost);
  m.expected_entropy(e.expected_entropy);
  m.value(e.value);
  m.reward(e.reward);
  return m;
}

/// The robot's goal for `command`: the same pose, stamped as the command (a MoveResult copies
/// the stamp, which names the command it answers).
geometry_msgs::msg::PoseStamped GoalPoseOf(const nextview_msgs::msg::ViewpointCommand& command) {
  geometry_msgs::msg::PoseStamped goal;
  goal.header() = command.header();
  goal.pose() = command.target();
  return goal;
}

std_msgs::msg::ColorRGBA ToColour(const Rgb& rgb) {
  std_msgs::msg::ColorRGBA c;
  c.r(static_cast<float>(rgb.r));
  c.g(static_cast<float>(rgb.g));
  c.b(static_cast<float>(rgb.b));
  c.a(1.0f);
  return c;
}

}  // namespace

visualization_msgs::msg::MarkerArray MakeViewpointMarkers(const Plan& plan, std::span<const Candidate> candidates,
                                                          const sim::CameraIntrinsics& intrinsics,
                                                          const std::string& frame_id,
                                                          const builtin_interfaces::msg::Time& stamp) {
  namespace marker = visualization_msgs::msg::Marker_Constants;
  const auto base = [&](const char* ns, std::int32_t id, std::int32_t type) {
    return convert::MakeMarker(frame_id, stamp, ns, id, type);
  };
  visualization_msgs::msg::MarkerArray array;
  array.markers().push_back(convert::DeleteAllMarkers(frame_id, stamp));  // a viewpoint no longer planned vanishes
  for (const auto& g : MakeViewpointGlyphs(plan, candidates, intrinsics)) {
    const auto id = static_cast<std::int32_t>(g.viewpoint_id);
    auto frustum = base("frustum", id, marker::LINE_LIST);
    frustum.scale().x(g.line_width_m);
    frustum.color(ToColour(g.colour));
    for (const auto& p : g.lines_world_m) frustum.points().push_back(convert::ToPointMsg(p));
    array.markers().push_back(std::move(frustum));
    auto label = base("label", id, marker::TEXT_VIEW_FACING);
    label.pose().position() = convert::ToPointMsg(g.label_world_m);
    label.scale().z(0.025);  // text height
    label.color(ToColour(g.colour));
    label.text(g.label);
    array.markers().push_back(std::move(label));
  }
  return array;
}

void PlannerNode::Config::Validate() const {
  planner.Validate();
  Estimation().Validate();
}

estimation::EstimationConfig PlannerNode::Config::Estimation() const {
  estimation::EstimationConfig c;
  c.entropy_threshold = entropy_threshold;
  c.motion_sigma_xy_m = motion_sigma_xy_m;
  c.motion_sigma_yaw_rad = motion_sigma_yaw_rad;
  c.max_components = max_components;
  return c;
}

PlannerNode::PlannerNode(const std::string& name, component::Context& context)
    : Component(name, context),
      config_(config::LoadSection<Config>(context.config_root, name)),
      database_(OpenDatabase(config_)),
      world_(world::LoadWorld(context.config_root)),
      viewpoints_(world::LoadViewpoints(world_)),
      scene_(participant(), "scene_model/objects", dds::Qos::Latched()),
      pose_(participant(), "camera/pose", dds::Qos::Latched()),
      plan_(participant(), "planner/plan", dds::Qos::Default().KeepLast(10)),
      goto_(participant(), "camera/goto", dds::Qos::Default().KeepLast(10)),
      goal_pose_(participant(), component::kGoalPoseTopic, dds::Qos::Default().KeepLast(1)),
      move_result_(participant(), component::kMoveResultTopic, dds::Qos::Default().KeepLast(10)),
      plans_(status().Counter("plans")),
      commands_(status().Counter("commands")),
      terminations_(status().Counter("terminations")),
      empty_scenes_(status().Counter("plans.empty_scene")),
      unreachable_(status().Counter("candidates.unreachable")),
      failed_(status().Counter("candidates.failed")),
      plans_with_older_map_(status().Counter("plans.older_map")),
      commands_repeated_(status().Counter("commands.repeated")),
      moves_failed_(status().Counter("moves.failed")),
      moves_timed_out_(status().Counter("moves.timed_out")) {
  perception::MeasurementModel model = perception::MeasurementModel::Default();
  if (!config_.measurement_model_file.empty())
    model = perception::MeasurementModel::Load(config_.measurement_model_file);
  PlannerConfig planner_config = config_.planner;
  planner_config.workspace_min_world_m = world_.WorkspaceMin();  // the exploration box
  planner_config.workspace_max_world_m = world_.WorkspaceMax();
  planner_ = std::make_unique<Planner>(std::move(planner_config), config_.Estimation(), model, database_);
  for (const auto& vp : viewpoints_.viewpoints) candidates_.push_back({vp.id, vp.X_world_camera, vp.reachable});
  if (config_.publish_viewpoint_markers)
    viewpoint_markers_ = std::make_unique<dds::Writer<visualization_msgs::msg::MarkerArray>>(
        participant(), "planner/viewpoint_markers", dds::Qos::Default().KeepLast(1));
  // LoadViewpoints checked that the start viewpoint is one of the set.
  const world::Viewpoint& start = *viewpoints_.Find(world_.start_viewpoint);
  X_world_camera_ = start.X_world_camera;  // until camera/pose says otherwise
  commanded_viewpoint_ = start.id;
  if (config_.use_octomap) {
    octomap_ = std::make_unique<dds::Reader<octomap_msgs::msg::Octomap>>(participant(), "scene_model/octomap",
                                                                         dds::Qos::Latched());
    WatchDecoding(*octomap_, "scene_model/octomap");
    loop().OnData(*octomap_, [this] { OnOctomap(); });
  }
  WatchDecoding(scene_, "scene_model/objects");
  WatchDecoding(pose_, "camera/pose");
  if (config_.pose.source == "tf")
    robot_pose_ = std::make_unique<component::CameraPoseInput>(participant(), loop(), status(),
                                                               component::InWorldFrame(config_.pose, world_.frame));
  WatchDecoding(move_result_, component::kMoveResultTopic);
  loop().OnData(move_result_, [this] { OnMoveResult(); });
  OnReset([this] { Reset(); });
  // The pose first: a scene model and the pose it was measured from may arrive together.
  loop().OnData(pose_, [this] { OnPose(); });
  loop().OnData(scene_, [this] { OnScene(); });
  loop().Every(kPollPeriod, [this] {
    PlanWhenMapIsReady();
    GiveUpLateMove();
    RepeatUnansweredCommand();
  });
  log().info("planner: strategy {}, {} candidates, {} workers", config_.planner.strategy, candidates_.size(),
             config_.planner.workers);
}

PlannerNode::~PlannerNode() = default;

void PlannerNode::OnPose() {
  pose_.TakeAll([this](const geometry_msgs::msg::PoseStamped& msg, const auto&) {
    try {
      X_world_camera_ = convert::FromPoseMsg(msg.pose(), "camera/pose.pose");
      have_pose_ = true;
      pose_stamp_ns_ = convert::ToNanoseconds(msg.header().stamp());
    } catch (const std::exception& e) {
      status().Reject("bad_pose", e.what());
    }
  });
}

void PlannerNode::OnOctomap() {
  octomap_->TakeAll([this](const octomap_msgs::msg::Octomap& msg, const auto&) {
    try {
      occupancy_ = OccupancyFromOctomapMsg(msg);
      have_octomap_ = true;
      octomap_stamp_ns_ = convert::ToNanoseconds(msg.header().stamp());
    } catch (const std::exception& e) {
      status().Reject("bad_octomap", std::string("scene_model/octomap: ") + e.what());
    }
  });
  PlanWhenMapIsReady();
}

void PlannerNode::OnScene() {
  // Only the newest model matters; plan once per measurement.
  bool have = false;
  while (scene_.TakeOne(scene_msg_)) have = true;
  if (!have) return;
  const auto sequence = scene_msg_.measurement_sequence();
  if (sequence == 0) return;  // nothing measured yet (a server's initial, empty model)
  if (last_measurement_sequence_ && *last_measurement_sequence_ == sequence) return;
  last_measurement_sequence_ = sequence;
  unanswered_command_.reset();  // a new measurement: the last command was answered
  pending_scene_ = scene_msg_;
  pending_since_ = std::chrono::steady_clock::now();
  PlanWhenMapIsReady();
}

void PlannerNode::RepeatUnansweredCommand() {
  // Never while the robot is on its way: only a move that arrived and brought no images.
  if (!unanswered_command_ || !command_arrived_ || config_.command_repeat_s <= 0.0) return;
  if (std::chrono::steady_clock::now() - command_sent_at_ < std::chrono::duration<double>(config_.command_repeat_s))
    return;
  // The same command again (same sequence number): the camera takes the view once more.
  component::StampNow(unanswered_command_->header().stamp());
  commands_repeated_.fetch_add(1);  // counted first: whoever gets the command may read the counter
  goto_.Write(*unanswered_command_);
  goal_pose_.Write(GoalPoseOf(*unanswered_command_));
  command_sent_at_ = std::chrono::steady_clock::now();
  log().warn("planner: no measurement {} s after command {} (viewpoint {}); sent it again", config_.command_repeat_s,
             unanswered_command_->sequence_number(), unanswered_command_->viewpoint_id());
}

void PlannerNode::OnMoveResult() {
  move_result_.TakeAll([this](const nextview_msgs::msg::MoveResult& result, const auto&) {
    if (!unanswered_command_ || command_arrived_) return;  // answered already, or not ours
    const auto& command = *unanswered_command_;
    if (!component::Answers(result, command)) return;  // an older goal's (late) answer
    if (result.success()) {
      command_arrived_ = true;
      command_sent_at_ = std::chrono::steady_clock::now();  // images are due from now
      return;
    }
    moves_failed_.fetch_add(1);
    GiveUpMove("move failed: " + (result.message().empty() ? std::string("no reason given") : result.message()));
  });
}

void PlannerNode::GiveUpLateMove() {
  if (!unanswered_command_ || command_arrived_ || config_.move_timeout_s <= 0.0) return;
  if (std::chrono::steady_clock::now() - command_sent_at_ < std::chrono::duration<double>(config_.move_timeout_s))
    return;
  moves_timed_out_.fetch_add(1);
  GiveUpMove(fmt::format("no arrival within {} s", config_.move_timeout_s));
}

void PlannerNode::GiveUpMove(const std::string& why) {
  const std::uint32_t viewpoint = unanswered_command_->viewpoint_id();
  unreachable_this_episode_[viewpoint] = why;
  unanswered_command_.reset();
  --steps_;  // the move was not made
  // Plan from where the robot stopped (a failed move may end anywhere on the way).
  if (robot_pose_) {
    if (const auto latest = robot_pose_->Latest()) {
      X_world_camera_ = latest->first;
      have_pose_ = true;
    }
  }
  log().warn("planner: viewpoint {} unreachable this episode ({}); planning again without it", viewpoint, why);
  if (!planned_scene_) return;
  const nextview_msgs::msg::SceneModel scene = *planned_scene_;
  PlanFor(scene);
}

void PlannerNode::Reset() {
  pending_scene_.reset();
  planned_scene_.reset();
  unanswered_command_.reset();
  command_arrived_ = false;
  last_measurement_sequence_.reset();
  unreachable_this_episode_.clear();
  views_taken_.clear();
  occupancy_.reset();
  have_octomap_ = false;
  octomap_stamp_ns_ = 0;
  steps_ = 0;
}

void PlannerNode::PlanWhenMapIsReady() {
  if (!pending_scene_) return;
  // The scene model stamps its map with the newest cloud's stamp, the camera its pose with
  // the images'; planning before the map holds the view just measured would make the plan
  // depend on timing (it would count as unknown what that view has seen).
  const bool map_ready = !octomap_ || !have_octomap_ || octomap_stamp_ns_ >= pose_stamp_ns_;
  const bool waited_enough =
      std::chrono::steady_clock::now() - pending_since_ >= std::chrono::duration<double>(config_.octomap_wait_s);
  if (!map_ready && !waited_enough) return;
  if (!map_ready) plans_with_older_map_.fetch_add(1);
  const nextview_msgs::msg::SceneModel scene = std::move(*pending_scene_);
  pending_scene_.reset();
  PlanFor(scene);
}

estimation::Scene PlannerNode::DecodeBelief(const nextview_msgs::msg::SceneModel& msg) {
  // Decode object by object, so one bad hypothesis costs only itself.
  estimation::Scene belief;
  for (std::size_t i = 0; i < msg.objects().size(); ++i) {
    const std::string field = "scene_model/objects.objects[" + std::to_string(i) + "]";
    try {
      auto hypothesis = convert::FromHypothesisMsg(msg.objects()[i], field);
      for (const auto& other : belief.objects)
        if (other.instance_id == hypothesis.instance_id)
          throw estimation::InvalidInput(
              estimation::InvalidInputKind::kInvalidArgument,
              field + ".instance_id: instance " + std::to_string(other.instance_id) + " twice");
      belief.objects.push_back(std::move(hypothesis));
    } catch (const std::exception& e) {
      status().Reject(KindOf(e), std::string(e.what()) + " (scene " + std::to_string(msg.sequence_number()) +
                                     "; planned without it)");
    }
  }
  return belief;
}

PlanInput PlannerNode::PlanInputFor(const estimation::Scene& belief) const {
  PlanInput input;
  input.belief = &belief;
  input.candidates = candidates_;
  input.X_world_camera = X_world_camera_;
  // The camera's pose names the viewpoint it stands at (within the world's tolerance); before
  // any pose, the commanded one.
  if (have_pose_) {
    const world::Viewpoint* at =
        viewpoints_.At(X_world_camera_, world_.viewpoint_tolerance_m, world_.viewpoint_tolerance_rad);
    input.current_viewpoint_id = at ? at->id : 0;
  } else {
    input.current_viewpoint_id = commanded_viewpoint_;
  }
  input.travel_cost = viewpoints_.travel_cost ? &*viewpoints_.travel_cost : nullptr;
  input.step = steps_;
  input.occupancy = occupancy_.get();
  // The view just measured was taken where the camera stands now (when its pose is known).
  input.view_taken_here = have_pose_;
  input.views_taken = views_taken_;
  input.unreachable_reason = [this](const Candidate& c) {
    const auto it = unreachable_this_episode_.find(c.viewpoint_id);
    return it == unreachable_this_episode_.end() ? std::string() : it->second;
  };
  return input;
}

void PlannerNode::CountPlan(const Plan& plan) {
  plans_.fetch_add(1);
  for (const auto& skipped : plan.skipped_objects) status().Reject("skipped_object", skipped);
  for (const auto& c : plan.candidates) {
    if (c.status == CandidateStatus::kUnreachable) unreachable_.fetch_add(1);
    if (c.status == CandidateStatus::kFailed) {
      failed_.fetch_add(1);
      status().Reject("candidate_failed", "viewpoint " + std::to_string(c.viewpoint_id) + ": " + c.reason);
    }
  }
}

void PlannerNode::PublishPlan(const nextview_msgs::msg::SceneModel& msg, const Plan& plan) {
  nextview_msgs::msg::PlanResult result;
  component::StampNow(result.header().stamp());
  result.header().frame_id(world_.frame);
  result.scene_sequence(msg.sequence_number());
  result.strategy(plan.strategy);
  for (const auto& c : plan.candidates) result.candidates().push_back(ToMsg(c));
  result.chosen_viewpoint(plan.chosen_viewpoint_id);
  result.terminate(plan.terminate);
  result.planning_ms(plan.planning_ms);
  plan_.Write(result);
  if (viewpoint_markers_)
    viewpoint_markers_->Write(MakeViewpointMarkers(plan, candidates_, config_.planner.camera.Intrinsics(), world_.frame,
                                                   result.header().stamp()));
}

void PlannerNode::SendCommand(std::uint32_t viewpoint_id) {
  nextview_msgs::msg::ViewpointCommand command;
  component::StampNow(command.header().stamp());
  command.header().frame_id(world_.frame);
  command.sequence_number(++command_sequence_);
  command.viewpoint_id(viewpoint_id);
  command.target(convert::ToPoseMsg(viewpoints_.Find(viewpoint_id)->X_world_camera));  // a candidate's id
  commands_.fetch_add(1);  // counted first: whoever gets the command may read the counter
  goto_.Write(command);
  goal_pose_.Write(GoalPoseOf(command));
  unanswered_command_ = command;
  command_arrived_ = false;
  command_sent_at_ = std::chrono::steady_clock::now();
  commanded_viewpoint_ = viewpoint_id;
  ++steps_;
}

void PlannerNode::LogMove(const nextview_msgs::msg::SceneModel& msg, const Plan& plan) {
  const auto satisfied = std::count_if(msg.objects().begin(), msg.objects().end(),
                                       [](const nextview_msgs::msg::ObjectHypothesis& o) { return o.satisfied(); });
  std::string tour;
  for (std::uint32_t id : plan.tour) tour += fmt::format("{}{}", tour.empty() ? "; exploration tour " : " -> ", id);
  const std::string unexplained =
      plan.unexplained_cells ? fmt::format(", {} cells occupied by nothing known", plan.unexplained_cells) : "";
  log().info(
      "planner: scene {} -> viewpoint {} ({:.1f} ms; {} of {} objects satisfied; unknown workspace {:.1f} l, a view "
      "reveals up to {:.1f} l{}{})",
      msg.sequence_number(), plan.chosen_viewpoint_id, plan.planning_ms, satisfied, msg.objects().size(),
      kLitresPerM3 * plan.unknown_workspace_m3, kLitresPerM3 * plan.revealable_m3, unexplained, tour);
}

void PlannerNode::PlanFor(const nextview_msgs::msg::SceneModel& msg) {
  planned_scene_ = msg;
  const estimation::Scene belief = DecodeBelief(msg);
  if (belief.objects.empty()) empty_scenes_.fetch_add(1);
  Plan plan = planner_->MakePlan(PlanInputFor(belief));
  views_taken_ = std::move(plan.views_taken);
  CountPlan(plan);
  PublishPlan(msg, plan);
  if (plan.terminate) {
    terminations_.fetch_add(1);
    log().info("planner: terminate after {} moves ({})", steps_, plan.reason);
    return;
  }
  if (plan.chosen_viewpoint_id == 0) {
    status().Reject("no_candidate", plan.reason + " (scene " + std::to_string(msg.sequence_number()) + ")");
    return;
  }
  SendCommand(plan.chosen_viewpoint_id);
  LogMove(msg, plan);
}

}  // namespace nextview::planner
