<?xml version="1.0" encoding="UTF-8"?>
<!--
  A discovery-server client: the participant finds the others through the Fast DDS discovery
  server (`fastdds discovery -i 0 -l 10.77.0.2 -p 11811`, Debian's fastdds-tools) instead of
  multicast, which routed, Wi-Fi and container networks often drop. UDP only: across machines
  shared memory cannot help.

  nextview's own components need no file for this (`--set dds.discovery_servers=10.77.0.2:11811`,
  which `nextview launch` sets from the launch file); this file is for ROS 2 nodes and other
  Fast DDS programs on the same system:
    FASTRTPS_DEFAULT_PROFILES_FILE=deploy/fastdds/discovery_client.xml ros2 topic echo /planner/plan
  or for nextview with `--set dds.profiles_file=deploy/fastdds/discovery_client.xml
  --set dds.participant_profile=nextview_discovery_client`. Change the address to your server's.
  The prefix is the one `fastdds discovery -i 0` uses (44.53.<id>.5f.45.50.52.4f.53.49.4d.41).
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>nextview_udp</transport_id>
        <type>UDPv4</type>
      </transport_descriptor>
    </transport_descriptors>

    <participant profile_name="nextview_discovery_client" is_default_profile="true">
      <rtps>
        <name>nextview</name>
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports>
          <transport_id>nextview_udp</transport_id>
        </userTransports>
        <builtin>
          <discovery_config>
            <discoveryProtocol>CLIENT</discoveryProtocol>
            <discoveryServersList>
              <RemoteServer prefix="44.53.00.5f.45.50.52.4f.53.49.4d.41">
                <metatrafficUnicastLocatorList>
                  <locator>
                    <udpv4>
                      <address>10.77.0.2</address>
                      <port>11811</port>
                    </udpv4>
                  </locator>
                </metatrafficUnicastLocatorList>
              </RemoteServer>
            </discoveryServersList>
          </discovery_config>
        </builtin>
      </rtps>
    </participant>

    <data_writer profile_name="nextview_writer">
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_writer>
    <data_reader profile_name="nextview_reader">
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_reader>
  </profiles>
</dds>
