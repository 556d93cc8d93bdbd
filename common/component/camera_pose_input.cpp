#include "common/component/camera_pose_input.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iterator>

#include "common/convert/msg_convert.hpp"

namespace nextview::component {
namespace {

constexpr double kNsPerS = 1e9;
/// tf2_ros's listener QoS: /tf keeps the last 100 samples, so a burst of broadcasters is not
/// lost before the loop takes it.
constexpr std::int32_t kTfDepth = 100;
/// /tf_static is latched by each broadcaster (one message with all its static transforms);
/// with several broadcasters a late joiner receives one sample from each, so the reader keeps
/// 100 as tf2_ros's static listener does, not the writers' 1.
constexpr std::int32_t kTfStaticDepth = 100;
/// camera/pose: one per capture, latched; as many as can wait for their images.
constexpr std::int32_t kPoseDepth = 16;

std::int64_t ToNs(double seconds) { return std::llround(seconds * kNsPerS); }

/// "sec.nanosec", as a header stamp reads.
std::string SecondsText(std::int64_t stamp_ns) {
  constexpr std::int64_t kNsPerSecond = 1'000'000'000;
  char text[32];
  std::snprintf(text, sizeof text, "%lld.%09lld", static_cast<long long>(stamp_ns / kNsPerSecond),
                static_cast<long long>(std::llabs(stamp_ns % kNsPerSecond)));
  return text;
}

}  // namespace

void CameraPoseInputConfig::Validate() const {
  const std::pair<const char*, const std::string*> names[] = {{"topic", &topic},
                                                              {"tf_topic", &tf_topic},
                                                              {"tf_static_topic", &tf_static_topic},
                                                              {"world_frame", &world_frame},
                                                              {"camera_frame", &camera_frame}};
  for (const auto& [field, value] : names)
    if (value->empty()) throw config::ConfigError(field, "must not be empty");
  if (world_frame == camera_frame)
    throw config::ConfigError("camera_frame", "\"" + camera_frame + "\" is also the world frame");
  if (tf_topic == tf_static_topic)
    throw config::ConfigError("tf_static_topic", "\"" + tf_static_topic + "\" is also tf_topic");
}

CameraPoseInput::CameraPoseInput(dds::Participant& participant, dds::WaitSetLoop& loop, StatusReporter& status,
                                 const CameraPoseInputConfig& config)
    : config_(config),
      status_(status),
      updates_(status.Counter("pose_input.updates")),
      ignored_(status.Counter("pose_input.ignored")) {
  auto watch_decoding = [&status](const dds::ReaderBase& reader, const std::string& topic) {
    const auto* stats = &reader.decode_stats();
    status.Gauge("rejected.undecodable." + topic, [stats] { return stats->rejected(); });
  };
  if (config_.source == "tf") {
    buffer_ = std::make_unique<transform::TransformBuffer>(config_.cache_s);
    tf_reader_ = std::make_unique<dds::Reader<tf2_msgs::msg::TFMessage>>(participant, config_.tf_topic,
                                                                         dds::Qos::Default().KeepLast(kTfDepth));
    tf_static_reader_ = std::make_unique<dds::Reader<tf2_msgs::msg::TFMessage>>(
        participant, config_.tf_static_topic, dds::Qos::Latched().KeepLast(kTfStaticDepth));
    watch_decoding(*tf_reader_, config_.tf_topic);
    watch_decoding(*tf_static_reader_, config_.tf_static_topic);
    // Static first: a static link and the dynamic data that needs it may arrive together.
    loop.OnData(*tf_static_reader_, [this] { TakeTransforms(*tf_static_reader_, config_.tf_static_topic, true); });
    loop.OnData(*tf_reader_, [this] { TakeTransforms(*tf_reader_, config_.tf_topic, false); });
  } else {
    pose_reader_ = std::make_unique<dds::Reader<geometry_msgs::msg::PoseStamped>>(
        participant, config_.topic, dds::Qos::Latched().KeepLast(kPoseDepth));
    watch_decoding(*pose_reader_, config_.topic);
    loop.OnData(*pose_reader_, [this] { TakePoses(); });
  }
}

CameraPoseInput::~CameraPoseInput() = default;

void CameraPoseInput::TakePoses() {
  bool updated = false;
  pose_reader_->TakeAll([&](const geometry_msgs::msg::PoseStamped& msg, const auto&) {
    const std::string& frame = msg.header().frame_id();
    // An empty frame_id is taken as the world frame: the pose topic has no other.
    if (!frame.empty() && frame != config_.world_frame) {
      status_.Reject("bad_pose", config_.topic + ".header.frame_id: \"" + frame + "\" is not the world frame \"" +
                                     config_.world_frame + "\"");
      return;
    }
    try {
      const Eigen::Isometry3d X_world_camera = convert::FromPoseMsg(msg.pose(), config_.topic + ".pose");
      const std::int64_t stamp_ns = convert::ToNanoseconds(msg.header().stamp());
      // As tf2 does with transforms: a pose the cache would drop at once is no new data.
      if (!X_world_camera_by_stamp_ns_.empty() &&
          stamp_ns < X_world_camera_by_stamp_ns_.rbegin()->first - ToNs(config_.cache_s)) {
        ignored_.fetch_add(1);
        return;
      }
      X_world_camera_by_stamp_ns_[stamp_ns] = X_world_camera;
      updated = true;
    } catch (const estimation::InvalidInput& e) {
      status_.Reject("bad_pose", e.what());
    }
  });
  if (!updated) return;
  const std::int64_t oldest_kept_ns = X_world_camera_by_stamp_ns_.rbegin()->first - ToNs(config_.cache_s);
  X_world_camera_by_stamp_ns_.erase(X_world_camera_by_stamp_ns_.begin(),
                                    X_world_camera_by_stamp_ns_.lower_bound(oldest_kept_ns));
  Notify();
}

void CameraPoseInput::TakeTransforms(dds::Reader<tf2_msgs::msg::TFMessage>& reader, const std::string& topic,
                                     bool is_static) {
  bool updated = false;
  reader.TakeAll([&](const tf2_msgs::msg::TFMessage& msg, const auto&) {
    // Transform by transform: one bad transform costs only itself.
    for (std::size_t i = 0; i < msg.transforms().size(); ++i) {
      const auto& t = msg.transforms()[i];
      const std::string field = topic + ".transforms[" + std::to_string(i) + "]";
      try {
        const Eigen::Isometry3d X_parent_child = convert::FromTransformMsg(t.transform(), field + ".transform");
        const bool added = buffer_->Add(t.header().frame_id(), t.child_frame_id(),
                                        convert::ToNanoseconds(t.header().stamp()), X_parent_child, is_static, field);
        if (added)
          updated = true;
        else
          ignored_.fetch_add(1);
      } catch (const estimation::InvalidInput& e) {
        status_.Reject("bad_transform", e.what());
      }
    }
  });
  if (updated) Notify();
}

void CameraPoseInput::Notify() {
  updates_.fetch_add(1);
  for (const auto& on_update : on_update_) on_update();
}

std::optional<Eigen::Isometry3d> CameraPoseInput::At(std::int64_t stamp_ns, std::string* why) const {
  const std::int64_t tolerance_ns = ToNs(config_.tolerance_s);
  if (buffer_) return buffer_->Lookup(config_.world_frame, config_.camera_frame, stamp_ns, tolerance_ns, why);

  const auto& poses = X_world_camera_by_stamp_ns_;
  if (poses.empty()) {
    if (why) *why = "no " + config_.topic + " received yet";
    return std::nullopt;
  }
  auto nearest = poses.lower_bound(stamp_ns);
  if (nearest == poses.end() ||
      (nearest != poses.begin() && stamp_ns - std::prev(nearest)->first < nearest->first - stamp_ns))
    nearest = std::prev(nearest);
  if (std::llabs(nearest->first - stamp_ns) <= tolerance_ns) return nearest->second;
  if (why)
    *why = "no " + config_.topic + " within " + std::to_string(config_.tolerance_s) + " s of stamp " +
           SecondsText(stamp_ns) + " (nearest: " + SecondsText(nearest->first) + ")";
  return std::nullopt;
}

std::optional<std::pair<Eigen::Isometry3d, std::int64_t>> CameraPoseInput::Latest() const {
  if (buffer_) {
    std::int64_t stamp_ns = 0;
    const auto X_world_camera = buffer_->LookupLatest(config_.world_frame, config_.camera_frame, nullptr, &stamp_ns);
    if (!X_world_camera) return std::nullopt;
    return std::pair{*X_world_camera, stamp_ns};
  }
  if (X_world_camera_by_stamp_ns_.empty()) return std::nullopt;
  const auto& [stamp_ns, X_world_camera] = *X_world_camera_by_stamp_ns_.rbegin();
  return std::pair{X_world_camera, stamp_ns};
}

void CameraPoseInput::OnUpdate(std::function<void()> on_update) { on_update_.push_back(std::move(on_update)); }

void CameraPoseInput::Clear() {
  X_world_camera_by_stamp_ns_.clear();
  if (buffer_) buffer_->Clear();
}

}  // namespace nextview::component
