#include "components/foxglove_bridge/client_queue.hpp"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <utility>

namespace nextview::foxglove {

ClientQueue::ClientQueue(std::size_t limit_bytes, std::size_t hard_cap_bytes)
    : limit_bytes_(limit_bytes), hard_cap_bytes_(hard_cap_bytes) {
  if (limit_bytes_ == 0 || hard_cap_bytes_ < limit_bytes_) {
    std::fprintf(stderr, "ClientQueue: need 0 < limit_bytes (%zu) <= hard_cap_bytes (%zu)\n", limit_bytes_,
                 hard_cap_bytes_);
    std::abort();
  }
}

bool ClientQueue::IsDroppable(const Frame& frame) const {
  switch (frame.kind) {
    case FrameKind::kControl:
      return false;
    case FrameKind::kStatus:
    case FrameKind::kTime:
      return true;
    case FrameKind::kData:
      return frame.droppable;
  }
  return false;
}

bool ClientQueue::Push(Frame frame) {
  const std::size_t frame_bytes = frame.bytes();
  if (frames_.empty() || frame.kind == FrameKind::kControl) {
    Insert(std::move(frame));
    return true;
  }
  while (bytes_ + frame_bytes > limit_bytes_ && DropOldestOf(droppable_)) {
  }
  if (IsDroppable(frame)) {
    if (bytes_ + frame_bytes > limit_bytes_ && !frames_.empty()) {
      CountDrop(frame);
      return false;
    }
    Insert(std::move(frame));
    return true;
  }
  while (bytes_ + frame_bytes > hard_cap_bytes_) {
    const auto own = reliable_samples_by_channel_.find(frame.channel);
    const bool dropped =
        own != reliable_samples_by_channel_.end() ? DropOldestOf(own->second) : DropOldestOf(reliable_samples_);
    if (!dropped) break;  // only control frames left: keep the sample, the queue is as small as it gets
  }
  Insert(std::move(frame));
  return true;
}

std::optional<Frame> ClientQueue::Pop() {
  if (frames_.empty()) return std::nullopt;
  return Erase(frames_.begin()->first);
}

void ClientQueue::DiscardChannel(ChannelId channel) {
  std::vector<Sequence> doomed;
  for (const auto& [sequence, frame] : frames_) {
    if (frame.kind == FrameKind::kData && frame.channel == channel) doomed.push_back(sequence);
  }
  for (const Sequence sequence : doomed) Erase(sequence);
}

void ClientQueue::Insert(Frame frame) {
  const Sequence sequence = next_sequence_++;
  if (IsDroppable(frame)) {
    droppable_.insert(sequence);
  } else if (frame.kind == FrameKind::kData) {
    reliable_samples_.insert(sequence);
    reliable_samples_by_channel_[frame.channel].insert(sequence);
  }
  bytes_ += frame.bytes();
  peak_bytes_ = std::max(peak_bytes_, bytes_);
  frames_.emplace(sequence, std::move(frame));
}

Frame ClientQueue::Erase(Sequence sequence) {
  const auto it = frames_.find(sequence);
  Frame frame = std::move(it->second);
  frames_.erase(it);
  droppable_.erase(sequence);
  if (reliable_samples_.erase(sequence) > 0) {
    const auto own = reliable_samples_by_channel_.find(frame.channel);
    own->second.erase(sequence);
    if (own->second.empty()) reliable_samples_by_channel_.erase(own);
  }
  bytes_ -= frame.bytes();
  return frame;
}

void ClientQueue::CountDrop(const Frame& frame) {
  const ChannelId key = frame.kind == FrameKind::kData     ? frame.channel
                        : frame.kind == FrameKind::kStatus ? kStatusDropKey
                                                           : kTimeDropKey;
  ++dropped_[key];
  ++dropped_total_;
}

bool ClientQueue::DropOldestOf(const std::set<Sequence>& index) {
  if (index.empty()) return false;
  CountDrop(Erase(*index.begin()));
  return true;
}

}  // namespace nextview::foxglove
