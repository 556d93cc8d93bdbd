#include "common/dds/discovery_servers.hpp"

#include <arpa/inet.h>

#include <fastdds/rtps/attributes/ServerAttributes.h>
#include <fastdds/rtps/common/Locator.h>
#include <fastrtps/utils/IPLocator.h>

#include <cstdlib>
#include <sstream>

#include "common/config/config.hpp"

namespace nextview::dds {

std::vector<DiscoveryServer> ParseDiscoveryServers(const std::string& text, const std::string& field) {
  std::vector<DiscoveryServer> servers;
  std::string entry;
  int id = 0;
  std::istringstream in(text);
  while (std::getline(in, entry, text.find(';') != std::string::npos ? ';' : ',')) {
    const int this_id = id++;
    const auto first = entry.find_first_not_of(" \t");
    if (first == std::string::npos) continue;  // an empty entry skips an id
    entry = entry.substr(first, entry.find_last_not_of(" \t") - first + 1);
    DiscoveryServer server;
    server.id = this_id;
    const auto colon = entry.rfind(':');
    server.address = colon == std::string::npos ? entry : entry.substr(0, colon);
    if (server.address == "localhost") server.address = "127.0.0.1";
    in_addr parsed{};
    if (inet_pton(AF_INET, server.address.c_str(), &parsed) != 1)
      throw config::ConfigError(field, "'" + entry + "' is not IPV4_ADDRESS[:PORT]");
    if (colon != std::string::npos) {
      const std::string port = entry.substr(colon + 1);
      char* end = nullptr;
      const long value = std::strtol(port.c_str(), &end, 10);
      if (port.empty() || *end != '\0' || value < 1 || value > 65535)
        throw config::ConfigError(field, "'" + entry + "': the port must be in [1, 65535]");
      server.port = static_cast<int>(value);
    }
    if (this_id > 255) throw config::ConfigError(field, "at most 256 discovery servers (ids 0-255)");
    servers.push_back(server);
  }
  return servers;
}

void ApplyDiscoveryServers(const std::vector<DiscoveryServer>& servers, bool super_client,
                           eprosima::fastdds::dds::DomainParticipantQos& qos) {
  namespace rtps = eprosima::fastrtps::rtps;
  auto& discovery = qos.wire_protocol().builtin.discovery_config;
  discovery.discoveryProtocol =
      super_client ? rtps::DiscoveryProtocol_t::SUPER_CLIENT : rtps::DiscoveryProtocol_t::CLIENT;
  discovery.m_DiscoveryServers.clear();
  for (const auto& s : servers) {
    rtps::RemoteServerAttributes remote;
    rtps::get_server_client_default_guidPrefix(s.id, remote.guidPrefix);
    rtps::Locator_t locator;
    rtps::IPLocator::setIPv4(locator, s.address);
    locator.port = static_cast<std::uint32_t>(s.port);
    remote.metatrafficUnicastLocatorList.push_back(locator);
    discovery.m_DiscoveryServers.push_back(remote);
  }
}

}  // namespace nextview::dds
