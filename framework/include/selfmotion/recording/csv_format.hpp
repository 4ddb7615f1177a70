// The recording format: CSV rows of the recorder (components/recorder), read back by the viewer's
// replay (csv_reader.hpp) and named by `selfmotion experiment` plots. One visitor per message
// type names every column and yields every value in the same order, so a file's header and its
// rows can never disagree, and a reader that runs the same visitor reads them in that order.
//
// Columns: time_ns, cycle (the sample's stamp), then each field flattened: arrays with an index
// suffix (q0..q6), 3-vectors with _x _y _z, quaternions with _w _x _y _z, the witnesses of a
// DistanceReport as w0_.. w7_, a ControllerStatus's diagnostics by their own names. Numbers are
// written shortest-round-trip (std::to_chars), so a parsed value equals the recorded one; text fields have ',' '"' and line breaks replaced by '_'.
#pragma once

#include <algorithm>
#include <charconv>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <limits>
#include <string>
#include <type_traits>

#include "selfmotion/runtime/messages.hpp"

namespace selfmotion::recording {

// The diagnostic slots of a ControllerStatus (the IDL's array).
inline constexpr std::size_t kStatusDiagnostics = sizeof(msg::ControllerStatus::diagnostics) / sizeof(msg::Diagnostic);

// Appends values of one row to a fixed buffer; never allocates.
class RowWriter {
 public:
  static constexpr std::size_t kCapacity = 16384;
  void clear() noexcept {
    n_ = 0;
    first_ = true;
  }
  const char* data() const noexcept { return buf_; }
  std::size_t size() const noexcept { return n_; }
  bool overflowed() const noexcept { return overflow_; }

  template <class T>
  void field(const char*, const char*, T value) noexcept {
    sep();
    if constexpr (std::is_same_v<T, bool>) {
      put(value ? "1" : "0");
    } else if constexpr (std::is_same_v<T, std::uint8_t>) {
      number(static_cast<unsigned>(value));
    } else {
      number(value);
    }
  }
  void text(const char*, const char*, const char* value, std::size_t max) noexcept {
    sep();
    for (std::size_t i = 0; i < max && value[i]; ++i) {
      const char c = value[i];
      put_char(c == ',' || c == '"' || c == '\n' || c == '\r' ? '_' : c);
    }
  }
  void end_row() noexcept { put_char('\n'); }

 private:
  template <class T>
  void number(T value) noexcept {
    const auto r = std::to_chars(buf_ + n_, buf_ + kCapacity - 1, value);
    if (r.ec != std::errc()) overflow_ = true;
    else n_ = static_cast<std::size_t>(r.ptr - buf_);
  }
  void sep() noexcept {
    if (!first_) put_char(',');
    first_ = false;
  }
  void put(const char* s) noexcept {
    while (*s) put_char(*s++);
  }
  void put_char(char c) noexcept {
    if (n_ + 1 < kCapacity) buf_[n_++] = c;
    else overflow_ = true;
  }
  char buf_[kCapacity];
  std::size_t n_ = 0;
  bool first_ = true;
  bool overflow_ = false;
};

// Collects the column names (once per file; allocates).
class HeaderWriter {
 public:
  template <class T>
  void field(const char* prefix, const char* name, T) {
    text(prefix, name, nullptr, 0);
  }
  void text(const char* prefix, const char* name, const char*, std::size_t) {
    if (!line_.empty()) line_ += ',';
    line_ += prefix;
    line_ += name;
  }
  void end_row() { line_ += '\n'; }
  const std::string& line() const { return line_; }

 private:
  std::string line_;
};

namespace detail {
inline constexpr const char* kIndex[] = {"0", "1", "2", "3", "4", "5", "6", "7",
                                         "8", "9", "10", "11", "12", "13", "14", "15"};
inline constexpr const char* kXyz[] = {"_x", "_y", "_z"};
inline constexpr const char* kWxyz[] = {"_w", "_x", "_y", "_z"};
inline constexpr const char* kWitness[] = {"w0_", "w1_", "w2_", "w3_", "w4_", "w5_", "w6_", "w7_"};
inline constexpr const char* kDiagnostic[] = {"diagnostic0", "diagnostic1", "diagnostic2", "diagnostic3",
                                              "diagnostic4", "diagnostic5", "diagnostic6", "diagnostic7"};
static_assert(sizeof(kIndex) / sizeof(kIndex[0]) >= 16);

// name + suffix[i] for every element; the suffix table gives the column names.
template <class V, class T, std::size_t N>
void array(V& v, const char* prefix, const char* name, const T (&a)[N], const char* const* suffix) {
  for (std::size_t i = 0; i < N; ++i) {
    if constexpr (std::is_same_v<V, HeaderWriter>) {
      v.field(prefix, (std::string(name) + suffix[i]).c_str(), a[i]);
    } else {
      v.field(prefix, name, a[i]);
    }
  }
}
template <class V, class T, std::size_t N>
void indexed(V& v, const char* prefix, const char* name, const T (&a)[N]) {
  static_assert(N <= 16);
  array(v, prefix, name, a, kIndex);
}
template <class V>
void stamp(V& v, const msg::Stamp& s) {
  v.field("", "time_ns", s.time_ns);
  v.field("", "cycle", s.cycle);
}
}  // namespace detail

template <class V>
void visit(V& v, const msg::JointState& m) {
  detail::stamp(v, m.stamp);
  detail::indexed(v, "", "q", m.q);
  detail::indexed(v, "", "q_dot", m.q_dot);
  detail::indexed(v, "", "tau_measured", m.tau_measured);
  detail::indexed(v, "", "status", m.status);
  v.field("", "driver_state", m.driver_state);
}

template <class V>
void visit(V& v, const msg::JointCommand& m) {
  detail::stamp(v, m.stamp);
  v.field("", "state_cycle", m.state_cycle);
  v.field("", "mode", m.mode);
  detail::indexed(v, "", "tau", m.tau);
  detail::indexed(v, "", "q", m.q);
}

template <class V>
void visit(V& v, const msg::CartesianReference& m) {
  detail::stamp(v, m.stamp);
  detail::array(v, "", "p_B", m.p_B, detail::kXyz);
  detail::array(v, "", "quat_B", m.quat_B, detail::kWxyz);
  detail::array(v, "", "v_B", m.v_B, detail::kXyz);
  detail::array(v, "", "w_B", m.w_B, detail::kXyz);
  detail::array(v, "", "a_B", m.a_B, detail::kXyz);
  detail::array(v, "", "alpha_B", m.alpha_B, detail::kXyz);
  v.field("", "progress", m.progress);
  v.field("", "phase", m.phase);
}

template <class V>
void visit(V& v, const msg::DistanceReport& m) {
  detail::stamp(v, m.stamp);
  v.field("", "state_cycle", m.state_cycle);
  v.field("", "min_distance", m.min_distance);
  v.field("", "count", m.count);
  // All 8 slots, so every row has the same columns; `count` says which are valid.
  for (int k = 0; k < 8; ++k) {
    const msg::Witness& w = m.witnesses[k];
    const char* p = detail::kWitness[k];
    detail::array(v, p, "p_B_arm", w.p_B_arm, detail::kXyz);
    detail::array(v, p, "p_B_obstacle", w.p_B_obstacle, detail::kXyz);
    v.field(p, "distance", w.distance);
    v.field(p, "arm_part", w.arm_part);
    v.field(p, "obstacle_id", w.obstacle_id);
  }
}

template <class V>
void visit(V& v, const msg::ControllerStatus& m) {
  detail::stamp(v, m.stamp);
  v.field("", "mode", m.mode);
  v.text("", "law", m.law, sizeof(m.law));
  v.field("", "repulsion", m.repulsion);
  v.field("", "d_min", m.d_min);
  v.field("", "ee_position_error", m.ee_position_error);
  v.field("", "ee_orientation_error", m.ee_orientation_error);
  v.field("", "errors", m.errors);
  // Then one column per diagnostic, named by it (psi, x_N, ...): the header comes from the first
  // sample (csv_header(sample)), and the controller keeps its slots for the whole run.
  const std::size_t n = std::min<std::size_t>(m.diagnostic_count, kStatusDiagnostics);
  for (std::size_t k = 0; k < n; ++k) {
    const msg::Diagnostic& d = m.diagnostics[k];
    v.field("", d.name[0] != '\0' ? d.name : detail::kDiagnostic[k], d.value);
  }
}

// Brings `m`'s diagnostics into `layout`'s slots by name (the file's columns): a name the layout
// lacks is dropped, a slot `m` lacks is NaN. A status from a controller keeps its slots, so this
// changes nothing; it keeps a file whole if a status from another publisher arrives.
inline void align_diagnostics(const msg::ControllerStatus& layout, msg::ControllerStatus& m) noexcept {
  const std::size_t n = std::min<std::size_t>(layout.diagnostic_count, kStatusDiagnostics);
  const std::size_t have = std::min<std::size_t>(m.diagnostic_count, kStatusDiagnostics);
  bool same = n == have;
  for (std::size_t k = 0; same && k < n; ++k)
    same = std::strncmp(layout.diagnostics[k].name, m.diagnostics[k].name, sizeof(m.diagnostics[k].name)) == 0;
  if (same) return;
  msg::Diagnostic aligned[kStatusDiagnostics];
  for (std::size_t k = 0; k < n; ++k) {
    aligned[k] = layout.diagnostics[k];
    aligned[k].value = std::numeric_limits<double>::quiet_NaN();
    for (std::size_t j = 0; j < have; ++j) {
      if (std::strncmp(layout.diagnostics[k].name, m.diagnostics[j].name, sizeof(m.diagnostics[j].name)) == 0) {
        aligned[k].value = m.diagnostics[j].value;
        break;
      }
    }
  }
  for (std::size_t k = 0; k < n; ++k) m.diagnostics[k] = aligned[k];
  m.diagnostic_count = static_cast<std::uint32_t>(n);
}

template <class V>
void visit(V& v, const msg::SimTruth& m) {
  detail::stamp(v, m.stamp);
  v.field("", "min_distance", m.min_distance);
  v.field("", "count", m.count);
  detail::array(v, "", "obstacle_distance", m.obstacle_distance, detail::kIndex);
  v.field("", "in_contact", m.in_contact);
}

template <class V>
void visit(V& v, const msg::Health& m) {
  detail::stamp(v, m.stamp);
  v.text("", "node", m.node, sizeof(m.node));
  v.field("", "state", m.state);
  v.field("", "steps", m.steps);
  v.field("", "deadline_misses", m.deadline_misses);
  v.field("", "dropped", m.dropped);
  v.field("", "rejected", m.rejected);
  v.field("", "crc_errors", m.crc_errors);
  v.field("", "timeouts", m.timeouts);
  v.field("", "step_time_p99_s", m.step_time_p99_s);
}

// The header of a file whose first sample is `first` (a ControllerStatus names its diagnostics'
// columns after the sample's; every other type has the same header whatever the sample).
template <class T>
std::string csv_header(const T& first) {
  HeaderWriter h;
  visit(h, first);
  h.end_row();
  return h.line();
}
template <class T>
std::string csv_header() {
  return csv_header(T{});
}

template <class T>
void csv_row(RowWriter& w, const T& m) noexcept {
  w.clear();
  visit(w, m);
  w.end_row();
}

}  // namespace selfmotion::recording
