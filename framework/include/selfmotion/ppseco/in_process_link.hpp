// InProcessLink: PPSeCo between a driver and a simulated joint side in the same process, with a
// function call where UdpTransport has a socket. The frames are the same bytes, through the
// same codec, CRC and state machine on both ends, and the simulator's fault injection applies
// as before; what goes is the socket and the thread on the joints' side: the host's send()
// hands the frame to the joints' handler on the host's own thread, and the handler's answers
// wait in the host end's queue for the receive() that follows. In lockstep that is the whole
// bus cycle on one thread, two thread hand-offs a cycle fewer (docs/PPSECO.md, "Transports").
//
// Not for a joint side with a clock of its own (realtime clocking ticks on a thread of its own):
// the handler would run on two threads. Not across processes or hosts.
//
// Links are found by name, process-wide: both ends ask for the same name, in any order, and
// get the same link. One handler at a time serves a link.
//
// Real-time: send and receive on both ends allocate nothing, lock nothing and never throw. The
// host end's receive never waits: whatever answers a frame is queued by the time its send
// returns, so an empty queue stays empty until the host sends again. named(), the transports'
// construction, attach() and detach() are not real-time.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <span>
#include <string>

#include "selfmotion/ppseco/frames.hpp"
#include "selfmotion/ppseco/transport.hpp"

namespace selfmotion::ppseco {

// The joints' side of a link: takes each frame the host sends, on the host's thread.
class FrameHandler {
 public:
  virtual ~FrameHandler() = default;
  virtual void on_frame(std::span<const std::uint8_t> frame) noexcept = 0;
};

class InProcessLink : public std::enable_shared_from_this<InProcessLink> {
 public:
  // The link of this name in this process; made on first use, gone with its last holder.
  // Throws std::invalid_argument for an empty name.
  static std::shared_ptr<InProcessLink> named(const std::string& name);

  InProcessLink(const InProcessLink&) = delete;
  InProcessLink& operator=(const InProcessLink&) = delete;

  const std::string& name() const noexcept { return name_; }

  // The joints' side starts and stops serving. attach() returns false when another handler
  // serves the link (true when this one already does). detach() returns once no frame is being
  // handled; it does nothing for a handler that does not serve the link.
  bool attach(FrameHandler* handler) noexcept;
  void detach(FrameHandler* handler) noexcept;
  bool attached() const noexcept { return handler_.load() != nullptr; }

  // The host's end (the driver's): send() runs the handler, closed when none serves the link.
  std::unique_ptr<Transport> host_end();
  // The joints' end: send() queues a frame for the host (would_block when kQueueFrames are
  // waiting); receive() has nothing (the frames come through the handler).
  std::unique_ptr<Transport> joint_end();

  // Frames for the host that a full queue turned away.
  std::uint64_t dropped_to_host() const noexcept { return dropped_.load(std::memory_order_relaxed); }

  static constexpr std::size_t kQueueFrames = 64;

 private:
  explicit InProcessLink(std::string name);
  class HostEnd;
  class JointEnd;
  friend class HostEnd;
  friend class JointEnd;

  SendResult to_joints(std::span<const std::uint8_t> frame) noexcept;
  SendResult to_host(std::span<const std::uint8_t> frame) noexcept;
  ReceiveResult take_for_host(std::span<std::uint8_t> buffer) noexcept;

  struct Slot {
    std::size_t size = 0;
    std::uint8_t bytes[kMaxFrameSize] = {};
  };

  std::string name_;
  std::atomic<FrameHandler*> handler_{nullptr};
  std::atomic<int> in_handler_{0};
  // Single producer (the handler's answers), single consumer (the host's receive).
  std::unique_ptr<Slot[]> queue_;
  std::atomic<std::uint64_t> head_{0};  // next slot to write
  std::atomic<std::uint64_t> tail_{0};  // next slot to read
  std::atomic<std::uint64_t> dropped_{0};
};

}  // namespace selfmotion::ppseco
