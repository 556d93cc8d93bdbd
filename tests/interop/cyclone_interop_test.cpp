// Interop with a second DDS implementation: a Cyclone DDS program whose IDL declares the ROS 2
// dds_ module names (as rmw_cyclonedds does) reads a sensor_msgs/Image our writer publishes on
// rt/..., and our reader receives the one it writes back.
#include "common/dds/endpoint.hpp"
#include "process.hpp"

#include <gtest/gtest.h>

namespace nextview::test {
namespace {

TEST(CycloneInterop, ImageCrossesBothWays) {
  const int domain = 230;
  const std::string prefix = "interop_" + std::to_string(getpid());
  Process peer({CYCLONE_PEER, std::to_string(domain), prefix});

  {
    dds::DdsConfig config;
    config.domain_id = domain;
    dds::Participant participant(config, "cyclone_interop");
    dds::Writer<sensor_msgs::msg::Image> writer(participant, prefix + "/from_fastdds");
    dds::Reader<sensor_msgs::msg::Image> reader(participant, prefix + "/from_cyclone");
    ASSERT_TRUE(writer.WaitForMatched(1, std::chrono::seconds(20))) << peer.Stderr();

    sensor_msgs::msg::Image image;
    image.header().stamp().sec(1765000000);
    image.header().stamp().nanosec(123456789u);
    image.header().frame_id("camera_left_optical");
    image.width(64);
    image.height(48);
    image.encoding("rgb8");
    image.step(64 * 3);
    image.data().resize(64 * 48 * 3);
    for (std::size_t k = 0; k < image.data().size(); ++k) image.data()[k] = static_cast<std::uint8_t>(k * 7u);
    // Reliable, but Cyclone may still be matching its reader when the first write goes out.
    std::optional<sensor_msgs::msg::Image> back;
    for (int attempt = 0; attempt < 40 && !back; ++attempt) {
      writer.Write(image);
      back = reader.WaitTakeOne(std::chrono::milliseconds(500));
    }
    ASSERT_TRUE(back.has_value()) << "nothing from Cyclone; its output:\n" << peer.Stdout() << peer.Stderr();
    EXPECT_EQ(back->header().frame_id(), "cyclone_frame");
    EXPECT_EQ(back->header().stamp().sec(), 1765000001);
    EXPECT_EQ(back->header().stamp().nanosec(), 987654321u);
    EXPECT_EQ(back->encoding(), "bgr8");
    ASSERT_EQ(back->data().size(), 64u * 48u * 3u);
    bool content_ok = true;
    for (std::size_t k = 0; k < back->data().size(); ++k)
      content_ok &= back->data()[k] == static_cast<std::uint8_t>(255u - k % 251u);
    EXPECT_TRUE(content_ok);
  }
  // Our endpoints are gone: the peer sees its reader leave and exits with its verdict.
  EXPECT_EQ(peer.Wait(std::chrono::seconds(30)), 0) << peer.Stdout() << peer.Stderr();
  EXPECT_NE(peer.Stdout().find("content intact"), std::string::npos) << peer.Stdout();
}

}  // namespace
}  // namespace nextview::test
