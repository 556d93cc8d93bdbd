// The DDS runtime on a real domain: malformed samples are rejected and counted while the
// reader runs on, the WaitSet loop delivers data and stops promptly, QoS presets behave as
// their ROS 2 namesakes.
#include "common/dds/endpoint.hpp"
#include "common/dds/raw_type.hpp"
#include "common/dds/waitset_loop.hpp"
#include "dds_test_util.hpp"

#include <fastdds/rtps/common/SerializedPayload.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <thread>

namespace nextview::test {
namespace {

using sensor_msgs::msg::Image;
constexpr const char* kImageType = "sensor_msgs::msg::dds_::Image_";

Image SmallImage(const std::string& frame_id) {
  Image image;
  image.header().frame_id(frame_id);
  image.height(2);
  image.width(3);
  image.encoding("mono8");
  image.step(3);
  image.data() = {1, 2, 3, 4, 5, 6};
  return image;
}

std::vector<std::uint8_t> Serialize(Image image) {
  sensor_msgs::msg::ImagePubSubType support;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(support.getSerializedSizeProvider(&image)());
  EXPECT_TRUE(support.serialize(&image, &payload));
  return {payload.data, payload.data + payload.length};
}

TEST(DdsRuntime, MalformedSamplesAreCountedAndTheReaderRunsOn) {
  dds::Participant attacker(DomainConfig(200), "attacker");
  dds::Participant victim(DomainConfig(200), "victim");
  const std::string topic = UniqueTopic("malformed");
  dds::RawWriter raw(attacker, topic, kImageType);
  dds::Reader<Image> reader(victim, topic);
  ASSERT_TRUE(raw.WaitForMatched(1, std::chrono::seconds(10)));

  const std::vector<std::uint8_t> valid = Serialize(SmallImage("good"));
  std::vector<std::vector<std::uint8_t>> bad;
  bad.push_back({0x12, 0x34, 0x00, 0x00, 1, 2, 3, 4});  // unknown encapsulation
  bad.push_back({0x00, 0x03, 0x00, 0x00, 1, 2, 3, 4});  // PL_CDR_LE: not plain CDR
  bad.push_back({0x00, 0x01, 0x00, 0x00, 1, 2, 3});     // truncated header fields
  bad.push_back({0x00, 0x01});                          // shorter than the header
  auto huge_string = std::vector<std::uint8_t>(valid.begin(), valid.begin() + 12);
  huge_string.insert(huge_string.end(), {0xf0, 0xff, 0xff, 0xff});  // frame_id length 4 GiB
  bad.push_back(huge_string);
  auto huge_sequence = valid;
  // data: its length prefix (6, little endian) right before the bytes 1..6.
  const std::vector<std::uint8_t> data_field = {6, 0, 0, 0, 1, 2, 3, 4, 5, 6};
  const auto at = std::search(valid.begin(), valid.end(), data_field.begin(), data_field.end());
  ASSERT_NE(at, valid.end());
  huge_sequence[static_cast<std::size_t>(at - valid.begin()) + 3] = 0x7f;  // 2 GiB of data
  bad.push_back(huge_sequence);

  for (const auto& bytes : bad) ASSERT_TRUE(raw.Write({bytes}));
  ASSERT_TRUE(raw.Write({valid}));

  std::vector<Image> received;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (received.empty() && std::chrono::steady_clock::now() < deadline) {
    if (auto image = reader.WaitTakeOne(std::chrono::milliseconds(100))) received.push_back(*image);
  }
  ASSERT_EQ(received.size(), 1u);
  EXPECT_TRUE(received[0] == SmallImage("good"));
  EXPECT_EQ(reader.decode_stats().rejected(), bad.size());
  EXPECT_FALSE(reader.decode_stats().last_error().empty());
}

TEST(DdsRuntime, RawReaderReceivesTheExactBytesATypedWriterSent) {
  dds::Participant typed(DomainConfig(201), "typed");
  dds::Participant raw_side(DomainConfig(201), "raw");
  const std::string topic = UniqueTopic("raw");
  dds::Writer<Image> writer(typed, topic);
  dds::RawReader reader(raw_side, topic, kImageType);
  ASSERT_TRUE(writer.WaitForMatched(1, std::chrono::seconds(10)));
  ASSERT_TRUE(writer.Write(SmallImage("bytes")));
  std::vector<std::uint8_t> got;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  while (got.empty() && std::chrono::steady_clock::now() < deadline) {
    reader.TakeAll([&](const dds::RawSample& s, const auto&) { got = s.bytes; });
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  EXPECT_EQ(got, Serialize(SmallImage("bytes")));
}

TEST(DdsRuntime, WaitSetLoopRunsHandlersOnItsThreadAndStopsPromptly) {
  dds::Participant participant(DomainConfig(202), "loop");
  const std::string topic = UniqueTopic("loop");
  dds::Writer<Image> writer(participant, topic);
  dds::Reader<Image> reader(participant, topic);
  dds::WaitSetLoop loop;
  std::atomic<int> samples{0}, ticks{0};
  std::thread::id handler_thread;
  loop.OnData(reader, [&] {
    handler_thread = std::this_thread::get_id();
    samples += static_cast<int>(reader.TakeAll([](const Image&, const auto&) {}));
  });
  loop.Every(std::chrono::milliseconds(20), [&] { ++ticks; });
  std::thread runner([&] { loop.Run(); });
  const auto runner_id = runner.get_id();
  ASSERT_TRUE(writer.WaitForMatched(1, std::chrono::seconds(10)));
  for (int i = 0; i < 5; ++i) writer.Write(SmallImage(std::to_string(i)));
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  while ((samples < 5 || ticks < 3) && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  const auto stop_at = std::chrono::steady_clock::now();
  loop.Stop();
  runner.join();
  const auto stop_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - stop_at).count();
  EXPECT_EQ(samples.load(), 5);
  EXPECT_GE(ticks.load(), 3);
  EXPECT_EQ(handler_thread, runner_id);
  EXPECT_LT(stop_ms, 500.0);  // a bound on wake-up, far above its microseconds; not a benchmark
}

TEST(DdsRuntime, LatchedTopicGivesALateReaderTheLastSampleOnly) {
  dds::Participant publisher_side(DomainConfig(203), "latched_writer");
  dds::Participant late_side(DomainConfig(203), "latched_reader");
  const std::string topic = UniqueTopic("latched");
  dds::Writer<Image> writer(publisher_side, topic, dds::Qos::Latched());
  for (const char* id : {"first", "second", "last"}) writer.Write(SmallImage(id));
  dds::Reader<Image> late(late_side, topic, dds::Qos::Latched());
  const auto image = late.WaitTakeOne(std::chrono::seconds(10));
  ASSERT_TRUE(image.has_value());
  EXPECT_EQ(image->header().frame_id(), "last");
  EXPECT_FALSE(late.WaitTakeOne(std::chrono::milliseconds(300)).has_value());
}

TEST(DdsRuntime, VolatileReaderMissesEarlierSamples) {
  dds::Participant publisher_side(DomainConfig(204), "volatile_writer");
  dds::Participant late_side(DomainConfig(204), "volatile_reader");
  const std::string topic = UniqueTopic("volatile");
  dds::Writer<Image> writer(publisher_side, topic);
  writer.Write(SmallImage("before"));
  dds::Reader<Image> late(late_side, topic);
  ASSERT_TRUE(writer.WaitForMatched(1, std::chrono::seconds(10)));
  EXPECT_FALSE(late.WaitTakeOne(std::chrono::milliseconds(300)).has_value());
  writer.Write(SmallImage("after"));
  const auto image = late.WaitTakeOne(std::chrono::seconds(5));
  ASSERT_TRUE(image.has_value());
  EXPECT_EQ(image->header().frame_id(), "after");
}

TEST(DdsRuntime, TopicReusedWithAnotherTypeIsAnError) {
  dds::Participant participant(DomainConfig(205), "types");
  const std::string topic = UniqueTopic("typed");
  dds::Writer<Image> writer(participant, topic);
  EXPECT_THROW(dds::Writer<sensor_msgs::msg::CameraInfo>(participant, topic), dds::DdsError);
}

TEST(DdsRuntime, UnknownParticipantProfileNamesIt) {
  auto config = DomainConfig(206);
  config.participant_profile = "no_such_profile";
  try {
    dds::Participant participant(config, "x");
    FAIL() << "expected DdsError";
  } catch (const dds::DdsError& e) {
    EXPECT_NE(std::string(e.what()).find("no_such_profile"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace nextview::test
