#include "common/dds/participant.hpp"

#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>

#include "common/dds/discovery_servers.hpp"
#include "common/dds/security.hpp"

#include <cstdlib>
#include <set>

namespace nextview::dds {
namespace fdds = eprosima::fastdds::dds;

namespace {

// Profiles are process-wide in Fast DDS: load each source once.
void EnsureProfilesLoaded(const std::string& profiles_file) {
  static std::mutex mutex;
  static std::set<std::string> loaded;
  std::lock_guard lock(mutex);
  const std::string key = profiles_file.empty() ? "<built-in>" : profiles_file;
  if (loaded.count(key)) return;
  auto* factory = fdds::DomainParticipantFactory::get_instance();
  const auto rc = profiles_file.empty()
                      ? factory->load_XML_profiles_string(DefaultProfilesXml().c_str(), DefaultProfilesXml().size())
                      : factory->load_XML_profiles_file(profiles_file);
  if (rc != eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) {
    throw DdsError("dds.profiles_file: cannot load Fast DDS XML profiles from " +
                   (profiles_file.empty() ? std::string("the built-in default") : "'" + profiles_file + "'"));
  }
  loaded.insert(key);
}

}  // namespace

int DdsConfig::DefaultDomainId() {
  if (const char* env = std::getenv("ROS_DOMAIN_ID"); env && *env) {
    char* end = nullptr;
    const long id = std::strtol(env, &end, 10);
    if (*end == '\0' && id >= 0 && id <= 232) return static_cast<int>(id);
    throw config::ConfigError("ROS_DOMAIN_ID", std::string("'") + env + "' is not a domain id in [0, 232]");
  }
  return 0;
}

void DdsConfig::Validate() const {
  if (!discovery_servers.empty()) (void)ParseDiscoveryServers(discovery_servers, "dds.discovery_servers");
}

std::string DdsConfig::DefaultProfilesFile() {
  const char* env = std::getenv("FASTRTPS_DEFAULT_PROFILES_FILE");
  return env ? env : "";
}

std::string DefaultSecurityIdentity(const std::string& participant_name) {
  std::string role = participant_name.rfind("nextview_", 0) == 0 ? participant_name.substr(9) : participant_name;
  if (role == "topics" || role == "reset") return "observer";
  if (role == "record") return "recorder";
  return role;
}

Participant::Participant(const DdsConfig& config, const std::string& name) : config_(config) {
  EnsureProfilesLoaded(config_.profiles_file);
  auto* factory = fdds::DomainParticipantFactory::get_instance();
  fdds::DomainParticipantQos qos;
  if (factory->get_participant_qos_from_profile(config_.participant_profile, qos) !=
      eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) {
    throw DdsError("dds.participant_profile: no participant profile '" + config_.participant_profile + "' in " +
                   (config_.profiles_file.empty() ? std::string("the built-in profiles") : config_.profiles_file));
  }
  qos.name(name);
  if (!config_.discovery_servers.empty())
    ApplyDiscoveryServers(ParseDiscoveryServers(config_.discovery_servers, "dds.discovery_servers"),
                          config_.discovery_super_client, qos);
  if (!config_.security_dir.empty()) {
    const std::string identity =
        config_.security_identity.empty() ? DefaultSecurityIdentity(name) : config_.security_identity;
    const SecurityFiles files = SecurityFilesFor(config_.security_dir, identity);
    VerifySecurityFiles(files);
    ApplySecurity(files, qos);
  }
  participant_ = factory->create_participant(config_.domain_id, qos);
  if (!participant_) {
    throw DdsError("cannot create the DDS participant '" + name + "' on domain " + std::to_string(config_.domain_id) +
                   (config_.security_dir.empty()
                        ? std::string()
                        : " with DDS Security from " + config_.security_dir + " (Fast DDS's log above says why)"));
  }
  publisher_ = participant_->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
  subscriber_ = participant_->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
  if (!publisher_ || !subscriber_) {
    participant_->delete_contained_entities();
    factory->delete_participant(participant_);
    throw DdsError("cannot create the publisher/subscriber of participant '" + name + "'");
  }
}

Participant::~Participant() {
  participant_->delete_contained_entities();
  fdds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
}

fdds::Topic& Participant::TopicWithType(const std::string& ros_topic, const std::string& type_name,
                                        const std::function<fdds::TypeSupport()>& make) {
  const std::string dds_topic = ToDdsTopicName(ros_topic);
  std::lock_guard lock(mutex_);
  if (auto it = topics_.find(dds_topic); it != topics_.end()) {
    if (it->second->get_type_name() != type_name)
      throw DdsError("topic " + dds_topic + " is already used with type " + it->second->get_type_name() + ", not " +
                     type_name);
    return *it->second;
  }
  if (!participant_->find_type(type_name).get()) {
    fdds::TypeSupport type = make();
    // No TypeObject/TypeInformation in discovery: Cyclone DDS 0.10 rejects Fast DDS 2.9's
    // encoding of it, and ROS 2's Fast DDS layer sends none either.
    type->auto_fill_type_object(false);
    type->auto_fill_type_information(false);
    if (type.register_type(participant_, type_name) != eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK)
      throw DdsError("cannot register type " + type_name);
  }
  fdds::Topic* topic = participant_->create_topic(dds_topic, type_name, fdds::TOPIC_QOS_DEFAULT);
  if (!topic) throw DdsError("cannot create topic " + dds_topic + " of type " + type_name);
  topics_[dds_topic] = topic;
  return *topic;
}

std::shared_ptr<DecodeStats> Participant::StatsFor(const std::string& type_name) {
  std::lock_guard lock(mutex_);
  auto& stats = stats_[type_name];
  if (!stats) stats = std::make_shared<DecodeStats>();
  return stats;
}

}  // namespace nextview::dds
