#pragma once
/// @file
/// One client's send queue and the policy that keeps it bounded when the client falls behind:
/// large best-effort samples go first, oldest first; small reliable ones are kept up to a hard
/// cap. No networking: the server pushes frames and its IO thread pops them into the socket.
/// Plain C++17 (ws_server.cpp includes it).

#include "components/foxglove_bridge/ws_server.hpp"

#include <cstddef>
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

namespace nextview::foxglove {

enum class FrameKind : std::uint8_t {
  kControl,  ///< serverInfo, advertise, unadvertise (text): never dropped
  kStatus,   ///< a status message (text): droppable, the client may ignore it anyway
  kTime,     ///< a time frame (binary): droppable, a later one supersedes it
  kData,     ///< message data (binary): droppable as its channel says
};

/// A frame waiting to be sent. `head` and `payload` are sent back to back as one WebSocket
/// message, so one payload buffer serves every client and only the head is per client.
struct Frame {
  FrameKind kind{FrameKind::kControl};
  ChannelId channel{0};   ///< kData: the channel the sample is on
  bool droppable{false};  ///< kData: the channel's ChannelInfo::droppable
  std::string head;       ///< the JSON text, or a binary frame's opcode and header fields
  std::shared_ptr<const std::vector<std::uint8_t>> payload;  ///< kData: the sample, shared

  [[nodiscard]] std::size_t bytes() const { return head.size() + (payload ? payload->size() : 0); }
  [[nodiscard]] bool binary() const { return kind == FrameKind::kTime || kind == FrameKind::kData; }
};

/// Keys of ClientQueue::dropped() for frames that are on no channel. Server channel ids start
/// at 1 and never reach these.
inline constexpr ChannelId kStatusDropKey = 0xFFFFFFFFu;
inline constexpr ChannelId kTimeDropKey = 0xFFFFFFFEu;

/// FIFO of frames with a byte budget. When a push would take the queue past `limit_bytes`,
/// the oldest droppable frames (any channel, status and time included) go first, then the new
/// frame itself if it is droppable. Non-droppable samples may take the queue up to
/// `hard_cap_bytes`, past which the oldest non-droppable samples of the same channel go, then
/// of any channel. Control frames are never dropped. A frame pushed into an empty queue is
/// always kept, so a sample larger than the limit still reaches a client that keeps up; the
/// queue holds at most max(hard cap, one frame) plus control frames.
/// Not thread-safe: the server guards it with its lock.
class ClientQueue {
 public:
  /// @pre 0 < limit_bytes <= hard_cap_bytes
  ClientQueue(std::size_t limit_bytes, std::size_t hard_cap_bytes);

  /// Queues `frame`, dropping what the policy says. Returns false when `frame` itself was
  /// dropped.
  bool Push(Frame frame);
  /// The oldest frame, removed; nullopt when empty.
  std::optional<Frame> Pop();
  /// Discards the queued samples of `channel` (unsubscribed or removed) without counting them
  /// as drops.
  void DiscardChannel(ChannelId channel);

  [[nodiscard]] bool empty() const { return frames_.empty(); }
  [[nodiscard]] std::size_t size() const { return frames_.size(); }
  [[nodiscard]] std::size_t bytes() const { return bytes_; }
  [[nodiscard]] std::size_t peak_bytes() const { return peak_bytes_; }
  /// Dropped frames by channel id, or kStatusDropKey / kTimeDropKey.
  [[nodiscard]] const std::map<ChannelId, std::uint64_t>& dropped() const { return dropped_; }
  [[nodiscard]] std::uint64_t dropped_total() const { return dropped_total_; }

 private:
  using Sequence = std::uint64_t;

  [[nodiscard]] bool IsDroppable(const Frame& frame) const;
  void Insert(Frame frame);
  /// Removes the frame numbered `sequence` from the queue and every index.
  Frame Erase(Sequence sequence);
  void CountDrop(const Frame& frame);
  /// Drops the oldest frame of `index` (a set of sequence numbers); false when it is empty.
  bool DropOldestOf(const std::set<Sequence>& index);

  std::size_t limit_bytes_;
  std::size_t hard_cap_bytes_;
  Sequence next_sequence_{0};
  std::map<Sequence, Frame> frames_;  ///< in push order
  std::set<Sequence> droppable_;
  std::set<Sequence> reliable_samples_;  ///< non-droppable kData
  std::map<ChannelId, std::set<Sequence>> reliable_samples_by_channel_;
  std::size_t bytes_{0};
  std::size_t peak_bytes_{0};
  std::map<ChannelId, std::uint64_t> dropped_;
  std::uint64_t dropped_total_{0};
};

}  // namespace nextview::foxglove
