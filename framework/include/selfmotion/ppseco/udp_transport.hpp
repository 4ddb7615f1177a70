// PPSeCo over UDP on IPv4, one frame per datagram: how the driver talks to the arm simulator.
// The socket is bound to `local` and exchanges frames with `peer` only; datagrams from anyone
// else are dropped and counted. Defaults are loopback-only. Construction throws
// std::invalid_argument or std::system_error naming the address; send and receive never throw.
#pragma once

#include <cstdint>
#include <string>

#include "selfmotion/ppseco/transport.hpp"

namespace selfmotion::ppseco {

inline constexpr std::uint16_t kDefaultHostPort = 47101;   // the driver's end
inline constexpr std::uint16_t kDefaultJointPort = 47102;  // the joints' (simulator's) end

struct UdpEndpoint {
  std::string address = "127.0.0.1";  // dotted IPv4
  std::uint16_t port = 0;             // 0 for local: let the kernel pick (see local_port())
};

struct UdpTransportConfig {
  UdpEndpoint local{"127.0.0.1", kDefaultHostPort};
  UdpEndpoint peer{"127.0.0.1", kDefaultJointPort};
};

class UdpTransport final : public Transport {
 public:
  explicit UdpTransport(const UdpTransportConfig& config);
  ~UdpTransport() override;
  UdpTransport(const UdpTransport&) = delete;
  UdpTransport& operator=(const UdpTransport&) = delete;

  SendResult send(std::span<const std::uint8_t> frame) noexcept override;
  ReceiveResult receive(std::span<std::uint8_t> buffer,
                        std::chrono::microseconds timeout) noexcept override;

  std::uint16_t local_port() const noexcept { return local_port_; }
  // Changes the peer, e.g. once a peer bound to port 0 knows its port. Not concurrent with I/O.
  void set_peer(const UdpEndpoint& peer);
  std::uint64_t foreign_datagrams() const noexcept { return foreign_datagrams_; }

 private:
  int fd_ = -1;
  std::uint16_t local_port_ = 0;
  std::uint32_t peer_address_ = 0;  // network byte order
  std::uint16_t peer_port_ = 0;     // network byte order
  std::uint64_t foreign_datagrams_ = 0;
  std::int64_t blocking_wait_ms_ = -1;  // the socket's SO_RCVTIMEO as last set (-1: never)
};

}  // namespace selfmotion::ppseco
