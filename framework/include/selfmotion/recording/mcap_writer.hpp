// A minimal MCAP writer (https://mcap.dev/spec, version 0): unchunked and uncompressed.
//
// File layout: magic, Header, the Schema and Channel records (before any message), Message
// records, DataEnd (data CRC 0: not computed, which the spec allows), then the summary section
// (every Schema, every Channel, one Statistics), the SummaryOffset records pointing at its three
// groups, the Footer (summary CRC 0) and the magic again. Readers that index (mcap info, @mcap/core's
// indexed reader, Foxglove) use the summary; streaming readers read the data section.
//
// Not thread-safe: one thread writes (the recorder's step thread). No dependency on selfmotion.
#pragma once

#include <cstdint>
#include <cstdio>
#include <map>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

namespace selfmotion::recording {

class McapWriter {
 public:
  McapWriter() = default;
  McapWriter(const McapWriter&) = delete;
  McapWriter& operator=(const McapWriter&) = delete;
  ~McapWriter();

  // Creates the file and writes magic + Header; empty string on success, else the error.
  std::string open(const std::string& path, std::string_view profile = "", std::string_view library = "selfmotion");
  bool is_open() const { return file_ != nullptr; }

  // Ids from 1 (0 is reserved by the spec for "no schema"). Call before the first message.
  std::uint16_t add_schema(std::string_view name, std::string_view encoding, std::string_view data);
  std::uint16_t add_channel(std::uint16_t schema_id, std::string_view topic, std::string_view message_encoding);

  // One Message record; the sequence number is counted per channel.
  void write_message(std::uint16_t channel_id, std::uint64_t log_time_ns, std::uint64_t publish_time_ns,
                     const std::uint8_t* data, std::size_t size);

  // Writes DataEnd, the summary, the footer and the closing magic; empty on success, else the error.
  std::string close();

  std::uint64_t message_count() const { return message_count_; }
  std::uint64_t message_count(std::uint16_t channel_id) const;

 private:
  struct Schema {
    std::uint16_t id;
    std::string name, encoding, data;
  };
  struct Channel {
    std::uint16_t id, schema_id;
    std::string topic, message_encoding;
    std::uint32_t sequence = 0;
    std::uint64_t count = 0;
  };
  void record(std::uint8_t opcode, const std::vector<std::uint8_t>& body);
  static void schema_body(std::vector<std::uint8_t>& b, const Schema& s);
  static void channel_body(std::vector<std::uint8_t>& b, const Channel& c);

  std::FILE* file_ = nullptr;
  std::unique_ptr<char[]> buffer_;
  std::string path_;
  std::uint64_t offset_ = 0;  // bytes written so far
  std::vector<Schema> schemas_;
  std::vector<Channel> channels_;
  std::vector<std::uint8_t> scratch_;
  std::uint64_t message_count_ = 0;
  std::uint64_t start_time_ = 0, end_time_ = 0;
};

}  // namespace selfmotion::recording
