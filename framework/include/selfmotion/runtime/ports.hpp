// Typed ports. A component gets its ports from its Context in configure() and keeps the
// pointers; the runtime owns the ports and keeps them alive until after cleanup().
//
// take() copies into caller-owned memory. Both calls go through Cyclone, which takes its own
// locks and, on write(), allocates the serialised sample (3 blocks per write in Cyclone 0.10.2,
// measured by tests/components/trajectory): the real-time rules of the project bind the code
// around them (control laws, components), not the DDS library.
#pragma once

#include <dds/dds.h>

#include <atomic>
#include <cstdint>
#include <optional>
#include <string>

#include "selfmotion/runtime/manifest.hpp"

namespace selfmotion {

class InputPortBase {
 public:
  InputPortBase(const PortSpec& spec, dds_entity_t reader);
  virtual ~InputPortBase() = default;
  const PortSpec& spec() const { return spec_; }
  bool connected() const { return reader_ > 0; }
  dds_entity_t reader() const { return reader_; }
  std::uint64_t received() const { return received_.load(std::memory_order_relaxed); }
  // How many samples the reader keeps (its KEEP_LAST depth); nullopt when it keeps all, or when
  // the port is not connected.
  std::optional<std::int32_t> history_depth() const { return depth_ > 0 ? std::optional<std::int32_t>(depth_) : std::nullopt; }

 protected:
  // Takes every waiting sample into `sample` in arrival order, leaving the newest; returns how
  // many valid samples it took.
  int take_newest(void* sample);
  const PortSpec& spec_;
  dds_entity_t reader_;
  // The reader keeps one sample at most (KEEP_LAST 1, and the topics have no keys): one take
  // empties it, without a second to find it empty.
  bool keeps_one_ = false;
  std::int32_t depth_ = 0;  // KEEP_LAST depth; 0: keeps all, or not connected
  std::atomic<std::uint64_t> received_{0};
};

template <class T>
class InputPort : public InputPortBase {
 public:
  using InputPortBase::InputPortBase;
  // The newest sample that arrived since the last take; false when none did.
  bool take(T& out) { return take_newest(&out) > 0; }
  // The oldest waiting sample, one at a time (the rest stay); false when none waits.
  bool take_oldest(T& out) {
    void* ptr = &out;
    dds_sample_info_t info;
    while (reader_ > 0 && dds_take(reader_, &ptr, &info, 1, 1) > 0) {
      if (!info.valid_data) continue;
      received_.fetch_add(1, std::memory_order_relaxed);
      return true;
    }
    return false;
  }
  // Calls f(const T&) for every waiting sample, oldest first, taking each into `scratch`;
  // returns how many.
  template <class F>
  int take_each(T& scratch, F&& f) {
    int n = 0;
    void* ptr = &scratch;
    dds_sample_info_t info;
    while (reader_ > 0 && dds_take(reader_, &ptr, &info, 1, 1) > 0) {
      if (info.valid_data) {
        received_.fetch_add(1, std::memory_order_relaxed);
        f(static_cast<const T&>(scratch));
        ++n;
      }
      if (keeps_one_) break;
    }
    return n;
  }
};

class OutputPortBase {
 public:
  OutputPortBase(const PortSpec& spec, dds_entity_t writer) : spec_(spec), writer_(writer) {}
  virtual ~OutputPortBase() = default;
  const PortSpec& spec() const { return spec_; }
  std::uint64_t sent() const { return sent_.load(std::memory_order_relaxed); }
  std::uint64_t failed() const { return failed_.load(std::memory_order_relaxed); }

 protected:
  bool write_raw(const void* sample);
  const PortSpec& spec_;
  dds_entity_t writer_;
  std::atomic<std::uint64_t> sent_{0};
  std::atomic<std::uint64_t> failed_{0};
};

template <class T>
class OutputPort : public OutputPortBase {
 public:
  using OutputPortBase::OutputPortBase;
  // Publishes one sample; false (and counted) when DDS refused it.
  bool write(const T& sample) { return write_raw(&sample); }
};

}  // namespace selfmotion
