#include "selfmotion/recording/cyclone_cdr.hpp"

#include <dds/ddsi/ddsi_cdrstream.h>

namespace selfmotion::recording {

namespace {
constexpr std::uint32_t kXcdr1 = 1;  // CDR_ENC_VERSION_1 (dds/ddsi/q_protocol.h)
}

void cyclone_cdr(std::vector<std::uint8_t>& out, const dds_topic_descriptor_t& descriptor, const void* sample) {
  dds_ostreamLE_t os;
  dds_ostreamLE_init(&os, 0, kXcdr1);
  dds_stream_writeLE(&os, static_cast<const char*>(sample), descriptor.m_ops);
  out.assign({0x00, 0x01, 0x00, 0x00});  // CDR_LE; offsets in the stream start after it
  out.insert(out.end(), os.x.m_buffer, os.x.m_buffer + os.x.m_index);
  dds_ostreamLE_fini(&os);
}

bool cyclone_from_cdr(std::span<const std::uint8_t> cdr, const dds_topic_descriptor_t& descriptor, void* sample) {
  if (cdr.size() < 4 || cdr[0] != 0x00 || (cdr[1] != 0x00 && cdr[1] != 0x01)) return false;
  const bool big_endian = cdr[1] == 0x00;
  std::vector<char> data(cdr.begin() + 4, cdr.end());  // normalising byte-swaps in place
  std::uint32_t off = 0;
  const auto size = static_cast<std::uint32_t>(data.size());
  if (!dds_stream_normalize_data(data.data(), &off, size, big_endian, kXcdr1, descriptor.m_ops)) return false;
  dds_istream_t is;
  dds_istream_init(&is, size, data.data(), kXcdr1);
  dds_stream_read(&is, static_cast<char*>(sample), descriptor.m_ops);
  dds_istream_fini(&is);
  return true;
}

}  // namespace selfmotion::recording
