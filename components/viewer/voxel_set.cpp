#include "voxel_set.hpp"

namespace selfmotion::viewer {

std::uint64_t VoxelSet::pack(const geometry::VoxelKey& k) {
  // 21 bits per coordinate, offset to unsigned: OctoMap's keys span 16 bits.
  constexpr std::int64_t kOffset = 1 << 20;
  return (static_cast<std::uint64_t>(k.x + kOffset) << 42) | (static_cast<std::uint64_t>(k.y + kOffset) << 21) |
         static_cast<std::uint64_t>(k.z + kOffset);
}

geometry::VoxelKey VoxelSet::unpack(std::uint64_t p) {
  constexpr std::int64_t kOffset = 1 << 20;
  constexpr std::uint64_t kMask = (1u << 21) - 1;
  return {static_cast<std::int32_t>(static_cast<std::int64_t>((p >> 42) & kMask) - kOffset),
          static_cast<std::int32_t>(static_cast<std::int64_t>((p >> 21) & kMask) - kOffset),
          static_cast<std::int32_t>(static_cast<std::int64_t>(p & kMask) - kOffset)};
}

void VoxelSet::update(const std::vector<geometry::VoxelKey>& keys, std::size_t limit,
                      std::vector<geometry::VoxelKey>& added, std::vector<geometry::VoxelKey>& removed) {
  added.clear();
  removed.clear();
  std::unordered_set<std::uint64_t> next;
  next.reserve(std::min(keys.size(), limit));
  for (const geometry::VoxelKey& k : keys) {
    if (next.size() >= limit) break;
    const std::uint64_t p = pack(k);
    if (next.insert(p).second && !keys_.count(p)) added.push_back(k);
  }
  for (const std::uint64_t p : keys_) {
    if (!next.count(p)) removed.push_back(unpack(p));
  }
  keys_.swap(next);
}

std::vector<geometry::VoxelKey> VoxelSet::all() const {
  std::vector<geometry::VoxelKey> out;
  out.reserve(keys_.size());
  for (const std::uint64_t p : keys_) out.push_back(unpack(p));
  return out;
}

}  // namespace selfmotion::viewer
