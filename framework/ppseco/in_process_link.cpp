#include "selfmotion/ppseco/in_process_link.hpp"

#include <cstring>
#include <map>
#include <mutex>
#include <stdexcept>
#include <thread>

namespace selfmotion::ppseco {

class InProcessLink::HostEnd final : public Transport {
 public:
  explicit HostEnd(std::shared_ptr<InProcessLink> link) : link_(std::move(link)) {}
  SendResult send(std::span<const std::uint8_t> frame) noexcept override { return link_->to_joints(frame); }
  ReceiveResult receive(std::span<std::uint8_t> buffer, std::chrono::microseconds) noexcept override {
    return link_->take_for_host(buffer);
  }

 private:
  std::shared_ptr<InProcessLink> link_;
};

class InProcessLink::JointEnd final : public Transport {
 public:
  explicit JointEnd(std::shared_ptr<InProcessLink> link) : link_(std::move(link)) {}
  SendResult send(std::span<const std::uint8_t> frame) noexcept override { return link_->to_host(frame); }
  ReceiveResult receive(std::span<std::uint8_t>, std::chrono::microseconds) noexcept override { return {}; }

 private:
  std::shared_ptr<InProcessLink> link_;
};

std::shared_ptr<InProcessLink> InProcessLink::named(const std::string& name) {
  if (name.empty()) throw std::invalid_argument("ppseco in-process link: the name is empty");
  static std::mutex mutex;
  static std::map<std::string, std::weak_ptr<InProcessLink>> links;
  const std::lock_guard<std::mutex> lock(mutex);
  std::weak_ptr<InProcessLink>& entry = links[name];
  std::shared_ptr<InProcessLink> link = entry.lock();
  if (!link) {
    link.reset(new InProcessLink(name));
    entry = link;
  }
  return link;
}

InProcessLink::InProcessLink(std::string name) : name_(std::move(name)), queue_(new Slot[kQueueFrames]) {}

bool InProcessLink::attach(FrameHandler* handler) noexcept {
  FrameHandler* none = nullptr;
  return handler != nullptr && (handler_.compare_exchange_strong(none, handler) || none == handler);
}

void InProcessLink::detach(FrameHandler* handler) noexcept {
  FrameHandler* expected = handler;
  if (!handler_.compare_exchange_strong(expected, nullptr)) return;
  // A send that saw the handler before it went may still be in it: wait for it to leave.
  while (in_handler_.load() != 0) std::this_thread::yield();
}

std::unique_ptr<Transport> InProcessLink::host_end() { return std::make_unique<HostEnd>(shared_from_this()); }
std::unique_ptr<Transport> InProcessLink::joint_end() { return std::make_unique<JointEnd>(shared_from_this()); }

SendResult InProcessLink::to_joints(std::span<const std::uint8_t> frame) noexcept {
  if (frame.size() > kMaxFrameSize) return {TransportStatus::too_large, 0};
  // Counted in before the handler is read: detach() either sees the count or this sees null.
  in_handler_.fetch_add(1);
  FrameHandler* handler = handler_.load();
  if (handler != nullptr) handler->on_frame(frame);
  in_handler_.fetch_sub(1);
  return {handler != nullptr ? TransportStatus::ok : TransportStatus::closed, 0};
}

SendResult InProcessLink::to_host(std::span<const std::uint8_t> frame) noexcept {
  if (frame.size() > kMaxFrameSize) return {TransportStatus::too_large, 0};
  const std::uint64_t head = head_.load(std::memory_order_relaxed);
  if (head - tail_.load(std::memory_order_acquire) >= kQueueFrames) {
    dropped_.fetch_add(1, std::memory_order_relaxed);
    return {TransportStatus::would_block, 0};
  }
  Slot& slot = queue_[head % kQueueFrames];
  slot.size = frame.size();
  std::memcpy(slot.bytes, frame.data(), frame.size());
  head_.store(head + 1, std::memory_order_release);
  return {};
}

ReceiveResult InProcessLink::take_for_host(std::span<std::uint8_t> buffer) noexcept {
  const std::uint64_t tail = tail_.load(std::memory_order_relaxed);
  if (tail == head_.load(std::memory_order_acquire)) return {TransportStatus::timeout, 0, 0};
  const Slot& slot = queue_[tail % kQueueFrames];
  ReceiveResult r;
  if (slot.size > buffer.size()) {
    r.status = TransportStatus::truncated;
  } else {
    std::memcpy(buffer.data(), slot.bytes, slot.size);
    r.status = TransportStatus::ok;
    r.size = slot.size;
  }
  tail_.store(tail + 1, std::memory_order_release);
  return r;
}

}  // namespace selfmotion::ppseco
