// The MCAP record scanner. A file is <magic 8><records><magic 8>; a record is <opcode u8>
// <length u64><content>. Opcodes read here: 0x03 schema (id u16, name, encoding, data), 0x04
// channel (id u16, schema_id u16, topic, message_encoding, metadata), 0x05 message (channel_id
// u16, sequence u32, log_time u64, publish_time u64, data), 0x06 chunk (start u64, end u64,
// uncompressed_size u64, crc u32, compression, records u64 + bytes), 0x02 footer. Strings are
// u32 length + bytes.
#include "forsense3d/io/mcap.hpp"

#include <zlib.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <mutex>
#include <stdexcept>

#include "byte_reader.hpp"
#include "chunked_file.hpp"
#include "decompress.hpp"
#include "forsense3d/io/capture.hpp"

namespace forsense3d {
namespace {

using detail::ByteError;
using detail::ByteReader;

constexpr uint8_t kMagic[8] = {0x89, 'M', 'C', 'A', 'P', '0', '\r', '\n'};

std::string Str(ByteReader& r, const char* what) {
  const uint32_t n = r.Count(what, 1);
  const uint8_t* p = r.Bytes(n, what);
  return std::string(reinterpret_cast<const char*>(p), n);
}

}  // namespace

void McapParams::Check() const {
  if (max_chunk_bytes < 1024)
    throw std::invalid_argument("McapParams: max_chunk_bytes must be at least 1024");
}

const McapChannel* McapIndex::Channel(uint16_t id) const {
  for (const McapChannel& c : channels)
    if (c.id == id) return &c;
  return nullptr;
}

struct McapFile::Impl {
  McapParams params;
  McapIndex index;
  std::map<uint16_t, std::string> schemas;
  detail::ChunkedFile file;

  std::vector<uint8_t> ReadAt(uint64_t offset, uint64_t n) const { return file.ReadAt(offset, n); }

  /// Lists message `m`, found at byte `at`, within the file's message bound.
  void AddMessage(const McapMessage& m, uint64_t at) {
    file.CheckMessageBound(index.messages.size(), at);
    index.messages.push_back(m);
  }

  std::vector<uint8_t> DecompressChunk(const McapChunk& c) const {
    std::vector<uint8_t> out = file.DecompressAt(c.compression.empty() ? "none" : c.compression,
                                                 c.data_offset,
                                                 c.data_size,
                                                 c.size,
                                                 "chunk records");
    // A CRC of 0 means none was computed (the spec's convention).
    if (c.crc != 0) {
      uLong crc = crc32(0L, Z_NULL, 0);
      for (size_t at = 0; at < out.size(); at += 1u << 30)
        crc = crc32(
            crc, out.data() + at, static_cast<uInt>(std::min<size_t>(out.size() - at, 1u << 30)));
      if (static_cast<uint32_t>(crc) != c.crc)
        throw ByteError(c.data_offset, "chunk records fail their CRC (a damaged payload)");
    }
    return out;
  }

  /// One record's content (in `r`, bounded to the record), at file or chunk position `pos`.
  void Record(uint8_t op, ByteReader& r, int chunk, uint64_t content_pos) {
    if (op == 0x03) {  // schema
      const uint16_t id = r.U16("schema id");
      schemas[id] = Str(r, "schema name");
    } else if (op == 0x04) {  // channel
      McapChannel c;
      c.id = r.U16("channel id");
      const uint16_t schema = r.U16("schema id");
      c.topic = Str(r, "topic");
      c.message_encoding = Str(r, "message encoding");
      const auto it = schemas.find(schema);
      if (it != schemas.end()) c.schema_name = it->second;
      if (!index.Channel(c.id)) {
        // Recorders write tens of channels; the bound keeps the lookups above linear.
        if (index.channels.size() >= detail::kMaxTopics)
          throw ByteError(r.offset(),
                          "more than " + std::to_string(detail::kMaxTopics) + " channels");
        index.channels.push_back(c);
      }
    } else if (op == 0x05) {  // message
      McapMessage m;
      m.channel = r.U16("channel id");
      r.U32("sequence");
      m.log_time_ns = r.U64("log time");
      r.U64("publish time");
      m.chunk = chunk;
      m.offset = content_pos + r.position();
      m.size = r.left();
      AddMessage(m, r.offset());
    }
  }

  void ScanChunk(const std::vector<uint8_t>& data, int chunk, uint64_t chunk_offset) {
    ByteReader r(data.data(), data.size());
    while (r.left() > 0) {
      try {
        const uint8_t op = r.U8("opcode");
        const uint64_t len = r.U64("record length");
        if (len > r.left())
          throw ByteError(
              r.offset(),
              "record of " + std::to_string(len) + " bytes runs past the end of its chunk");
        const size_t start = r.position();
        ByteReader rec(r.Bytes(static_cast<size_t>(len), "record"), static_cast<size_t>(len));
        Record(op, rec, chunk, start);
      } catch (const ByteError& e) {
        throw ByteError(chunk_offset,
                        "chunk record at byte " + std::to_string(e.offset()) + " of its " +
                            std::to_string(data.size()) + " decompressed bytes: " + e.what());
      }
    }
  }

  void Scan() {
    const uint64_t size = index.file_size;
    uint64_t pos = 8;
    while (pos < size) {
      try {
        if (size - pos < 9) {
          // Only the closing magic may follow the footer.
          if (index.has_footer && size - pos == 8) {
            const std::vector<uint8_t> tail = ReadAt(pos, 8);
            if (std::memcmp(tail.data(), kMagic, 8) == 0) break;
          }
          throw ByteError(pos, "record header runs past the end of the file");
        }
        const std::vector<uint8_t> head = ReadAt(pos, 9);
        const uint8_t op = head[0];
        uint64_t len;
        std::memcpy(&len, head.data() + 1, 8);
        const uint64_t content = pos + 9;
        if (len > size - content)
          throw ByteError(pos,
                          "record of " + std::to_string(len) +
                              " bytes runs past the end of the file (" +
                              std::to_string(size - content) + " left)");
        if (op == 0x06) {  // chunk: read its header fields, then its records
          const uint64_t fixed = std::min<uint64_t>(len, 8 + 8 + 8 + 4 + 4 + 64);
          const std::vector<uint8_t> h = ReadAt(content, fixed);
          ByteReader r(h.data(), h.size(), content);
          r.U64("message start time");
          r.U64("message end time");
          McapChunk c;
          c.size = r.U64("uncompressed size");
          c.crc = r.U32("uncompressed crc");
          const uint32_t clen = r.U32("compression length");
          if (clen > 32)
            throw ByteError(r.offset(), "compression name of " + std::to_string(clen) + " bytes");
          c.compression =
              std::string(reinterpret_cast<const char*>(r.Bytes(clen, "compression")), clen);
          const uint64_t records_len_at = content + 8 + 8 + 8 + 4 + 4 + clen;
          if (records_len_at + 8 > content + len)
            throw ByteError(pos, "chunk record too short for its records' length");
          const std::vector<uint8_t> lb = ReadAt(records_len_at, 8);
          std::memcpy(&c.data_size, lb.data(), 8);
          c.data_offset = records_len_at + 8;
          if (c.data_size > content + len - c.data_offset)
            throw ByteError(pos,
                            "chunk records of " + std::to_string(c.data_size) +
                                " bytes run past the end of their chunk");
          if (c.size > params.max_chunk_bytes)
            throw ByteError(pos,
                            "chunk of " + std::to_string(c.size) +
                                " decompressed bytes, over the limit of " +
                                std::to_string(params.max_chunk_bytes));
          const std::vector<uint8_t> data = DecompressChunk(c);
          index.chunks.push_back(c);
          ScanChunk(data, static_cast<int>(index.chunks.size()) - 1, pos);
        } else if (op == 0x03 || op == 0x04 || op == 0x05) {
          // Schemas, channels and messages outside chunks: small but bounded by the file.
          const uint64_t n = op == 0x05 ? std::min<uint64_t>(len, 22) : len;
          const std::vector<uint8_t> b = ReadAt(content, n);
          ByteReader r(b.data(), b.size(), content);
          if (op == 0x05) {
            McapMessage m;
            m.channel = r.U16("channel id");
            r.U32("sequence");
            m.log_time_ns = r.U64("log time");
            r.U64("publish time");
            m.offset = content + 22;
            m.size = len - 22;
            AddMessage(m, pos);
          } else {
            Record(op, r, -1, content);
          }
        } else if (op == 0x02) {  // footer
          index.has_footer = true;
        }
        pos = content + len;
      } catch (const ByteError& e) {
        index.problem = McapIndex::Problem{e.offset(), e.what()};
        break;
      }
    }
  }
};

McapFile::McapFile(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
McapFile::McapFile(McapFile&&) noexcept = default;
McapFile& McapFile::operator=(McapFile&&) noexcept = default;
McapFile::~McapFile() = default;

McapFile McapFile::Open(const std::string& path, const McapParams& params) {
  params.Check();
  auto impl = std::make_unique<Impl>();
  impl->params = params;
  // One chunk is kept: a recording's messages are read in time order, chunk after chunk.
  impl->file.Open(path,
                  kMagic,
                  8,
                  "not an MCAP file (it does not start with the MCAP magic)",
                  params.max_total_decompressed_bytes,
                  params.max_messages,
                  1);
  impl->index.file_size = impl->file.size();
  impl->Scan();
  return McapFile(std::move(impl));
}

const std::string& McapFile::path() const { return impl_->file.path(); }
const McapIndex& McapFile::index() const { return impl_->index; }

std::vector<uint8_t> McapFile::ReadMessage(size_t i) const {
  const McapIndex& ix = impl_->index;
  if (i >= ix.messages.size())
    throw std::out_of_range("McapFile::ReadMessage: no message " + std::to_string(i));
  const McapMessage& m = ix.messages[i];
  return impl_->file.Locked([&]() -> std::vector<uint8_t> {
    if (m.chunk < 0) return impl_->ReadAt(m.offset, m.size);
    const McapChunk& c = ix.chunks[static_cast<size_t>(m.chunk)];
    const std::shared_ptr<const std::vector<uint8_t>> data =
        impl_->file.Chunk(m.chunk, [&] { return impl_->DecompressChunk(c); });
    if (m.offset > data->size() || m.size > data->size() - m.offset)
      throw ByteError(c.data_offset, "message outside its chunk");
    return std::vector<uint8_t>(data->begin() + static_cast<std::ptrdiff_t>(m.offset),
                                data->begin() + static_cast<std::ptrdiff_t>(m.offset + m.size));
  });
}

}  // namespace forsense3d
