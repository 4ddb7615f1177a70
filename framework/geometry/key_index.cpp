#include "selfmotion/geometry/key_index.hpp"

#include <stdexcept>

namespace selfmotion::geometry {

void KeyIndex::reserve(std::size_t n) {
  std::size_t slot_count = 16;
  while (slot_count < 2 * n) slot_count *= 2;  // load factor at most 1/2
  if (slot_count > slots_.size()) rehash(slot_count);
  keys_.reserve(n);
  used_slots_.reserve(n);
}

std::pair<std::uint32_t, bool> KeyIndex::insert(std::uint64_t key) {
  if (key == kEmptyKey) throw std::invalid_argument("KeyIndex: the all-ones key is reserved");
  if (2 * (keys_.size() + 1) > slots_.size()) rehash(slots_.empty() ? 16 : 2 * slots_.size());
  for (std::size_t i = mix(key) & mask_;; i = (i + 1) & mask_) {
    Slot& s = slots_[i];
    if (s.key == key) return {s.index, false};
    if (s.key == kEmptyKey) {
      s.key = key;
      s.index = static_cast<std::uint32_t>(keys_.size());
      keys_.push_back(key);
      used_slots_.push_back(static_cast<std::uint32_t>(i));
      return {s.index, true};
    }
  }
}

void KeyIndex::clear() noexcept {
  for (const std::uint32_t i : used_slots_) slots_[i] = Slot{};
  used_slots_.clear();
  keys_.clear();
}

void KeyIndex::rehash(std::size_t slot_count) {
  slots_.assign(slot_count, Slot{});
  mask_ = slot_count - 1;
  used_slots_.clear();
  for (std::uint32_t index = 0; index < keys_.size(); ++index) {
    std::size_t i = mix(keys_[index]) & mask_;
    while (slots_[i].key != kEmptyKey) i = (i + 1) & mask_;
    slots_[i] = Slot{keys_[index], index};
    used_slots_.push_back(static_cast<std::uint32_t>(i));
  }
}

}  // namespace selfmotion::geometry
