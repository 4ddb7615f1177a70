// The CDR of a selfmotion message as Cyclone DDS puts it on the wire: XCDR1, little endian, with
// the 4-byte encapsulation header 00 01 00 00 in front. Cyclone 0.10.2 serialises from the
// idlc-generated ops of the type's topic descriptor (dds_stream_writeLE, exported from libddsc
// in its ddsi headers), so the bytes follow framework/msgs/selfmotion_msgs.idl exactly.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include <dds/dds.h>

namespace selfmotion::recording {

// Replaces `out` with the encapsulated CDR of `sample` (a C struct of `descriptor`'s type).
void cyclone_cdr(std::vector<std::uint8_t>& out, const dds_topic_descriptor_t& descriptor, const void* sample);

// The reverse, for fixed-size types (no heap memory in the sample): checks the encapsulation
// (CDR_LE or CDR_BE, XCDR1) and the data against the type (dds_stream_normalize_data), then fills
// `sample`. False when the bytes are not a valid sample of the type.
bool cyclone_from_cdr(std::span<const std::uint8_t> cdr, const dds_topic_descriptor_t& descriptor, void* sample);

}  // namespace selfmotion::recording
