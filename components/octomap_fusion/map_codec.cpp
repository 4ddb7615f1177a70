#include "map_codec.hpp"

#include <sstream>

namespace selfmotion::perception {
namespace {

void copy_stream(const std::ostringstream& s, std::vector<std::uint8_t>& bytes) {
  const std::string data = s.str();
  bytes.assign(data.begin(), data.end());
}

}  // namespace

void encode_full(const octomap::OcTree& tree, std::vector<std::uint8_t>& bytes) {
  std::ostringstream s(std::ios::binary);
  tree.writeBinaryConst(s);
  copy_stream(s, bytes);
}

void encode_changes(const octomap::OcTree& tree, const std::vector<octomap::OcTreeKey>& changed,
                    std::vector<std::uint8_t>& bytes) {
  octomap::OcTree delta(tree.getResolution());
  for (const octomap::OcTreeKey& key : changed) {
    const octomap::OcTreeNode* node = tree.search(key);
    if (!node) continue;
    const bool occupied = tree.isNodeOccupied(node);
    delta.setNodeValue(key, occupied ? delta.getClampingThresMaxLog() : delta.getClampingThresMinLog(), true);
  }
  delta.updateInnerOccupancy();
  std::ostringstream s(std::ios::binary);
  delta.writeBinaryConst(s);
  copy_stream(s, bytes);
}

}  // namespace selfmotion::perception
