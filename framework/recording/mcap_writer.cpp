#include "selfmotion/recording/mcap_writer.hpp"

#include <cerrno>
#include <cstring>

namespace selfmotion::recording {

namespace {

constexpr std::uint8_t kMagic[8] = {0x89, 'M', 'C', 'A', 'P', '0', '\r', '\n'};
constexpr std::uint8_t kOpHeader = 0x01, kOpFooter = 0x02, kOpSchema = 0x03, kOpChannel = 0x04,
                       kOpMessage = 0x05, kOpStatistics = 0x0B, kOpSummaryOffset = 0x0E, kOpDataEnd = 0x0F;
constexpr std::size_t kFileBuffer = 1 << 20;

// All integers little endian (the spec's byte order).
template <class T>
void put(std::vector<std::uint8_t>& b, T v) {
  for (std::size_t i = 0; i < sizeof(T); ++i) b.push_back(static_cast<std::uint8_t>(static_cast<std::uint64_t>(v) >> (8 * i)));
}
void put_string(std::vector<std::uint8_t>& b, std::string_view s) {
  put<std::uint32_t>(b, static_cast<std::uint32_t>(s.size()));
  b.insert(b.end(), s.begin(), s.end());
}

}  // namespace

McapWriter::~McapWriter() {
  if (file_) close();
}

std::string McapWriter::open(const std::string& path, std::string_view profile, std::string_view library) {
  path_ = path;
  file_ = std::fopen(path.c_str(), "wb");
  if (!file_) return "cannot open '" + path + "' for writing: " + std::strerror(errno);
  buffer_ = std::make_unique_for_overwrite<char[]>(kFileBuffer);  // not zeroed: its pages stay untouched until written
  std::setvbuf(file_, buffer_.get(), _IOFBF, kFileBuffer);
  std::fwrite(kMagic, 1, sizeof(kMagic), file_);
  offset_ = sizeof(kMagic);
  std::vector<std::uint8_t> b;
  put_string(b, profile);
  put_string(b, library);
  record(kOpHeader, b);
  return {};
}

void McapWriter::record(std::uint8_t opcode, const std::vector<std::uint8_t>& body) {
  std::uint8_t head[9];
  head[0] = opcode;
  const std::uint64_t n = body.size();
  for (int i = 0; i < 8; ++i) head[1 + i] = static_cast<std::uint8_t>(n >> (8 * i));
  std::fwrite(head, 1, sizeof(head), file_);
  if (!body.empty()) std::fwrite(body.data(), 1, body.size(), file_);
  offset_ += sizeof(head) + body.size();
}

void McapWriter::schema_body(std::vector<std::uint8_t>& b, const Schema& s) {
  b.clear();
  put<std::uint16_t>(b, s.id);
  put_string(b, s.name);
  put_string(b, s.encoding);
  put_string(b, s.data);  // bytes: uint32 length prefix, like a string
}

void McapWriter::channel_body(std::vector<std::uint8_t>& b, const Channel& c) {
  b.clear();
  put<std::uint16_t>(b, c.id);
  put<std::uint16_t>(b, c.schema_id);
  put_string(b, c.topic);
  put_string(b, c.message_encoding);
  put<std::uint32_t>(b, 0);  // metadata: empty map (byte length 0)
}

std::uint16_t McapWriter::add_schema(std::string_view name, std::string_view encoding, std::string_view data) {
  Schema s{static_cast<std::uint16_t>(schemas_.size() + 1), std::string(name), std::string(encoding), std::string(data)};
  if (file_) {
    schema_body(scratch_, s);
    record(kOpSchema, scratch_);
  }
  schemas_.push_back(std::move(s));
  return schemas_.back().id;
}

std::uint16_t McapWriter::add_channel(std::uint16_t schema_id, std::string_view topic, std::string_view message_encoding) {
  Channel c{static_cast<std::uint16_t>(channels_.size() + 1), schema_id, std::string(topic), std::string(message_encoding)};
  if (file_) {
    channel_body(scratch_, c);
    record(kOpChannel, scratch_);
  }
  channels_.push_back(std::move(c));
  return channels_.back().id;
}

void McapWriter::write_message(std::uint16_t channel_id, std::uint64_t log_time_ns, std::uint64_t publish_time_ns,
                               const std::uint8_t* data, std::size_t size) {
  if (!file_ || channel_id == 0 || channel_id > channels_.size()) return;
  Channel& c = channels_[channel_id - 1];
  scratch_.clear();
  put<std::uint16_t>(scratch_, channel_id);
  put<std::uint32_t>(scratch_, c.sequence++);
  put<std::uint64_t>(scratch_, log_time_ns);
  put<std::uint64_t>(scratch_, publish_time_ns);
  scratch_.insert(scratch_.end(), data, data + size);
  record(kOpMessage, scratch_);
  ++c.count;
  if (message_count_ == 0 || log_time_ns < start_time_) start_time_ = log_time_ns;
  if (message_count_ == 0 || log_time_ns > end_time_) end_time_ = log_time_ns;
  ++message_count_;
}

std::uint64_t McapWriter::message_count(std::uint16_t channel_id) const {
  return channel_id == 0 || channel_id > channels_.size() ? 0 : channels_[channel_id - 1].count;
}

std::string McapWriter::close() {
  if (!file_) return {};
  std::vector<std::uint8_t> b;
  put<std::uint32_t>(b, 0);  // data section CRC: 0, not computed
  record(kOpDataEnd, b);

  // Summary section: the schema group, the channel group, the statistics group.
  const std::uint64_t summary_start = offset_;
  const std::uint64_t schema_start = offset_;
  for (const Schema& s : schemas_) {
    schema_body(b, s);
    record(kOpSchema, b);
  }
  const std::uint64_t channel_start = offset_;
  for (const Channel& c : channels_) {
    channel_body(b, c);
    record(kOpChannel, b);
  }
  const std::uint64_t statistics_start = offset_;
  b.clear();
  put<std::uint64_t>(b, message_count_);
  put<std::uint16_t>(b, static_cast<std::uint16_t>(schemas_.size()));
  put<std::uint32_t>(b, static_cast<std::uint32_t>(channels_.size()));
  put<std::uint32_t>(b, 0);  // attachments
  put<std::uint32_t>(b, 0);  // metadata
  put<std::uint32_t>(b, 0);  // chunks
  put<std::uint64_t>(b, start_time_);
  put<std::uint64_t>(b, end_time_);
  put<std::uint32_t>(b, static_cast<std::uint32_t>(channels_.size() * (2 + 8)));
  for (const Channel& c : channels_) {
    put<std::uint16_t>(b, c.id);
    put<std::uint64_t>(b, c.count);
  }
  record(kOpStatistics, b);
  const std::uint64_t statistics_end = offset_;

  const std::uint64_t summary_offset_start = offset_;
  auto offset_record = [&](std::uint8_t opcode, std::uint64_t start, std::uint64_t end) {
    if (end == start) return;
    b.clear();
    put<std::uint8_t>(b, opcode);
    put<std::uint64_t>(b, start);
    put<std::uint64_t>(b, end - start);
    record(kOpSummaryOffset, b);
  };
  offset_record(kOpSchema, schema_start, channel_start);
  offset_record(kOpChannel, channel_start, statistics_start);
  offset_record(kOpStatistics, statistics_start, statistics_end);

  b.clear();
  put<std::uint64_t>(b, summary_start);
  put<std::uint64_t>(b, summary_offset_start);
  put<std::uint32_t>(b, 0);  // summary CRC: 0, not computed
  record(kOpFooter, b);
  std::fwrite(kMagic, 1, sizeof(kMagic), file_);
  offset_ += sizeof(kMagic);

  bool ok = std::fflush(file_) == 0 && !std::ferror(file_);
  const int err = errno;
  ok = std::fclose(file_) == 0 && ok;
  file_ = nullptr;
  buffer_.reset();
  if (!ok) return "writing '" + path_ + "' failed: " + std::strerror(err);
  return {};
}

}  // namespace selfmotion::recording
