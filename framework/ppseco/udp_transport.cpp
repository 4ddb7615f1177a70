#include "selfmotion/ppseco/udp_transport.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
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
  fd_ = socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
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
  for (;;) {
    sockaddr_in sender{};
    socklen_t sender_size = sizeof sender;
    // MSG_TRUNC makes recvfrom report the datagram's real size, so oversize frames are seen.
    const ssize_t size = recvfrom(fd_, buffer.data(), buffer.size(), MSG_DONTWAIT | MSG_TRUNC,
                                  reinterpret_cast<sockaddr*>(&sender), &sender_size);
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
