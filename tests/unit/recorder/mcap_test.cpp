#include "components/recorder/mcap.hpp"
#include "common/dds/ros2_schema.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

namespace nextview::recorder {
namespace {

std::string TempPath(const std::string& name) {
  return (std::filesystem::path(::testing::TempDir()) / (name + "_" + std::to_string(getpid()) + ".mcap")).string();
}

std::vector<McapMessage> SomeMessages(int n) {
  std::vector<McapMessage> messages;
  for (int i = 0; i < n; ++i) {
    McapMessage m;
    m.channel_id = static_cast<std::uint16_t>(i % 2);
    m.sequence = static_cast<std::uint32_t>(i / 2);
    m.log_time_ns = 1'000'000'000ull + static_cast<std::uint64_t>(i) * 1000;
    m.publish_time_ns = m.log_time_ns - 10;
    m.data.assign(100 + static_cast<std::size_t>(i), static_cast<std::uint8_t>(i));
    messages.push_back(m);
  }
  return messages;
}

void WriteFile(const std::string& path, Compression compression, const std::vector<McapMessage>& messages,
               std::size_t chunk_size = 2000) {
  McapWriter writer(path, {compression, chunk_size, "ros2", "test"});
  const auto schema =
      writer.AddSchema("sensor_msgs/msg/Image", "ros2msg", *dds::Ros2MessageDefinition("sensor_msgs/msg/Image"));
  writer.AddChannel(schema, "/a", "cdr", {{"offered_qos_profiles", "- reliability: 1\n"}});
  writer.AddChannel(schema, "/b", "cdr", {});
  for (const auto& m : messages) writer.Write(m);
  writer.Close();
}

class McapRoundTrip : public ::testing::TestWithParam<Compression> {};

TEST_P(McapRoundTrip, ReaderGetsBackEverythingWritten) {
  const auto path = TempPath("round_trip_" + CompressionName(GetParam()));
  const auto messages = SomeMessages(100);
  WriteFile(path, GetParam(), messages);
  std::vector<McapMessage> read;
  std::vector<McapChannel> channels;
  McapReader reader(path);
  EXPECT_TRUE(reader.ReadAll([](const McapSchema& s) { EXPECT_EQ(s.name, "sensor_msgs/msg/Image"); },
                             [&](const McapChannel& c) { channels.push_back(c); },
                             [&](const McapMessage& m) { read.push_back(m); }));
  ASSERT_EQ(read.size(), messages.size());
  for (std::size_t i = 0; i < read.size(); ++i) {
    EXPECT_EQ(read[i].data, messages[i].data);
    EXPECT_EQ(read[i].log_time_ns, messages[i].log_time_ns);
    EXPECT_EQ(read[i].publish_time_ns, messages[i].publish_time_ns);
    EXPECT_EQ(read[i].channel_id, messages[i].channel_id);
  }
  ASSERT_EQ(channels.size(), 2u);
  EXPECT_EQ(channels[0].topic, "/a");
  EXPECT_EQ(channels[0].metadata.at("offered_qos_profiles"), "- reliability: 1\n");
  std::filesystem::remove(path);
}

INSTANTIATE_TEST_SUITE_P(Compressions, McapRoundTrip,
                         ::testing::Values(Compression::kNone, Compression::kZstd, Compression::kLz4),
                         [](const auto& param_info) {
                           return std::string(
                               param_info.param == Compression::kNone ? "none" : CompressionName(param_info.param));
                         });

TEST(Mcap, FileCutShortGivesItsCompleteChunks) {
  const auto path = TempPath("cut");
  WriteFile(path, Compression::kZstd, SomeMessages(100), 1000);
  const auto size = std::filesystem::file_size(path);
  std::filesystem::resize_file(path, size / 2);
  std::vector<McapMessage> read;
  McapReader reader(path);
  EXPECT_FALSE(
      reader.ReadAll([](const auto&) {}, [](const auto&) {}, [&](const McapMessage& m) { read.push_back(m); }));
  EXPECT_GT(read.size(), 10u);
  EXPECT_LT(read.size(), 100u);
  for (std::size_t i = 0; i < read.size(); ++i) EXPECT_EQ(read[i].data.size(), 100 + i);  // a prefix, in order
  std::filesystem::remove(path);
}

TEST(Mcap, CorruptChunkIsReportedNotDelivered) {
  const auto path = TempPath("corrupt");
  WriteFile(path, Compression::kNone, SomeMessages(10), 1 << 20);
  {
    std::fstream f(path, std::ios::in | std::ios::out | std::ios::binary);
    std::vector<char> bytes((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
    // Flip one byte of message data (the pattern 0x05 repeated 105 times is message 5's).
    const std::string pattern(105, '\x05');
    const auto at = std::search(bytes.begin(), bytes.end(), pattern.begin(), pattern.end());
    ASSERT_NE(at, bytes.end());
    f.seekp(at - bytes.begin() + 50);
    f.put('\x77');
  }
  McapReader reader(path);
  EXPECT_THROW(reader.ReadAll([](const auto&) {}, [](const auto&) {}, [](const auto&) {}), McapError);
  std::filesystem::remove(path);
}

TEST(Mcap, NotAnMcapFileIsRejectedWithItsName) {
  const auto path = TempPath("not_mcap");
  std::ofstream(path) << "hello";
  try {
    McapReader reader(path);
    FAIL();
  } catch (const McapError& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos);
  }
  std::filesystem::remove(path);
}

TEST(Ros2Schema, FullDefinitionIncludesEveryDependencyOnce) {
  const auto text = dds::Ros2MessageDefinition("visualization_msgs/msg/MarkerArray");
  ASSERT_TRUE(text.has_value());
  for (const char* dependency :
       {"MSG: visualization_msgs/Marker\n", "MSG: std_msgs/Header\n", "MSG: builtin_interfaces/Time\n",
        "MSG: sensor_msgs/CompressedImage\n", "MSG: geometry_msgs/Pose\n"}) {
    const auto first = text->find(dependency);
    EXPECT_NE(first, std::string::npos) << dependency;
    EXPECT_EQ(text->find(dependency, first + 1), std::string::npos) << dependency;
  }
  EXPECT_FALSE(dds::Ros2MessageDefinition("unknown_msgs/msg/Thing").has_value());
  EXPECT_EQ(dds::DdsTypeName("sensor_msgs/msg/Image"), "sensor_msgs::msg::dds_::Image_");
}

}  // namespace
}  // namespace nextview::recorder
