#pragma once
/// @file
/// RAII around a Fast DDS DomainParticipant with one publisher and one subscriber, the
/// topics and types registered on it, and the project's defaults (domain id and XML
/// profile from config or ROS_DOMAIN_ID / FASTRTPS_DEFAULT_PROFILES_FILE).

#include "common/config/config.hpp"
#include "common/dds/guarded_type.hpp"
#include "common/dds/topic_names.hpp"

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include "nextview_idl/all_types.hpp"

#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>

namespace nextview::dds {

/// Thrown when a DDS entity cannot be created; names the entity.
class DdsError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The `dds:` config section.
struct DdsConfig {
  /// ROS_DOMAIN_ID when set, else 0.
  int domain_id{DefaultDomainId()};
  /// Fast DDS XML profiles file; empty: the built-in copy of deploy/fastdds/default.xml.
  /// Defaults to FASTRTPS_DEFAULT_PROFILES_FILE when that is set.
  std::string profiles_file{DefaultProfilesFile()};
  /// Participant profile to create the participant from.
  std::string participant_profile{"nextview"};
  /// Data writer / reader profiles the QoS presets are applied on top of.
  std::string writer_profile{"nextview_writer"};
  std::string reader_profile{"nextview_reader"};
  /// Discovery servers to join as a client ("ADDRESS:PORT;ADDRESS:PORT", the n-th the server
  /// started with `fastdds discovery -i n`); empty: simple discovery (multicast), or whatever
  /// ROS_DISCOVERY_SERVER says, which Fast DDS reads itself.
  std::string discovery_servers;
  /// DDS Security folder (`deploy/security/make-pki.sh` layout); empty: no security.
  std::string security_dir;
  /// Identity in security_dir; empty: the participant's role (the component's name, or
  /// observer / recorder for the tools).
  std::string security_identity;
  /// Not an option: set by participants that must see every endpoint of the domain (topic
  /// discovery, the recorder). A plain discovery-server client only hears of the endpoints
  /// that match its own; a super client hears of all.
  bool discovery_super_client{false};

  template <class V>
  void Visit(V& v) {
    // 232 is the largest id the RTPS port mapping allows with the default port parameters.
    v("domain_id", domain_id, "DDS domain id (ROS_DOMAIN_ID)", config::Range<int>{0, 232});
    v("profiles_file", profiles_file, "Fast DDS XML profiles file; empty: built-in default profile");
    v("participant_profile", participant_profile, "participant profile name in the XML");
    v("writer_profile", writer_profile, "data_writer profile name in the XML");
    v("reader_profile", reader_profile, "data_reader profile name in the XML");
    v("discovery_servers", discovery_servers,
      "discovery servers to join as a client, ADDRESS:PORT;... (position = server id); empty: simple discovery");
    v("security_dir", security_dir, "DDS Security folder made by deploy/security/make-pki.sh; empty: no security");
    v("security_identity", security_identity, "identity in security_dir; empty: the component's name");
  }

  /// dds.discovery_servers must parse (checked at load, before anything starts).
  void Validate() const;

  static int DefaultDomainId();
  static std::string DefaultProfilesFile();
};

/// The built-in default profiles (deploy/fastdds/default.xml at build time).
const std::string& DefaultProfilesXml();

/// The security identity a participant named `participant_name` uses when the config names
/// none: "nextview_camera" -> camera; the tools' participants map to observer / recorder.
std::string DefaultSecurityIdentity(const std::string& participant_name);

/// A participant with one publisher and one subscriber. Not copyable; entities are
/// deleted in the destructor. Create writers/readers from one thread at a time.
class Participant {
 public:
  /// @throws DdsError when the profile cannot be loaded or an entity cannot be created.
  Participant(const DdsConfig& config, const std::string& name);
  ~Participant();
  Participant(const Participant&) = delete;
  Participant& operator=(const Participant&) = delete;

  eprosima::fastdds::dds::DomainParticipant& native() { return *participant_; }
  eprosima::fastdds::dds::Publisher& publisher() { return *publisher_; }
  eprosima::fastdds::dds::Subscriber& subscriber() { return *subscriber_; }
  const DdsConfig& config() const { return config_; }

  /// The topic `ros_topic` of message type `Msg`, creating type and topic on first use.
  template <class Msg>
  eprosima::fastdds::dds::Topic& TopicFor(const std::string& ros_topic) {
    using Support = idl::TypeSupportOf<Msg>;
    auto stats = StatsFor(Support::kDdsName);
    return TopicWithType(ros_topic, Support::kDdsName, [stats] {
      return eprosima::fastdds::dds::TypeSupport(new GuardedType<typename Support::type>(stats));
    });
  }

  /// The topic `ros_topic` with an already-built type support (e.g. raw bytes for a type
  /// name discovered at run time). The type is registered under its own name once.
  eprosima::fastdds::dds::Topic& TopicWithType(const std::string& ros_topic, const std::string& type_name,
                                               const std::function<eprosima::fastdds::dds::TypeSupport()>& make);

  /// Rejected-sample statistics of a registered type (shared by its readers).
  std::shared_ptr<DecodeStats> StatsFor(const std::string& type_name);

 private:
  DdsConfig config_;
  eprosima::fastdds::dds::DomainParticipant* participant_ = nullptr;
  eprosima::fastdds::dds::Publisher* publisher_ = nullptr;
  eprosima::fastdds::dds::Subscriber* subscriber_ = nullptr;
  std::mutex mutex_;
  std::map<std::string, eprosima::fastdds::dds::Topic*> topics_;
  std::map<std::string, std::shared_ptr<DecodeStats>> stats_;
};

}  // namespace nextview::dds
