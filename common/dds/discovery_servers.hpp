#pragma once
/// @file
/// Discovery-server client settings (`dds.discovery_servers`) for a participant's QoS.

#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>

#include <string>
#include <vector>

namespace nextview::dds {

/// One discovery server: its id (as `fastdds discovery -i ID`), IPv4 address and UDP port.
struct DiscoveryServer {
  int id{0};
  std::string address;
  int port{11811};
};

/// Parses "ADDRESS:PORT;ADDRESS:PORT" (also ','-separated) as ROS_DISCOVERY_SERVER does: the
/// n-th entry is the server with id n, an empty entry skips an id; PORT defaults to 11811.
/// @throws config::ConfigError (field `field`) for an entry that is not IPv4:PORT.
std::vector<DiscoveryServer> ParseDiscoveryServers(const std::string& text, const std::string& field);

/// Makes the participant a discovery-server client of `servers` (no multicast discovery); a
/// super client also hears of endpoints that match none of its own.
void ApplyDiscoveryServers(const std::vector<DiscoveryServer>& servers, bool super_client,
                           eprosima::fastdds::dds::DomainParticipantQos& qos);

}  // namespace nextview::dds
