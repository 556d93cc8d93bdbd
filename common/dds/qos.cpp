#include "common/dds/qos.hpp"

namespace nextview::dds {
namespace fdds = eprosima::fastdds::dds;

namespace {
template <class EndpointQos>
void Apply(const Qos& q, EndpointQos& qos) {
  qos.reliability().kind = q.reliable ? fdds::RELIABLE_RELIABILITY_QOS : fdds::BEST_EFFORT_RELIABILITY_QOS;
  qos.durability().kind = q.transient_local ? fdds::TRANSIENT_LOCAL_DURABILITY_QOS : fdds::VOLATILE_DURABILITY_QOS;
  qos.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
  qos.history().depth = q.depth;
}
}  // namespace

void Qos::ApplyTo(fdds::DataWriterQos& qos) const {
  Apply(*this, qos);
  // Reliable writers must not block a component for long when a reader is slow.
  qos.reliability().max_blocking_time = eprosima::fastrtps::Duration_t(0, 100'000'000);
}

void Qos::ApplyTo(fdds::DataReaderQos& qos) const { Apply(*this, qos); }

}  // namespace nextview::dds
