// A scene's primitives as the distance query's known obstacles, and the map voxels that are only
// those obstacles seen: shared by the distance monitor and the fallback planner, so both measure
// the same world.
#pragma once

#include <vector>

#include <Eigen/Geometry>

#include "selfmotion/geometry/distance_query.hpp"
#include "selfmotion/geometry/voxel_obstacles.hpp"
#include "selfmotion/scene/scene.hpp"

namespace selfmotion::geometry {

// The scene's obstacles in the robot's base frame B (X_BW from the scene's robot mounting).
// Throws std::runtime_error, with its place, for an obstacle that moves, appears or disappears.
std::vector<KnownObstacle> known_obstacles(const scene::Scene& scene);

// Removes the voxels whose centre lies within a voxel diagonal of a known obstacle's surface: the
// map's view of a known obstacle is that obstacle, kept exact.
void drop_voxels_of_known(std::vector<VoxelKey>& keys, double resolution, const std::vector<KnownObstacle>& known);

}  // namespace selfmotion::geometry
