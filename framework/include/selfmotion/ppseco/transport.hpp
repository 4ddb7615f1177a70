// How PPSeCo frames travel: one whole frame per send, one whole frame per receive. The driver
// talks to this interface only, so it serves the simulator (UdpTransport) and the hardware
// (DeviceTransport) alike. send and receive never throw and never allocate; they are meant for
// the 1 kHz loop. An instance is used by one thread at a time.
#pragma once

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <span>

namespace selfmotion::ppseco {

enum class TransportStatus : std::uint8_t {
  ok = 0,
  timeout,      // nothing arrived within the timeout
  would_block,  // send: the outgoing queue is full, the frame was dropped
  truncated,    // receive: the frame did not fit the buffer and was dropped
  too_large,    // send: the frame exceeds kMaxFrameSize
  closed,       // the peer or device went away
  io_error,     // any other operating-system error; errno_value says which
};

const char* to_string(TransportStatus status) noexcept;

struct ReceiveResult {
  TransportStatus status = TransportStatus::timeout;
  std::size_t size = 0;  // bytes of the frame written to the buffer when status is ok
  int errno_value = 0;   // set when status is io_error
};

struct SendResult {
  TransportStatus status = TransportStatus::ok;
  int errno_value = 0;  // set when status is io_error
};

class Transport {
 public:
  virtual ~Transport() = default;

  // Sends one frame. Never blocks longer than the device's own write path.
  virtual SendResult send(std::span<const std::uint8_t> frame) noexcept = 0;
  // Waits at most `timeout` (zero: just look) for one frame and copies it into `buffer`.
  virtual ReceiveResult receive(std::span<std::uint8_t> buffer,
                                std::chrono::microseconds timeout) noexcept = 0;
};

}  // namespace selfmotion::ppseco
