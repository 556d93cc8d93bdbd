#pragma once
/// @file
/// The Foxglove WebSocket protocol's messages (https://github.com/foxglove/ws-protocol,
/// docs/spec.md) as plain values: what the server sends, encoded; what a client sends, parsed,
/// with a named error for every malformed input. No sockets, no JSON types in this header.
/// Plain C++17 (ws_server.cpp includes it).

#include "components/foxglove_bridge/ws_server.hpp"

#include <array>
#include <cstddef>
#include <cstdint>
#include <map>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

namespace nextview::foxglove::protocol {

inline constexpr const char* kSubprotocolV1 = "foxglove.websocket.v1";
inline constexpr const char* kSubprotocolSdkV1 = "foxglove.sdk.v1";

/// The subprotocol to select from those a client offered, in the client's order of
/// preference; empty when it offered neither (the handshake is then refused).
std::string SelectSubprotocol(const std::vector<std::string>& offered);

using SubscriptionId = std::uint32_t;
using ClientChannelId = std::uint32_t;

// ---- Server to client ----

struct ServerInfo {
  std::string name;
  std::vector<std::string> capabilities;  ///< "clientPublish", "time"
  std::vector<std::string> supported_encodings;
  std::string session_id;
};
std::string EncodeServerInfo(const ServerInfo& info);
std::string EncodeAdvertise(const std::map<ChannelId, ChannelInfo>& channels);
std::string EncodeUnadvertise(const std::vector<ChannelId>& channel_ids);

enum class StatusLevel : std::uint8_t { kInfo = 0, kWarning = 1, kError = 2 };
std::string EncodeStatus(StatusLevel level, std::string_view message);

enum class BinaryOpcode : std::uint8_t { kMessageData = 0x01, kTime = 0x02 };
inline constexpr std::size_t kMessageDataHeaderBytes = 1 + 4 + 8;
inline constexpr std::size_t kTimeFrameBytes = 1 + 8;
/// Opcode, subscription id and log time, little-endian; the payload follows.
std::string EncodeMessageDataHeader(SubscriptionId subscription, std::uint64_t log_time_ns);
std::string EncodeTime(std::uint64_t time_ns);

/// RFC 6455 frame header of an unmasked, final, server-to-client frame of `payload_bytes`
/// (text when `text`, else binary): 2, 4 or 10 bytes. The server prepares frames itself so that
/// a sample is copied once into the socket layer instead of twice.
std::string EncodeWebSocketFrameHeader(bool text, std::uint64_t payload_bytes);

// ---- Client to server ----

struct Subscription {
  SubscriptionId id{0};
  ChannelId channel_id{0};
};
struct Subscribe {
  std::vector<Subscription> subscriptions;
};
struct Unsubscribe {
  std::vector<SubscriptionId> subscription_ids;
};
struct ClientChannel {
  ClientChannelId id{0};
  std::string topic;
  std::string encoding;
  std::string schema_name;
};
struct ClientAdvertise {
  std::vector<ClientChannel> channels;
};
struct ClientUnadvertise {
  std::vector<ClientChannelId> channel_ids;
};
/// A client's binary message data; `payload` points into the parsed buffer.
struct ClientMessageData {
  ClientChannelId channel_id{0};
  const std::uint8_t* payload{nullptr};
  std::size_t payload_bytes{0};
};

enum class ParseErrorKind : std::uint8_t {
  kInvalidJson,              ///< not JSON at all
  kNotAnObject,              ///< JSON, but not an object
  kMissingOp,                ///< no string "op"
  kUnknownOp,                ///< an op the protocol does not have
  kUnsupportedOp,            ///< an op of a capability this server does not offer
  kMissingField,             ///< a required field is absent
  kWrongType,                ///< a field has the wrong type or is out of range
  kEmptyBinary,              ///< a binary message without even an opcode
  kTruncatedBinary,          ///< shorter than its opcode's fixed fields
  kUnknownBinaryOpcode,      ///< an opcode the protocol does not have
  kUnsupportedBinaryOpcode,  ///< an opcode of a capability this server does not offer
};
/// "invalid_json", "unknown_op", ...
const char* ParseErrorName(ParseErrorKind kind);

struct ParseError {
  ParseErrorKind kind{ParseErrorKind::kInvalidJson};
  std::string message;  ///< what is wrong and where, for the client's status message
};
/// Unsupported ops and opcodes are warnings (the client asked for a feature this server lacks),
/// the rest errors.
StatusLevel LevelOf(ParseErrorKind kind);

using TextRequest = std::variant<Subscribe, Unsubscribe, ClientAdvertise, ClientUnadvertise, ParseError>;
/// A client's text message. Extra fields are ignored, as the spec allows.
TextRequest ParseTextMessage(std::string_view text);

using BinaryRequest = std::variant<ClientMessageData, ParseError>;
/// A client's binary message; the result points into `data`.
BinaryRequest ParseBinaryMessage(const std::uint8_t* data, std::size_t size);

}  // namespace nextview::foxglove::protocol
