#include "components/foxglove_bridge/protocol.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdio>
#include <limits>
#include <utility>

namespace nextview::foxglove::protocol {
namespace {

using nlohmann::json;

/// Unwinds a parse to its top, where it becomes the returned ParseError.
struct Failure {
  ParseErrorKind kind;
  std::string message;
};

void AppendLittleEndian(std::string& out, std::uint64_t value, int bytes) {
  for (int i = 0; i < bytes; ++i) out.push_back(static_cast<char>((value >> (8 * i)) & 0xFFu));
}

std::uint64_t ReadLittleEndian(const std::uint8_t* data, int bytes) {
  std::uint64_t value = 0;
  for (int i = 0; i < bytes; ++i) value |= static_cast<std::uint64_t>(data[i]) << (8 * i);
  return value;
}

/// A value as an error message quotes it: a number as written, anything else by its type (a
/// client's deeply nested array would overflow the stack of a recursive dump()).
std::string Describe(const json& value) {
  if (value.is_number()) return value.dump();
  return std::string("a JSON ") + value.type_name();
}

/// Entries a request's array may hold: more is not a viewer but an attack, and each bad entry
/// would cost an error status.
constexpr std::size_t kMaxIdsPerRequest = 10000;

const json& Field(const json& object, const char* name, const std::string& where) {
  const auto it = object.find(name);
  if (it == object.end()) throw Failure{ParseErrorKind::kMissingField, where + "." + name + " is missing"};
  return *it;
}

std::uint32_t U32Field(const json& object, const char* name, const std::string& where) {
  const json& value = Field(object, name, where);
  // nlohmann parses every non-negative integer literal as number_unsigned.
  if (!value.is_number_unsigned() || value.get<std::uint64_t>() > std::numeric_limits<std::uint32_t>::max()) {
    throw Failure{ParseErrorKind::kWrongType,
                  where + "." + name + " must be an unsigned 32-bit integer, not " + Describe(value)};
  }
  return value.get<std::uint32_t>();
}

std::string StringField(const json& object, const char* name, const std::string& where) {
  const json& value = Field(object, name, where);
  if (!value.is_string()) throw Failure{ParseErrorKind::kWrongType, where + "." + name + " must be a string"};
  return value.get<std::string>();
}

const json& ArrayField(const json& object, const char* name, const std::string& where) {
  const json& value = Field(object, name, where);
  if (!value.is_array()) throw Failure{ParseErrorKind::kWrongType, where + "." + name + " must be an array"};
  if (value.size() > kMaxIdsPerRequest)
    throw Failure{ParseErrorKind::kWrongType, where + "." + name + " holds " + std::to_string(value.size()) +
                                                  " entries, more than " + std::to_string(kMaxIdsPerRequest)};
  return value;
}

const json& ObjectElement(const json& array, std::size_t i, const std::string& where) {
  if (!array[i].is_object()) {
    throw Failure{ParseErrorKind::kWrongType, where + "[" + std::to_string(i) + "] must be an object"};
  }
  return array[i];
}

std::vector<std::uint32_t> U32Array(const json& object, const char* name, const std::string& op) {
  const json& array = ArrayField(object, name, op);
  std::vector<std::uint32_t> ids;
  for (std::size_t i = 0; i < array.size(); ++i) {
    const json& value = array[i];
    if (!value.is_number_unsigned() || value.get<std::uint64_t>() > std::numeric_limits<std::uint32_t>::max()) {
      throw Failure{ParseErrorKind::kWrongType, op + "." + name + "[" + std::to_string(i) +
                                                    "] must be an unsigned 32-bit integer, not " + Describe(value)};
    }
    ids.push_back(value.get<std::uint32_t>());
  }
  return ids;
}

Subscribe ParseSubscribe(const json& message) {
  const std::string where = "subscribe.subscriptions";
  const json& array = ArrayField(message, "subscriptions", "subscribe");
  Subscribe subscribe;
  for (std::size_t i = 0; i < array.size(); ++i) {
    const std::string element = where + "[" + std::to_string(i) + "]";
    const json& entry = ObjectElement(array, i, where);
    subscribe.subscriptions.push_back({U32Field(entry, "id", element), U32Field(entry, "channelId", element)});
  }
  return subscribe;
}

ClientAdvertise ParseClientAdvertise(const json& message) {
  const std::string where = "advertise.channels";
  const json& array = ArrayField(message, "channels", "advertise");
  ClientAdvertise advertise;
  for (std::size_t i = 0; i < array.size(); ++i) {
    const std::string element = where + "[" + std::to_string(i) + "]";
    const json& entry = ObjectElement(array, i, where);
    advertise.channels.push_back({U32Field(entry, "id", element), StringField(entry, "topic", element),
                                  StringField(entry, "encoding", element), StringField(entry, "schemaName", element)});
  }
  return advertise;
}

/// Ops of the protocol that need a capability this server never offers, with that capability.
const char* MissingCapabilityOf(const std::string& op) {
  static const std::map<std::string, const char*> kOps = {
      {"getParameters", "parameters"},
      {"setParameters", "parameters"},
      {"subscribeParameterUpdates", "parametersSubscribe"},
      {"unsubscribeParameterUpdates", "parametersSubscribe"},
      {"subscribeConnectionGraph", "connectionGraph"},
      {"unsubscribeConnectionGraph", "connectionGraph"},
      {"fetchAsset", "assets"},
  };
  const auto it = kOps.find(op);
  return it == kOps.end() ? nullptr : it->second;
}

TextRequest ParseOp(const json& message) {
  const auto op_field = message.find("op");
  if (op_field == message.end() || !op_field->is_string()) {
    throw Failure{ParseErrorKind::kMissingOp, "the message has no string field \"op\""};
  }
  const std::string op = op_field->get<std::string>();
  if (op == "subscribe") return ParseSubscribe(message);
  if (op == "unsubscribe") return Unsubscribe{U32Array(message, "subscriptionIds", op)};
  if (op == "advertise") return ParseClientAdvertise(message);
  if (op == "unadvertise") return ClientUnadvertise{U32Array(message, "channelIds", op)};
  if (const char* capability = MissingCapabilityOf(op)) {
    throw Failure{ParseErrorKind::kUnsupportedOp,
                  "op \"" + op + "\" needs capability \"" + capability + "\", which this server does not offer"};
  }
  throw Failure{ParseErrorKind::kUnknownOp, "unknown op \"" + op + "\""};
}

}  // namespace

std::string SelectSubprotocol(const std::vector<std::string>& offered) {
  const auto it = std::find_if(offered.begin(), offered.end(), [](const std::string& name) {
    return name == kSubprotocolV1 || name == kSubprotocolSdkV1;
  });
  return it == offered.end() ? std::string{} : *it;
}

std::string EncodeServerInfo(const ServerInfo& info) {
  return json{{"op", "serverInfo"},
              {"name", info.name},
              {"capabilities", info.capabilities},
              {"supportedEncodings", info.supported_encodings},
              {"metadata", json::object()},
              {"sessionId", info.session_id}}
      .dump();
}

std::string EncodeAdvertise(const std::map<ChannelId, ChannelInfo>& channels) {
  json array = json::array();
  for (const auto& [id, channel] : channels) {
    array.push_back({{"id", id},
                     {"topic", channel.topic},
                     {"encoding", channel.encoding},
                     {"schemaName", channel.schema_name},
                     {"schema", channel.schema},
                     {"schemaEncoding", channel.schema_encoding}});
  }
  // A foreign DDS peer's topic name may not be UTF-8: replaced, not thrown.
  return json{{"op", "advertise"}, {"channels", std::move(array)}}.dump(-1, ' ', false, json::error_handler_t::replace);
}

std::string EncodeUnadvertise(const std::vector<ChannelId>& channel_ids) {
  return json{{"op", "unadvertise"}, {"channelIds", channel_ids}}.dump();
}

std::string EncodeStatus(StatusLevel level, std::string_view message) {
  // Replacement of invalid UTF-8 keeps a client's garbage quoted back from making dump() throw.
  return json{{"op", "status"}, {"level", static_cast<int>(level)}, {"message", std::string(message)}}.dump(
      -1, ' ', false, json::error_handler_t::replace);
}

std::string EncodeMessageDataHeader(SubscriptionId subscription, std::uint64_t log_time_ns) {
  std::string header;
  header.reserve(kMessageDataHeaderBytes);
  header.push_back(static_cast<char>(BinaryOpcode::kMessageData));
  AppendLittleEndian(header, subscription, 4);
  AppendLittleEndian(header, log_time_ns, 8);
  return header;
}

std::string EncodeTime(std::uint64_t time_ns) {
  std::string frame;
  frame.reserve(kTimeFrameBytes);
  frame.push_back(static_cast<char>(BinaryOpcode::kTime));
  AppendLittleEndian(frame, time_ns, 8);
  return frame;
}

std::string EncodeWebSocketFrameHeader(bool text, std::uint64_t payload_bytes) {
  constexpr unsigned kFin = 0x80;
  constexpr unsigned kText = 0x1;
  constexpr unsigned kBinary = 0x2;
  std::string header;
  header.push_back(static_cast<char>(kFin | (text ? kText : kBinary)));
  const auto big_endian = [&header](std::uint64_t value, int bytes) {
    for (int i = bytes - 1; i >= 0; --i) header.push_back(static_cast<char>((value >> (8 * i)) & 0xFFu));
  };
  if (payload_bytes < 126) {
    header.push_back(static_cast<char>(payload_bytes));
  } else if (payload_bytes <= 0xFFFF) {
    header.push_back(static_cast<char>(126));
    big_endian(payload_bytes, 2);
  } else {
    header.push_back(static_cast<char>(127));
    big_endian(payload_bytes, 8);
  }
  return header;
}

const char* ParseErrorName(ParseErrorKind kind) {
  switch (kind) {
    case ParseErrorKind::kInvalidJson:
      return "invalid_json";
    case ParseErrorKind::kNotAnObject:
      return "not_an_object";
    case ParseErrorKind::kMissingOp:
      return "missing_op";
    case ParseErrorKind::kUnknownOp:
      return "unknown_op";
    case ParseErrorKind::kUnsupportedOp:
      return "unsupported_op";
    case ParseErrorKind::kMissingField:
      return "missing_field";
    case ParseErrorKind::kWrongType:
      return "wrong_type";
    case ParseErrorKind::kEmptyBinary:
      return "empty_binary";
    case ParseErrorKind::kTruncatedBinary:
      return "truncated_binary";
    case ParseErrorKind::kUnknownBinaryOpcode:
      return "unknown_binary_opcode";
    case ParseErrorKind::kUnsupportedBinaryOpcode:
      return "unsupported_binary_opcode";
  }
  return "unknown";
}

StatusLevel LevelOf(ParseErrorKind kind) {
  return kind == ParseErrorKind::kUnsupportedOp || kind == ParseErrorKind::kUnsupportedBinaryOpcode
             ? StatusLevel::kWarning
             : StatusLevel::kError;
}

TextRequest ParseTextMessage(std::string_view text) {
  json message;
  try {
    message = json::parse(text.begin(), text.end());
  } catch (const json::parse_error& e) {
    return ParseError{ParseErrorKind::kInvalidJson, "invalid JSON at byte " + std::to_string(e.byte)};
  } catch (const json::exception& e) {  // e.g. a number out of range (1e400)
    return ParseError{ParseErrorKind::kInvalidJson, std::string("invalid JSON: ") + e.what()};
  }
  if (!message.is_object()) return ParseError{ParseErrorKind::kNotAnObject, "the message is not a JSON object"};
  try {
    return ParseOp(message);
  } catch (Failure& failure) {
    return ParseError{failure.kind, std::move(failure.message)};
  } catch (const json::exception& e) {
    return ParseError{ParseErrorKind::kWrongType, std::string("unreadable request: ") + e.what()};
  }
}

BinaryRequest ParseBinaryMessage(const std::uint8_t* data, std::size_t size) {
  constexpr std::uint8_t kClientMessageData = 0x01;
  constexpr std::uint8_t kServiceCallRequest = 0x02;
  constexpr std::size_t kMessageDataFixedBytes = 1 + 4;
  if (size == 0) return ParseError{ParseErrorKind::kEmptyBinary, "empty binary message (no opcode)"};
  const std::uint8_t opcode = data[0];
  if (opcode == kClientMessageData) {
    if (size < kMessageDataFixedBytes) {
      return ParseError{ParseErrorKind::kTruncatedBinary, "binary message data (opcode 0x01) of " +
                                                              std::to_string(size) +
                                                              " bytes, shorter than opcode and channel id (5)"};
    }
    return ClientMessageData{static_cast<ClientChannelId>(ReadLittleEndian(data + 1, 4)), data + kMessageDataFixedBytes,
                             size - kMessageDataFixedBytes};
  }
  if (opcode == kServiceCallRequest) {
    return ParseError{ParseErrorKind::kUnsupportedBinaryOpcode,
                      "service call request (opcode 0x02) needs capability \"services\", which this server does "
                      "not offer"};
  }
  char hex[8];
  std::snprintf(hex, sizeof hex, "0x%02x", opcode);
  return ParseError{ParseErrorKind::kUnknownBinaryOpcode, std::string("unknown binary opcode ") + hex};
}

}  // namespace nextview::foxglove::protocol
