// PPSeCo over a file descriptor: the joints' character device (/dev/ppseco0), a pty, or any
// bidirectional descriptor (a socketpair in tests). Packet devices deliver one frame per read;
// byte streams (ptys) are cut into frames by looking for the magic and the length field, so
// the receiver resynchronises after garbage or a torn frame. Terminals are switched to raw mode.
// Construction throws std::system_error naming the path; send and receive never throw and
// never allocate (the reassembly buffer is a member).
#pragma once

#include <array>
#include <cstdint>
#include <string>

#include "selfmotion/ppseco/frames.hpp"
#include "selfmotion/ppseco/transport.hpp"

namespace selfmotion::ppseco {

class DeviceTransport final : public Transport {
 public:
  // Opens `path` read-write, non-blocking.
  explicit DeviceTransport(const std::string& path);
  // Takes ownership of an open descriptor; `name` appears in error messages.
  DeviceTransport(int fd, std::string name);
  ~DeviceTransport() override;
  DeviceTransport(const DeviceTransport&) = delete;
  DeviceTransport& operator=(const DeviceTransport&) = delete;

  SendResult send(std::span<const std::uint8_t> frame) noexcept override;
  ReceiveResult receive(std::span<std::uint8_t> buffer,
                        std::chrono::microseconds timeout) noexcept override;

  // Bytes skipped while looking for the start of a frame.
  std::uint64_t discarded_bytes() const noexcept { return discarded_bytes_; }

 private:
  void prepare_descriptor();
  bool take_frame(std::span<std::uint8_t> buffer, ReceiveResult& result) noexcept;
  void consume(std::size_t count) noexcept;

  int fd_ = -1;
  std::string name_;
  std::array<std::uint8_t, 2 * kMaxFrameSize> pending_{};
  std::size_t pending_size_ = 0;
  std::uint64_t discarded_bytes_ = 0;
};

}  // namespace selfmotion::ppseco
