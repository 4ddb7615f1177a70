#include "map_codec.hpp"

#include <sstream>

namespace selfmotion::perception {
namespace {

// OcTree::writeBinaryConst's stream, without the progress line the library prints to stderr.
void write_binary(const octomap::OcTree& tree, std::vector<std::uint8_t>& bytes) {
  std::ostringstream s(std::ios::binary);
  s << "# Octomap OcTree binary file\n# (feel free to add / change comments, but leave the first line as it is!)\n#\n";
  s << "id " << tree.getTreeType() << "\nsize " << tree.size() << "\nres " << tree.getResolution() << "\ndata\n";
  if (tree.getRoot()) tree.writeBinaryNode(s, tree.getRoot());
  const std::string data = s.str();
  bytes.assign(data.begin(), data.end());
}

}  // namespace

void encode_full(const octomap::OcTree& tree, std::vector<std::uint8_t>& bytes) { write_binary(tree, bytes); }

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
  write_binary(delta, bytes);
}

}  // namespace selfmotion::perception
