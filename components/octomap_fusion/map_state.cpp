#include "map_state.hpp"

#include <cmath>
#include <sstream>

namespace selfmotion::perception {
namespace {

constexpr int kKeyOffset = 1 << 15;  // OctoMap's tree_max_val at depth 16

std::unique_ptr<octomap::OcTree> read_tree(const msg::MapUpdate& update, std::string& error) {
  if (!(update.resolution > 0.0) || !std::isfinite(update.resolution)) {
    error = "expected a resolution > 0, got " + std::to_string(update.resolution);
    return nullptr;
  }
  std::istringstream in(std::string(reinterpret_cast<const char*>(update.octree._buffer), update.octree._length),
                        std::ios::binary);
  // The .bt header (OcTree::readBinary would also print progress lines to stderr).
  std::string line, id;
  double res = 0.0;
  std::size_t size = 0;
  if (!std::getline(in, line) || line.rfind("# Octomap OcTree binary file", 0) != 0) {
    error = "expected an OctoMap binary stream (" + std::to_string(update.octree._length) + " bytes), got none";
    return nullptr;
  }
  while (std::getline(in, line) && line != "data") {
    std::istringstream fields(line);
    std::string key;
    fields >> key;
    if (key == "id") fields >> id;
    if (key == "res") fields >> res;
    if (key == "size") fields >> size;
  }
  if (line != "data" || id != "OcTree") {
    error = "expected an OcTree binary stream, got id '" + id + "'";
    return nullptr;
  }
  auto tree = std::make_unique<octomap::OcTree>(res > 0.0 ? res : update.resolution);
  if (size > 0) tree->readBinaryData(in);
  if (!in && !in.eof()) {
    error = "the octree stream ends early";
    return nullptr;
  }
  if (std::abs(tree->getResolution() - update.resolution) > 1e-9) {
    error = "expected the stream's resolution " + std::to_string(tree->getResolution()) + " to be the message's " +
            std::to_string(update.resolution);
    return nullptr;
  }
  return tree;
}

}  // namespace

void occupied_voxels(const octomap::OcTree& tree, std::vector<geometry::VoxelKey>& keys) {
  keys.clear();
  const unsigned depth = tree.getTreeDepth();
  for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it) {
    if (!tree.isNodeOccupied(*it)) continue;
    const octomap::OcTreeKey k = it.getIndexKey();  // the covered cube's lowest finest key
    const int n = 1 << (depth - it.getDepth());
    for (int dz = 0; dz < n; ++dz)
      for (int dy = 0; dy < n; ++dy)
        for (int dx = 0; dx < n; ++dx)
          keys.push_back({int(k[0]) + dx - kKeyOffset, int(k[1]) + dy - kKeyOffset, int(k[2]) + dz - kKeyOffset});
  }
}

Status MapState::apply(const msg::MapUpdate& update) {
  std::string error;
  std::unique_ptr<octomap::OcTree> incoming = read_tree(update, error);
  if (!incoming) return Status::Error("map " + std::to_string(update.stamp.cycle) + ": " + error);
  if (update.full || !tree_) {
    tree_ = std::move(incoming);
  } else {
    if (std::abs(tree_->getResolution() - incoming->getResolution()) > 1e-9)
      return Status::Error("map " + std::to_string(update.stamp.cycle) + ": expected resolution " +
                           std::to_string(tree_->getResolution()) + ", got " + std::to_string(incoming->getResolution()));
    // Each changed leaf takes its new state, occupied or free.
    const unsigned depth = incoming->getTreeDepth();
    for (auto it = incoming->begin_leafs(), end = incoming->end_leafs(); it != end; ++it) {
      const float value = incoming->isNodeOccupied(*it) ? tree_->getClampingThresMaxLog() : tree_->getClampingThresMinLog();
      const octomap::OcTreeKey k = it.getIndexKey();
      const int n = 1 << (depth - it.getDepth());
      for (int dz = 0; dz < n; ++dz)
        for (int dy = 0; dy < n; ++dy)
          for (int dx = 0; dx < n; ++dx)
            tree_->setNodeValue(octomap::OcTreeKey(k[0] + dx, k[1] + dy, k[2] + dz), value, true);
    }
    tree_->updateInnerOccupancy();
  }
  ++updates_;
  return Status::Ok();
}

}  // namespace selfmotion::perception
