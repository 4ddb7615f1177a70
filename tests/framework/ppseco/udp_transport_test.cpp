// UdpTransport between endpoints on 127.0.0.1 with kernel-chosen ports (never another address).
#include "selfmotion/ppseco/udp_transport.hpp"

#include <gtest/gtest.h>

#include <array>
#include <memory>
#include <stdexcept>
#include <system_error>

#include "sample_frames.hpp"
#include "selfmotion/ppseco/codec.hpp"

namespace selfmotion::ppseco {
namespace {

using namespace std::chrono_literals;

constexpr auto kPatience = 2s;  // only reached if the test is about to fail

std::unique_ptr<UdpTransport> loopback_endpoint() {
  // The peer is set once the other end's port is known.
  return std::make_unique<UdpTransport>(UdpTransportConfig{{"127.0.0.1", 0}, {"127.0.0.1", 1}});
}

class UdpPair : public ::testing::Test {
 protected:
  void SetUp() override {
    host_ = loopback_endpoint();
    joints_ = loopback_endpoint();
    host_->set_peer({"127.0.0.1", joints_->local_port()});
    joints_->set_peer({"127.0.0.1", host_->local_port()});
  }
  std::unique_ptr<UdpTransport> host_;
  std::unique_ptr<UdpTransport> joints_;
  std::array<std::uint8_t, kMaxFrameSize> wire_{};
  std::array<std::uint8_t, kMaxFrameSize> received_{};
};

TEST_F(UdpPair, ExchangesFramesBothWaysUnchanged) {
  test::FrameSampler sampler(11);
  const std::size_t command_size = encode(sampler.command(), wire_);
  ASSERT_EQ(host_->send(std::span(wire_).first(command_size)).status, TransportStatus::ok);
  ReceiveResult result = joints_->receive(received_, kPatience);
  ASSERT_EQ(result.status, TransportStatus::ok);
  ASSERT_EQ(result.size, command_size);
  EXPECT_TRUE(std::equal(wire_.begin(), wire_.begin() + command_size, received_.begin()));
  CommandFrame command;
  EXPECT_EQ(decode(std::span(received_).first(result.size), command), FrameStatus::ok);

  const std::size_t status_size = encode(sampler.status(), wire_);
  ASSERT_EQ(joints_->send(std::span(wire_).first(status_size)).status, TransportStatus::ok);
  result = host_->receive(received_, kPatience);
  ASSERT_EQ(result.status, TransportStatus::ok);
  ASSERT_EQ(result.size, status_size);
  EXPECT_TRUE(std::equal(wire_.begin(), wire_.begin() + status_size, received_.begin()));
}

TEST_F(UdpPair, FramesArriveInOrderOnePerReceive) {
  for (std::uint32_t sequence = 0; sequence < 20; ++sequence) {
    const std::size_t size = encode(EnumerationRequest{sequence, sequence}, wire_);
    ASSERT_EQ(host_->send(std::span(wire_).first(size)).status, TransportStatus::ok);
  }
  for (std::uint32_t sequence = 0; sequence < 20; ++sequence) {
    const ReceiveResult result = joints_->receive(received_, kPatience);
    ASSERT_EQ(result.status, TransportStatus::ok);
    EnumerationRequest request;
    ASSERT_EQ(decode(std::span(received_).first(result.size), request), FrameStatus::ok);
    EXPECT_EQ(request.sequence, sequence);
  }
}

TEST_F(UdpPair, WaitsAtLeastTheTimeoutWhenNothingArrives) {
  const auto start = std::chrono::steady_clock::now();
  EXPECT_EQ(host_->receive(received_, 30ms).status, TransportStatus::timeout);
  EXPECT_GE(std::chrono::steady_clock::now() - start, 30ms);
  EXPECT_EQ(host_->receive(received_, 0us).status, TransportStatus::timeout);
}

TEST_F(UdpPair, DropsDatagramsFromAnyoneButThePeer) {
  const std::unique_ptr<UdpTransport> stranger = loopback_endpoint();
  stranger->set_peer({"127.0.0.1", host_->local_port()});
  const std::size_t size = encode(EnumerationRequest{1, 1}, wire_);
  ASSERT_EQ(stranger->send(std::span(wire_).first(size)).status, TransportStatus::ok);
  EXPECT_EQ(host_->receive(received_, 50ms).status, TransportStatus::timeout);
  EXPECT_EQ(host_->foreign_datagrams(), 1u);
  ASSERT_EQ(joints_->send(std::span(wire_).first(size)).status, TransportStatus::ok);
  EXPECT_EQ(host_->receive(received_, kPatience).status, TransportStatus::ok);
}

TEST_F(UdpPair, ReportsAFrameTooBigForTheBuffer) {
  const std::size_t size = encode(EnumerationRequest{1, 1}, wire_);
  ASSERT_EQ(host_->send(std::span(wire_).first(size)).status, TransportStatus::ok);
  std::array<std::uint8_t, 10> small{};
  EXPECT_EQ(joints_->receive(small, kPatience).status, TransportStatus::truncated);
}

TEST_F(UdpPair, RefusesToSendMoreThanTheLargestFrame) {
  std::array<std::uint8_t, kMaxFrameSize + 1> oversized{};
  EXPECT_EQ(host_->send(oversized).status, TransportStatus::too_large);
}

TEST(UdpTransport, DefaultsAreLoopbackOnly) {
  const UdpTransportConfig config;
  EXPECT_EQ(config.local.address, "127.0.0.1");
  EXPECT_EQ(config.peer.address, "127.0.0.1");
  EXPECT_EQ(config.local.port, kDefaultHostPort);
  EXPECT_EQ(config.peer.port, kDefaultJointPort);
}

template <typename Error>
std::string error_of(const UdpTransportConfig& config) {
  try {
    UdpTransport transport(config);
  } catch (const Error& error) {
    return error.what();
  }
  return "no error";
}

TEST(UdpTransport, ConstructionErrorsNameTheAddress) {
  EXPECT_NE(
      error_of<std::invalid_argument>({{"localhost", 0}, {"127.0.0.1", 1}}).find("'localhost'"),
      std::string::npos);
  EXPECT_NE(
      error_of<std::invalid_argument>({{"127.0.0.1", 0}, {"127.0.0.300", 1}}).find("'127.0.0.300'"),
      std::string::npos);
  EXPECT_NE(error_of<std::invalid_argument>({{"127.0.0.1", 0}, {"127.0.0.1", 0}}).find("got 0"),
            std::string::npos);
  const std::unique_ptr<UdpTransport> taken = loopback_endpoint();
  const std::string port = std::to_string(taken->local_port());
  EXPECT_NE(error_of<std::system_error>({{"127.0.0.1", taken->local_port()}, {"127.0.0.1", 1}})
                .find("cannot bind 127.0.0.1:" + port),
            std::string::npos);
}

}  // namespace
}  // namespace selfmotion::ppseco
