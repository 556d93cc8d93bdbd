#include "components/foxglove_bridge/protocol.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <string>
#include <vector>

namespace nextview::foxglove::protocol {
namespace {

using nlohmann::json;

std::vector<std::uint8_t> Bytes(const std::string& s) { return {s.begin(), s.end()}; }

ParseError TextError(const std::string& text) {
  const TextRequest request = ParseTextMessage(text);
  const auto* error = std::get_if<ParseError>(&request);
  if (error == nullptr) {
    ADD_FAILURE() << "parsed without error: " << text;
    return {};
  }
  return *error;
}

ParseError BinaryError(const std::vector<std::uint8_t>& data) {
  const BinaryRequest request = ParseBinaryMessage(data.data(), data.size());
  const auto* error = std::get_if<ParseError>(&request);
  if (error == nullptr) {
    ADD_FAILURE() << "parsed without error: " << data.size() << " bytes";
    return {};
  }
  return *error;
}

TEST(Subprotocol, SelectsEitherNameInTheClientsOrder) {
  EXPECT_EQ(SelectSubprotocol({"foxglove.websocket.v1"}), "foxglove.websocket.v1");
  EXPECT_EQ(SelectSubprotocol({"foxglove.sdk.v1"}), "foxglove.sdk.v1");
  EXPECT_EQ(SelectSubprotocol({"x", "foxglove.sdk.v1", "foxglove.websocket.v1"}), "foxglove.sdk.v1");
  EXPECT_EQ(SelectSubprotocol({"foxglove.websocket.v1", "foxglove.sdk.v1"}), "foxglove.websocket.v1");
}

TEST(Subprotocol, SelectsNothingWhenNeitherIsOffered) {
  EXPECT_EQ(SelectSubprotocol({}), "");
  EXPECT_EQ(SelectSubprotocol({"foxglove.websocket.v2", "chat"}), "");
}

TEST(ServerMessages, ServerInfoHasEveryField) {
  const json info = json::parse(EncodeServerInfo({"nextview", {"clientPublish", "time"}, {"cdr"}, "1234"}));
  EXPECT_EQ(info["op"], "serverInfo");
  EXPECT_EQ(info["name"], "nextview");
  EXPECT_EQ(info["capabilities"], json::array({"clientPublish", "time"}));
  EXPECT_EQ(info["supportedEncodings"], json::array({"cdr"}));
  EXPECT_TRUE(info["metadata"].is_object());
  EXPECT_EQ(info["sessionId"], "1234");
}

TEST(ServerMessages, ServerInfoWithoutCapabilitiesHasAnEmptyArray) {
  const json info = json::parse(EncodeServerInfo({"n", {}, {"cdr"}, "1"}));
  EXPECT_TRUE(info["capabilities"].is_array());
  EXPECT_TRUE(info["capabilities"].empty());
}

TEST(ServerMessages, AdvertiseListsEveryChannelWithItsSchema) {
  ChannelInfo image;
  image.topic = "/camera/left/image_raw";
  image.schema_name = "sensor_msgs/msg/Image";
  image.schema = "uint32 height\nuint32 width\n";
  ChannelInfo status;
  status.topic = "/status";
  status.encoding = "json";
  status.schema_name = "Status";
  status.schema_encoding = "jsonschema";
  const json advertise = json::parse(EncodeAdvertise({{3, image}, {7, status}}));
  EXPECT_EQ(advertise["op"], "advertise");
  ASSERT_EQ(advertise["channels"].size(), 2u);
  const json& first = advertise["channels"][0];
  EXPECT_EQ(first["id"], 3);
  EXPECT_EQ(first["topic"], "/camera/left/image_raw");
  EXPECT_EQ(first["encoding"], "cdr");
  EXPECT_EQ(first["schemaName"], "sensor_msgs/msg/Image");
  EXPECT_EQ(first["schema"], "uint32 height\nuint32 width\n");
  EXPECT_EQ(first["schemaEncoding"], "ros2msg");
  EXPECT_EQ(advertise["channels"][1]["id"], 7);
  EXPECT_EQ(advertise["channels"][1]["encoding"], "json");
  EXPECT_EQ(advertise["channels"][1]["schemaEncoding"], "jsonschema");
}

TEST(ServerMessages, AdvertiseOfNoChannelsHasAnEmptyArray) {
  const json advertise = json::parse(EncodeAdvertise({}));
  EXPECT_TRUE(advertise["channels"].is_array());
  EXPECT_TRUE(advertise["channels"].empty());
}

TEST(ServerMessages, UnadvertiseAndStatus) {
  EXPECT_EQ(json::parse(EncodeUnadvertise({1, 2})), json::parse(R"({"op":"unadvertise","channelIds":[1,2]})"));
  EXPECT_EQ(json::parse(EncodeStatus(StatusLevel::kWarning, "careful")),
            json::parse(R"({"op":"status","level":1,"message":"careful"})"));
  EXPECT_EQ(json::parse(EncodeStatus(StatusLevel::kError, "bad"))["level"], 2);
}

TEST(ServerMessages, StatusQuotingInvalidUtf8StillEncodes) {
  const json status = json::parse(EncodeStatus(StatusLevel::kError, std::string("bad \xff byte")));
  EXPECT_EQ(status["op"], "status");
}

TEST(ServerMessages, MessageDataHeaderIsOpcodeSubscriptionAndTimeLittleEndian) {
  const std::string header = EncodeMessageDataHeader(0x04030201u, 0x0C0B0A0908070605ull);
  const std::vector<std::uint8_t> expected = {0x01, 0x01, 0x02, 0x03, 0x04, 0x05, 0x06,
                                              0x07, 0x08, 0x09, 0x0A, 0x0B, 0x0C};
  EXPECT_EQ(header.size(), kMessageDataHeaderBytes);
  EXPECT_EQ(Bytes(header), expected);
}

TEST(ServerMessages, TimeFrameIsOpcodeAndTimeLittleEndian) {
  const std::vector<std::uint8_t> expected = {0x02, 0xEF, 0xCD, 0xAB, 0x89, 0x67, 0x45, 0x23, 0x01};
  EXPECT_EQ(Bytes(EncodeTime(0x0123456789ABCDEFull)), expected);
  EXPECT_EQ(EncodeTime(0).size(), kTimeFrameBytes);
}

TEST(WebSocketFrameHeader, UsesTheShortestLengthForm) {
  EXPECT_EQ(Bytes(EncodeWebSocketFrameHeader(true, 5)), (std::vector<std::uint8_t>{0x81, 5}));
  EXPECT_EQ(Bytes(EncodeWebSocketFrameHeader(false, 125)), (std::vector<std::uint8_t>{0x82, 125}));
  EXPECT_EQ(Bytes(EncodeWebSocketFrameHeader(false, 126)), (std::vector<std::uint8_t>{0x82, 126, 0x00, 126}));
  EXPECT_EQ(Bytes(EncodeWebSocketFrameHeader(false, 0xFFFF)), (std::vector<std::uint8_t>{0x82, 126, 0xFF, 0xFF}));
  EXPECT_EQ(Bytes(EncodeWebSocketFrameHeader(false, 0x10000)),
            (std::vector<std::uint8_t>{0x82, 127, 0, 0, 0, 0, 0, 0x01, 0x00, 0x00}));
  EXPECT_EQ(Bytes(EncodeWebSocketFrameHeader(false, 921'613)),
            (std::vector<std::uint8_t>{0x82, 127, 0, 0, 0, 0, 0, 0x0E, 0x10, 0x0D}));
}

TEST(ClientRequests, ParsesSubscribe) {
  const TextRequest request =
      ParseTextMessage(R"({"op":"subscribe","subscriptions":[{"id":0,"channelId":3},{"id":1,"channelId":5}]})");
  const auto* subscribe = std::get_if<Subscribe>(&request);
  ASSERT_NE(subscribe, nullptr);
  ASSERT_EQ(subscribe->subscriptions.size(), 2u);
  EXPECT_EQ(subscribe->subscriptions[0].id, 0u);
  EXPECT_EQ(subscribe->subscriptions[0].channel_id, 3u);
  EXPECT_EQ(subscribe->subscriptions[1].id, 1u);
  EXPECT_EQ(subscribe->subscriptions[1].channel_id, 5u);
}

TEST(ClientRequests, ParsesUnsubscribeAdvertiseAndUnadvertise) {
  const TextRequest unsubscribe = ParseTextMessage(R"({"op":"unsubscribe","subscriptionIds":[0,4294967295]})");
  ASSERT_TRUE(std::holds_alternative<Unsubscribe>(unsubscribe));
  EXPECT_EQ(std::get<Unsubscribe>(unsubscribe).subscription_ids, (std::vector<SubscriptionId>{0, 4294967295u}));

  const TextRequest advertise = ParseTextMessage(
      R"({"op":"advertise","channels":[{"id":2,"topic":"/goal","encoding":"cdr","schemaName":"geometry_msgs/msg/PoseStamped","schema":"..."}]})");
  ASSERT_TRUE(std::holds_alternative<ClientAdvertise>(advertise));
  const ClientChannel& channel = std::get<ClientAdvertise>(advertise).channels.at(0);
  EXPECT_EQ(channel.id, 2u);
  EXPECT_EQ(channel.topic, "/goal");
  EXPECT_EQ(channel.encoding, "cdr");
  EXPECT_EQ(channel.schema_name, "geometry_msgs/msg/PoseStamped");

  const TextRequest unadvertise = ParseTextMessage(R"({"op":"unadvertise","channelIds":[2]})");
  ASSERT_TRUE(std::holds_alternative<ClientUnadvertise>(unadvertise));
  EXPECT_EQ(std::get<ClientUnadvertise>(unadvertise).channel_ids, (std::vector<ClientChannelId>{2}));
}

TEST(ClientRequests, IgnoresExtraFields) {
  EXPECT_TRUE(std::holds_alternative<Subscribe>(
      ParseTextMessage(R"({"op":"subscribe","extra":1,"subscriptions":[{"id":0,"channelId":3,"x":"y"}]})")));
}

TEST(ClientRequests, NamesEveryMalformedTextMessage) {
  struct Case {
    const char* text;
    ParseErrorKind kind;
    const char* where;  ///< what the message must mention
  };
  const Case cases[] = {
      {"{\"op\":", ParseErrorKind::kInvalidJson, "byte"},
      {"", ParseErrorKind::kInvalidJson, "invalid JSON"},
      {"[1,2]", ParseErrorKind::kNotAnObject, "object"},
      {"{\"subscriptions\":[]}", ParseErrorKind::kMissingOp, "op"},
      {"{\"op\":3}", ParseErrorKind::kMissingOp, "op"},
      {"{\"op\":\"dance\"}", ParseErrorKind::kUnknownOp, "dance"},
      {"{\"op\":\"getParameters\",\"parameterNames\":[]}", ParseErrorKind::kUnsupportedOp, "parameters"},
      {"{\"op\":\"subscribeConnectionGraph\"}", ParseErrorKind::kUnsupportedOp, "connectionGraph"},
      {"{\"op\":\"fetchAsset\",\"uri\":\"x\",\"requestId\":1}", ParseErrorKind::kUnsupportedOp, "assets"},
      {"{\"op\":\"subscribe\"}", ParseErrorKind::kMissingField, "subscribe.subscriptions"},
      {"{\"op\":\"subscribe\",\"subscriptions\":{}}", ParseErrorKind::kWrongType, "subscribe.subscriptions"},
      {"{\"op\":\"subscribe\",\"subscriptions\":[{\"id\":1,\"channelId\":2},3]}", ParseErrorKind::kWrongType,
       "subscribe.subscriptions[1]"},
      {"{\"op\":\"subscribe\",\"subscriptions\":[{\"id\":1}]}", ParseErrorKind::kMissingField,
       "subscribe.subscriptions[0].channelId"},
      {"{\"op\":\"subscribe\",\"subscriptions\":[{\"id\":-1,\"channelId\":2}]}", ParseErrorKind::kWrongType,
       "subscribe.subscriptions[0].id"},
      {"{\"op\":\"subscribe\",\"subscriptions\":[{\"id\":1.5,\"channelId\":2}]}", ParseErrorKind::kWrongType,
       "subscribe.subscriptions[0].id"},
      {"{\"op\":\"subscribe\",\"subscriptions\":[{\"id\":\"1\",\"channelId\":2}]}", ParseErrorKind::kWrongType,
       "subscribe.subscriptions[0].id"},
      {"{\"op\":\"subscribe\",\"subscriptions\":[{\"id\":4294967296,\"channelId\":2}]}", ParseErrorKind::kWrongType,
       "subscribe.subscriptions[0].id"},
      {"{\"op\":\"unsubscribe\"}", ParseErrorKind::kMissingField, "unsubscribe.subscriptionIds"},
      {"{\"op\":\"unsubscribe\",\"subscriptionIds\":[1,\"2\"]}", ParseErrorKind::kWrongType,
       "unsubscribe.subscriptionIds[1]"},
      {"{\"op\":\"advertise\",\"channels\":[{\"id\":1,\"topic\":\"/a\",\"encoding\":\"cdr\"}]}",
       ParseErrorKind::kMissingField, "advertise.channels[0].schemaName"},
      {"{\"op\":\"advertise\",\"channels\":[{\"id\":1,\"topic\":5,\"encoding\":\"cdr\",\"schemaName\":\"x\"}]}",
       ParseErrorKind::kWrongType, "advertise.channels[0].topic"},
      {"{\"op\":\"unadvertise\",\"channelIds\":null}", ParseErrorKind::kWrongType, "unadvertise.channelIds"},
  };
  for (const Case& c : cases) {
    const ParseError error = TextError(c.text);
    EXPECT_EQ(error.kind, c.kind) << c.text << ": " << ParseErrorName(error.kind) << " " << error.message;
    EXPECT_NE(error.message.find(c.where), std::string::npos) << c.text << ": " << error.message;
  }
}

TEST(ClientRequests, ParsesClientMessageData) {
  const std::vector<std::uint8_t> data = {0x01, 0x02, 0x01, 0x00, 0x00, 0xAA, 0xBB};
  const BinaryRequest request = ParseBinaryMessage(data.data(), data.size());
  const auto* message = std::get_if<ClientMessageData>(&request);
  ASSERT_NE(message, nullptr);
  EXPECT_EQ(message->channel_id, 0x0102u);
  ASSERT_EQ(message->payload_bytes, 2u);
  EXPECT_EQ(message->payload, data.data() + 5);
}

TEST(ClientRequests, AcceptsClientMessageDataWithAnEmptyPayload) {
  const std::vector<std::uint8_t> data = {0x01, 0x07, 0x00, 0x00, 0x00};
  const BinaryRequest request = ParseBinaryMessage(data.data(), data.size());
  ASSERT_TRUE(std::holds_alternative<ClientMessageData>(request));
  EXPECT_EQ(std::get<ClientMessageData>(request).payload_bytes, 0u);
}

TEST(ClientRequests, NamesEveryMalformedBinaryMessage) {
  EXPECT_EQ(BinaryError({}).kind, ParseErrorKind::kEmptyBinary);
  const ParseError truncated = BinaryError({0x01, 0x02, 0x00});
  EXPECT_EQ(truncated.kind, ParseErrorKind::kTruncatedBinary);
  EXPECT_NE(truncated.message.find("3 bytes"), std::string::npos) << truncated.message;
  const ParseError service = BinaryError({0x02, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0});
  EXPECT_EQ(service.kind, ParseErrorKind::kUnsupportedBinaryOpcode);
  EXPECT_NE(service.message.find("services"), std::string::npos) << service.message;
  const ParseError unknown = BinaryError({0x7F, 1, 2, 3});
  EXPECT_EQ(unknown.kind, ParseErrorKind::kUnknownBinaryOpcode);
  EXPECT_NE(unknown.message.find("0x7f"), std::string::npos) << unknown.message;
}

TEST(ClientRequests, UnsupportedFeaturesAreWarningsAndTheRestErrors) {
  EXPECT_EQ(LevelOf(ParseErrorKind::kUnsupportedOp), StatusLevel::kWarning);
  EXPECT_EQ(LevelOf(ParseErrorKind::kUnsupportedBinaryOpcode), StatusLevel::kWarning);
  EXPECT_EQ(LevelOf(ParseErrorKind::kInvalidJson), StatusLevel::kError);
  EXPECT_EQ(LevelOf(ParseErrorKind::kTruncatedBinary), StatusLevel::kError);
  EXPECT_STREQ(ParseErrorName(ParseErrorKind::kUnknownBinaryOpcode), "unknown_binary_opcode");
}

}  // namespace
}  // namespace nextview::foxglove::protocol
