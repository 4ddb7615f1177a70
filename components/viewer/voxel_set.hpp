// VoxelSet: the map's occupied voxels as the page has them, and the change to a new map as
// voxels added and removed, so that each tick sends only what changed (incremental updates).
// Keys are the finest-resolution voxel keys of the map (geometry::VoxelKey), packed in 64 bits
// by geometry::pack_key.
//
// Not real-time: allocates. Used on the viewer's own thread.
#pragma once

#include <cstdint>
#include <unordered_set>
#include <vector>

#include "selfmotion/geometry/voxel_obstacles.hpp"

namespace selfmotion::viewer {

class VoxelSet {
 public:
  // Replaces the set by `keys` (at most `limit` of them); fills the keys added and removed.
  void update(const std::vector<geometry::VoxelKey>& keys, std::size_t limit,
              std::vector<geometry::VoxelKey>& added, std::vector<geometry::VoxelKey>& removed);
  std::vector<geometry::VoxelKey> all() const;
  std::size_t size() const { return keys_.size(); }

  static std::uint64_t pack(const geometry::VoxelKey& k);
  static geometry::VoxelKey unpack(std::uint64_t p);

 private:
  std::unordered_set<std::uint64_t> keys_;
};

}  // namespace selfmotion::viewer
