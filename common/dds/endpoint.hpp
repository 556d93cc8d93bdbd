#pragma once
/// @file
/// Typed writers and readers (RAII). Readers are drained on a thread the component owns
/// (see WaitSetLoop), never in listener callbacks.

#include "common/dds/duration.hpp"
#include "common/dds/participant.hpp"
#include "common/dds/qos.hpp"

#include <fastdds/dds/core/condition/StatusCondition.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>

#include <chrono>
#include <optional>
#include <thread>

namespace nextview::dds {

namespace detail {
eprosima::fastdds::dds::DataWriter* CreateWriter(Participant& participant, eprosima::fastdds::dds::Topic& topic,
                                                 const Qos& qos);
eprosima::fastdds::dds::DataReader* CreateReader(Participant& participant, eprosima::fastdds::dds::Topic& topic,
                                                 const Qos& qos);
/// Polls `count()` until it reaches `n` or `timeout` passes.
bool WaitFor(const std::function<std::size_t()>& count, std::size_t n, std::chrono::milliseconds timeout);
}  // namespace detail

/// A DataWriter of one topic. Writing is thread-safe (Fast DDS serializes it).
class WriterBase {
 public:
  WriterBase(Participant& participant, eprosima::fastdds::dds::Topic& topic, const Qos& qos)
      : participant_(participant), writer_(detail::CreateWriter(participant, topic, qos)) {}
  ~WriterBase() { participant_.publisher().delete_datawriter(writer_); }
  WriterBase(const WriterBase&) = delete;
  WriterBase& operator=(const WriterBase&) = delete;

  /// Number of matched readers.
  std::size_t Matched() const;
  /// Waits until at least `n` readers have matched. @return false on timeout.
  bool WaitForMatched(std::size_t n, std::chrono::milliseconds timeout) const {
    return detail::WaitFor([this] { return Matched(); }, n, timeout);
  }
  /// Waits until every matched reliable reader acknowledged all samples written (call before
  /// tearing a writer down right after its last write). @return false on timeout.
  bool WaitForAcknowledgments(std::chrono::milliseconds timeout) const;
  eprosima::fastdds::dds::DataWriter& native() { return *writer_; }

 protected:
  Participant& participant_;
  eprosima::fastdds::dds::DataWriter* writer_;
};

/// A DataWriter of message type `Msg` on the ROS topic `ros_topic`.
template <class Msg>
class Writer : public WriterBase {
 public:
  Writer(Participant& participant, const std::string& ros_topic, const Qos& qos = Qos::Default())
      : WriterBase(participant, participant.TopicFor<Msg>(ros_topic), qos) {}
  /// @return false when the sample could not be sent (e.g. a reliable reader blocked the
  ///         history for longer than max_blocking_time).
  bool Write(const Msg& message) { return writer_->write(const_cast<Msg*>(&message)); }
};

/// A DataReader's common part: its condition for a WaitSet, matching, rejected samples.
class ReaderBase {
 public:
  ReaderBase(Participant& participant, eprosima::fastdds::dds::Topic& topic, const Qos& qos,
             std::shared_ptr<DecodeStats> stats)
      : participant_(participant), reader_(detail::CreateReader(participant, topic, qos)), stats_(std::move(stats)) {}
  ~ReaderBase() { participant_.subscriber().delete_datareader(reader_); }
  ReaderBase(const ReaderBase&) = delete;
  ReaderBase& operator=(const ReaderBase&) = delete;

  /// Triggered while data is available (DATA_AVAILABLE); attach it to a WaitSet.
  eprosima::fastdds::dds::StatusCondition& condition() { return reader_->get_statuscondition(); }
  std::size_t Matched() const;
  bool WaitForMatched(std::size_t n, std::chrono::milliseconds timeout) const {
    return detail::WaitFor([this] { return Matched(); }, n, timeout);
  }
  /// Samples of this type that failed to decode in this participant (shared by its readers).
  const DecodeStats& decode_stats() const { return *stats_; }
  eprosima::fastdds::dds::DataReader& native() { return *reader_; }

 protected:
  Participant& participant_;
  eprosima::fastdds::dds::DataReader* reader_;
  std::shared_ptr<DecodeStats> stats_;
};

/// Taking samples of type `Sample` (a message, or raw bytes). Take from one thread.
template <class Sample>
class SampleReader : public ReaderBase {
 public:
  using ReaderBase::ReaderBase;

  /// Takes every available sample, calling `on_sample(const Sample&, const SampleInfo&)` for
  /// each one with data. Malformed samples never arrive here (they are counted in
  /// decode_stats()). @return the number of samples passed on.
  template <class F>
  std::size_t TakeAll(F&& on_sample) {
    std::size_t taken = 0;
    eprosima::fastdds::dds::SampleInfo info;
    while (reader_->take_next_sample(&scratch_, &info) == eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      on_sample(static_cast<const Sample&>(scratch_), static_cast<const eprosima::fastdds::dds::SampleInfo&>(info));
      ++taken;
    }
    return taken;
  }

  /// Takes the next sample with data into `out`, reusing its buffers. @return false if none.
  bool TakeOne(Sample& out) {
    eprosima::fastdds::dds::SampleInfo info;
    while (reader_->take_next_sample(&out, &info) == eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) {
      if (info.valid_data) return true;
    }
    return false;
  }

  /// Waits up to `timeout` for a sample and takes it into `out` (for tools and loops that own
  /// their thread; components usually use a WaitSetLoop). @return false on timeout.
  bool WaitTakeOne(Sample& out, std::chrono::milliseconds timeout) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (true) {
      const auto now = std::chrono::steady_clock::now();
      if (TakeOne(out)) return true;
      if (now >= deadline) return false;
      const auto left = std::chrono::duration_cast<std::chrono::nanoseconds>(deadline - now).count();
      reader_->wait_for_unread_message(ToDdsDuration(std::chrono::nanoseconds(left)));
    }
  }

  /// The same, returning a new sample (convenient in tests; allocates).
  std::optional<Sample> TakeOne() {
    Sample sample;
    if (TakeOne(sample)) return sample;
    return std::nullopt;
  }
  std::optional<Sample> WaitTakeOne(std::chrono::milliseconds timeout) {
    Sample sample;
    if (WaitTakeOne(sample, timeout)) return sample;
    return std::nullopt;
  }

 private:
  Sample scratch_;  // reused: large messages keep their buffers between takes
};

/// A DataReader of message type `Msg` on the ROS topic `ros_topic`.
template <class Msg>
class Reader : public SampleReader<Msg> {
 public:
  Reader(Participant& participant, const std::string& ros_topic, const Qos& qos = Qos::Default())
      : SampleReader<Msg>(participant, participant.TopicFor<Msg>(ros_topic), qos,
                          participant.StatsFor(idl::TypeSupportOf<Msg>::kDdsName)) {}
};

}  // namespace nextview::dds
