#include "cyclone_cdr.hpp"

#include <dds/ddsi/ddsi_cdrstream.h>

namespace selfmotion::recorder {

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

}  // namespace selfmotion::recorder
