// The octree bytes of a MapUpdate: OctoMap's binary stream (the bytes of OcTree::writeBinaryConst,
// the .bt format, written without the library's progress line on stderr), of the whole map or
// of the leaves that changed since the last update.
//
// An incremental update is a small OcTree of the same resolution holding only the changed
// leaves, each occupied or free as it now is; a receiver sets each of its leaves to that
// state. Not real-time (allocates).
#pragma once

#include <octomap/OcTree.h>

#include <cstdint>
#include <vector>

namespace selfmotion::perception {

// The whole tree, thresholded to occupied / free, without changing it.
void encode_full(const octomap::OcTree& tree, std::vector<std::uint8_t>& bytes);

// The given voxels (ScanInserter::take_changes) with their state in the tree now.
void encode_changes(const octomap::OcTree& tree, const std::vector<octomap::OcTreeKey>& changed,
                    std::vector<std::uint8_t>& bytes);

}  // namespace selfmotion::perception
