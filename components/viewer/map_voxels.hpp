// MapVoxels: the viewer's copy of the fused map, as the set of its occupied finest voxels, kept
// from MapUpdate samples without building an OcTree.
//
// octomap_fusion publishes OctoMap's binary stream (OcTree::writeBinary, the .bt format): a few
// header lines, "data", then the tree depth first, two bytes per inner node holding two bits per
// child (none, free leaf, occupied leaf, inner node). read_leaf_cubes walks those bytes and
// returns each leaf as the cube of finest voxels it covers. The viewer only draws occupied
// voxels, so it needs no tree: decoding a full 5 mm map of the paper's scene this way allocates
// no nodes and takes a fraction of OcTree::readBinary's time (measured in docs/components/
// viewer.md), which keeps the viewer's bursts of work short beside the real-time loop.
//
// Not real-time: allocates. Used on the viewer's own thread.
#pragma once

#include <cstddef>
#include <cstdint>
#include <unordered_set>
#include <vector>

#include "selfmotion/geometry/voxel_obstacles.hpp"
#include "selfmotion/runtime/messages.hpp"
#include "selfmotion/runtime/status.hpp"

namespace selfmotion::viewer {

// One leaf of the stream: the cube of edge^3 finest voxels from `min` (a geometry::VoxelKey:
// OctoMap's key minus 2^15, as perception::occupied_voxels gives them).
struct LeafCube {
  geometry::VoxelKey min;
  std::int32_t edge = 1;
  bool occupied = false;
};

// Reads an OcTree binary stream: its resolution and every leaf (the occupied ones only unless
// with_free), depth first. An error names what was wrong and at which byte; `cubes` is then
// unspecified.
Status read_leaf_cubes(const std::uint8_t* bytes, std::size_t size, double& resolution, std::vector<LeafCube>& cubes,
                       bool with_free = true);

class MapVoxels {
 public:
  // At most `limit` occupied voxels are kept (a map, or a bad stream, of larger occupied leaves
  // stops there: truncated() then says so).
  explicit MapVoxels(std::size_t limit = 10'000'000) : limit_(limit) {}

  // A full map replaces the set; an incremental one (the changed leaves) adds its occupied
  // cubes and removes its free ones. An error leaves the set as it was.
  Status apply(const msg::MapUpdate& update);

  bool has_map() const { return have_map_; }
  double resolution() const { return resolution_; }
  std::size_t size() const { return occupied_.size(); }
  // Every occupied voxel, in no particular order.
  void keys(std::vector<geometry::VoxelKey>& out) const;
  // Whether an update held more occupied voxels than the limit.
  bool truncated() const { return truncated_; }

 private:
  std::unordered_set<std::uint64_t> occupied_;  // VoxelSet::pack of each key
  std::vector<LeafCube> cubes_;                 // scratch
  std::size_t limit_;
  double resolution_ = 0.0;
  bool have_map_ = false, truncated_ = false;
};

}  // namespace selfmotion::viewer
