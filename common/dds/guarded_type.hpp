#pragma once
/// @file
/// Decoding that no sample can break. Fast DDS 2.9's generated `deserialize` catches only
/// NotEnoughMemoryException; a sample with a bad encapsulation header throws
/// BadParamException out of `take` and ends the process. Every typed reader in nextview
/// goes through this wrapper, which turns any decoding failure into a rejected, counted
/// sample.

#include <fastdds/dds/topic/TopicDataType.hpp>

#include <atomic>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>

namespace nextview::dds {

/// Rejected-sample statistics of one registered type; shared by its readers. Thread-safe.
class DecodeStats {
 public:
  void Reject(const std::string& why) {
    rejected_.fetch_add(1, std::memory_order_relaxed);
    std::lock_guard lock(mutex_);
    last_error_ = why;
  }
  std::uint64_t rejected() const { return rejected_.load(std::memory_order_relaxed); }
  std::string last_error() const {
    std::lock_guard lock(mutex_);
    return last_error_;
  }

 private:
  std::atomic<std::uint64_t> rejected_{0};
  mutable std::mutex mutex_;
  std::string last_error_;
};

/// The generated TopicDataType `PubSub`, with a `deserialize` that never throws and checks
/// the encapsulation header first (only CDR little/big endian, as every ROS 2 RMW sends).
template <class PubSub>
class GuardedType final : public PubSub {
 public:
  explicit GuardedType(std::shared_ptr<DecodeStats> stats) : stats_(std::move(stats)) {}

  bool deserialize(eprosima::fastrtps::rtps::SerializedPayload_t* payload, void* data) override {
    if (payload->length < 4) {
      stats_->Reject(std::string(this->getName()) + ": sample of " + std::to_string(payload->length) +
                     " bytes is shorter than its encapsulation header");
      return false;
    }
    // Encapsulation: 0x00 0x00 (CDR_BE) or 0x00 0x01 (CDR_LE); options bytes follow.
    if (payload->data[0] != 0x00 || payload->data[1] > 0x01) {
      stats_->Reject(std::string(this->getName()) + ": unsupported encapsulation 0x" + Hex(payload->data[0]) +
                     Hex(payload->data[1]) + " (only plain CDR is accepted)");
      return false;
    }
    try {
      if (PubSub::deserialize(payload, data)) return true;
      stats_->Reject(std::string(this->getName()) + ": truncated sample of " + std::to_string(payload->length) +
                     " bytes");
    } catch (const std::exception& e) {
      stats_->Reject(std::string(this->getName()) + ": malformed sample: " + e.what());
    } catch (...) {
      stats_->Reject(std::string(this->getName()) + ": malformed sample");
    }
    return false;
  }

 private:
  static std::string Hex(unsigned char b) {
    static const char* digits = "0123456789abcdef";
    return {digits[b >> 4], digits[b & 0xf]};
  }
  std::shared_ptr<DecodeStats> stats_;
};

}  // namespace nextview::dds
