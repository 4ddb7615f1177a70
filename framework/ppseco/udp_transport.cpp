#include "selfmotion/ppseco/udp_transport.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <sys/time.h>
#include <unistd.h>

#include <cerrno>
#include <stdexcept>
#include <system_error>

#include "poll_wait.hpp"
#include "selfmotion/ppseco/frames.hpp"

namespace selfmotion::ppseco {
namespace {

sockaddr_in to_socket_address(const UdpEndpoint& endpoint, const char* role) {
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_port = htons(endpoint.port);
  if (inet_pton(AF_INET, endpoint.address.c_str(), &address.sin_addr) != 1) {
    throw std::invalid_argument(std::string("ppseco udp: ") + role +
                                " address: expected a dotted IPv4 address, got '" +
                                endpoint.address + "'");
  }
  return address;
}

std::string describe(const UdpEndpoint& endpoint) {
  return endpoint.address + ":" + std::to_string(endpoint.port);
}

}  // namespace

UdpTransport::UdpTransport(const UdpTransportConfig& config) {
  const sockaddr_in local = to_socket_address(config.local, "local");
  set_peer(config.peer);
  // A blocking socket: every call but receive()'s long wait passes MSG_DONTWAIT.
  fd_ = socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd_ < 0) {
    throw std::system_error(errno, std::generic_category(), "ppseco udp: cannot create a socket");
  }
  if (bind(fd_, reinterpret_cast<const sockaddr*>(&local), sizeof local) != 0) {
    const int error = errno;
    close(fd_);
    throw std::system_error(error, std::generic_category(),
                            "ppseco udp: cannot bind " + describe(config.local));
  }
  sockaddr_in bound{};
  socklen_t bound_size = sizeof bound;
  if (getsockname(fd_, reinterpret_cast<sockaddr*>(&bound), &bound_size) != 0) {
    const int error = errno;
    close(fd_);
    throw std::system_error(error, std::generic_category(),
                            "ppseco udp: cannot read the port bound for " + describe(config.local));
  }
  local_port_ = ntohs(bound.sin_port);
}

UdpTransport::~UdpTransport() {
  close(fd_);
}

void UdpTransport::set_peer(const UdpEndpoint& peer) {
  const sockaddr_in address = to_socket_address(peer, "peer");
  if (peer.port == 0) {
    throw std::invalid_argument("ppseco udp: peer " + describe(peer) +
                                ": expected a port in 1..65535, got 0");
  }
  peer_address_ = address.sin_addr.s_addr;
  peer_port_ = address.sin_port;
}

SendResult UdpTransport::send(std::span<const std::uint8_t> frame) noexcept {
  if (frame.size() > kMaxFrameSize) return {TransportStatus::too_large, 0};
  sockaddr_in peer{};
  peer.sin_family = AF_INET;
  peer.sin_addr.s_addr = peer_address_;
  peer.sin_port = peer_port_;
  for (;;) {
    const ssize_t sent = sendto(fd_, frame.data(), frame.size(), MSG_DONTWAIT,
                                reinterpret_cast<const sockaddr*>(&peer), sizeof peer);
    if (sent >= 0) return {TransportStatus::ok, 0};
    if (errno == EINTR) continue;
    if (errno == EAGAIN || errno == EWOULDBLOCK || errno == ENOBUFS) {
      return {TransportStatus::would_block, errno};
    }
    return {TransportStatus::io_error, errno};
  }
}

ReceiveResult UdpTransport::receive(std::span<std::uint8_t> buffer,
                                    std::chrono::microseconds timeout) noexcept {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  // A long wait (the lockstep answer, awaited with a timeout of many cycles) is one blocking
  // recvfrom with the socket's receive timeout, not a recvfrom, a ppoll and a recvfrom: two
  // system calls fewer a cycle on each end of the bus. The blocking part ends 20 ms or more
  // before the deadline (the kernel rounds the timeout up to its tick), and is set in 10 ms steps
  // so that a steady caller sets it once; the rest of the wait is the precise path below.
  constexpr std::int64_t kMarginMs = 20, kStepMs = 10;
  const std::int64_t block_ms = (timeout.count() / 1000 - kMarginMs) / kStepMs * kStepMs;
  int flags = MSG_DONTWAIT;
  if (block_ms > 0) {
    if (block_ms != blocking_wait_ms_) {
      const timeval wait{static_cast<time_t>(block_ms / 1000), static_cast<suseconds_t>(block_ms % 1000 * 1000)};
      if (setsockopt(fd_, SOL_SOCKET, SO_RCVTIMEO, &wait, sizeof wait) == 0) blocking_wait_ms_ = block_ms;
    }
    if (block_ms == blocking_wait_ms_) flags = 0;
  }
  for (;;) {
    sockaddr_in sender{};
    socklen_t sender_size = sizeof sender;
    // MSG_TRUNC makes recvfrom report the datagram's real size, so oversize frames are seen.
    const ssize_t size = recvfrom(fd_, buffer.data(), buffer.size(), flags | MSG_TRUNC,
                                  reinterpret_cast<sockaddr*>(&sender), &sender_size);
    flags = MSG_DONTWAIT;  // blocks at most once: after it, the precise path
    if (size >= 0) {
      if (sender.sin_addr.s_addr != peer_address_ || sender.sin_port != peer_port_) {
        ++foreign_datagrams_;
        continue;
      }
      if (static_cast<std::size_t>(size) > buffer.size()) return {TransportStatus::truncated, 0, 0};
      return {TransportStatus::ok, static_cast<std::size_t>(size), 0};
    }
    if (errno == EINTR) continue;
    if (errno != EAGAIN && errno != EWOULDBLOCK) return {TransportStatus::io_error, 0, errno};
    switch (detail::wait_for(fd_, POLLIN, deadline)) {
      case detail::WaitResult::ready: break;
      case detail::WaitResult::timeout: return {TransportStatus::timeout, 0, 0};
      case detail::WaitResult::hangup: return {TransportStatus::closed, 0, 0};
      case detail::WaitResult::error: return {TransportStatus::io_error, 0, errno};
    }
  }
}

}  // namespace selfmotion::ppseco
