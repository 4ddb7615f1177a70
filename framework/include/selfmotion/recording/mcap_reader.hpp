// Reads the messages of an MCAP file as the recorder writes it (mcap_writer.hpp): the data
// section, record by record, unchunked. Chunked or compressed files (other writers) are refused
// with a message; the summary is not needed.
#pragma once

#include <cstdint>
#include <functional>
#include <span>
#include <string>

namespace selfmotion::recording {

// Calls on_message(topic, log_time_ns, data) for every Message record, in file order. Throws
// std::runtime_error naming the file on a bad magic, a truncated record or a Chunk record.
void read_mcap_messages(const std::string& path,
                        const std::function<void(const std::string& topic, std::uint64_t log_time_ns,
                                                 std::span<const std::uint8_t> data)>& on_message);

}  // namespace selfmotion::recording
