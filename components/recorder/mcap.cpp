#include "components/recorder/mcap.hpp"

#include <lz4frame.h>
#include <zstd.h>

#include <array>
#include <cstring>
#include <filesystem>

namespace nextview::recorder {
namespace {

constexpr std::uint8_t kMagic[8] = {0x89, 'M', 'C', 'A', 'P', '0', '\r', '\n'};
enum Opcode : std::uint8_t {
  kHeader = 0x01,
  kFooter = 0x02,
  kSchema = 0x03,
  kChannel = 0x04,
  kMessage = 0x05,
  kChunk = 0x06,
  kMessageIndex = 0x07,
  kChunkIndex = 0x08,
  kStatistics = 0x0B,
  kSummaryOffset = 0x0E,
  kDataEnd = 0x0F,
};

/// Little-endian record builder.
class Bytes {
 public:
  template <class T>
  void Int(T value) {
    for (std::size_t i = 0; i < sizeof(T); ++i)
      data.push_back(static_cast<std::uint8_t>(static_cast<std::uint64_t>(value) >> (8 * i)));
  }
  void Raw(const void* p, std::size_t n) {
    const auto* b = static_cast<const std::uint8_t*>(p);
    data.insert(data.end(), b, b + n);
  }
  void Str(const std::string& s) {
    Int<std::uint32_t>(static_cast<std::uint32_t>(s.size()));
    Raw(s.data(), s.size());
  }
  void StrMap(const std::map<std::string, std::string>& m) {
    Bytes body;
    for (const auto& [k, v] : m) {
      body.Str(k);
      body.Str(v);
    }
    Int<std::uint32_t>(static_cast<std::uint32_t>(body.data.size()));
    Raw(body.data.data(), body.data.size());
  }
  std::vector<std::uint8_t> data;
};

std::vector<std::uint8_t> Record(Opcode op, const Bytes& content) {
  Bytes r;
  r.Int<std::uint8_t>(op);
  r.Int<std::uint64_t>(content.data.size());
  r.Raw(content.data.data(), content.data.size());
  return r.data;
}

Bytes SchemaContent(const McapSchema& s) {
  Bytes b;
  b.Int<std::uint16_t>(s.id);
  b.Str(s.name);
  b.Str(s.encoding);
  b.Int<std::uint32_t>(static_cast<std::uint32_t>(s.data.size()));
  b.Raw(s.data.data(), s.data.size());
  return b;
}

Bytes ChannelContent(const McapChannel& c) {
  Bytes b;
  b.Int<std::uint16_t>(c.id);
  b.Int<std::uint16_t>(c.schema_id);
  b.Str(c.topic);
  b.Str(c.message_encoding);
  b.StrMap(c.metadata);
  return b;
}

std::vector<std::uint8_t> Compress(Compression compression, const std::vector<std::uint8_t>& in) {
  std::vector<std::uint8_t> out;
  if (compression == Compression::kZstd) {
    out.resize(ZSTD_compressBound(in.size()));
    const std::size_t n = ZSTD_compress(out.data(), out.size(), in.data(), in.size(), 1);
    if (ZSTD_isError(n)) throw McapError(std::string("zstd: ") + ZSTD_getErrorName(n));
    out.resize(n);
  } else if (compression == Compression::kLz4) {
    out.resize(LZ4F_compressFrameBound(in.size(), nullptr));
    const std::size_t n = LZ4F_compressFrame(out.data(), out.size(), in.data(), in.size(), nullptr);
    if (LZ4F_isError(n)) throw McapError(std::string("lz4: ") + LZ4F_getErrorName(n));
    out.resize(n);
  } else {
    out = in;
  }
  return out;
}

std::vector<std::uint8_t> Decompress(const std::string& compression, const std::uint8_t* in, std::size_t size,
                                     std::uint64_t uncompressed_size) {
  std::vector<std::uint8_t> out(uncompressed_size);
  if (compression.empty()) {
    if (size != uncompressed_size) throw McapError("uncompressed chunk size mismatch");
    std::memcpy(out.data(), in, size);
  } else if (compression == "zstd") {
    const std::size_t n = ZSTD_decompress(out.data(), out.size(), in, size);
    if (ZSTD_isError(n) || n != uncompressed_size) throw McapError("corrupt zstd chunk");
  } else if (compression == "lz4") {
    LZ4F_dctx* dctx = nullptr;
    LZ4F_createDecompressionContext(&dctx, LZ4F_VERSION);
    std::size_t out_size = out.size(), in_size = size;
    const std::size_t rc = LZ4F_decompress(dctx, out.data(), &out_size, in, &in_size, nullptr);
    LZ4F_freeDecompressionContext(dctx);
    if (LZ4F_isError(rc) || out_size != uncompressed_size) throw McapError("corrupt lz4 chunk");
  } else {
    throw McapError("unknown chunk compression '" + compression + "'");
  }
  return out;
}

/// Bounds-checked little-endian parser over a byte range.
class Parser {
 public:
  Parser(const std::uint8_t* p, std::size_t n, std::string where) : p_(p), n_(n), where_(std::move(where)) {}
  template <class T>
  T Int() {
    Need(sizeof(T));
    std::uint64_t v = 0;
    for (std::size_t i = 0; i < sizeof(T); ++i) v |= static_cast<std::uint64_t>(p_[pos_ + i]) << (8 * i);
    pos_ += sizeof(T);
    return static_cast<T>(v);
  }
  std::string Str() {
    const auto n = Int<std::uint32_t>();
    Need(n);
    std::string s(reinterpret_cast<const char*>(p_ + pos_), n);
    pos_ += n;
    return s;
  }
  std::map<std::string, std::string> StrMap() {
    const auto n = Int<std::uint32_t>();
    Need(n);
    Parser inner(p_ + pos_, n, where_);
    pos_ += n;
    std::map<std::string, std::string> m;
    while (!inner.done()) {
      auto k = inner.Str();
      m[k] = inner.Str();
    }
    return m;
  }
  const std::uint8_t* Take(std::size_t n) {
    Need(n);
    const auto* at = p_ + pos_;
    pos_ += n;
    return at;
  }
  std::size_t left() const { return n_ - pos_; }
  bool done() const { return pos_ == n_; }
  std::size_t pos() const { return pos_; }

 private:
  void Need(std::size_t k) const {
    if (k > n_ - pos_) throw McapError(where_ + ": record runs past its end");
  }
  const std::uint8_t* p_;
  std::size_t n_;
  std::size_t pos_ = 0;
  std::string where_;
};

}  // namespace

std::uint32_t Crc32(const std::uint8_t* data, std::size_t size, std::uint32_t crc) {
  static const auto table = [] {
    std::array<std::uint32_t, 256> t{};
    for (std::uint32_t i = 0; i < 256; ++i) {
      std::uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
      t[i] = c;
    }
    return t;
  }();
  crc = ~crc;
  for (std::size_t i = 0; i < size; ++i) crc = table[(crc ^ data[i]) & 0xff] ^ (crc >> 8);
  return ~crc;
}

Compression ParseCompression(const std::string& name) {
  if (name == "none") return Compression::kNone;
  if (name == "zstd") return Compression::kZstd;
  if (name == "lz4") return Compression::kLz4;
  throw std::invalid_argument("compression '" + name + "' is not one of none, zstd, lz4");
}

std::string CompressionName(Compression compression) {
  switch (compression) {
    case Compression::kZstd:
      return "zstd";
    case Compression::kLz4:
      return "lz4";
    case Compression::kNone:
      break;
  }
  return "";  // MCAP: empty string means uncompressed
}

McapWriter::McapWriter(const std::string& path, const Options& options) : path_(path), options_(options) {
  out_.open(path, std::ios::binary | std::ios::trunc);
  if (!out_) throw McapError("cannot create '" + path + "'");
  std::vector<std::uint8_t> magic(kMagic, kMagic + 8);
  Emit(magic);
  Bytes header;
  header.Str(options_.profile);
  header.Str(options_.library);
  Emit(Record(kHeader, header));
  out_.flush();
}

McapWriter::~McapWriter() {
  try {
    Close();
  } catch (...) {
  }
}

void McapWriter::Emit(const std::vector<std::uint8_t>& bytes) {
  out_.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  data_crc_ = Crc32(bytes.data(), bytes.size(), data_crc_);
  offset_ += bytes.size();
}

std::uint16_t McapWriter::AddSchema(const std::string& name, const std::string& encoding, const std::string& data) {
  McapSchema s{static_cast<std::uint16_t>(schemas_.size() + 1), name, encoding, data};
  schemas_.push_back(s);
  // Outside chunks, right away: a reader of a cut-off file still learns every schema.
  Emit(Record(kSchema, SchemaContent(s)));
  return s.id;
}

std::uint16_t McapWriter::AddChannel(std::uint16_t schema_id, const std::string& topic,
                                     const std::string& message_encoding,
                                     const std::map<std::string, std::string>& metadata) {
  McapChannel c{static_cast<std::uint16_t>(channels_.size()), schema_id, topic, message_encoding, metadata};
  channels_.push_back(c);
  Emit(Record(kChannel, ChannelContent(c)));
  out_.flush();
  return c.id;
}

void McapWriter::Write(const McapMessage& m) {
  if (closed_) throw McapError(path_ + ": write after close");
  if (chunk_.empty()) chunk_start_ns_ = chunk_end_ns_ = m.log_time_ns;
  chunk_start_ns_ = std::min(chunk_start_ns_, m.log_time_ns);
  chunk_end_ns_ = std::max(chunk_end_ns_, m.log_time_ns);
  chunk_index_entries_[m.channel_id].emplace_back(m.log_time_ns, chunk_.size());
  Bytes b;
  b.Int<std::uint16_t>(m.channel_id);
  b.Int<std::uint32_t>(m.sequence);
  b.Int<std::uint64_t>(m.log_time_ns);
  b.Int<std::uint64_t>(m.publish_time_ns);
  b.Raw(m.data.data(), m.data.size());
  const auto record = Record(kMessage, b);
  chunk_.insert(chunk_.end(), record.begin(), record.end());
  if (message_count_ == 0) message_start_ns_ = message_end_ns_ = m.log_time_ns;
  message_start_ns_ = std::min(message_start_ns_, m.log_time_ns);
  message_end_ns_ = std::max(message_end_ns_, m.log_time_ns);
  ++message_count_;
  ++channel_message_counts_[m.channel_id];
  if (chunk_.size() >= options_.chunk_size_bytes) FlushChunk();
}

void McapWriter::FlushChunk() {
  if (chunk_.empty()) return;
  const std::uint64_t chunk_start = offset_;
  const auto compressed = Compress(options_.compression, chunk_);
  Bytes c;
  c.Int<std::uint64_t>(chunk_start_ns_);
  c.Int<std::uint64_t>(chunk_end_ns_);
  c.Int<std::uint64_t>(chunk_.size());
  c.Int<std::uint32_t>(Crc32(chunk_.data(), chunk_.size()));
  c.Str(CompressionName(options_.compression));
  c.Int<std::uint64_t>(compressed.size());
  c.Raw(compressed.data(), compressed.size());
  const auto chunk_record = Record(kChunk, c);
  Emit(chunk_record);
  const std::uint64_t index_start = offset_;
  std::map<std::uint16_t, std::uint64_t> index_offsets;
  for (const auto& [channel, entries] : chunk_index_entries_) {
    index_offsets[channel] = offset_;
    Bytes idx;
    idx.Int<std::uint16_t>(channel);
    idx.Int<std::uint32_t>(static_cast<std::uint32_t>(entries.size() * 16));
    for (const auto& [time, offset] : entries) {
      idx.Int<std::uint64_t>(time);
      idx.Int<std::uint64_t>(offset);
    }
    Emit(Record(kMessageIndex, idx));
  }
  Bytes ci;
  ci.Int<std::uint64_t>(chunk_start_ns_);
  ci.Int<std::uint64_t>(chunk_end_ns_);
  ci.Int<std::uint64_t>(chunk_start);
  ci.Int<std::uint64_t>(chunk_record.size());
  ci.Int<std::uint32_t>(static_cast<std::uint32_t>(index_offsets.size() * 10));
  for (const auto& [channel, offset] : index_offsets) {
    ci.Int<std::uint16_t>(channel);
    ci.Int<std::uint64_t>(offset);
  }
  ci.Int<std::uint64_t>(offset_ - index_start);
  ci.Str(CompressionName(options_.compression));
  ci.Int<std::uint64_t>(compressed.size());
  ci.Int<std::uint64_t>(chunk_.size());
  chunk_indexes_.push_back(Record(kChunkIndex, ci));
  ++chunk_count_;
  chunk_.clear();
  chunk_index_entries_.clear();
  out_.flush();  // a killed recorder keeps every chunk written so far
  if (!out_) throw McapError("cannot write '" + path_ + "'");
}

void McapWriter::Close() {
  if (closed_) return;
  FlushChunk();
  closed_ = true;
  Bytes data_end;
  data_end.Int<std::uint32_t>(data_crc_);
  Emit(Record(kDataEnd, data_end));

  // Summary: schemas, channels, statistics, chunk indexes, each group once; then offsets.
  const std::uint64_t summary_start = offset_;
  std::vector<std::uint8_t> summary;
  struct Group {
    Opcode op;
    std::uint64_t start, length;
  };
  std::vector<Group> groups;
  const auto add_group = [&](Opcode op, const std::vector<std::vector<std::uint8_t>>& records) {
    if (records.empty()) return;
    const std::uint64_t start = summary_start + summary.size();
    for (const auto& r : records) summary.insert(summary.end(), r.begin(), r.end());
    groups.push_back({op, start, summary_start + summary.size() - start});
  };
  std::vector<std::vector<std::uint8_t>> schema_records, channel_records;
  for (const auto& s : schemas_) schema_records.push_back(Record(kSchema, SchemaContent(s)));
  for (const auto& c : channels_) channel_records.push_back(Record(kChannel, ChannelContent(c)));
  Bytes stats;
  stats.Int<std::uint64_t>(message_count_);
  stats.Int<std::uint16_t>(static_cast<std::uint16_t>(schemas_.size()));
  stats.Int<std::uint32_t>(static_cast<std::uint32_t>(channels_.size()));
  stats.Int<std::uint32_t>(0);  // attachments
  stats.Int<std::uint32_t>(0);  // metadata
  stats.Int<std::uint32_t>(chunk_count_);
  stats.Int<std::uint64_t>(message_start_ns_);
  stats.Int<std::uint64_t>(message_end_ns_);
  stats.Int<std::uint32_t>(static_cast<std::uint32_t>(channel_message_counts_.size() * 10));
  for (const auto& [channel, count] : channel_message_counts_) {
    stats.Int<std::uint16_t>(channel);
    stats.Int<std::uint64_t>(count);
  }
  add_group(kSchema, schema_records);
  add_group(kChannel, channel_records);
  add_group(kStatistics, {Record(kStatistics, stats)});
  add_group(kChunkIndex, chunk_indexes_);
  const std::uint64_t summary_offset_start = summary_start + summary.size();
  for (const auto& g : groups) {
    Bytes so;
    so.Int<std::uint8_t>(g.op);
    so.Int<std::uint64_t>(g.start);
    so.Int<std::uint64_t>(g.length);
    const auto r = Record(kSummaryOffset, so);
    summary.insert(summary.end(), r.begin(), r.end());
  }
  // Footer; its CRC covers the summary and the footer's fields before the CRC.
  Bytes footer_head;
  footer_head.Int<std::uint8_t>(kFooter);
  footer_head.Int<std::uint64_t>(20);
  footer_head.Int<std::uint64_t>(summary.empty() ? 0 : summary_start);
  footer_head.Int<std::uint64_t>(summary_offset_start);
  summary.insert(summary.end(), footer_head.data.begin(), footer_head.data.end());
  Bytes crc;
  crc.Int<std::uint32_t>(Crc32(summary.data(), summary.size()));
  summary.insert(summary.end(), crc.data.begin(), crc.data.end());
  summary.insert(summary.end(), kMagic, kMagic + 8);
  Emit(summary);
  out_.flush();
  if (!out_) throw McapError("cannot write '" + path_ + "'");
  out_.close();
}

McapReader::McapReader(const std::string& path) : path_(path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw McapError("cannot open '" + path + "'");
  bytes_.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  if (bytes_.size() < 8 || std::memcmp(bytes_.data(), kMagic, 8) != 0)
    throw McapError("'" + path + "' is not an MCAP file (no magic at its start)");
}

bool McapReader::ReadAll(const std::function<void(const McapSchema&)>& on_schema,
                         const std::function<void(const McapChannel&)>& on_channel,
                         const std::function<void(const McapMessage&)>& on_message) {
  std::map<std::uint16_t, bool> seen_schema, seen_channel;
  const auto handle = [&](std::uint8_t op, Parser& p, bool in_chunk, auto& self) -> bool {
    if (op == kSchema) {
      McapSchema s;
      s.id = p.Int<std::uint16_t>();
      s.name = p.Str();
      s.encoding = p.Str();
      const auto n = p.Int<std::uint32_t>();
      s.data.assign(reinterpret_cast<const char*>(p.Take(n)), n);
      if (!seen_schema[s.id]) on_schema(s);
      seen_schema[s.id] = true;
    } else if (op == kChannel) {
      McapChannel c;
      c.id = p.Int<std::uint16_t>();
      c.schema_id = p.Int<std::uint16_t>();
      c.topic = p.Str();
      c.message_encoding = p.Str();
      c.metadata = p.StrMap();
      if (!seen_channel[c.id]) on_channel(c);
      seen_channel[c.id] = true;
    } else if (op == kMessage) {
      McapMessage m;
      m.channel_id = p.Int<std::uint16_t>();
      m.sequence = p.Int<std::uint32_t>();
      m.log_time_ns = p.Int<std::uint64_t>();
      m.publish_time_ns = p.Int<std::uint64_t>();
      const auto n = p.left();
      const auto* d = p.Take(n);
      m.data.assign(d, d + n);
      on_message(m);
    } else if (op == kChunk && !in_chunk) {
      p.Int<std::uint64_t>();
      p.Int<std::uint64_t>();
      const auto uncompressed_size = p.Int<std::uint64_t>();
      const auto crc = p.Int<std::uint32_t>();
      const auto compression = p.Str();
      const auto n = p.Int<std::uint64_t>();
      const auto records = Decompress(compression, p.Take(n), n, uncompressed_size);
      if (crc != 0 && Crc32(records.data(), records.size()) != crc) throw McapError(path_ + ": chunk CRC mismatch");
      Parser inner(records.data(), records.size(), path_ + " (chunk)");
      while (!inner.done()) {
        const auto inner_op = inner.Int<std::uint8_t>();
        const auto len = inner.Int<std::uint64_t>();
        Parser record(inner.Take(len), len, path_);
        self(inner_op, record, true, self);
      }
    } else if (op == kFooter) {
      return false;
    }
    return true;  // other records (indexes, statistics, ...) are not needed front to back
  };
  Parser file(bytes_.data() + 8, bytes_.size() - 8, path_);
  while (true) {
    if (file.left() < 9) return false;  // cut short
    const auto op = file.Int<std::uint8_t>();
    const auto len = file.Int<std::uint64_t>();
    if (len > file.left()) return false;  // the last record was cut short
    Parser record(file.Take(len), len, path_);
    if (!handle(op, record, false, handle)) {
      return file.left() == 8 && std::memcmp(bytes_.data() + bytes_.size() - 8, kMagic, 8) == 0;
    }
  }
}

}  // namespace nextview::recorder
