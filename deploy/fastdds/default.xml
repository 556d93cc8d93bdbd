<?xml version="1.0" encoding="UTF-8"?>
<!--
  nextview's default Fast DDS profile (compiled into the nextview binary; this file is the
  source). Shared memory with a 16 MiB segment for processes on one host, so a 640x480 RGB
  stereo pair (1.8 MiB) crosses processes in well under a millisecond instead of ~21 ms of
  UDP fragments through Fast DDS's built-in 512 KiB segment; UDPv4 beside it so other hosts
  (and ROS 2 nodes on any RMW) still discover and reach us. Use it by name from your own
  profiles: participant "nextview" (or "nextview_udp", UDP only), data_writer "nextview_writer", data_reader "nextview_reader".
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>nextview_shm</transport_id>
        <type>SHM</type>
        <segment_size>16777216</segment_size>
        <port_queue_capacity>512</port_queue_capacity>
      </transport_descriptor>
      <!-- 4 MiB socket buffers (the kernel caps them at net.core.rmem_max / wmem_max): a
           stereo pair is 1.8 MiB of 64 KiB fragments, and Linux's default 208 KiB receive
           buffer drops most of them, which reliable QoS then repairs round by round. -->
      <transport_descriptor>
        <transport_id>nextview_udp</transport_id>
        <type>UDPv4</type>
        <sendBufferSize>4194304</sendBufferSize>
        <receiveBufferSize>4194304</receiveBufferSize>
      </transport_descriptor>
    </transport_descriptors>

    <participant profile_name="nextview">
      <rtps>
        <name>nextview</name>
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports>
          <transport_id>nextview_shm</transport_id>
          <transport_id>nextview_udp</transport_id>
        </userTransports>
      </rtps>
    </participant>

    <!-- UDP only: for participants that must not reach each other through shared memory
         although they share a kernel (network-namespace test hosts, containers with a common
         /dev/shm that stand for separate machines). -->
    <participant profile_name="nextview_udp">
      <rtps>
        <name>nextview</name>
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports>
          <transport_id>nextview_udp</transport_id>
        </userTransports>
      </rtps>
    </participant>

    <!-- Unbounded ROS types (images, clouds): grow history buffers on demand. -->
    <!-- Heartbeats every 100 ms instead of Fast DDS's 3 s, so that a lost fragment of a
         reliable sample is repaired in a fraction of a second, not seconds. -->
    <data_writer profile_name="nextview_writer">
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
      <times>
        <heartbeatPeriod>
          <sec>0</sec>
          <nanosec>100000000</nanosec>
        </heartbeatPeriod>
      </times>
    </data_writer>
    <data_reader profile_name="nextview_reader">
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_reader>
  </profiles>
</dds>
