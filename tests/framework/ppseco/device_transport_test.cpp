// DeviceTransport over a pseudo-terminal (a byte stream, like a serial line) and over a
// SOCK_SEQPACKET socketpair (one frame per read, like the joints' character device).
#include "selfmotion/ppseco/device_transport.hpp"

#include <gtest/gtest.h>

#include <fcntl.h>
#include <sys/socket.h>
#include <unistd.h>

#include <array>
#include <cstdlib>
#include <system_error>
#include <vector>

#include "sample_frames.hpp"
#include "selfmotion/ppseco/codec.hpp"

namespace selfmotion::ppseco {
namespace {

using namespace std::chrono_literals;

constexpr auto kPatience = 2s;  // only reached if the test is about to fail

template <typename Frame>
std::vector<std::uint8_t> wire_of(const Frame& frame) {
  std::array<std::uint8_t, kMaxFrameSize> buffer{};
  const std::size_t size = encode(frame, buffer);
  return {buffer.begin(), buffer.begin() + static_cast<std::ptrdiff_t>(size)};
}

std::vector<std::uint8_t> received(DeviceTransport& transport) {
  std::array<std::uint8_t, kMaxFrameSize> buffer{};
  const ReceiveResult result = transport.receive(buffer, kPatience);
  EXPECT_EQ(result.status, TransportStatus::ok) << to_string(result.status);
  return {buffer.begin(), buffer.begin() + static_cast<std::ptrdiff_t>(result.size)};
}

class PtyPair : public ::testing::Test {
 protected:
  void SetUp() override {
    const int master = posix_openpt(O_RDWR | O_NOCTTY);
    ASSERT_GE(master, 0);
    ASSERT_EQ(grantpt(master), 0);
    ASSERT_EQ(unlockpt(master), 0);
    const std::string slave_path = ptsname(master);
    joints_ = std::make_unique<DeviceTransport>(slave_path);  // opened by path, as hardware is
    host_ = std::make_unique<DeviceTransport>(master, "pty master");
  }
  std::unique_ptr<DeviceTransport> joints_;
  std::unique_ptr<DeviceTransport> host_;
  test::FrameSampler sampler_{21};
};

TEST_F(PtyPair, ExchangesFramesBothWaysUnchanged) {
  const std::vector<std::uint8_t> command = wire_of(sampler_.command());
  ASSERT_EQ(host_->send(command).status, TransportStatus::ok);
  EXPECT_EQ(received(*joints_), command);
  const std::vector<std::uint8_t> status = wire_of(sampler_.status());
  ASSERT_EQ(joints_->send(status).status, TransportStatus::ok);
  EXPECT_EQ(received(*host_), status);
}

TEST_F(PtyPair, SplitsBackToBackFrames) {
  const std::vector<std::uint8_t> first = wire_of(sampler_.command());
  const std::vector<std::uint8_t> second = wire_of(EnumerationRequest{3, 4});
  ASSERT_EQ(host_->send(first).status, TransportStatus::ok);
  ASSERT_EQ(host_->send(second).status, TransportStatus::ok);
  EXPECT_EQ(received(*joints_), first);
  EXPECT_EQ(received(*joints_), second);
}

TEST_F(PtyPair, ReassemblesATornFrame) {
  const std::vector<std::uint8_t> frame = wire_of(sampler_.status());
  const std::span<const std::uint8_t> bytes(frame);
  ASSERT_EQ(joints_->send(bytes.first(50)).status, TransportStatus::ok);
  std::array<std::uint8_t, kMaxFrameSize> buffer{};
  EXPECT_EQ(host_->receive(buffer, 20ms).status, TransportStatus::timeout);
  ASSERT_EQ(joints_->send(bytes.subspan(50)).status, TransportStatus::ok);
  EXPECT_EQ(received(*host_), frame);
}

TEST_F(PtyPair, SkipsGarbageBeforeAFrame) {
  // Noise, a magic prefix, and a magic with an impossible length, then a real frame.
  const std::vector<std::uint8_t> garbage{0x00, 0xFF, 'P',  'P', 'S', 'x', 'P', 'P', 'S', 'C', 0x01,
                                          0x01, 0xFF, 0xFF, 0,   0,   0,   0,   0,   0,   0,   0};
  const std::vector<std::uint8_t> frame = wire_of(sampler_.command());
  ASSERT_EQ(host_->send(garbage).status, TransportStatus::ok);
  ASSERT_EQ(host_->send(frame).status, TransportStatus::ok);
  EXPECT_EQ(received(*joints_), frame);
  EXPECT_EQ(joints_->discarded_bytes(), garbage.size());
}

TEST_F(PtyPair, HandsUpACorruptFrameAndStillFindsTheNext) {
  std::vector<std::uint8_t> corrupt = wire_of(sampler_.command());
  corrupt[100] ^= 0x10;
  const std::vector<std::uint8_t> good = wire_of(sampler_.command());
  ASSERT_EQ(host_->send(corrupt).status, TransportStatus::ok);
  ASSERT_EQ(host_->send(good).status, TransportStatus::ok);
  const std::vector<std::uint8_t> first = received(*joints_);
  CommandFrame frame;
  EXPECT_EQ(decode(first, frame), FrameStatus::bad_crc);
  EXPECT_EQ(received(*joints_), good);
}

TEST_F(PtyPair, WaitsAtLeastTheTimeoutWhenNothingArrives) {
  std::array<std::uint8_t, kMaxFrameSize> buffer{};
  const auto start = std::chrono::steady_clock::now();
  EXPECT_EQ(joints_->receive(buffer, 30ms).status, TransportStatus::timeout);
  EXPECT_GE(std::chrono::steady_clock::now() - start, 30ms);
}

TEST_F(PtyPair, ReportsAFrameTooBigForTheBuffer) {
  ASSERT_EQ(host_->send(wire_of(sampler_.status())).status, TransportStatus::ok);
  std::array<std::uint8_t, 100> small{};
  EXPECT_EQ(joints_->receive(small, kPatience).status, TransportStatus::truncated);
  ASSERT_EQ(host_->send(wire_of(EnumerationRequest{1, 2})).status, TransportStatus::ok);
  EXPECT_EQ(received(*joints_), wire_of(EnumerationRequest{1, 2}));
}

class PacketPair : public ::testing::Test {
 protected:
  void SetUp() override {
    std::array<int, 2> ends{};
    ASSERT_EQ(socketpair(AF_UNIX, SOCK_SEQPACKET | SOCK_CLOEXEC, 0, ends.data()), 0);
    host_ = std::make_unique<DeviceTransport>(ends[0], "socketpair host end");
    joints_ = std::make_unique<DeviceTransport>(ends[1], "socketpair joint end");
  }
  std::unique_ptr<DeviceTransport> host_;
  std::unique_ptr<DeviceTransport> joints_;
};

TEST_F(PacketPair, ExchangesFramesOnePerPacket) {
  test::FrameSampler sampler(22);
  for (int n = 0; n < 50; ++n) {
    const std::vector<std::uint8_t> command = wire_of(sampler.command());
    ASSERT_EQ(host_->send(command).status, TransportStatus::ok);
    EXPECT_EQ(received(*joints_), command);
    const std::vector<std::uint8_t> status = wire_of(sampler.status());
    ASSERT_EQ(joints_->send(status).status, TransportStatus::ok);
    EXPECT_EQ(received(*host_), status);
  }
}

TEST_F(PacketPair, ReportsAClosedPeer) {
  joints_.reset();
  std::array<std::uint8_t, kMaxFrameSize> buffer{};
  EXPECT_EQ(host_->receive(buffer, kPatience).status, TransportStatus::closed);
}

TEST(DeviceTransport, OpenErrorsNameThePath) {
  try {
    DeviceTransport transport("/nonexistent/ppseco0");
    FAIL() << "expected std::system_error";
  } catch (const std::system_error& error) {
    EXPECT_NE(std::string(error.what()).find("cannot open /nonexistent/ppseco0"),
              std::string::npos);
  }
}

}  // namespace
}  // namespace selfmotion::ppseco
