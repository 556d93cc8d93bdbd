#include "common/dds/endpoint.hpp"

#include <fastdds/dds/core/status/PublicationMatchedStatus.hpp>
#include <fastdds/dds/core/status/SubscriptionMatchedStatus.hpp>

namespace nextview::dds::detail {
namespace fdds = eprosima::fastdds::dds;

fdds::DataWriter* CreateWriter(Participant& participant, fdds::Topic& topic, const Qos& qos) {
  fdds::DataWriterQos writer_qos = participant.publisher().get_default_datawriter_qos();
  // The profile first, then the preset on top (fetching defaults afterwards would undo it).
  participant.publisher().get_datawriter_qos_from_profile(participant.config().writer_profile, writer_qos);
  qos.ApplyTo(writer_qos);
  fdds::DataWriter* writer = participant.publisher().create_datawriter(&topic, writer_qos);
  if (!writer) throw DdsError("cannot create a writer on " + topic.get_name() + " (" + topic.get_type_name() + ")");
  return writer;
}

fdds::DataReader* CreateReader(Participant& participant, fdds::Topic& topic, const Qos& qos) {
  fdds::DataReaderQos reader_qos = participant.subscriber().get_default_datareader_qos();
  participant.subscriber().get_datareader_qos_from_profile(participant.config().reader_profile, reader_qos);
  qos.ApplyTo(reader_qos);
  fdds::DataReader* reader = participant.subscriber().create_datareader(&topic, reader_qos);
  if (!reader) throw DdsError("cannot create a reader on " + topic.get_name() + " (" + topic.get_type_name() + ")");
  reader->get_statuscondition().set_enabled_statuses(fdds::StatusMask::data_available());
  return reader;
}

bool WaitFor(const std::function<std::size_t()>& count, std::size_t n, std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (count() < n) {
    if (std::chrono::steady_clock::now() >= deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return true;
}

}  // namespace nextview::dds::detail

namespace nextview::dds {

std::size_t WriterBase::Matched() const {
  eprosima::fastdds::dds::PublicationMatchedStatus status;
  writer_->get_publication_matched_status(status);
  return static_cast<std::size_t>(status.current_count);
}

bool WriterBase::WaitForAcknowledgments(std::chrono::milliseconds timeout) const {
  return writer_->wait_for_acknowledgments(ToDdsDuration(timeout)) ==
         eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK;
}

std::size_t ReaderBase::Matched() const {
  eprosima::fastdds::dds::SubscriptionMatchedStatus status;
  reader_->get_subscription_matched_status(status);
  return static_cast<std::size_t>(status.current_count);
}

}  // namespace nextview::dds
