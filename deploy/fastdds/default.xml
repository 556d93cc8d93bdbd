<?xml version="1.0" encoding="UTF-8"?>
<!--
  nextview's default Fast DDS profile (compiled into the nextview binary; this file is the
  source). Shared memory with a 16 MiB segment for processes on one host, so a 640x480 RGB
  stereo pair (1.8 MiB) crosses processes in well under a millisecond instead of ~21 ms of
  UDP fragments through Fast DDS's built-in 512 KiB segment; UDPv4 beside it so other hosts
  (and ROS 2 nodes on any RMW) still discover and reach us. Use it by name from your own
  profiles: participant "nextview", data_writer "nextview_writer", data_reader "nextview_reader".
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
      <transport_descriptor>
        <transport_id>nextview_udp</transport_id>
        <type>UDPv4</type>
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

    <!-- Unbounded ROS types (images, clouds): grow history buffers on demand. -->
    <data_writer profile_name="nextview_writer">
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_writer>
    <data_reader profile_name="nextview_reader">
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_reader>
  </profiles>
</dds>
