// InProcessLink: frames between a host end and a handler in the same process. The oracle is the
// frame itself: the bytes the handler sees and the host receives are compared with those sent,
// and decode() must accept them.
#include "selfmotion/ppseco/in_process_link.hpp"

#include <gtest/gtest.h>

#include <array>
#include <atomic>
#include <thread>
#include <vector>

#include "sample_frames.hpp"
#include "selfmotion/ppseco/codec.hpp"

namespace selfmotion::ppseco {
namespace {

using namespace std::chrono_literals;

// A joint side: keeps what it is given; answers each frame with `answers` copies of `answer`.
class Echo final : public FrameHandler {
 public:
  explicit Echo(Transport* joints) : joints_(joints) {}
  void on_frame(std::span<const std::uint8_t> frame) noexcept override {
    seen.emplace_back(frame.begin(), frame.end());
    for (int i = 0; i < answers; ++i) last_send = joints_->send(answer).status;
  }
  std::vector<std::vector<std::uint8_t>> seen;
  std::span<const std::uint8_t> answer;
  int answers = 1;
  TransportStatus last_send = TransportStatus::ok;

 private:
  Transport* joints_;
};

TEST(InProcessLink, TheHandlerSeesTheFrameAndItsAnswerIsWaitingWhenSendReturns) {
  const auto link = InProcessLink::named("link_test_exchange");
  const auto host = link->host_end();
  const auto joints = link->joint_end();
  Echo echo(joints.get());
  ASSERT_TRUE(link->attach(&echo));
  test::FrameSampler sampler(5);
  std::array<std::uint8_t, kMaxFrameSize> command{}, status{}, received{};
  const std::size_t command_size = encode(sampler.command(), command);
  const std::size_t status_size = encode(sampler.status(), status);
  echo.answer = std::span(status).first(status_size);

  ASSERT_EQ(host->send(std::span(command).first(command_size)).status, TransportStatus::ok);
  ASSERT_EQ(echo.seen.size(), 1u);
  EXPECT_EQ(echo.seen[0], std::vector<std::uint8_t>(command.begin(), command.begin() + command_size));
  const ReceiveResult r = host->receive(received, 0us);
  ASSERT_EQ(r.status, TransportStatus::ok);
  ASSERT_EQ(r.size, status_size);
  EXPECT_TRUE(std::equal(status.begin(), status.begin() + status_size, received.begin()));
  StatusFrame decoded;
  EXPECT_EQ(decode(std::span(received).first(r.size), decoded), FrameStatus::ok);
  // Nothing more will come until the host sends again: receive says so at once, whatever it may wait.
  EXPECT_EQ(host->receive(received, 10s).status, TransportStatus::timeout);
  // The joints' end never receives: its frames come through the handler.
  EXPECT_EQ(joints->receive(received, 0us).status, TransportStatus::timeout);
  link->detach(&echo);
}

TEST(InProcessLink, AnswersArriveInOrderOnePerReceive) {
  const auto link = InProcessLink::named("link_test_order");
  const auto host = link->host_end();
  const auto joints = link->joint_end();
  // Answers queued by the joints' end, as a held-back status is sent beside the next one.
  std::array<std::uint8_t, kMaxFrameSize> wire{}, received{};
  for (std::uint32_t sequence = 0; sequence < 20; ++sequence) {
    const std::size_t size = encode(EnumerationRequest{sequence, sequence}, wire);
    ASSERT_EQ(joints->send(std::span(wire).first(size)).status, TransportStatus::ok);
  }
  for (std::uint32_t sequence = 0; sequence < 20; ++sequence) {
    const ReceiveResult r = host->receive(received, 0us);
    ASSERT_EQ(r.status, TransportStatus::ok);
    EnumerationRequest request;
    ASSERT_EQ(decode(std::span(received).first(r.size), request), FrameStatus::ok);
    EXPECT_EQ(request.sequence, sequence);
  }
  EXPECT_EQ(host->receive(received, 0us).status, TransportStatus::timeout);
}

TEST(InProcessLink, AFullQueueTurnsFramesAwayAndCountsThem) {
  const auto link = InProcessLink::named("link_test_full");
  const auto host = link->host_end();
  const auto joints = link->joint_end();
  std::array<std::uint8_t, kMaxFrameSize> wire{}, received{};
  const std::size_t size = encode(EnumerationRequest{1, 1}, wire);
  for (std::size_t i = 0; i < InProcessLink::kQueueFrames; ++i)
    ASSERT_EQ(joints->send(std::span(wire).first(size)).status, TransportStatus::ok) << i;
  EXPECT_EQ(joints->send(std::span(wire).first(size)).status, TransportStatus::would_block);
  EXPECT_EQ(link->dropped_to_host(), 1u);
  // One taken, one more fits.
  ASSERT_EQ(host->receive(received, 0us).status, TransportStatus::ok);
  EXPECT_EQ(joints->send(std::span(wire).first(size)).status, TransportStatus::ok);
  EXPECT_EQ(link->dropped_to_host(), 1u);
}

TEST(InProcessLink, OversizeFramesAndSmallBuffersAreRefused) {
  const auto link = InProcessLink::named("link_test_sizes");
  const auto host = link->host_end();
  const auto joints = link->joint_end();
  Echo echo(joints.get());
  ASSERT_TRUE(link->attach(&echo));
  std::vector<std::uint8_t> big(kMaxFrameSize + 1, 0x5a);
  EXPECT_EQ(host->send(big).status, TransportStatus::too_large);
  EXPECT_EQ(joints->send(big).status, TransportStatus::too_large);
  EXPECT_TRUE(echo.seen.empty());
  // A frame larger than the receiver's buffer is dropped whole, as a datagram would be.
  std::array<std::uint8_t, kMaxFrameSize> wire{};
  const std::size_t size = encode(EnumerationRequest{3, 3}, wire);
  ASSERT_EQ(joints->send(std::span(wire).first(size)).status, TransportStatus::ok);
  std::array<std::uint8_t, 4> tiny{};
  EXPECT_EQ(host->receive(tiny, 0us).status, TransportStatus::truncated);
  std::array<std::uint8_t, kMaxFrameSize> received{};
  EXPECT_EQ(host->receive(received, 0us).status, TransportStatus::timeout);
  link->detach(&echo);
}

TEST(InProcessLink, WithoutAHandlerTheHostsFramesFindNobody) {
  const auto link = InProcessLink::named("link_test_unserved");
  const auto host = link->host_end();
  std::array<std::uint8_t, kMaxFrameSize> wire{}, received{};
  const std::size_t size = encode(EnumerationRequest{1, 1}, wire);
  EXPECT_FALSE(link->attached());
  EXPECT_EQ(host->send(std::span(wire).first(size)).status, TransportStatus::closed);
  EXPECT_EQ(host->receive(received, 0us).status, TransportStatus::timeout);
  // Served, then no longer: the frames find nobody again.
  const auto joints = link->joint_end();
  Echo echo(joints.get());
  echo.answer = std::span(wire).first(size);
  ASSERT_TRUE(link->attach(&echo));
  EXPECT_EQ(host->send(std::span(wire).first(size)).status, TransportStatus::ok);
  link->detach(&echo);
  EXPECT_EQ(host->send(std::span(wire).first(size)).status, TransportStatus::closed);
  EXPECT_EQ(echo.seen.size(), 1u);
}

TEST(InProcessLink, OneHandlerServesALinkAndNamesFindTheSameLink) {
  const auto a = InProcessLink::named("link_test_names");
  const auto b = InProcessLink::named("link_test_names");
  const auto other = InProcessLink::named("link_test_names_other");
  EXPECT_EQ(a.get(), b.get());
  EXPECT_NE(a.get(), other.get());
  EXPECT_EQ(a->name(), "link_test_names");
  EXPECT_THROW(InProcessLink::named(""), std::invalid_argument);

  const auto joints = a->joint_end();
  Echo first(joints.get()), second(joints.get());
  EXPECT_TRUE(a->attach(&first));
  EXPECT_TRUE(a->attach(&first));    // already serving: still so
  EXPECT_FALSE(a->attach(&second));  // another one: refused
  EXPECT_FALSE(other->attached());
  a->detach(&second);                // not serving: nothing happens
  EXPECT_TRUE(b->attached());
  a->detach(&first);
  EXPECT_FALSE(b->attached());
  EXPECT_TRUE(a->attach(&second));
  a->detach(&second);
}

TEST(InProcessLink, ALinkNobodyHoldsIsGoneAndTheNameStartsAfresh) {
  std::array<std::uint8_t, kMaxFrameSize> wire{}, received{};
  const std::size_t size = encode(EnumerationRequest{1, 1}, wire);
  {
    // A frame left waiting on a link whose holders all go.
    const auto link = InProcessLink::named("link_test_lifetime");
    ASSERT_EQ(link->joint_end()->send(std::span(wire).first(size)).status, TransportStatus::ok);
  }
  const auto link = InProcessLink::named("link_test_lifetime");
  EXPECT_EQ(link->host_end()->receive(received, 0us).status, TransportStatus::timeout);
  // While a holder remains, the name finds the link and what waits on it.
  ASSERT_EQ(link->joint_end()->send(std::span(wire).first(size)).status, TransportStatus::ok);
  EXPECT_EQ(InProcessLink::named("link_test_lifetime")->host_end()->receive(received, 0us).status, TransportStatus::ok);
}

TEST(InProcessLink, DetachWaitsForAFrameBeingHandled) {
  const auto link = InProcessLink::named("link_test_detach");
  const auto host = link->host_end();
  // A handler that stays inside on_frame until released.
  struct Slow final : FrameHandler {
    std::atomic<bool> inside{false}, release{false};
    void on_frame(std::span<const std::uint8_t>) noexcept override {
      inside.store(true);
      while (!release.load()) std::this_thread::yield();
    }
  } slow;
  ASSERT_TRUE(link->attach(&slow));
  std::array<std::uint8_t, kMaxFrameSize> wire{};
  const std::size_t size = encode(EnumerationRequest{1, 1}, wire);
  std::thread sender([&] { host->send(std::span(wire).first(size)); });
  while (!slow.inside.load()) std::this_thread::yield();
  std::atomic<bool> detached{false};
  std::thread detacher([&] {
    link->detach(&slow);
    detached.store(true);
  });
  // The handler is still running: detach cannot have returned, however long it is given.
  std::this_thread::sleep_for(20ms);
  EXPECT_FALSE(detached.load());
  slow.release.store(true);
  sender.join();
  detacher.join();
  EXPECT_TRUE(detached.load());
  EXPECT_FALSE(link->attached());
}

}  // namespace
}  // namespace selfmotion::ppseco
