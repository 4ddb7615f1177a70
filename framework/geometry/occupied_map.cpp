#include "selfmotion/geometry/occupied_map.hpp"

#include <algorithm>
#include <array>
#include <climits>
#include <cmath>
#include <cstdlib>
#include <string_view>

#include "selfmotion/geometry/key_index.hpp"

namespace selfmotion::geometry {
namespace {

constexpr int kTreeDepth = 16;               // OcTree's depth: keys of 16 bits per axis
constexpr std::int32_t kKeyOffset = 1 << 15;  // OctoMap's key of the origin's voxel

VoxelKey voxel_of(std::uint64_t p) {
  VoxelKey k;
  unpack_key(p, k.x, k.y, k.z);
  return k;
}

// The two-bit code of child j (0..3) in a byte of the stream: bit 2j set alone is a free leaf,
// bit 2j+1 alone an occupied leaf, both an inner node, neither no child.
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
  StreamWalker(std::span<const std::uint8_t> stream, std::size_t at, bool with_free, std::vector<LeafCube>& cubes)
      : stream_(stream), at_(at), with_free_(with_free), cubes_(cubes) {}

  // The inner node whose cube starts at OctoMap key `min` (x, y, z) at depth `depth`; its two
  // bytes, then its inner children's, in child order. Child i's cube is the upper half of the
  // parent's along axis k when bit k of i is set (x the lowest bit).
  std::string node(const std::int32_t (&min)[3], int depth) {
    if (depth >= kTreeDepth) return "an inner node below the finest depth at byte " + std::to_string(at_);
    if (stream_.size() - at_ < 2)
      return "the tree ends early at byte " + std::to_string(at_) + " of " + std::to_string(stream_.size());
    const std::uint8_t codes[2] = {stream_[at_], stream_[at_ + 1]};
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
    for (int i = 0; i < 8; ++i) {
      if (kinds[i] != Child::inner) continue;
      if (std::string e = node(child_min[i], depth + 1); !e.empty()) return e;
    }
    return {};
  }

  std::size_t at() const { return at_; }

 private:
  std::span<const std::uint8_t> stream_;
  std::size_t at_;
  bool with_free_;
  std::vector<LeafCube>& cubes_;
};

}  // namespace

std::string read_leaf_cubes(std::span<const std::uint8_t> stream, double& resolution, std::vector<LeafCube>& cubes,
                            bool with_free) {
  cubes.clear();
  const std::string not_a_map = "expected an OctoMap binary stream (" + std::to_string(stream.size()) + " bytes), got none";
  // The header: text lines up to and including "data".
  std::size_t at = 0;
  std::string_view id;
  bool first = true, have_res = false, data = false;
  long long nodes = -1;
  while (at < stream.size() && !data) {
    std::size_t end = at;
    while (end < stream.size() && stream[end] != '\n') ++end;
    if (end == stream.size()) break;
    const std::string_view line(reinterpret_cast<const char*>(stream.data()) + at, end - at);
    at = end + 1;
    if (first) {
      if (line.rfind("# Octomap OcTree binary file", 0) != 0) return not_a_map;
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
  if (first) return not_a_map;
  if (!data) return "the stream's header has no 'data' line";
  if (id != "OcTree") return "expected an OcTree binary stream, got id '" + std::string(id) + "'";
  if (!have_res) return "the stream's header has no resolution > 0";
  if (nodes < 0) return "the stream's header has no node count";
  if (nodes == 0) {
    if (at != stream.size()) return "an empty tree followed by " + std::to_string(stream.size() - at) + " byte(s)";
    return {};
  }
  StreamWalker walker(stream, at, with_free, cubes);
  const std::int32_t root[3] = {0, 0, 0};
  if (std::string e = walker.node(root, 0); !e.empty()) return e;
  if (walker.at() != stream.size())
    return std::to_string(stream.size() - walker.at()) + " byte(s) after the tree, from byte " + std::to_string(walker.at());
  return {};
}

std::string OccupiedMap::apply(std::span<const std::uint8_t> stream, double resolution, bool full) {
  if (!(resolution > 0.0) || !std::isfinite(resolution)) return "expected a resolution > 0, got " + std::to_string(resolution);
  // A map that replaces the set: its free leaves (most of a sensor map's) need not be listed.
  const bool replace = full || !have_map_;
  double stream_resolution = 0.0;
  if (std::string e = read_leaf_cubes(stream, stream_resolution, cubes_, !replace); !e.empty()) return e;
  if (std::abs(stream_resolution - resolution) > 1e-9)
    return "expected the stream's resolution " + std::to_string(stream_resolution) + " to be the message's " +
           std::to_string(resolution);
  if (!replace && std::abs(resolution - resolution_) > 1e-9)
    return "expected resolution " + std::to_string(resolution_) + ", got " + std::to_string(resolution);
  bool changed = false;
  if (replace) {
    previous_.swap(occupied_);
    occupied_.clear();
  }
  for (const LeafCube& c : cubes_) {
    const std::int64_t n = static_cast<std::int64_t>(c.edge) * c.edge * c.edge;
    if (!c.occupied && n > static_cast<std::int64_t>(occupied_.size())) {
      // A large free cube: look through the (fewer) occupied voxels instead of the cube's.
      changed |= std::erase_if(occupied_, [&](std::uint64_t p) {
                   const VoxelKey k = voxel_of(p);
                   return k.x >= c.min.x && k.x < c.min.x + c.edge && k.y >= c.min.y && k.y < c.min.y + c.edge &&
                          k.z >= c.min.z && k.z < c.min.z + c.edge;
                 }) > 0;
      continue;
    }
    if (c.occupied && n > static_cast<std::int64_t>(limit_)) {
      truncated_ = true;  // more voxels than the whole set may hold: none of it is kept
      continue;
    }
    for (std::int32_t dz = 0; dz < c.edge; ++dz)
      for (std::int32_t dy = 0; dy < c.edge; ++dy)
        for (std::int32_t dx = 0; dx < c.edge; ++dx) {
          const std::uint64_t p = pack_key(c.min.x + dx, c.min.y + dy, c.min.z + dz);
          if (!c.occupied) changed |= occupied_.erase(p) > 0;
          else if (occupied_.size() < limit_) changed |= occupied_.insert(p).second;
          else truncated_ = true;
        }
  }
  if (replace) {
    // A full map: changed unless it holds exactly the voxels it replaces.
    changed = !have_map_ || occupied_.size() != previous_.size() ||
              std::any_of(occupied_.begin(), occupied_.end(), [&](std::uint64_t p) { return !previous_.contains(p); });
    previous_.clear();
  }
  if (changed || std::abs(resolution - resolution_) > 1e-9) ++version_;
  resolution_ = resolution;
  have_map_ = true;
  ++updates_;
  return {};
}

void OccupiedMap::sorted_keys(std::vector<VoxelKey>& out, std::vector<std::uint64_t>& scratch) const {
  // The keys relative to their least corner, z y x from the high bits down in as few bits as
  // the map's extent needs (a few tens: an integer order that is the (z, y, x) order), sorted by
  // a least-significant-digit radix sort of 11-bit digits: two or three passes over the keys
  // instead of a comparison sort's dozen.
  const std::size_t n = occupied_.size();
  out.clear();
  if (n == 0) return;
  std::int32_t lo[3] = {INT32_MAX, INT32_MAX, INT32_MAX}, hi[3] = {INT32_MIN, INT32_MIN, INT32_MIN};
  for (const std::uint64_t p : occupied_) {
    std::int32_t c[3];
    unpack_key(p, c[0], c[1], c[2]);
    for (int d = 0; d < 3; ++d) lo[d] = std::min(lo[d], c[d]), hi[d] = std::max(hi[d], c[d]);
  }
  int bits[3] = {0, 0, 0};
  for (int d = 0; d < 3; ++d)
    while ((static_cast<std::int64_t>(hi[d]) - lo[d]) >> bits[d]) ++bits[d];
  const int shift_y = bits[0], shift_z = bits[0] + bits[1], total = shift_z + bits[2];
  scratch.resize(2 * n);
  std::uint64_t* keys = scratch.data();
  std::uint64_t* other = keys + n;
  std::size_t i = 0;
  for (const std::uint64_t p : occupied_) {
    std::int32_t x, y, z;
    unpack_key(p, x, y, z);
    keys[i++] = static_cast<std::uint64_t>(x - lo[0]) | (static_cast<std::uint64_t>(y - lo[1]) << shift_y) |
                (static_cast<std::uint64_t>(z - lo[2]) << shift_z);
  }
  constexpr int kDigit = 11;
  std::array<std::uint32_t, 1u << kDigit> count;
  for (int shift = 0; shift < total; shift += kDigit) {
    count.fill(0);
    for (std::size_t k = 0; k < n; ++k) ++count[(keys[k] >> shift) & ((1u << kDigit) - 1)];
    std::uint32_t sum = 0;
    for (std::uint32_t& c : count) {
      const std::uint32_t here = c;
      c = sum;
      sum += here;
    }
    for (std::size_t k = 0; k < n; ++k) other[count[(keys[k] >> shift) & ((1u << kDigit) - 1)]++] = keys[k];
    std::swap(keys, other);
  }
  out.reserve(n);
  const std::uint64_t mask_x = (std::uint64_t{1} << bits[0]) - 1, mask_y = (std::uint64_t{1} << bits[1]) - 1;
  for (std::size_t k = 0; k < n; ++k)
    out.push_back({lo[0] + static_cast<std::int32_t>(keys[k] & mask_x),
                   lo[1] + static_cast<std::int32_t>((keys[k] >> shift_y) & mask_y),
                   lo[2] + static_cast<std::int32_t>(keys[k] >> shift_z)});
}

void OccupiedMap::keys(std::vector<VoxelKey>& out) const {
  out.clear();
  out.reserve(occupied_.size());
  for (const std::uint64_t p : occupied_) out.push_back(voxel_of(p));
}

}  // namespace selfmotion::geometry
