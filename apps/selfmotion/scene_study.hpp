// Scene studies: an experiment spec's `scenes:` section (docs/BENCHMARK.md). Seeded random scenes
// are drawn from families (a panel near a reference pose; spheres and capsules across a reference
// run's elbow path, fixed or moving), every run of the spec is run on each of them, and each
// scene is classified: invalid (the arm starts within d_safe of the obstacle), easy (the
// classifying run, a baseline, does not collide) or hard.
//
// This file holds what can be computed without running anything: the families' parameters,
// the reference path's arm geometry, the drawing of scenes and their scene files, and the
// judgement of one run's summary. Drawing is reproducible: scene k of a family depends only on
// the study's seed, the family's name and k, never on the order or size of the other families.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "selfmotion/geometry/arm_geometry.hpp"
#include "selfmotion/runtime/graph.hpp"
#include "selfmotion/scene/scene.hpp"

namespace selfmotion::cli {

struct Range {
  double lo = 0.0, hi = 0.0;
};

enum class FamilyKind { kPanel, kSphere, kCapsule };

struct SceneFamily {
  std::string name;
  FamilyKind kind = FamilyKind::kSphere;
  int count = 0;
  SourceLocation where;
  // panel: the reference box (its size, thickness along the normal) and how far a drawn panel
  // may be from it: moved by up to offset_m (uniform in a ball), turned about the world's z by
  // up to turn_deg, tilted about its own horizontal edge by up to tilt_deg, each edge of its
  // face drawn in `edge_m`.
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Vector3d normal = Eigen::Vector3d::UnitX();
  double thickness_m = 0.01;
  Range edge_m{0.4, 0.4};
  double offset_m = 0.04, turn_deg = 25.0, tilt_deg = 15.0;
  // sphere, capsule: placed beside the reference run's elbow at a time drawn in time_s, on a
  // side drawn uniformly around the elbow's path, its surface `clearance_m` from the elbow's
  // surface (negative: across the path, so the reference run would collide).
  Range radius_m{0.03, 0.07};
  Range length_m{0.1, 0.3};  // capsule, between the caps' centres
  Range time_s{3.0, 7.0};
  Range clearance_m{-0.03, 0.0};
  // moving: arrives at that place at that time along a drawn direction from the obstacle's side
  // of the path, at a drawn speed, stays dwell_s, and leaves the way it came.
  bool moving = false;
  Range speed_m_s{0.05, 0.25};
  Range dwell_s{0.5, 2.0};
  double travel_m = 0.3;
};

struct SceneStudy {
  bool present = false;
  SourceLocation where;
  std::uint64_t seed = 1;
  std::string base_scene;  // the world every scene adds its obstacle to (absolute path)
  std::string urdf, geometry;  // the arm, for distances of the reference path (absolute paths)
  std::string reference;   // the run whose path on the base scene places the obstacles
  std::string classify;    // the run whose collision makes a scene hard
  // Judgement (docs/BENCHMARK.md, "Success").
  double d_safe = 0.05;              // an arm that starts nearer than this: invalid scene
  double d_lim = 0.01;               // true distance a successful run never goes below
  double wrist_clear_m = 0.05;       // drawn obstacles stay this far from the reference wrist
  double tool_error_moving_m = 0.001;
  double tool_error_rest_m = 0.0001;
  std::vector<SceneFamily> families;
};

// The reference run's joint path, sampled (time from the run's first sample).
struct ArmPath {
  std::vector<double> t;
  std::vector<std::array<double, 7>> q;
};

// Reads a recorder joint_state.csv (the recording format, selfmotion/recording/csv_reader.hpp).
// Throws std::runtime_error with file:line.
ArmPath read_arm_path(const std::string& joint_state_csv);

struct DrawnScene {
  std::string id;       // "017-moving_ball": folder and scene name
  std::string family;
  int index = 0;        // within the family
  FamilyKind kind = FamilyKind::kSphere;
  bool moving = false;
  scene::Obstacle obstacle;
  double t_cross = NAN;     // sphere/capsule: the time it meets the reference elbow's path
  double clearance = NAN;   // its drawn clearance from the elbow there
  double speed = 0.0;       // moving: its speed [m/s]
  double start_distance = NAN;  // arm at the start pose to the obstacle at t = 0
  bool invalid = false;         // start_distance < d_safe
  std::string yaml;             // the scene file
};

// The arm along the reference path, for placing obstacles and measuring them.
class ArmSweep {
 public:
  // X_WB: the robot's mounting in the world (the base scene's); positions are in the world.
  ArmSweep(const std::string& urdf, const std::string& geometry, ArmPath path, const Eigen::Isometry3d& X_WB);
  ~ArmSweep();
  ArmSweep(const ArmSweep&) = delete;
  ArmSweep& operator=(const ArmSweep&) = delete;

  const ArmPath& path() const;
  // The elbow centre E and its velocity at time t (base frame).
  void elbow(double t, Eigen::Vector3d& position, Eigen::Vector3d& velocity) const;
  double elbow_radius() const;
  // The arm's capsules at path sample i (base frame).
  const geometry::ArmPose& pose(std::size_t i) const;
  // The least distance of the whole arm (or of its wrist part only) at path sample i to the
  // obstacle at its pose at time path.t[i]; 0 when they touch or overlap.
  double distance(std::size_t i, const scene::Obstacle& o, bool wrist_only) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Draws every family's scenes. Throws std::runtime_error when a family finds no placement
// clear of the wrist within its draws (with the family's place in the spec).
std::vector<DrawnScene> draw_scenes(const SceneStudy& study, const scene::Scene& base, const ArmSweep& sweep);

// The scene file of `base` plus `obstacle`, named `name`.
std::string scene_yaml(const scene::Scene& base, const std::string& name, const scene::Obstacle& obstacle);

// One run of one scene, judged (docs/BENCHMARK.md, "Success"): "" when it succeeded, else its
// first failure category: faulted, collided, below_d_lim, stalled, timed_out, tool_error,
// not_done. `all` gets every category that applies, `why` the figures behind them.
std::string judge_run(const SceneStudy& study, int status, const nlohmann::json* summary, std::vector<std::string>& all,
                      std::string& why);

const char* to_string(FamilyKind kind);

}  // namespace selfmotion::cli
