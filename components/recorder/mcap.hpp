#pragma once
/// @file
/// MCAP files (https://mcap.dev/spec), written and read without DDS: chunked, optionally zstd
/// or lz4 compressed, with message indexes, chunk indexes, statistics and summary offsets, so
/// Foxglove, rosbag2 and the mcap CLI read them. Used with the ROS 2 profile: schema encoding
/// "ros2msg", message encoding "cdr".

#include <cstdint>
#include <fstream>
#include <functional>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace nextview::recorder {

/// A file that is not valid MCAP, or an I/O failure; names the file and what is wrong.
class McapError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

enum class Compression { kNone, kZstd, kLz4 };
/// "none", "zstd", "lz4" <-> Compression. @throws std::invalid_argument for other names.
Compression ParseCompression(const std::string& name);
std::string CompressionName(Compression compression);

struct McapSchema {
  std::uint16_t id = 0;
  std::string name;      ///< e.g. sensor_msgs/msg/Image
  std::string encoding;  ///< ros2msg
  std::string data;      ///< the complete .msg text, dependencies included
};

struct McapChannel {
  std::uint16_t id = 0;
  std::uint16_t schema_id = 0;
  std::string topic;             ///< ROS 2 name, e.g. /camera/left/image_raw
  std::string message_encoding;  ///< cdr
  std::map<std::string, std::string> metadata;
};

struct McapMessage {
  std::uint16_t channel_id = 0;
  std::uint32_t sequence = 0;
  std::uint64_t log_time_ns = 0;      ///< reception time
  std::uint64_t publish_time_ns = 0;  ///< source timestamp
  std::vector<std::uint8_t> data;
};

/// Writes an MCAP file. Not thread-safe: one writer thread. Each chunk is written whole once
/// full, so a killed process leaves a file readable up to its last complete chunk.
class McapWriter {
 public:
  struct Options {
    Compression compression = Compression::kZstd;
    std::size_t chunk_size_bytes = 4 << 20;  ///< uncompressed bytes per chunk
    std::string profile = "ros2";
    std::string library = "nextview";
  };
  /// @throws McapError when the file cannot be created.
  McapWriter(const std::string& path, const Options& options);
  /// Finishes the file (Close()) if not done yet; errors are swallowed here.
  ~McapWriter();
  McapWriter(const McapWriter&) = delete;
  McapWriter& operator=(const McapWriter&) = delete;

  /// @return the schema id (assigned from 1).
  std::uint16_t AddSchema(const std::string& name, const std::string& encoding, const std::string& data);
  /// @return the channel id (assigned from 0).
  std::uint16_t AddChannel(std::uint16_t schema_id, const std::string& topic, const std::string& message_encoding,
                           const std::map<std::string, std::string>& metadata);
  void Write(const McapMessage& message);
  /// Writes the last chunk, the summary and the footer. @throws McapError on I/O failure.
  void Close();

  std::uint64_t message_count() const { return message_count_; }

 private:
  void FlushChunk();
  void Emit(const std::vector<std::uint8_t>& bytes);

  std::string path_;
  Options options_;
  std::ofstream out_;
  std::uint64_t offset_ = 0;
  std::uint32_t data_crc_ = 0;
  bool closed_ = false;
  std::vector<McapSchema> schemas_;
  std::vector<McapChannel> channels_;
  // the open chunk
  std::vector<std::uint8_t> chunk_;
  std::uint64_t chunk_start_ns_ = 0, chunk_end_ns_ = 0;
  std::map<std::uint16_t, std::vector<std::pair<std::uint64_t, std::uint64_t>>> chunk_index_entries_;
  // summary
  std::vector<std::vector<std::uint8_t>> chunk_indexes_;
  std::map<std::uint16_t, std::uint64_t> channel_message_counts_;
  std::uint64_t message_count_ = 0, message_start_ns_ = 0, message_end_ns_ = 0;
  std::uint32_t chunk_count_ = 0;
};

/// Reads an MCAP file front to back (schemas, channels, messages in chunks), as a replay needs.
/// A truncated file yields everything before the damage and then reports it.
class McapReader {
 public:
  /// @throws McapError when the file is missing or does not start with the MCAP magic.
  explicit McapReader(const std::string& path);

  /// Calls the handlers in file order. @return true when the file ended properly (footer and
  /// magic), false when it was cut short (everything complete before the cut was delivered).
  /// @throws McapError for malformed records (bad lengths, CRC mismatch, unknown compression).
  bool ReadAll(const std::function<void(const McapSchema&)>& on_schema,
               const std::function<void(const McapChannel&)>& on_channel,
               const std::function<void(const McapMessage&)>& on_message);

 private:
  std::string path_;
  std::vector<std::uint8_t> bytes_;
};

/// CRC-32 (IEEE 802.3, as zlib), continuing from `crc`.
std::uint32_t Crc32(const std::uint8_t* data, std::size_t size, std::uint32_t crc = 0);

}  // namespace nextview::recorder
