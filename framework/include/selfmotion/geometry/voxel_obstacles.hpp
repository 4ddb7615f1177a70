// VoxelObstacles: the occupied voxels of a map, as whole cubes, grouped for fast distance
// queries and clustered into distinct obstacles.
//
// A voxel with key (x, y, z) is the cube [x, x+1] x [y, y+1] x [z, z+1] times the resolution
// (OctoMap's grid: key = floor(coordinate / resolution)). Voxels are bucketed into blocks of
// block_size^3 voxels, each block with the tight box around its voxels and the list of
// obstacles it touches; blocks are grouped into super-blocks of 4^3 blocks, and a hash from
// super-block coordinates to their blocks is the broad phase. Obstacles
// are the connected components of the voxels, two voxels being connected when their keys
// differ by at most cluster_reach in every coordinate (1: the 26-neighbourhood; 2 also bridges
// one-voxel gaps, which depth-sensor surfaces have).
//
// Built off the real-time path (allocates, throws std::invalid_argument); constant after that,
// so any number of threads may read it.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "selfmotion/geometry/key_index.hpp"
#include "selfmotion/geometry/primitives.hpp"

namespace selfmotion::geometry {

struct VoxelKey {
  std::int32_t x = 0, y = 0, z = 0;
};

struct VoxelObstaclesOptions {
  int block_size = 8;     // voxels per block edge, a power of two
  int cluster_reach = 2;  // Chebyshev distance (in voxels) that still joins two voxels
};

class VoxelObstacles {
 public:
  // Duplicate keys are merged.
  VoxelObstacles(double resolution, std::span<const VoxelKey> occupied, VoxelObstaclesOptions options = {});

  static VoxelKey key_of(const Vec3& p, double resolution) noexcept;

  double resolution() const noexcept { return resolution_; }
  std::size_t voxel_count() const noexcept { return centers_.size(); }
  std::size_t cluster_count() const noexcept { return cluster_count_; }
  std::size_t block_count() const noexcept { return blocks_.size(); }
  double block_edge() const noexcept { return block_edge_; }
  int block_shift() const noexcept { return block_shift_; }

  // Voxel i (in block order): its centre, cube and obstacle.
  const Vec3& center(std::size_t i) const noexcept { return centers_[i]; }
  Aabb voxel_box(std::size_t i) const noexcept;
  std::uint32_t cluster_of(std::size_t i) const noexcept { return clusters_[i]; }

  struct Block {
    Aabb box;                         // tight around the block's voxel cubes
    std::uint32_t voxel_begin = 0, voxel_end = 0;
    std::uint32_t cluster_begin = 0, cluster_end = 0;  // into block_clusters()
  };
  const std::vector<Block>& blocks() const noexcept { return blocks_; }
  const std::vector<std::uint32_t>& block_clusters() const noexcept { return block_clusters_; }
  static constexpr int kSuperShift = 2;  // a super-block is 4 x 4 x 4 blocks
  double super_edge() const noexcept { return block_edge_ * (1 << kSuperShift); }
  // The blocks [first, last) of the super-block at (sx, sy, sz); false when it has none.
  bool find_super(std::int32_t sx, std::int32_t sy, std::int32_t sz, std::uint32_t& first,
                  std::uint32_t& last) const noexcept {
    const std::uint32_t i = super_index_.find(pack_key(sx, sy, sz));
    if (i == KeyIndex::kNotFound) return false;
    first = super_begin_[i];
    last = super_begin_[i + 1];
    return true;
  }

 private:
  double resolution_;
  double block_edge_;
  int block_shift_;
  std::size_t cluster_count_ = 0;
  std::vector<Vec3> centers_;
  std::vector<std::uint32_t> clusters_;
  std::vector<Block> blocks_;
  std::vector<std::uint32_t> block_clusters_;
  KeyIndex super_index_;
  std::vector<std::uint32_t> super_begin_;  // blocks of super-block i: [super_begin_[i], super_begin_[i+1])
};

}  // namespace selfmotion::geometry
