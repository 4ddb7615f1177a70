// MapState: a MapUpdate stream (what octomap_fusion publishes: full OctoMap binary streams, or
// incremental ones holding only the changed leaves) read back into an OcTree with OctoMap's own
// code, and the occupied voxels of an OcTree as geometry::VoxelKey keys. For the tests and the
// benchmarks, which want OctoMap's reading of the plugin's output; the components themselves
// read the stream into voxels with geometry::OccupiedMap, without a tree.
//
// Not real-time (OctoMap allocates).
#pragma once

#include <octomap/OcTree.h>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "selfmotion/geometry/voxel_obstacles.hpp"
#include "selfmotion/runtime/messages.hpp"
#include "selfmotion/runtime/status.hpp"

namespace selfmotion::perception {

// Every occupied leaf of the tree as finest-resolution voxel keys (a pruned leaf becomes all
// the voxels it covers). VoxelObstacles' key of a voxel is OctoMap's key minus 2^15.
void occupied_voxels(const octomap::OcTree& tree, std::vector<geometry::VoxelKey>& keys);

class MapState {
 public:
  // Applies one update; an error leaves the map as it was.
  Status apply(const msg::MapUpdate& update);

  bool has_map() const { return tree_ != nullptr; }
  const octomap::OcTree* tree() const { return tree_.get(); }
  std::uint64_t updates() const { return updates_; }

 private:
  std::unique_ptr<octomap::OcTree> tree_;
  std::uint64_t updates_ = 0;
};

}  // namespace selfmotion::perception
