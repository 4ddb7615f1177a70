#include "voxel_set.hpp"

#include "selfmotion/geometry/key_index.hpp"

namespace selfmotion::viewer {

std::uint64_t VoxelSet::pack(const geometry::VoxelKey& k) { return geometry::pack_key(k.x, k.y, k.z); }

geometry::VoxelKey VoxelSet::unpack(std::uint64_t p) {
  geometry::VoxelKey k;
  geometry::unpack_key(p, k.x, k.y, k.z);
  return k;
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
