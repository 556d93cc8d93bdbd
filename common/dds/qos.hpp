#pragma once
/// @file
/// QoS presets matching ROS 2's (rclcpp's QoS profiles), applied on top of the XML profile's
/// writer/reader defaults so transport and memory settings stay in deploy/ profiles.

#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>

#include <cstdint>

namespace nextview::dds {

/// Reliability, durability and history depth of one endpoint.
struct Qos {
  bool reliable = true;
  bool transient_local = false;
  std::int32_t depth = 10;

  /// rclcpp's default: reliable, volatile, keep last 10.
  static Qos Default() { return {}; }
  /// rclcpp's SensorDataQoS: best effort, volatile, keep last 5.
  static Qos SensorData() { return {false, false, 5}; }
  /// "Latched": reliable, transient local, keep last 1, so a late joiner gets the last sample.
  static Qos Latched() { return {true, true, 1}; }
  /// Heartbeats: best effort, keep last 1.
  static Qos Status() { return {false, false, 1}; }

  Qos KeepLast(std::int32_t n) const {
    Qos q = *this;
    q.depth = n;
    return q;
  }

  /// Writes these settings into `qos` (the profile's other settings stay).
  void ApplyTo(eprosima::fastdds::dds::DataWriterQos& qos) const;
  void ApplyTo(eprosima::fastdds::dds::DataReaderQos& qos) const;
};

}  // namespace nextview::dds
