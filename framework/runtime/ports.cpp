#include "selfmotion/runtime/ports.hpp"

namespace selfmotion {

InputPortBase::InputPortBase(const PortSpec& spec, dds_entity_t reader) : spec_(spec), reader_(reader) {
  if (reader_ <= 0) return;
  dds_qos_t* qos = dds_create_qos();
  dds_history_kind_t kind = DDS_HISTORY_KEEP_ALL;
  std::int32_t depth = 0;
  if (dds_get_qos(reader_, qos) == DDS_RETCODE_OK && dds_qget_history(qos, &kind, &depth) &&
      kind == DDS_HISTORY_KEEP_LAST && depth > 0) {
    depth_ = depth;
  }
  dds_delete_qos(qos);
  keeps_one_ = depth_ == 1;
}

int InputPortBase::take_newest(void* sample) {
  if (reader_ <= 0) return 0;
  int taken = 0;
  void* ptr = sample;
  dds_sample_info_t info;
  // KEEP_LAST history holds at most `depth` samples; draining leaves the newest in `sample`.
  while (dds_take(reader_, &ptr, &info, 1, 1) > 0) {
    if (info.valid_data) ++taken;
    if (keeps_one_) break;
  }
  if (taken) received_.fetch_add(static_cast<std::uint64_t>(taken), std::memory_order_relaxed);
  return taken;
}

bool OutputPortBase::write_raw(const void* sample) {
  if (writer_ <= 0 || dds_write(writer_, sample) < 0) {
    failed_.fetch_add(1, std::memory_order_relaxed);
    return false;
  }
  sent_.fetch_add(1, std::memory_order_relaxed);
  return true;
}

}  // namespace selfmotion
