// The JSON messages the viewer's page reads (docs/components/viewer.md, "Messages"), built from
// the bus's samples, live or replayed. All positions are in the robot's base frame B, metres.
//
//   hello    once per client: what does not change (obstacles, thresholds, live or replay)
//   frame    per tick: the arm's capsules and S-E-W triangle, tip, reference, witnesses,
//            controller status, the run's closest approach, and the replay position
//   history  the plots' and paths' points so far (to a new client, and after a seek)
//   voxels   the map's occupied voxels: all of them, or the ones added and removed
//
// Not real-time: allocates (nlohmann::json). Used from the viewer's own thread only.
#pragma once

#include <nlohmann/json.hpp>

#include <cmath>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "selfmotion/arm/data.hpp"
#include "selfmotion/arm/model.hpp"
#include "selfmotion/geometry/arm_geometry.hpp"
#include "selfmotion/runtime/messages.hpp"
#include "selfmotion/scene/scene.hpp"

namespace selfmotion::viewer {

// The arm's body at a joint state: the geometry file's capsules and the arm plane, and the tip.
class ArmPoser {
 public:
  // Loads the URDF (empty: the geometry file's urdf:) and the geometry; throws with the place.
  ArmPoser(const std::string& geometry_path, const std::string& urdf_path);
  // {"caps": [[ax,ay,az,bx,by,bz,r], ...], "sew": [[S],[E],[W]] or null, "tip": [x,y,z]};
  // nullopt when q is not finite.
  std::optional<nlohmann::json> pose(const double (&q)[7]);
  const Eigen::Vector3d& tip() const { return tip_; }

 private:
  std::unique_ptr<arm::ArmModel> model_;
  std::unique_ptr<arm::ArmData> data_;
  geometry::ArmGeometry geometry_;
  geometry::ArmPose pose_;
  Eigen::Vector3d tip_ = Eigen::Vector3d::Zero();
};

// The scene's obstacles in B: [{name, id, shape, size|radius|length, p: [x,y,z], q: [w,x,y,z]}].
nlohmann::json obstacles_json(const scene::Scene& scene);
// The scene's moving obstacles at time t [s], in B: [{name, present, p: [x,y,z], q: [w,x,y,z]}].
nlohmann::json movers_json(const scene::Scene& scene, double t);

nlohmann::json witnesses_json(const msg::DistanceReport& report);
nlohmann::json status_json(const msg::ControllerStatus& status);
// A finite number, or null (JSON has no infinity).
nlohmann::json number_or_null(double value);

// One point of the plots and paths.
struct HistoryPoint {
  double t = 0;
  double d_min = 0;  // NaN: unknown
  double psi = 0;    // NaN: unknown
  Eigen::Vector3d tip = Eigen::Vector3d::Constant(std::nan(""));
  Eigen::Vector3d ref = Eigen::Vector3d::Constant(std::nan(""));
};

nlohmann::json history_json(const std::vector<HistoryPoint>& points);

// The run's closest approach as the distance monitor reported it: the least min_distance over
// every DistanceReport seen, and when.
struct ClosestApproach {
  double d = std::numeric_limits<double>::infinity();
  double t = 0;
  std::uint64_t reports = 0;
  void add(const msg::DistanceReport& r, double t_s);
  nlohmann::json to_json() const;
};

}  // namespace selfmotion::viewer
