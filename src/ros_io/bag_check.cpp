#include "ros_io/bag_check.hpp"

#include <bzlib.h>
#include <roslz4/lz4s.h>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <functional>
#include <map>
#include <set>
#include <string>

#include "core/error.hpp"

namespace glidr::ros_io {
namespace {

// The ops of bag v2.0 records.
constexpr std::uint8_t kMessageData = 0x02, kBagHeader = 0x03, kIndexData = 0x04, kChunk = 0x05, kChunkInfo = 0x06,
                       kConnection = 0x07;
constexpr std::uint32_t kMaxHeader = 1u << 24;  // a connection's message definition is a few kB
// rosbag's chunks are 768 kB unless asked otherwise, or one message larger than that (a scan of
// 120,000 points: 2 to 4 MB); what a chunk claims is allocated before it is decompressed.
constexpr std::uint32_t kMaxChunk = 1u << 28;

struct Record {
  std::uint64_t at = 0;  // the record's offset in the file
  std::uint8_t op = 0;
  std::map<std::string, std::string> fields;
  std::uint64_t data_at = 0, data_len = 0;
};

/// The name=value fields of `bytes` (each a 4-byte length and its text); `bad` on any problem.
template <class Bad>
std::map<std::string, std::string> parse_fields(const std::string& bytes, std::uint64_t at, const Bad& bad) {
  std::map<std::string, std::string> out;
  for (std::size_t i = 0; i < bytes.size();) {
    if (bytes.size() - i < 4) bad("a field at byte " + std::to_string(at + i) + " is cut short");
    std::uint32_t len = 0;
    std::memcpy(&len, bytes.data() + i, 4);
    i += 4;
    if (len > bytes.size() - i)
      bad("a field at byte " + std::to_string(at + i) + " claims " + std::to_string(len) + " bytes");
    const std::string field = bytes.substr(i, len);
    const std::size_t eq = field.find('=');
    if (eq == std::string::npos) bad("a field at byte " + std::to_string(at + i) + " has no '='");
    out[field.substr(0, eq)] = field.substr(eq + 1);
    i += len;
  }
  return out;
}

/// The record at `at`, which must end by `end`, of bytes that `read(at, out, n)` gives (the file,
/// or a chunk's data in memory).
template <class Read, class Bad>
Record parse_record(const Read& read, std::uint64_t at, std::uint64_t end, const Bad& bad) {
  Record r;
  r.at = at;
  std::uint32_t header_len = 0;
  if (end - at < 4) bad("a record at byte " + std::to_string(at) + " is cut short");
  read(at, &header_len, 4);
  if (header_len > kMaxHeader || header_len > end - at - 4)
    bad("a record header at byte " + std::to_string(at) + " claims " + std::to_string(header_len) + " bytes");
  std::string header(header_len, '\0');
  read(at + 4, header.data(), header_len);
  r.fields = parse_fields(header, at + 4, bad);
  const std::uint64_t data_len_at = at + 4 + header_len;
  if (end - data_len_at < 4) bad("the record at byte " + std::to_string(at) + " has no data length");
  std::uint32_t data_len = 0;
  read(data_len_at, &data_len, 4);
  r.data_len = data_len;
  r.data_at = data_len_at + 4;
  if (r.data_len > end - r.data_at)
    bad("the record at byte " + std::to_string(at) + " claims " + std::to_string(r.data_len) + " data bytes");
  const auto op = r.fields.find("op");
  if (op == r.fields.end() || op->second.size() != 1) bad("the record at byte " + std::to_string(at) + " has no op");
  r.op = std::uint8_t(op->second[0]);
  return r;
}

class BagFile {
 public:
  explicit BagFile(const std::filesystem::path& path) : path_(path), in_(path, std::ios::binary) {
    if (!in_) fail_io(path, "cannot open");
    std::error_code ec;
    size_ = std::filesystem::file_size(path, ec);
    if (ec) fail_io(path, "cannot stat: " + ec.message());
  }
  std::uint64_t size() const { return size_; }
  [[noreturn]] void bad(const std::string& problem) const { fail(path_, "not a readable ROS bag (" + problem + ")"); }
  std::function<void(const std::string&)> bad_fn() const {
    return [this](const std::string& problem) { bad(problem); };
  }

  void read(std::uint64_t at, void* out, std::uint64_t n) {
    in_.seekg(std::streamoff(at));
    in_.read(static_cast<char*>(out), std::streamsize(n));
    if (!in_) bad("short read at byte " + std::to_string(at));
  }
  std::string bytes(std::uint64_t at, std::uint64_t n) {
    std::string out(n, '\0');
    read(at, out.data(), n);
    return out;
  }
  Record record(std::uint64_t at, std::uint64_t end) {
    return parse_record([this](std::uint64_t a, void* out, std::uint64_t n) { read(a, out, n); }, at, end, bad_fn());
  }

 private:
  std::filesystem::path path_;
  std::ifstream in_;
  std::uint64_t size_ = 0;
};

/// A little-endian integer field of exactly sizeof(T) bytes.
template <class T>
T field(const BagFile& bag, const Record& r, const std::string& name) {
  const auto f = r.fields.find(name);
  if (f == r.fields.end() || f->second.size() != sizeof(T)) {
    bag.bad("the record at byte " + std::to_string(r.at) + " has no " + std::to_string(sizeof(T)) + "-byte " + name);
  }
  T v;
  std::memcpy(&v, f->second.data(), sizeof(T));
  return v;
}

/// A chunk's records, uncompressed: message data and connections, each inside the chunk. Returns
/// the offsets of its message and connection records (the index's entries must point at one:
/// rosbag reads on past a connection record to the message after it).
std::set<std::uint32_t> check_chunk(BagFile& bag, const Record& chunk) {
  const auto size = field<std::uint32_t>(bag, chunk, "size");
  const auto compression = chunk.fields.find("compression");
  const std::string where = "the chunk at byte " + std::to_string(chunk.at);
  if (compression == chunk.fields.end()) bag.bad(where + " names no compression");
  if (size > kMaxChunk || chunk.data_len > kMaxChunk)
    bag.bad(where + " claims " + std::to_string(std::max<std::uint64_t>(size, chunk.data_len)) + " bytes");
  std::string data = bag.bytes(chunk.data_at, chunk.data_len);
  if (compression->second == "none") {
    if (size != chunk.data_len)
      bag.bad(where + " holds " + std::to_string(chunk.data_len) + " bytes, not its size " + std::to_string(size));
  } else if (compression->second == "bz2" || compression->second == "lz4") {
    std::string raw(size, '\0');
    unsigned int got = size;
    const bool ok =
        compression->second == "bz2"
            ? BZ2_bzBuffToBuffDecompress(raw.data(), &got, data.data(), unsigned(data.size()), 0, 0) == BZ_OK
            : roslz4_buffToBuffDecompress(data.data(), unsigned(data.size()), raw.data(), &got) == ROSLZ4_OK;
    if (!ok || got != size) bag.bad(where + " does not decompress to its size " + std::to_string(size));
    data = std::move(raw);
  } else {
    bag.bad(where + " has unknown compression '" + compression->second + "'");
  }
  const auto read = [&](std::uint64_t at, void* out, std::uint64_t n) { std::memcpy(out, data.data() + at, n); };
  std::set<std::uint32_t> messages;
  for (std::uint64_t at = 0; at < data.size();) {
    const Record m = parse_record(read, at, data.size(), bag.bad_fn());
    if (m.op == kMessageData) {
      field<std::uint32_t>(bag, m, "conn");
      field<std::uint64_t>(bag, m, "time");
      messages.insert(std::uint32_t(m.at));
    } else if (m.op == kConnection) {
      parse_fields(data.substr(m.data_at, m.data_len), m.data_at, bag.bad_fn());
      messages.insert(std::uint32_t(m.at));
    } else {
      bag.bad("a record of op " + std::to_string(m.op) + " inside " + where);
    }
    at = m.data_at + m.data_len;
  }
  return messages;
}

}  // namespace

void check_bag_file(const std::filesystem::path& path) {
  BagFile bag(path);
  char magic[13];
  if (bag.size() < sizeof magic) bag.bad("too short for a bag");
  bag.read(0, magic, sizeof magic);
  if (std::memcmp(magic, "#ROSBAG V2.0\n", sizeof magic) != 0) bag.bad("no '#ROSBAG V2.0' line");

  Record header = bag.record(sizeof magic, bag.size());
  if (header.op != kBagHeader) bag.bad("the first record is not the bag header");
  const auto index_pos = field<std::uint64_t>(bag, header, "index_pos");
  const auto conn_count = field<std::uint32_t>(bag, header, "conn_count");
  const auto chunk_count = field<std::uint32_t>(bag, header, "chunk_count");
  if (index_pos == 0) bag.bad("no index: the bag was not closed; 'rosbag reindex' can mend it");

  std::set<std::uint64_t> chunks;
  std::set<std::uint32_t> messages;  // of the last chunk
  std::uint32_t index_connections = 0, chunk_infos = 0;
  bool index_found = false;
  for (std::uint64_t at = header.data_at + header.data_len; at < bag.size();) {
    const Record r = bag.record(at, bag.size());
    at = r.data_at + r.data_len;
    index_found |= r.at == index_pos;
    if (r.op == kChunk) {
      if (r.at >= index_pos) bag.bad("a chunk after the index");
      chunks.insert(r.at);
      messages = check_chunk(bag, r);
    } else if (r.op == kIndexData) {  // the entries (time, offset) of the chunk before it: each at one of its messages
      const std::string where = "the index at byte " + std::to_string(r.at);
      if (field<std::uint32_t>(bag, r, "count") * std::uint64_t(12) != r.data_len)
        bag.bad(where + " does not hold its count");
      if (r.data_len > kMaxChunk) bag.bad(where + " claims " + std::to_string(r.data_len) + " bytes");
      const std::string entries = bag.bytes(r.data_at, r.data_len);
      for (std::size_t e = 0; e < entries.size(); e += 12) {
        std::uint32_t offset = 0;
        std::memcpy(&offset, entries.data() + e + 8, 4);
        if (!messages.count(offset)) bag.bad(where + " points at no message of its chunk");
      }
    } else if (r.op == kChunkInfo) {
      if (field<std::uint32_t>(bag, r, "count") * std::uint64_t(8) != r.data_len)
        bag.bad("the chunk info at byte " + std::to_string(r.at) + " does not hold its count");
      if (!chunks.count(field<std::uint64_t>(bag, r, "chunk_pos")))
        bag.bad("the chunk info at byte " + std::to_string(r.at) + " points at no chunk");
      ++chunk_infos;
    } else if (r.op == kConnection) {
      if (r.data_len > kMaxHeader)
        bag.bad("the connection at byte " + std::to_string(r.at) + " claims " + std::to_string(r.data_len) + " bytes");
      parse_fields(bag.bytes(r.data_at, r.data_len), r.data_at, bag.bad_fn());
      if (r.at >= index_pos) ++index_connections;
    } else {
      bag.bad("a record of op " + std::to_string(r.op) + " at byte " + std::to_string(r.at));
    }
  }
  if (!index_found && !(index_pos == bag.size() && chunk_count == 0 && conn_count == 0))
    bag.bad("its index position is no record");
  if (index_connections != conn_count || chunk_infos != chunk_count) {
    bag.bad("its header counts " + std::to_string(conn_count) + " connections and " + std::to_string(chunk_count) +
            " chunks; its index " + std::to_string(index_connections) + " and " + std::to_string(chunk_infos));
  }
}

}  // namespace glidr::ros_io
