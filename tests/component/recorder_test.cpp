// nextview record / replay between real processes: the file is read back by Foxglove's MCAP
// reader and ROS 2 decoder (tests/interop/js/mcap_check.mjs), a killed recorder leaves a
// readable file, a replay republishes the same bytes with the original timing, and a 30 Hz
// stereo stream is recorded without loss.
#include "common/dds/endpoint.hpp"
#include "common/dds/raw_type.hpp"
#include "components/recorder/mcap.hpp"
#include "dds_test_util.hpp"
#include "process.hpp"
#include "rosgraph_msgs/msg/Clock.h"

#include <fastdds/rtps/common/SerializedPayload.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <set>

namespace nextview::test {
namespace {

const std::string kNextview = NEXTVIEW_BINARY;
std::string Domain(int id) { return "dds.domain_id=" + std::to_string(id); }
std::string TempFile(const std::string& stem) {
  return ::testing::TempDir() + "/" + stem + "_" + std::to_string(getpid()) + ".mcap";
}

std::string RunNode(const std::vector<std::string>& args, int* exit_code) {
  std::vector<std::string> argv = {NODE_BINARY, std::string(JS_DIR) + "/mcap_check.mjs"};
  argv.insert(argv.end(), args.begin(), args.end());
  Process node(argv);
  const auto code = node.Wait(std::chrono::seconds(60));
  *exit_code = code.value_or(-1);
  return node.Stdout() + node.Stderr();
}

/// Waits until the recorder has subscribed (it logs each topic it records).
void WaitForRecording(Process& recorder, const std::string& topic) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  while (recorder.Stderr().find("recording " + topic) == std::string::npos &&
         std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
}

TEST(Recorder, RecordingOfALinkCheckIsReadByFoxglovesReadersWithEveryMessage) {
  const std::string file = TempFile("record");
  Process echo({kNextview, "run", "echo", "--set", Domain(220)});
  Process recorder({kNextview, "record", "-o", file, "--set", Domain(220), "--compression", "zstd", "--chunk-size",
                    "65536", "/nextview/ping", "/nextview/pong"});
  WaitForRecording(recorder, "/nextview/pong");
  std::this_thread::sleep_for(std::chrono::milliseconds(500));  // its reader matches echo's writer
  // Two readers of the ping topic (echo and recorder) before the first ping goes out.
  Process ping({kNextview, "run", "ping", "--set", Domain(220), "--set", "ping.count=100", "--set",
                "ping.payload_bytes=20000", "--set", "ping.readers=2"});
  ASSERT_EQ(ping.Wait(std::chrono::seconds(60)), 0) << ping.Stderr();
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  recorder.Signal(SIGINT);
  ASSERT_EQ(recorder.Wait(std::chrono::seconds(10)), 0) << recorder.Stderr();
  EXPECT_NE(recorder.Stdout().find("/nextview/ping                   100 messages"), std::string::npos)
      << recorder.Stdout();
  int code = 0;
  const std::string out = RunNode({file, "--expect", "/nextview/ping=100", "--expect", "/nextview/pong=100"}, &code);
  EXPECT_EQ(code, 0) << out;
  std::filesystem::remove(file);
}

// The demo's recording is checked in loop_test.cpp (Loop.RecordingIsReadByFoxglovesReaders...).

TEST(Recorder, KilledRecorderLeavesAFileReadableUpToItsLastChunk) {
  const std::string file = TempFile("killed");
  Process echo({kNextview, "run", "echo", "--set", Domain(221)});
  Process recorder({kNextview, "record", "-o", file, "--set", Domain(221), "--chunk-size", "16384", "--compression",
                    "none", "/nextview/pong"});
  WaitForRecording(recorder, "/nextview/pong");
  Process ping({kNextview, "run", "ping", "--set", Domain(221), "--set", "ping.payload_bytes=4000"});
  // Kill it mid-stream, once several 16 KiB chunks are on disk.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (std::chrono::steady_clock::now() < deadline &&
         (!std::filesystem::exists(file) || std::filesystem::file_size(file) < 128 * 1024))
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  recorder.Signal(SIGKILL);
  recorder.Wait(std::chrono::seconds(5));
  ping.Signal(SIGINT);
  int code = 0;
  const std::string out = RunNode({file, "--stream"}, &code);
  EXPECT_EQ(code, 0) << out;
  EXPECT_NE(out.find("complete: false"), std::string::npos) << out;
  // Our own reader agrees: a prefix of complete messages, in sequence.
  recorder::McapReader reader(file);
  std::vector<std::uint32_t> sequences;
  EXPECT_FALSE(reader.ReadAll([](const auto&) {}, [](const auto&) {},
                              [&](const recorder::McapMessage& m) { sequences.push_back(m.sequence); }));
  ASSERT_GT(sequences.size(), 10u) << out;
  for (std::size_t i = 0; i < sequences.size(); ++i) EXPECT_EQ(sequences[i], i);
  std::filesystem::remove(file);
}

sensor_msgs::msg::Image StereoImage(const std::string& frame, std::uint32_t sequence) {
  sensor_msgs::msg::Image image;
  image.header().frame_id(frame + "/" + std::to_string(sequence));
  image.width(640);
  image.height(480);
  image.encoding("rgb8");
  image.step(640 * 3);
  image.data().assign(640 * 480 * 3, static_cast<std::uint8_t>(sequence));
  return image;
}

sensor_msgs::msg::Image Decode(const std::vector<std::uint8_t>& bytes) {
  sensor_msgs::msg::ImagePubSubType type;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(static_cast<std::uint32_t>(bytes.size()));
  std::memcpy(payload.data, bytes.data(), bytes.size());
  payload.length = static_cast<std::uint32_t>(bytes.size());
  sensor_msgs::msg::Image image;
  EXPECT_TRUE(type.deserialize(&payload, &image));
  return image;
}

TEST(Recorder, ReplayRepublishesTheSameBytesWithTheOriginalTiming) {
  const std::string file = TempFile("replay");
  {
    // 20 images at 10 Hz: 1.9 s of recording.
    dds::Participant participant(DomainConfig(222), "replay_source");
    dds::Writer<sensor_msgs::msg::Image> writer(participant, "camera/left/image_raw", dds::Qos::Default().KeepLast(2));
    Process recorder({kNextview, "record", "-o", file, "--set", Domain(222), "/camera/left/image_raw"});
    ASSERT_TRUE(writer.WaitForMatched(1, std::chrono::seconds(20))) << recorder.Stderr();
    std::this_thread::sleep_for(std::chrono::milliseconds(500));  // the reader's side matches too
    for (std::uint32_t i = 0; i < 20; ++i) {
      writer.Write(StereoImage("left", i));
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    recorder.Signal(SIGINT);
    ASSERT_EQ(recorder.Wait(std::chrono::seconds(10)), 0) << recorder.Stderr();
    ASSERT_NE(recorder.Stdout().find("/camera/left/image_raw           20 messages"), std::string::npos)
        << recorder.Stdout();
  }
  dds::Participant participant(DomainConfig(222), "replay_sink");
  dds::Reader<sensor_msgs::msg::Image> reader(participant, "camera/left/image_raw", dds::Qos::Default().KeepLast(50));
  Process replay({kNextview, "replay", file, "--set", Domain(222), "--wait-for-readers-s", "20", "--rate", "2"});
  std::vector<std::pair<std::string, std::chrono::steady_clock::time_point>> received;
  sensor_msgs::msg::Image image;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  while (received.size() < 20 && std::chrono::steady_clock::now() < deadline) {
    if (reader.WaitTakeOne(image, std::chrono::milliseconds(100))) {
      received.emplace_back(image.header().frame_id(), std::chrono::steady_clock::now());
      EXPECT_TRUE(image == StereoImage("left", static_cast<std::uint32_t>(received.size() - 1)));
    }
  }
  ASSERT_EQ(received.size(), 20u) << replay.Stderr() << (received.empty() ? std::string() : received.front().first);
  EXPECT_EQ(replay.Wait(std::chrono::seconds(10)), 0) << replay.Stderr();
  // At rate 2 the 1.9 s of the recording take about 0.95 s (generous bounds: a shared machine).
  const double span = std::chrono::duration<double>(received.back().second - received.front().second).count();
  EXPECT_GT(span, 0.7);
  EXPECT_LT(span, 1.7);  // at rate 1 it would be 1.9 s

  // --start-offset-s skips the recording's first second (frames 0..9 were logged in it).
  Process later({kNextview, "replay", file, "--set", Domain(222), "--wait-for-readers-s", "20", "--rate", "4",
                 "--start-offset-s", "1.0"});
  EXPECT_EQ(later.Wait(std::chrono::seconds(20)), 0) << later.Stderr();
  std::vector<std::uint32_t> frames;
  while (reader.WaitTakeOne(image, std::chrono::milliseconds(300)))
    frames.push_back(static_cast<std::uint32_t>(std::stoul(image.header().frame_id().substr(5))));
  ASSERT_FALSE(frames.empty());
  EXPECT_GE(frames.front(), 9u);  // reception times jitter around the 100 ms grid
  EXPECT_LE(frames.front(), 11u);
  EXPECT_EQ(frames.back(), 19u);
  EXPECT_EQ(frames.size(), 20u - frames.front());

  // --topics keeps only the named topics: none of this recording's.
  Process filtered({kNextview, "replay", file, "--set", Domain(222), "--topics", "/camera/right/image_raw",
                    "--wait-for-readers-s", "0"});
  EXPECT_EQ(filtered.Wait(std::chrono::seconds(20)), 0) << filtered.Stderr();
  EXPECT_NE(filtered.Stdout().find("0 messages published"), std::string::npos) << filtered.Stdout();
  EXPECT_FALSE(reader.WaitTakeOne(image, std::chrono::milliseconds(300)));

  // --clock publishes the recording's time on /clock, as `ros2 bag play --clock` does.
  dds::Reader<rosgraph_msgs::msg::Clock> clock(participant, "clock", dds::Qos::SensorData().KeepLast(200));
  Process clocked(
      {kNextview, "replay", file, "--set", Domain(222), "--wait-for-readers-s", "20", "--rate", "2", "--clock", "50"});
  std::vector<double> clock_s;
  const auto take_clock = [&] {
    clock.TakeAll([&](const rosgraph_msgs::msg::Clock& c, const auto&) {
      clock_s.push_back(c.clock().sec() + 1e-9 * c.clock().nanosec());
    });
  };
  // Taken while the replay runs: a reader may drop a writer's samples once the writer is gone.
  const auto clock_deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  while (!clocked.Wait(std::chrono::milliseconds(20)) && std::chrono::steady_clock::now() < clock_deadline)
    take_clock();
  take_clock();
  EXPECT_EQ(clocked.Wait(std::chrono::seconds(1)), 0) << clocked.Stderr();
  // 1.9 s of recording at rate 2, a tick every 20 ms of playing: about 48 ticks, 0.04 s apart.
  ASSERT_GE(clock_s.size(), 20u) << clocked.Stderr();
  EXPECT_TRUE(std::is_sorted(clock_s.begin(), clock_s.end()));
  EXPECT_NEAR(clock_s.back() - clock_s.front(), 1.9, 0.3);
  EXPECT_GT(clock_s.front(), 1e9);  // the recording's own time (system clock), not time since start
  std::filesystem::remove(file);
}

TEST(Recorder, RecordsA30HzStereoStreamFor60sWithoutLoss) {
  const std::string file = TempFile("stereo");
  const std::uint32_t frames = 30 * 60;
  dds::Participant participant(DomainConfig(223), "stereo_source");
  // A second of history: the recorder must keep up on average; the suite runs other heavy
  // tests beside this one on 2 cores, and with a camera's 2 samples one stall of theirs lost
  // a frame here.
  const auto qos = dds::Qos::Default().KeepLast(30);
  dds::Writer<sensor_msgs::msg::Image> left(participant, "camera/left/image_raw", qos);
  dds::Writer<sensor_msgs::msg::Image> right(participant, "camera/right/image_raw", qos);
  Process recorder({kNextview, "record", "-o", file, "--set", Domain(223), "--compression", "lz4",
                    "/camera/left/image_raw", "/camera/right/image_raw"});
  ASSERT_TRUE(left.WaitForMatched(1, std::chrono::seconds(20)) && right.WaitForMatched(1, std::chrono::seconds(20)))
      << recorder.Stderr();
  std::this_thread::sleep_for(std::chrono::milliseconds(500));  // the reader's side matches too
  auto next = std::chrono::steady_clock::now();
  auto left_image = StereoImage("left", 0), right_image = StereoImage("right", 0);
  for (std::uint32_t i = 0; i < frames; ++i) {
    left_image.header().frame_id("left/" + std::to_string(i));
    right_image.header().frame_id("right/" + std::to_string(i));
    left.Write(left_image);
    right.Write(right_image);
    next += std::chrono::microseconds(33'333);
    std::this_thread::sleep_until(next);
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  recorder.Signal(SIGINT);
  ASSERT_EQ(recorder.Wait(std::chrono::seconds(30)), 0) << recorder.Stderr();
  std::map<std::uint16_t, std::string> topics;
  std::map<std::string, std::set<std::uint32_t>> sequences;
  recorder::McapReader reader(file);
  EXPECT_TRUE(reader.ReadAll([](const auto&) {}, [&](const recorder::McapChannel& c) { topics[c.id] = c.topic; },
                             [&](const recorder::McapMessage& m) {
                               const auto id = Decode(m.data).header().frame_id();
                               sequences[topics[m.channel_id]].insert(
                                   static_cast<std::uint32_t>(std::stoul(id.substr(id.find('/') + 1))));
                             }));
  for (const char* topic : {"/camera/left/image_raw", "/camera/right/image_raw"}) {
    EXPECT_EQ(sequences[topic].size(), frames) << topic;
    if (!sequences[topic].empty()) {
      EXPECT_EQ(*sequences[topic].begin(), 0u) << topic;
      EXPECT_EQ(*sequences[topic].rbegin(), frames - 1) << topic;
    }
  }
  std::filesystem::remove(file);
}

}  // namespace
}  // namespace nextview::test
