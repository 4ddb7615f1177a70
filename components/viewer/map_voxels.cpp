#include "map_voxels.hpp"

#include <cmath>
#include <cstdlib>
#include <string>
#include <string_view>

#include "voxel_set.hpp"

namespace selfmotion::viewer {
namespace {

constexpr int kTreeDepth = 16;               // OcTree's depth: keys of 16 bits per axis
constexpr std::int32_t kKeyOffset = 1 << 15;  // OctoMap's key of the origin's voxel

// The two-bit child codes of the stream (bit 2j set, bit 2j+1 set) for child j of a byte.
enum class Child { none, free_leaf, occupied_leaf, inner };

Child child_code(std::uint8_t byte, int j) {
  const bool low = (byte >> (2 * j)) & 1u, high = (byte >> (2 * j + 1)) & 1u;
  if (low && high) return Child::inner;
  if (low) return Child::free_leaf;
  if (high) return Child::occupied_leaf;
  return Child::none;
}

class StreamWalker {
 public:
  StreamWalker(const std::uint8_t* bytes, std::size_t size, std::size_t at, bool with_free, std::vector<LeafCube>& cubes)
      : bytes_(bytes), size_(size), at_(at), with_free_(with_free), cubes_(cubes) {}

  // The inner node whose cube starts at OctoMap key `min` (x, y, z) at depth `depth`.
  Status node(const std::int32_t (&min)[3], int depth) {
    if (depth >= kTreeDepth) return Status::Error("an inner node below the finest depth at byte " + std::to_string(at_));
    if (size_ - at_ < 2) return Status::Error("the tree ends early at byte " + std::to_string(at_) + " of " + std::to_string(size_));
    const std::uint8_t codes[2] = {bytes_[at_], bytes_[at_ + 1]};
    at_ += 2;
    const std::int32_t half = 1 << (kTreeDepth - depth - 1);  // the children's edge
    std::int32_t child_min[8][3];
    Child kinds[8];
    for (int i = 0; i < 8; ++i) {
      kinds[i] = child_code(codes[i / 4], i % 4);
      for (int k = 0; k < 3; ++k) child_min[i][k] = min[k] + (((i >> k) & 1) ? half : 0);
      if (kinds[i] == Child::occupied_leaf || (with_free_ && kinds[i] == Child::free_leaf)) {
        cubes_.push_back({{child_min[i][0] - kKeyOffset, child_min[i][1] - kKeyOffset, child_min[i][2] - kKeyOffset},
                          half, kinds[i] == Child::occupied_leaf});
      }
    }
    // The children's own children follow, in child order.
    for (int i = 0; i < 8; ++i) {
      if (kinds[i] != Child::inner) continue;
      if (Status s = node(child_min[i], depth + 1); !s) return s;
    }
    return Status::Ok();
  }

  std::size_t at() const { return at_; }

 private:
  const std::uint8_t* bytes_;
  std::size_t size_;
  std::size_t at_;
  bool with_free_;
  std::vector<LeafCube>& cubes_;
};

}  // namespace

Status read_leaf_cubes(const std::uint8_t* bytes, std::size_t size, double& resolution, std::vector<LeafCube>& cubes,
                       bool with_free) {
  cubes.clear();
  // The header: text lines up to and including "data".
  std::size_t at = 0;
  std::string_view id;
  bool first = true, have_res = false, data = false;
  long long nodes = -1;
  while (at < size && !data) {
    std::size_t end = at;
    while (end < size && bytes[end] != '\n') ++end;
    if (end == size) break;
    const std::string_view line(reinterpret_cast<const char*>(bytes) + at, end - at);
    at = end + 1;
    if (first) {
      if (line.rfind("# Octomap OcTree binary file", 0) != 0)
        return Status::Error("expected an OctoMap binary stream (" + std::to_string(size) + " bytes), got none");
      first = false;
    } else if (line == "data") {
      data = true;
    } else if (line.rfind("id ", 0) == 0) {
      id = line.substr(3);
    } else if (line.rfind("res ", 0) == 0) {
      const std::string value(line.substr(4));
      char* stop = nullptr;
      resolution = std::strtod(value.c_str(), &stop);
      have_res = stop != value.c_str() && std::isfinite(resolution) && resolution > 0.0;
    } else if (line.rfind("size ", 0) == 0) {
      nodes = std::atoll(std::string(line.substr(5)).c_str());
    }
  }
  if (first) return Status::Error("expected an OctoMap binary stream (" + std::to_string(size) + " bytes), got none");
  if (!data) return Status::Error("the stream's header has no 'data' line");
  if (id != "OcTree") return Status::Error("expected an OcTree binary stream, got id '" + std::string(id) + "'");
  if (!have_res) return Status::Error("the stream's header has no resolution > 0");
  if (nodes < 0) return Status::Error("the stream's header has no node count");
  if (nodes == 0) {
    if (at != size) return Status::Error("an empty tree followed by " + std::to_string(size - at) + " bytes");
    return Status::Ok();
  }
  StreamWalker walker(bytes, size, at, with_free, cubes);
  const std::int32_t root[3] = {0, 0, 0};
  if (Status s = walker.node(root, 0); !s) return s;
  if (walker.at() != size) return Status::Error(std::to_string(size - walker.at()) + " byte(s) after the tree, from byte " + std::to_string(walker.at()));
  return Status::Ok();
}

Status MapVoxels::apply(const msg::MapUpdate& update) {
  const std::string which = "map " + std::to_string(update.stamp.cycle) + ": ";
  if (!(update.resolution > 0.0) || !std::isfinite(update.resolution))
    return Status::Error(which + "expected a resolution > 0, got " + std::to_string(update.resolution));
  double resolution = 0.0;
  // A full map replaces the set: its free leaves (most of a sensor map's) need not be listed.
  const bool replace = update.full || !have_map_;
  if (Status s = read_leaf_cubes(update.octree._buffer, update.octree._length, resolution, cubes_, !replace); !s)
    return Status::Error(which + s.reason());
  if (std::abs(resolution - update.resolution) > 1e-9)
    return Status::Error(which + "expected the stream's resolution " + std::to_string(resolution) + " to be the message's " +
                         std::to_string(update.resolution));
  if (!update.full && have_map_ && std::abs(resolution - resolution_) > 1e-9)
    return Status::Error(which + "expected resolution " + std::to_string(resolution_) + ", got " + std::to_string(resolution));
  if (replace) occupied_.clear();
  for (const LeafCube& c : cubes_) {
    const std::int64_t n = static_cast<std::int64_t>(c.edge) * c.edge * c.edge;
    if (!c.occupied && n > static_cast<std::int64_t>(occupied_.size())) {
      // A large free cube: look through the (fewer) occupied voxels instead of the cube's.
      std::erase_if(occupied_, [&](std::uint64_t p) {
        const geometry::VoxelKey k = VoxelSet::unpack(p);
        return k.x >= c.min.x && k.x < c.min.x + c.edge && k.y >= c.min.y && k.y < c.min.y + c.edge && k.z >= c.min.z &&
               k.z < c.min.z + c.edge;
      });
      continue;
    }
    if (c.occupied && n > static_cast<std::int64_t>(limit_)) {
      truncated_ = true;  // more voxels than the whole set may hold: none of it is drawn
      continue;
    }
    for (std::int32_t dz = 0; dz < c.edge; ++dz)
      for (std::int32_t dy = 0; dy < c.edge; ++dy)
        for (std::int32_t dx = 0; dx < c.edge; ++dx) {
          const std::uint64_t p = VoxelSet::pack({c.min.x + dx, c.min.y + dy, c.min.z + dz});
          if (!c.occupied) occupied_.erase(p);
          else if (occupied_.size() < limit_) occupied_.insert(p);
          else truncated_ = true;
        }
  }
  resolution_ = resolution;
  have_map_ = true;
  return Status::Ok();
}

void MapVoxels::keys(std::vector<geometry::VoxelKey>& out) const {
  out.clear();
  out.reserve(occupied_.size());
  for (const std::uint64_t p : occupied_) out.push_back(VoxelSet::unpack(p));
}

}  // namespace selfmotion::viewer
