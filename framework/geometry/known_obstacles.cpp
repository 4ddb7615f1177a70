#include "selfmotion/geometry/known_obstacles.hpp"

#include <cmath>
#include <stdexcept>

namespace selfmotion::geometry {
namespace {

KnownObstacle to_known(const scene::Obstacle& o, const Eigen::Isometry3d& X_BW) {
  using Shape = KnownObstacle::Shape;
  KnownObstacle k;
  k.id = o.id;
  k.name = o.name;
  k.X_BO = X_BW * o.X_WO;
  k.half_size = 0.5 * o.box_size;
  k.radius = o.radius;
  k.length = o.length;
  switch (o.shape) {
    case scene::Shape::kBox: k.shape = Shape::kBox; break;
    case scene::Shape::kSphere: k.shape = Shape::kSphere; break;
    case scene::Shape::kCapsule: k.shape = Shape::kCapsule; break;
    case scene::Shape::kCylinder: k.shape = Shape::kCylinder; break;
    case scene::Shape::kPlane: k.shape = Shape::kPlane; break;
  }
  return k;
}

}  // namespace

std::vector<KnownObstacle> known_obstacles(const scene::Scene& scene) {
  const Eigen::Isometry3d X_BW = scene.robot.X_WB.inverse();
  std::vector<KnownObstacle> known;
  known.reserve(scene.obstacles.size());
  for (const scene::Obstacle& o : scene.obstacles) {
    // A known fixture is measured where the file puts it; one that moves is for the sensors.
    if (o.motion.changes())
      throw std::runtime_error(o.where.str() + ": obstacle '" + o.name +
                               "' has a motion: a known obstacle must stay where the scene puts it (take a moving one "
                               "from the map, and declare only the fixed ones under known:)");
    known.push_back(to_known(o, X_BW));
  }
  return known;
}

void drop_voxels_of_known(std::vector<VoxelKey>& keys, double resolution, const std::vector<KnownObstacle>& known) {
  if (known.empty()) return;
  const double near = std::sqrt(3.0) * resolution;
  std::erase_if(keys, [&](const VoxelKey& k) {
    const Eigen::Vector3d c = (Eigen::Vector3d(k.x, k.y, k.z) + Eigen::Vector3d::Constant(0.5)) * resolution;
    for (const KnownObstacle& o : known)
      if (distance_to(o, c) <= near) return true;
    return false;
  });
}

}  // namespace selfmotion::geometry
