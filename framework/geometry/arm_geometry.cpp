#include "selfmotion/geometry/arm_geometry.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

#include "selfmotion/arm/srs.hpp"

namespace selfmotion::geometry {
namespace {

class Parser {
 public:
  Parser(std::string where, const arm::ArmModel& model) : where_(std::move(where)), model_(model) {}

  ArmGeometry parse(const std::string& text) {
    YAML::Node root;
    try {
      root = YAML::Load(text);
    } catch (const YAML::Exception& e) {
      throw GeometryError(place(e.mark) + ": " + e.msg);
    }
    if (!root.IsMap()) fail(root, "expected a map with `capsules:`, got " + kind(root));
    ArmGeometry g;
    for (const auto& entry : root) {
      const std::string key = entry.first.as<std::string>();
      if (key != "robot" && key != "urdf" && key != "tip_frame" && key != "capsules" && key != "arm_plane")
        fail(entry.first, "unknown key '" + key + "': expected robot, urdf, tip_frame, capsules or arm_plane");
    }
    if (const YAML::Node robot = root["robot"]) {
      g.robot = scalar(robot, "robot");
      if (g.robot != model_.name())
        fail(robot, "expected robot '" + model_.name() + "' (the URDF's name), got '" + g.robot + "'");
    }
    tip_ = &model_.tip();
    if (const YAML::Node tip = root["tip_frame"]) tip_ = &frame(tip);
    const YAML::Node capsules = root["capsules"];
    if (!capsules || !capsules.IsSequence()) fail(capsules ? capsules : root, "expected a list `capsules:`");
    if (capsules.size() > static_cast<std::size_t>(kMaxCapsules))
      fail(capsules, "expected at most " + std::to_string(kMaxCapsules) + " capsules, got " +
                         std::to_string(capsules.size()));
    for (const YAML::Node& c : capsules) g.capsules.push_back(capsule(c));
    if (const YAML::Node plane = root["arm_plane"]) {
      arm_plane(plane, g);
      if (g.arm_plane) need_srs(plane);
    } else {
      default_arm_plane(g);
    }
    if (g.arm_plane) {
      g.s = srs_point("S");
      g.e = srs_point("E");
      g.w = srs_point("W");
    }
    return g;
  }

 private:
  [[noreturn]] void fail(const YAML::Node& node, const std::string& what) const {
    throw GeometryError(place(node.Mark()) + ": " + what);
  }
  std::string place(const YAML::Mark& m) const {
    if (m.line < 0) return where_;
    return where_ + ":" + std::to_string(m.line + 1) + ":" + std::to_string(m.column + 1);
  }
  static std::string kind(const YAML::Node& n) {
    if (n.IsMap()) return "a map";
    if (n.IsSequence()) return "a list";
    if (n.IsScalar()) return "'" + n.Scalar() + "'";
    return "nothing";
  }
  std::string scalar(const YAML::Node& n, const std::string& what) const {
    if (!n.IsScalar()) fail(n, "expected " + what + " as a string, got " + kind(n));
    return n.Scalar();
  }
  double number(const YAML::Node& n, const std::string& what) const {
    double v = 0.0;
    if (!n.IsScalar() || !YAML::convert<double>::decode(n, v) || !std::isfinite(v))
      fail(n, "expected " + what + " as a number, got " + kind(n));
    return v;
  }

  CapsuleSpec capsule(const YAML::Node& c) {
    if (!c.IsMap()) fail(c, "expected a capsule {name, part, from, to, radius}, got " + kind(c));
    for (const auto& entry : c) {
      const std::string key = entry.first.as<std::string>();
      if (key != "name" && key != "part" && key != "from" && key != "to" && key != "radius" && key != "links")
        fail(entry.first, "unknown capsule key '" + key + "': expected name, part, from, to, radius or links");
    }
    for (const char* key : {"name", "from", "to", "radius"})
      if (!c[key]) fail(c, std::string("capsule: expected `") + key + ":`, got none");
    CapsuleSpec s;
    s.name = scalar(c["name"], "name");
    s.part = c["part"] ? part(c["part"]) : part_from_name(s.name);
    s.from = point(c["from"]);
    s.to = point(c["to"]);
    s.radius = number(c["radius"], "radius");
    if (!(s.radius > 0.0)) fail(c["radius"], "expected a radius > 0, got " + c["radius"].Scalar());
    return s;
  }

  ArmPart part(const YAML::Node& n) const {
    const std::string p = scalar(n, "part");
    if (p == "upper_arm") return ArmPart::kUpperArm;
    if (p == "forearm") return ArmPart::kForearm;
    if (p == "wrist") return ArmPart::kWrist;
    if (p == "other") return ArmPart::kOther;
    fail(n, "expected part upper_arm, forearm, wrist or other, got '" + p + "'");
  }
  static ArmPart part_from_name(const std::string& name) {
    if (name == "upper_arm") return ArmPart::kUpperArm;
    if (name == "forearm") return ArmPart::kForearm;
    if (name == "wrist") return ArmPart::kWrist;
    return ArmPart::kOther;
  }

  const arm::FrameInfo& frame(const YAML::Node& n) const {
    const std::string name = scalar(n, "frame");
    const arm::FrameInfo* f = model_.find_frame(name);
    if (!f) {
      std::string names;
      for (const arm::FrameInfo& fi : model_.frames()) names += (names.empty() ? "" : ", ") + fi.name;
      fail(n, "unknown frame '" + name + "': expected one of " + names);
    }
    return *f;
  }

  BodyPoint point(const YAML::Node& n) {
    constexpr const char* kExpected = "expected a point S, E, W, base, tip or {frame: F, xyz: [x, y, z]}";
    if (n.IsScalar()) {
      const std::string name = n.Scalar();
      if (name == "S" || name == "E" || name == "W") {
        need_srs(n);
        return srs_point(name);
      }
      if (name == "base") return {0, Vec3::Zero()};
      if (name == "tip") return {tip_->body, tip_->X_LF.translation()};
      fail(n, std::string(kExpected) + ", got '" + name + "'");
    }
    if (!n.IsMap() || !n["frame"]) fail(n, std::string(kExpected) + ", got " + kind(n));
    const arm::FrameInfo& f = frame(n["frame"]);
    Vec3 xyz = Vec3::Zero();
    if (const YAML::Node v = n["xyz"]) {
      if (!v.IsSequence() || v.size() != 3) fail(v, "expected xyz: [x, y, z], got " + kind(v));
      for (int i = 0; i < 3; ++i) xyz[i] = number(v[i], "a coordinate");
    }
    return {f.body, f.X_LF * xyz};
  }

  // Without an `arm_plane:` entry: the triangle S-E-W with the thinner of the two links' radii,
  // when the file has both links (a thicker triangle would hide the links' own witnesses).
  void default_arm_plane(ArmGeometry& g) const {
    double upper = 0.0, fore = 0.0;
    for (const CapsuleSpec& c : g.capsules) {
      if (c.part == ArmPart::kUpperArm) upper = std::max(upper, c.radius);
      if (c.part == ArmPart::kForearm) fore = std::max(fore, c.radius);
    }
    g.arm_plane = upper > 0.0 && fore > 0.0 && model_.srs().is_srs;
    g.arm_plane_radius = std::min(upper, fore);
  }

  void arm_plane(const YAML::Node& n, ArmGeometry& g) {
    if (n.IsScalar()) {
      bool on = false;
      if (!YAML::convert<bool>::decode(n, on) || on)
        fail(n, "expected arm_plane: {radius: r} or false, got " + kind(n));
      return;
    }
    if (!n.IsMap() || !n["radius"]) fail(n, "expected arm_plane: {radius: r} or false, got " + kind(n));
    g.arm_plane = true;
    g.arm_plane_radius = number(n["radius"], "radius");
    if (!(g.arm_plane_radius >= 0.0)) fail(n["radius"], "expected a radius >= 0, got " + n["radius"].Scalar());
  }

  void need_srs(const YAML::Node& n) const {
    if (!model_.srs().is_srs) fail(n, "expected an S-R-S arm for S, E, W, got: " + model_.srs().failure());
  }
  BodyPoint srs_point(const std::string& name) const {
    const arm::SrsReport& r = model_.srs();
    if (name == "S") return {arm::kBodyOfS, r.p_LS};
    if (name == "E") return {arm::kBodyOfE, r.p_LE};
    return {arm::kBodyOfW, r.p_LW};
  }

  std::string where_;
  const arm::ArmModel& model_;
  const arm::FrameInfo* tip_ = nullptr;
};

Vec3 posed(const BodyPoint& p, const arm::ArmData& data) { return data.X_BL[p.body] * p.p_L; }

}  // namespace

const char* to_string(ArmPart part) {
  switch (part) {
    case ArmPart::kUpperArm: return "upper_arm";
    case ArmPart::kForearm: return "forearm";
    case ArmPart::kArmPlane: return "arm_plane";
    case ArmPart::kWrist: return "wrist";
    case ArmPart::kOther: return "other";
  }
  return "other";
}

double ArmGeometry::max_radius() const {
  double r = arm_plane ? arm_plane_radius : 0.0;
  for (const CapsuleSpec& c : capsules) r = std::max(r, c.radius);
  return r;
}

ArmGeometry parse_arm_geometry(const std::string& yaml_text, const std::string& where,
                               const arm::ArmModel& model) {
  return Parser(where, model).parse(yaml_text);
}

ArmGeometry load_arm_geometry(const std::string& path, const arm::ArmModel& model) {
  std::ifstream in(path);
  if (!in) throw GeometryError(path + ": cannot open the arm geometry file");
  std::ostringstream text;
  text << in.rdbuf();
  return parse_arm_geometry(text.str(), path, model);
}

std::string geometry_urdf_path(const std::string& path) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::Exception& e) {
    throw GeometryError(path + ": " + e.what());
  }
  if (!root.IsMap() || !root["urdf"] || !root["urdf"].IsScalar()) return {};
  const std::filesystem::path urdf(root["urdf"].Scalar());
  return urdf.is_absolute() ? urdf.string() : (std::filesystem::path(path).parent_path() / urdf).string();
}

void pose_arm(const ArmGeometry& geometry, const arm::ArmData& data, ArmPose& pose) noexcept {
  pose.capsule_count = static_cast<int>(std::min<std::size_t>(geometry.capsules.size(), kMaxCapsules));
  for (int i = 0; i < pose.capsule_count; ++i) {
    const CapsuleSpec& c = geometry.capsules[i];
    pose.capsules[i] = {{posed(c.from, data), posed(c.to, data)}, c.radius, c.part};
  }
  pose.has_plane = geometry.arm_plane;
  pose.plane_radius = geometry.arm_plane_radius;
  if (pose.has_plane) pose.plane = {posed(geometry.s, data), posed(geometry.e, data), posed(geometry.w, data)};
}

double distance_to_capsules(const ArmPose& pose, const Vec3& x) noexcept {
  double d = std::numeric_limits<double>::infinity();
  for (int i = 0; i < pose.capsule_count; ++i) {
    const PosedCapsule& c = pose.capsules[i];
    d = std::min(d, segment_point(c.axis, x).distance - c.radius);
  }
  return d;
}

}  // namespace selfmotion::geometry
