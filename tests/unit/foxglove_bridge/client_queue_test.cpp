#include "components/foxglove_bridge/client_queue.hpp"

#include <gtest/gtest.h>

#include <random>
#include <vector>

namespace nextview::foxglove {
namespace {

constexpr std::size_t kLimit = 100;
constexpr std::size_t kHardCap = 200;

/// A sample of `bytes` bytes on `channel`: a 4-byte head naming it by `tag`, the rest payload.
Frame Sample(ChannelId channel, bool droppable, std::size_t bytes, char tag) {
  return Frame{FrameKind::kData, channel, droppable, std::string(4, tag),
               std::make_shared<const std::vector<std::uint8_t>>(bytes - 4, std::uint8_t{0})};
}

Frame Control(std::size_t bytes, char tag) { return Frame{FrameKind::kControl, 0, false, std::string(bytes, tag), {}}; }

/// The tags of the queued frames, oldest first; empties the queue.
std::string Drain(ClientQueue& queue) {
  std::string tags;
  while (auto frame = queue.Pop()) tags.push_back(frame->head.at(0));
  return tags;
}

TEST(ClientQueue, KeepsPushOrderUnderTheLimit) {
  ClientQueue queue(kLimit, kHardCap);
  EXPECT_TRUE(queue.Push(Sample(1, true, 20, 'a')));
  EXPECT_TRUE(queue.Push(Control(10, 'b')));
  EXPECT_TRUE(queue.Push(Sample(2, false, 20, 'c')));
  EXPECT_EQ(queue.size(), 3u);
  EXPECT_EQ(queue.bytes(), 50u);
  EXPECT_EQ(Drain(queue), "abc");
  EXPECT_EQ(queue.bytes(), 0u);
  EXPECT_EQ(queue.dropped_total(), 0u);
}

TEST(ClientQueue, DropsOldestDroppableOfAnyChannelToMakeRoom) {
  ClientQueue queue(kLimit, kHardCap);
  queue.Push(Sample(1, true, 40, 'a'));
  queue.Push(Sample(2, true, 40, 'b'));
  EXPECT_TRUE(queue.Push(Sample(2, true, 40, 'c')));
  EXPECT_EQ(queue.bytes(), 80u);
  EXPECT_EQ(queue.dropped().at(1), 1u);
  EXPECT_EQ(queue.dropped().count(2), 0u);
  EXPECT_EQ(Drain(queue), "bc");
}

TEST(ClientQueue, DropsTheNewDroppableSampleWhenOnlyReliableOnesAreQueued) {
  ClientQueue queue(kLimit, kHardCap);
  queue.Push(Sample(1, false, 80, 'a'));
  EXPECT_FALSE(queue.Push(Sample(2, true, 40, 'b')));
  EXPECT_EQ(queue.dropped().at(2), 1u);
  EXPECT_EQ(queue.bytes(), 80u);
  EXPECT_EQ(Drain(queue), "a");
}

TEST(ClientQueue, ReliableSampleEvictsDroppableOnesBeforeGrowingPastTheLimit) {
  ClientQueue queue(kLimit, kHardCap);
  queue.Push(Sample(1, true, 60, 'a'));
  EXPECT_TRUE(queue.Push(Sample(2, false, 60, 'b')));
  EXPECT_EQ(queue.dropped().at(1), 1u);
  EXPECT_EQ(Drain(queue), "b");
}

TEST(ClientQueue, ReliableSamplesGrowToTheHardCapThenLoseTheirOwnOldest) {
  ClientQueue queue(kLimit, kHardCap);
  for (char tag = 'a'; tag < 'f'; ++tag) EXPECT_TRUE(queue.Push(Sample(1, false, 40, tag)));
  EXPECT_EQ(queue.bytes(), kHardCap);
  EXPECT_EQ(queue.dropped_total(), 0u);
  EXPECT_TRUE(queue.Push(Sample(1, false, 40, 'f')));
  EXPECT_EQ(queue.bytes(), kHardCap);
  EXPECT_EQ(queue.dropped().at(1), 1u);
  EXPECT_EQ(Drain(queue), "bcdef");
}

TEST(ClientQueue, HardCapDropsTheSameChannelBeforeAnOlderSampleOfAnother) {
  ClientQueue queue(kLimit, kHardCap);
  queue.Push(Sample(1, false, 40, 'a'));
  queue.Push(Sample(1, false, 40, 'b'));
  queue.Push(Sample(2, false, 40, 'c'));
  queue.Push(Sample(1, false, 40, 'd'));
  queue.Push(Sample(2, false, 40, 'e'));
  queue.Push(Sample(2, false, 40, 'f'));
  EXPECT_EQ(queue.dropped().at(2), 1u);
  EXPECT_EQ(queue.dropped().count(1), 0u);
  EXPECT_EQ(Drain(queue), "abdef");
}

TEST(ClientQueue, HardCapDropsTheOldestReliableSampleOfAnyChannelWhenItsOwnHasNone) {
  ClientQueue queue(kLimit, kHardCap);
  for (char tag = 'a'; tag < 'f'; ++tag) queue.Push(Sample(1, false, 40, tag));
  EXPECT_TRUE(queue.Push(Sample(2, false, 40, 'z')));
  EXPECT_EQ(queue.dropped().at(1), 1u);
  EXPECT_EQ(Drain(queue), "bcdez");
}

TEST(ClientQueue, NeverDropsControlFrames) {
  ClientQueue queue(kLimit, kHardCap);
  for (char tag = 'a'; tag < 'f'; ++tag) queue.Push(Sample(1, false, 40, tag));
  EXPECT_TRUE(queue.Push(Control(150, 'x')));
  EXPECT_TRUE(queue.Push(Sample(1, false, 40, 'y')));
  // The sample took its channel's samples until only the control frame was left.
  EXPECT_EQ(queue.dropped().at(1), 5u);
  EXPECT_EQ(Drain(queue), "xy");
}

TEST(ClientQueue, KeepsASampleLargerThanTheLimitWhenTheQueueIsEmpty) {
  ClientQueue queue(kLimit, kHardCap);
  EXPECT_TRUE(queue.Push(Sample(1, true, 500, 'a')));
  EXPECT_EQ(queue.bytes(), 500u);
  // A newer droppable sample displaces it, as any older droppable sample.
  EXPECT_TRUE(queue.Push(Sample(1, true, 20, 'b')));
  EXPECT_EQ(queue.dropped().at(1), 1u);
  EXPECT_EQ(Drain(queue), "b");
  EXPECT_TRUE(queue.Push(Sample(2, false, 500, 'c')));
  EXPECT_EQ(queue.peak_bytes(), 500u);
  EXPECT_EQ(Drain(queue), "c");
}

TEST(ClientQueue, CountsDroppedStatusAndTimeUnderTheirOwnKeys) {
  ClientQueue queue(kLimit, kHardCap);
  queue.Push(Frame{FrameKind::kStatus, 0, true, std::string(40, 's'), {}});
  queue.Push(Frame{FrameKind::kTime, 0, true, std::string(40, 't'), {}});
  queue.Push(Sample(1, false, 100, 'a'));
  EXPECT_EQ(queue.dropped().at(kStatusDropKey), 1u);
  EXPECT_EQ(queue.dropped().at(kTimeDropKey), 1u);
  EXPECT_EQ(queue.dropped_total(), 2u);
  EXPECT_EQ(Drain(queue), "a");
}

TEST(ClientQueue, DiscardsAChannelWithoutCountingDrops) {
  ClientQueue queue(kLimit, kHardCap);
  queue.Push(Sample(1, true, 20, 'a'));
  queue.Push(Sample(2, false, 20, 'b'));
  queue.Push(Sample(1, false, 20, 'c'));
  queue.Push(Control(10, 'd'));
  queue.DiscardChannel(1);
  EXPECT_EQ(queue.bytes(), 30u);
  EXPECT_EQ(queue.dropped_total(), 0u);
  EXPECT_EQ(Drain(queue), "bd");
}

TEST(ClientQueue, SharesThePayloadInsteadOfCopyingIt) {
  const auto payload = std::make_shared<const std::vector<std::uint8_t>>(50, std::uint8_t{7});
  ClientQueue first(kLimit, kHardCap);
  ClientQueue second(kLimit, kHardCap);
  first.Push(Frame{FrameKind::kData, 1, true, "head", payload});
  second.Push(Frame{FrameKind::kData, 1, true, "head", payload});
  EXPECT_EQ(payload.use_count(), 3);
  EXPECT_EQ(first.bytes(), 54u);
  EXPECT_EQ(first.Pop()->payload.get(), payload.get());
}

/// Random traffic, seeded: the byte count always matches what is queued, stays within the
/// hard cap (plus the one oversized first frame the policy allows), and a reliable sample is
/// never dropped while a droppable one is queued.
TEST(ClientQueue, StaysBoundedAndAccurateUnderRandomTraffic) {
  std::mt19937 random(42);
  std::uniform_int_distribution<std::size_t> size(5, 60);
  std::uniform_int_distribution<int> choice(0, 9);
  ClientQueue queue(kLimit, kHardCap);
  const auto reliable_drops = [&queue] {
    std::uint64_t drops = 0;
    for (const auto& [channel, count] : queue.dropped()) drops += channel == 1 ? 0 : count;
    return drops;
  };
  std::uint64_t pushed = 0;
  std::uint64_t popped = 0;
  for (int step = 0; step < 20000; ++step) {
    const int what = choice(random);
    const std::uint64_t reliable_drops_before = reliable_drops();
    if (what < 2) {
      if (queue.Pop()) ++popped;
    } else {
      const bool droppable = what < 7;  // channel 1 droppable, channels 2 and 3 reliable
      queue.Push(Sample(droppable ? 1 : static_cast<ChannelId>(2 + what % 2), droppable, size(random), 'x'));
      ++pushed;
    }
    ASSERT_LE(queue.bytes(), kHardCap + 60);
    std::size_t bytes = 0;
    std::size_t frames = 0;
    std::size_t droppable_frames = 0;
    ClientQueue copy = queue;
    while (auto frame = copy.Pop()) {
      bytes += frame->bytes();
      ++frames;
      droppable_frames += frame->droppable ? 1 : 0;
    }
    ASSERT_EQ(bytes, queue.bytes());
    ASSERT_EQ(frames, queue.size());
    ASSERT_EQ(pushed, popped + queue.size() + queue.dropped_total());
    if (reliable_drops() > reliable_drops_before) {
      ASSERT_EQ(droppable_frames, 0u) << "step " << step;
    }
  }
  EXPECT_GT(queue.dropped().at(1), 0u);
  EXPECT_GT(reliable_drops(), 0u);
}

}  // namespace
}  // namespace nextview::foxglove
