// Every message type through a real DDS domain: written with seeded values by one participant,
// read by another, compared field by field (operator== of the generated types, and the JSON
// rendering on failure so the differing field is visible).
#include "common/dds/endpoint.hpp"
#include "dds_test_util.hpp"
#include "msg_values.hpp"

#include <gtest/gtest.h>

namespace nextview::test {
namespace {

template <class Msg>
class RoundTrip : public ::testing::Test {};

#define NEXTVIEW_TYPE_OF(pkg, name) , pkg::msg::name
// A leading dummy keeps the comma-prefixed list well formed; it is dropped by Tail.
template <class First, class... Rest>
struct Tail {
  using type = ::testing::Types<Rest...>;
};
using AllMessageTypes = Tail<void NEXTVIEW_FOR_EACH_IDL_TYPE(NEXTVIEW_TYPE_OF)>::type;
#undef NEXTVIEW_TYPE_OF

class TypeNames {
 public:
  template <class Msg>
  static std::string GetName(int) {
    std::string name = idl::TypeSupportOf<Msg>::kRosName;
    for (auto& c : name)
      if (c == '/') c = '_';
    return name;
  }
};

TYPED_TEST_SUITE(RoundTrip, AllMessageTypes, TypeNames);

TYPED_TEST(RoundTrip, ArrivesFieldForFieldEqual) {
  using Msg = TypeParam;
  // Each type on its own domain (100 + a hash of the type name, within [100, 199]).
  const std::string type_name = idl::TypeSupportOf<Msg>::kRosName;
  const int domain = 100 + static_cast<int>(std::hash<std::string>{}(type_name) % 100);
  dds::Participant writer_side(DomainConfig(domain), "round_trip_writer");
  dds::Participant reader_side(DomainConfig(domain), "round_trip_reader");
  const std::string topic = UniqueTopic("round_trip");
  dds::Writer<Msg> writer(writer_side, topic);
  dds::Reader<Msg> reader(reader_side, topic);
  ASSERT_TRUE(writer.WaitForMatched(1, std::chrono::seconds(10)));
  ASSERT_TRUE(reader.WaitForMatched(1, std::chrono::seconds(10)));

  for (std::uint64_t seed : {1u, 2u, 3u}) {
    Msg sent;
    std::mt19937_64 rng(seed);
    Fill(sent, rng);
    ASSERT_TRUE(writer.Write(sent));
    const auto received = reader.WaitTakeOne(std::chrono::seconds(5));
    ASSERT_TRUE(received.has_value()) << "seed " << seed;
    EXPECT_TRUE(*received == sent) << "sent     " << ToJson(sent) << "\nreceived " << ToJson(*received);
  }
  EXPECT_EQ(reader.decode_stats().rejected(), 0u);
}

}  // namespace
}  // namespace nextview::test
