#include "common/dds/raw_type.hpp"

#include <cstring>

namespace nextview::dds {

RawBytesType::RawBytesType(const std::string& type_name) {
  setName(type_name.c_str());
  // Initial buffer size per history slot; PREALLOCATED_WITH_REALLOC grows it as needed.
  m_typeSize = 64 * 1024;
  m_isGetKeyDefined = false;
}

bool RawBytesType::serialize(void* data, eprosima::fastrtps::rtps::SerializedPayload_t* payload) {
  const auto& sample = *static_cast<RawSample*>(data);
  if (sample.bytes.size() > payload->max_size) return false;
  std::memcpy(payload->data, sample.bytes.data(), sample.bytes.size());
  payload->length = static_cast<std::uint32_t>(sample.bytes.size());
  payload->encapsulation = (sample.bytes.size() >= 2 && sample.bytes[1] == 0x00) ? CDR_BE : CDR_LE;
  return true;
}

bool RawBytesType::deserialize(eprosima::fastrtps::rtps::SerializedPayload_t* payload, void* data) {
  auto& sample = *static_cast<RawSample*>(data);
  sample.bytes.assign(payload->data, payload->data + payload->length);
  return true;
}

std::function<std::uint32_t()> RawBytesType::getSerializedSizeProvider(void* data) {
  return [data] { return static_cast<std::uint32_t>(static_cast<RawSample*>(data)->bytes.size()); };
}

void* RawBytesType::createData() { return new RawSample(); }

void RawBytesType::deleteData(void* data) { delete static_cast<RawSample*>(data); }

bool RawBytesType::getKey(void*, eprosima::fastrtps::rtps::InstanceHandle_t*, bool) { return false; }

namespace {
eprosima::fastdds::dds::Topic& RawTopic(Participant& participant, const std::string& ros_topic,
                                        const std::string& type_name) {
  return participant.TopicWithType(ros_topic, type_name,
                                   [&] { return eprosima::fastdds::dds::TypeSupport(new RawBytesType(type_name)); });
}
}  // namespace

RawWriter::RawWriter(Participant& participant, const std::string& ros_topic, const std::string& type_name,
                     const Qos& qos)
    : WriterBase(participant, RawTopic(participant, ros_topic, type_name), qos) {}

RawReader::RawReader(Participant& participant, const std::string& ros_topic, const std::string& type_name,
                     const Qos& qos)
    : SampleReader(participant, RawTopic(participant, ros_topic, type_name), qos, participant.StatsFor(type_name)) {}

}  // namespace nextview::dds
