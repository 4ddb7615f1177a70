// libFuzzer target for the PPSeCo decoders. Each input is decoded as it is and once more with
// its trailing CRC recomputed, so the fuzzer reaches the body checks behind the CRC. Whatever a
// decoder accepts must encode back to exactly the same bytes. Built with ASan and UBSan.
#include <algorithm>
#include <array>
#include <cstdint>
#include <cstdlib>
#include <span>
#include <vector>

#include "selfmotion/ppseco/codec.hpp"
#include "selfmotion/ppseco/crc32c.hpp"

namespace {

using namespace selfmotion::ppseco;

template <typename Frame>
void decode_and_reencode(std::span<const std::uint8_t> bytes) {
  Frame frame;
  if (decode(bytes, frame) != FrameStatus::ok) return;
  std::array<std::uint8_t, kMaxFrameSize> again{};
  const std::size_t size = encode(frame, again);
  if (size != bytes.size() || !std::equal(bytes.begin(), bytes.end(), again.begin())) std::abort();
}

void decode_all(std::span<const std::uint8_t> bytes) {
  FrameHeader header;
  const FrameStatus header_status = decode_header(bytes, header);
  if (header_status == FrameStatus::ok && header.length != bytes.size()) std::abort();
  decode_and_reencode<CommandFrame>(bytes);
  decode_and_reencode<StatusFrame>(bytes);
  decode_and_reencode<EnumerationRequest>(bytes);
  decode_and_reencode<EnumerationResponse>(bytes);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  // An exact-size heap copy, so ASan flags any read past the end.
  const std::vector<std::uint8_t> input(data, data + size);
  decode_all(input);
  if (size >= kCrcSize) {
    std::vector<std::uint8_t> sealed = input;
    const std::uint32_t crc = crc32c(std::span(sealed).first(size - kCrcSize));
    for (std::size_t i = 0; i < kCrcSize; ++i) {
      sealed[size - kCrcSize + i] = static_cast<std::uint8_t>(crc >> (8 * i));
    }
    decode_all(sealed);
  }
  return 0;
}
