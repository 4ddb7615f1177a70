// Manifest rules for parameters that name a file: a URDF, an arm geometry (link capsules), a
// scene. Each opens and parses the file with the parser the components use (ArmModel::
// from_urdf_file, load_arm_geometry, load_scene_file), so `selfmotion validate` refuses at the
// parameter's FILE:LINE:COL, with the file's own error, what configure() would refuse:
//
//   ManifestBuilder(...)
//       .param_string("urdf", std::nullopt, {}, "robot description")
//       .rule(urdf_file_rule("urdf", {.tip_param = "tip", .srs = true}))
//
// Header-only: the rules run the parsers of the plugin that declares them (the plugin links
// selfmotion::arm, ::geometry, ::scene anyway); the runtime library itself stays free of them.
// An empty parameter passes (the components read it as "none"), unless `required` is set.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <system_error>
#include <variant>

#include "selfmotion/arm/model.hpp"
#include "selfmotion/geometry/arm_geometry.hpp"
#include "selfmotion/runtime/parameters.hpp"
#include "selfmotion/scene/scene.hpp"

namespace selfmotion::file_rules {

// Empty when `path` is a regular file we may read; else why not. Refuses devices and FIFOs
// before a parser would block on them.
inline std::string unreadable(const std::string& path) {
  std::error_code ec;
  const auto st = std::filesystem::status(path, ec);
  if (ec || !std::filesystem::exists(st)) return "no such file '" + path + "'";
  if (!std::filesystem::is_regular_file(st)) return "'" + path + "' is not a regular file";
  return {};
}

struct UrdfOptions {
  std::string tip_param;  // a string parameter naming the tip frame (empty: the chain's end)
  bool srs = false;       // the arm must be S-R-S (arm::require_srs), as the controller needs
  bool required = false;  // an empty path is a violation
};

inline arm::LoadOptions load_options(const Parameters& p, const std::string& tip_param) {
  arm::LoadOptions o;
  if (!tip_param.empty()) {
    if (const auto* t = p.find(tip_param); t && std::holds_alternative<std::string>(*t)) o.tip_frame = std::get<std::string>(*t);
  }
  return o;
}

inline const std::string& string_param(const Parameters& p, const std::string& name) {
  static const std::string kEmpty;
  const auto* v = p.find(name);
  return v && std::holds_alternative<std::string>(*v) ? std::get<std::string>(*v) : kEmpty;
}

// The URDF the parameter names loads as the arm's chain (revolute joints with lower < upper,
// inertials, a serial chain, the tip frame).
inline ParamRule urdf_file_rule(std::string param, UrdfOptions options = {}) {
  ParamRule r;
  r.param = param;
  if (!options.tip_param.empty()) r.reads.push_back(options.tip_param);
  r.file_kind = "URDF";
  r.check = [param, options](const Parameters& p, const PathResolver& resolve) -> std::string {
    const std::string& value = string_param(p, param);
    if (value.empty()) return options.required ? "expected a URDF file, got an empty path" : std::string();
    const std::string path = resolve(value);
    if (auto why = unreadable(path); !why.empty()) return "URDF: " + why;
    try {
      const arm::ArmModel model = arm::ArmModel::from_urdf_file(path, load_options(p, options.tip_param));
      if (options.srs) arm::require_srs(model);
    } catch (const std::exception& e) {
      return std::string("URDF: ") + e.what();
    }
    return {};
  };
  return r;
}

// The arm geometry file the parameter names parses against its robot: the URDF of
// `urdf_param` when set, else the geometry file's own `urdf:` entry. A URDF given by
// `urdf_param` that fails is left to that parameter's urdf_file_rule.
inline ParamRule geometry_file_rule(std::string param, std::string urdf_param, bool required = false) {
  ParamRule r;
  r.param = param;
  r.reads = {urdf_param};
  r.file_kind = "arm geometry";
  r.check = [param, urdf_param, required](const Parameters& p, const PathResolver& resolve) -> std::string {
    const std::string& value = string_param(p, param);
    if (value.empty()) return required ? "expected an arm geometry file, got an empty path" : std::string();
    const std::string path = resolve(value);
    if (auto why = unreadable(path); !why.empty()) return "arm geometry: " + why;
    std::string urdf = string_param(p, urdf_param);
    const bool own_urdf = urdf.empty();
    try {
      urdf = own_urdf ? geometry::geometry_urdf_path(path) : resolve(urdf);
    } catch (const std::exception& e) {
      return std::string("arm geometry: ") + e.what();
    }
    if (urdf.empty()) {
      return "arm geometry: '" + path + "' names no urdf: and parameter '" + urdf_param + "' is empty";
    }
    std::optional<arm::ArmModel> model;
    try {
      if (auto why = unreadable(urdf); !why.empty()) throw arm::ModelError("URDF: " + why);
      model.emplace(arm::ArmModel::from_urdf_file(urdf));
    } catch (const std::exception& e) {
      if (!own_urdf) return {};  // reported by the urdf parameter's own rule
      return "arm geometry: its urdf: " + std::string(e.what());
    }
    try {
      geometry::load_arm_geometry(path, *model);
    } catch (const std::exception& e) {
      return std::string("arm geometry: ") + e.what();
    }
    return {};
  };
  return r;
}

// The scene file the parameter names loads (docs/SCENES.md; every problem of the file).
inline ParamRule scene_file_rule(std::string param, bool required = false) {
  ParamRule r;
  r.param = param;
  r.file_kind = "scene";
  r.check = [param, required](const Parameters& p, const PathResolver& resolve) -> std::string {
    const std::string& value = string_param(p, param);
    if (value.empty()) return required ? "expected a scene file, got an empty path" : std::string();
    const std::string path = resolve(value);
    if (auto why = unreadable(path); !why.empty()) return "scene: " + why;
    try {
      scene::load_scene_file(path);
    } catch (const std::exception& e) {
      return std::string("scene: ") + e.what();
    }
    return {};
  };
  return r;
}

}  // namespace selfmotion::file_rules
