#pragma once
/// @file
/// A topic data type that keeps a sample's serialized bytes (encapsulation header included)
/// as they are, under any type name: for tools that move samples without decoding them
/// (recording, replay, fault injection in tests).

#include "common/dds/endpoint.hpp"

#include <fastdds/dds/topic/TopicDataType.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace nextview::dds {

/// One serialized sample: 4-byte CDR encapsulation header, then the payload.
struct RawSample {
  std::vector<std::uint8_t> bytes;
};

class RawBytesType final : public eprosima::fastdds::dds::TopicDataType {
 public:
  /// @param type_name the DDS type name to register under, e.g. "sensor_msgs::msg::dds_::Image_".
  explicit RawBytesType(const std::string& type_name);

  bool serialize(void* data, eprosima::fastrtps::rtps::SerializedPayload_t* payload) override;
  bool deserialize(eprosima::fastrtps::rtps::SerializedPayload_t* payload, void* data) override;
  std::function<std::uint32_t()> getSerializedSizeProvider(void* data) override;
  void* createData() override;
  void deleteData(void* data) override;
  bool getKey(void* data, eprosima::fastrtps::rtps::InstanceHandle_t* handle, bool force_md5) override;
};

/// Writes raw samples on `ros_topic` under the DDS type name `type_name`.
class RawWriter : public WriterBase {
 public:
  RawWriter(Participant& participant, const std::string& ros_topic, const std::string& type_name,
            const Qos& qos = Qos::Default());
  bool Write(const RawSample& sample) { return writer_->write(const_cast<RawSample*>(&sample)); }
};

/// Reads raw samples of any type on `ros_topic` under the DDS type name `type_name`.
class RawReader : public SampleReader<RawSample> {
 public:
  RawReader(Participant& participant, const std::string& ros_topic, const std::string& type_name,
            const Qos& qos = Qos::Default());
};

}  // namespace nextview::dds
