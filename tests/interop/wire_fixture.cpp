// Writes every message type, filled with seeded values and serialized by our generated code,
// as <out>/<pkg>__<Name>.cdr (the bytes a DataWriter sends) and .json (the field values), for
// wire_check.mjs to decode with Foxglove's ROS 2 reader.
#include "msg_values.hpp"

#include <fastdds/rtps/common/SerializedPayload.h>

#include <filesystem>
#include <fstream>
#include <iostream>

namespace {

template <class Msg>
void WriteFixture(const std::filesystem::path& out, const char* pkg, const char* name, std::uint64_t seed) {
  using Support = typename nextview::idl::TypeSupportOf<Msg>::type;
  Msg message;
  std::mt19937_64 rng(seed);
  nextview::test::Fill(message, rng);
  Support support;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(support.getSerializedSizeProvider(&message)());
  if (!support.serialize(&message, &payload)) throw std::runtime_error(std::string("cannot serialize ") + name);
  const std::string stem = std::string(pkg) + "__" + name;
  std::ofstream(out / (stem + ".cdr"), std::ios::binary)
      .write(reinterpret_cast<const char*>(payload.data), static_cast<std::streamsize>(payload.length));
  std::ofstream(out / (stem + ".json")) << nextview::test::ToJson(message) << "\n";
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: wire_fixture OUT_DIR\n";
    return 2;
  }
  const std::filesystem::path out = argv[1];
  std::filesystem::create_directories(out);
  std::uint64_t seed = 1;
#define NEXTVIEW_WRITE_FIXTURE(pkg, name) WriteFixture<pkg::msg::name>(out, #pkg, #name, seed++);
  NEXTVIEW_FOR_EACH_IDL_TYPE(NEXTVIEW_WRITE_FIXTURE)
#undef NEXTVIEW_WRITE_FIXTURE
  std::cout << "wrote " << seed - 1 << " message types to " << out.string() << "\n";
  return 0;
}
