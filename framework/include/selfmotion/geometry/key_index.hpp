// KeyIndex: an open-addressing hash from 64-bit keys (packed voxel or block coordinates) to
// dense indices 0, 1, 2, ... in insertion order. Faster than std::unordered_set for the sets of
// voxel keys that ray casting and the obstacle grid build, and clear() keeps its memory.
//
// find() is real-time safe (no allocation). insert() allocates when it grows past the capacity
// reserve() gave it. Not thread-safe for writes.
#pragma once

#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

namespace selfmotion::geometry {

// Packs a signed voxel coordinate triple (each within +-2^20) into one key; never kEmptyKey.
inline std::uint64_t pack_key(std::int32_t x, std::int32_t y, std::int32_t z) noexcept {
  constexpr std::uint64_t kOffset = 1u << 20, kMask = (1u << 21) - 1;
  return ((static_cast<std::uint64_t>(x) + kOffset) & kMask) |
         (((static_cast<std::uint64_t>(y) + kOffset) & kMask) << 21) |
         (((static_cast<std::uint64_t>(z) + kOffset) & kMask) << 42);
}

// The coordinate triple pack_key packed.
inline void unpack_key(std::uint64_t key, std::int32_t& x, std::int32_t& y, std::int32_t& z) noexcept {
  constexpr std::int64_t kOffset = 1 << 20;
  constexpr std::uint64_t kMask = (1u << 21) - 1;
  x = static_cast<std::int32_t>(static_cast<std::int64_t>(key & kMask) - kOffset);
  y = static_cast<std::int32_t>(static_cast<std::int64_t>((key >> 21) & kMask) - kOffset);
  z = static_cast<std::int32_t>(static_cast<std::int64_t>((key >> 42) & kMask) - kOffset);
}

class KeyIndex {
 public:
  static constexpr std::uint32_t kNotFound = 0xffffffffu;

  explicit KeyIndex(std::size_t expected = 0) { reserve(expected); }

  // Room for n keys without growing.
  void reserve(std::size_t n);

  // The index of key, appending it when new; second is true when it was new.
  std::pair<std::uint32_t, bool> insert(std::uint64_t key);

  std::uint32_t find(std::uint64_t key) const noexcept {
    if (slots_.empty()) return kNotFound;
    for (std::size_t i = mix(key) & mask_;; i = (i + 1) & mask_) {
      const Slot& s = slots_[i];
      if (s.key == key) return s.index;
      if (s.key == kEmptyKey) return kNotFound;
    }
  }
  bool contains(std::uint64_t key) const noexcept { return find(key) != kNotFound; }

  // The keys in insertion order: keys()[find(k)] == k.
  const std::vector<std::uint64_t>& keys() const noexcept { return keys_; }
  std::size_t size() const noexcept { return keys_.size(); }
  bool empty() const noexcept { return keys_.empty(); }

  // Removes every key; keeps the memory. Cost proportional to size().
  void clear() noexcept;

 private:
  static constexpr std::uint64_t kEmptyKey = ~std::uint64_t{0};
  struct Slot {
    std::uint64_t key = kEmptyKey;
    std::uint32_t index = 0;
  };
  static std::size_t mix(std::uint64_t k) noexcept {
    k ^= k >> 33;
    k *= 0xff51afd7ed558ccdull;
    k ^= k >> 33;
    k *= 0xc4ceb9fe1a85ec53ull;
    k ^= k >> 33;
    return static_cast<std::size_t>(k);
  }
  void rehash(std::size_t slot_count);

  std::vector<Slot> slots_;
  std::vector<std::uint64_t> keys_;
  std::vector<std::uint32_t> used_slots_;
  std::size_t mask_ = 0;
};

}  // namespace selfmotion::geometry
