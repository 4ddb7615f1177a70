// OccupiedMap: the fused map as the set of its occupied finest voxels, kept from the map
// stream that octomap_fusion publishes, without building an OcTree.
//
// The stream is OctoMap's binary format (OcTree::writeBinary, the .bt format): a few header
// lines, "data", then the tree depth first, two bytes per inner node holding two bits per child
// (none, free leaf, occupied leaf, inner node). read_leaf_cubes walks those bytes and gives each
// leaf as the cube of finest voxels it covers. The distance monitor, the fallback planner and
// the viewer only use the occupied voxels, so they need no tree: on the experiment's full 5 mm
// maps (160-195k leaves) this takes some 2.5 ms where OcTree::readBinary took some 27 ms, and it
// needs no OctoMap.
//
// Not real-time: allocates. Used on map threads, never in the 1 kHz step.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <unordered_set>
#include <vector>

#include "selfmotion/geometry/voxel_obstacles.hpp"

namespace selfmotion::geometry {

// One leaf of the stream: the cube of edge^3 finest voxels from `min`. Keys are OctoMap's keys
// minus 2^15, so that the voxel of key k spans [k, k + 1) x resolution on each axis.
struct LeafCube {
  VoxelKey min;
  std::int32_t edge = 1;
  bool occupied = false;
};

// Reads an OcTree binary stream: its resolution and every leaf (the occupied ones only unless
// with_free), depth first. Returns an empty string, or what was wrong and at which byte
// (`cubes` then unspecified).
std::string read_leaf_cubes(std::span<const std::uint8_t> stream, double& resolution, std::vector<LeafCube>& cubes,
                            bool with_free = true);

class OccupiedMap {
 public:
  // At most `limit` occupied voxels are kept (a map, or a bad stream, of larger occupied leaves
  // stops there, and truncated() says so).
  explicit OccupiedMap(std::size_t limit = 20'000'000) : limit_(limit) {}

  // One MapUpdate's stream: a full map replaces the set; an incremental one (the changed leaves,
  // each as it now is) adds its occupied cubes and removes its free ones. `resolution` is the
  // message's, which the stream's must equal. Returns an empty string, or the reason, and then
  // leaves the set as it was.
  std::string apply(std::span<const std::uint8_t> stream, double resolution, bool full);

  bool has_map() const { return have_map_; }
  double resolution() const { return resolution_; }
  std::size_t size() const { return occupied_.size(); }
  std::uint64_t updates() const { return updates_; }
  // Counts the updates that changed the set (a voxel in or out; a full map of the same voxels
  // does not): equal versions, the same voxels.
  std::uint64_t version() const { return version_; }
  bool truncated() const { return truncated_; }
  // Every occupied voxel, in no particular order.
  void keys(std::vector<VoxelKey>& out) const;
  // Every occupied voxel, ordered by (z, y, x); `scratch` keeps its memory between calls.
  void sorted_keys(std::vector<VoxelKey>& out, std::vector<std::uint64_t>& scratch) const;

 private:
  std::unordered_set<std::uint64_t> occupied_;  // pack_key of each voxel
  std::unordered_set<std::uint64_t> previous_;  // scratch: the set a full map replaces
  std::vector<LeafCube> cubes_;                 // scratch
  std::size_t limit_;
  double resolution_ = 0.0;
  std::uint64_t updates_ = 0, version_ = 0;
  bool have_map_ = false, truncated_ = false;
};

}  // namespace selfmotion::geometry
