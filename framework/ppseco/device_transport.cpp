#include "selfmotion/ppseco/device_transport.hpp"

#include <fcntl.h>
#include <termios.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <string>
#include <system_error>
#include <utility>

#include "poll_wait.hpp"
#include "selfmotion/ppseco/codec.hpp"
#include "wire.hpp"

namespace selfmotion::ppseco {
namespace {

// A writer that stalls this long in the middle of a frame has failed; the reader resynchronises.
constexpr std::chrono::milliseconds kWriteStallLimit{1};

}  // namespace

DeviceTransport::DeviceTransport(const std::string& path) : name_(path) {
  fd_ = open(path.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (fd_ < 0) {
    throw std::system_error(errno, std::generic_category(), "ppseco device: cannot open " + path);
  }
  prepare_descriptor();
}

DeviceTransport::DeviceTransport(int fd, std::string name) : fd_(fd), name_(std::move(name)) {
  if (fd_ < 0) {
    throw std::system_error(EBADF, std::generic_category(), "ppseco device: " + name_);
  }
  prepare_descriptor();
}

DeviceTransport::~DeviceTransport() {
  close(fd_);
}

void DeviceTransport::prepare_descriptor() {
  const int flags = fcntl(fd_, F_GETFL);
  if (flags < 0 || fcntl(fd_, F_SETFL, flags | O_NONBLOCK) != 0) {
    const int error = errno;
    close(fd_);
    throw std::system_error(error, std::generic_category(),
                            "ppseco device: cannot make " + name_ + " non-blocking");
  }
  termios settings{};
  if (tcgetattr(fd_, &settings) != 0) return;  // not a terminal: nothing to undo
  // A terminal's line discipline would echo, translate CR/LF and buffer lines: frames are binary.
  cfmakeraw(&settings);
  if (tcsetattr(fd_, TCSANOW, &settings) != 0) {
    const int error = errno;
    close(fd_);
    throw std::system_error(error, std::generic_category(),
                            "ppseco device: cannot set " + name_ + " to raw mode");
  }
}

SendResult DeviceTransport::send(std::span<const std::uint8_t> frame) noexcept {
  if (frame.size() > kMaxFrameSize) return {TransportStatus::too_large, 0};
  std::size_t written = 0;
  const auto deadline = std::chrono::steady_clock::now() + kWriteStallLimit;
  while (written < frame.size()) {
    const ssize_t count = write(fd_, frame.data() + written, frame.size() - written);
    if (count > 0) {
      written += static_cast<std::size_t>(count);
      continue;
    }
    if (count < 0 && errno == EINTR) continue;
    if (count < 0 && errno == EIO) return {TransportStatus::closed, errno};
    if (count < 0 && errno != EAGAIN && errno != EWOULDBLOCK) {
      return {TransportStatus::io_error, errno};
    }
    if (written == 0) return {TransportStatus::would_block, EAGAIN};
    if (detail::wait_for(fd_, POLLOUT, deadline) != detail::WaitResult::ready) {
      return {TransportStatus::io_error, EAGAIN};
    }
  }
  return {TransportStatus::ok, 0};
}

ReceiveResult DeviceTransport::receive(std::span<std::uint8_t> buffer,
                                       std::chrono::microseconds timeout) noexcept {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  for (;;) {
    ReceiveResult result;
    if (take_frame(buffer, result)) return result;
    const ssize_t count =
        read(fd_, pending_.data() + pending_size_, pending_.size() - pending_size_);
    if (count > 0) {
      pending_size_ += static_cast<std::size_t>(count);
      continue;
    }
    if (count == 0) return {TransportStatus::closed, 0, 0};
    if (errno == EINTR) continue;
    if (errno == EIO) return {TransportStatus::closed, 0, 0};  // a pty whose other end closed
    if (errno != EAGAIN && errno != EWOULDBLOCK) return {TransportStatus::io_error, 0, errno};
    switch (detail::wait_for(fd_, POLLIN, deadline)) {
      case detail::WaitResult::ready: break;
      case detail::WaitResult::timeout: return {TransportStatus::timeout, 0, 0};
      case detail::WaitResult::hangup: return {TransportStatus::closed, 0, 0};
      case detail::WaitResult::error: return {TransportStatus::io_error, 0, errno};
    }
  }
}

// Cuts the next frame out of pending_. A candidate starts with the magic and has a plausible
// length; one that fails the header or CRC check is still handed up (so the driver counts it)
// but only its first byte is consumed, so a real frame hidden inside it is found next.
bool DeviceTransport::take_frame(std::span<std::uint8_t> buffer, ReceiveResult& result) noexcept {
  for (;;) {
    std::size_t start = 0;
    while (start < pending_size_) {
      const std::size_t compared = std::min(kMagic.size(), pending_size_ - start);
      if (std::equal(kMagic.begin(), kMagic.begin() + compared, pending_.begin() + start)) break;
      ++start;
    }
    consume(start);
    discarded_bytes_ += start;
    if (pending_size_ < kHeaderSize) return false;
    const std::size_t length = wire::load_u16(pending_, wire::kLengthAt);
    if (length < kMinFrameSize || length > kMaxFrameSize) {
      consume(1);
      ++discarded_bytes_;
      continue;
    }
    if (pending_size_ < length) return false;
    const std::span<const std::uint8_t> candidate(pending_.data(), length);
    FrameHeader header;
    const bool intact = decode_header(candidate, header) == FrameStatus::ok;
    if (buffer.size() < length) {
      result = {TransportStatus::truncated, 0, 0};
    } else {
      std::copy(candidate.begin(), candidate.end(), buffer.begin());
      result = {TransportStatus::ok, length, 0};
    }
    consume(intact ? length : 1);
    return true;
  }
}

void DeviceTransport::consume(std::size_t count) noexcept {
  std::copy(pending_.begin() + static_cast<std::ptrdiff_t>(count),
            pending_.begin() + static_cast<std::ptrdiff_t>(pending_size_), pending_.begin());
  pending_size_ -= count;
}

}  // namespace selfmotion::ppseco
