// selfmotion robot URDF: prints what the arm library makes of a robot description (the chain, the
// S-R-S structure) and its kinematics, dynamics and arm angle at one configuration.
// The JSON keys are documented in docs/ARM.md.
#include <cmath>
#include <cstdio>
#include <sstream>
#include <string>
#include <vector>

#include <console_bridge/console.h>
#include <nlohmann/json.hpp>

#include "args.hpp"
#include "commands.hpp"
#include "selfmotion/arm/arm_angle.hpp"
#include "selfmotion/arm/dynamics.hpp"
#include "selfmotion/arm/kinematics.hpp"

namespace selfmotion::cli {
namespace {

using json = nlohmann::ordered_json;
namespace arm = selfmotion::arm;

constexpr const char* kUsage = R"(usage: selfmotion robot URDF [--tip FRAME] [--q Q1,...,Q7] [--json]

Loads URDF as a serial arm and prints its chain (joints, axes, limits, masses), its S-R-S
structure (S, E, W and d_bs, d_se, d_ew, d_wf, or which axes break it and by how much), and at
the configuration q (radians, default zeros): the tip pose, the tip Jacobian, the mass matrix,
the gravity torques and the arm-angle quantities (rho, J_N, n_q).

  --tip FRAME   tip frame (a link of the URDF); default: the end of the chain
  --q Q1,...    joint positions in radians, one per joint
  --json        one JSON object instead of text (keys: docs/ARM.md)
)";

// urdfdom reports a parse error through console_bridge, to stderr, before our own message;
// collected here instead, its first error becomes the detail of ours.
class UrdfErrors final : public console_bridge::OutputHandler {
 public:
  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_ERROR && first_.empty()) first_ = text;
  }
  const std::string& first() const { return first_; }

 private:
  std::string first_;
};

std::vector<double> parse_q(const std::string& text, std::string& error) {
  std::vector<double> q;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    std::size_t used = 0;
    try {
      q.push_back(std::stod(item, &used));
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || used != item.size() || !std::isfinite(q.back())) {
      error = "--q: expected numbers (radians), got '" + item + "'";
      return {};
    }
  }
  if (q.size() != arm::kDof)
    error = "--q: expected " + std::to_string(arm::kDof) + " comma-separated numbers, got " + std::to_string(q.size());
  return q;
}

json rows(const Eigen::MatrixXd& m) {
  json out = json::array();
  for (int r = 0; r < m.rows(); ++r) {
    json row = json::array();
    for (int c = 0; c < m.cols(); ++c) row.push_back(m(r, c));
    out.push_back(row);
  }
  return out;
}

json vec(const Eigen::VectorXd& v) { return json(std::vector<double>(v.data(), v.data() + v.size())); }

json chain_json(const arm::ArmModel& model) {
  json joints = json::array();
  Eigen::Isometry3d X_BL = Eigen::Isometry3d::Identity();
  for (int i = 0; i < model.dof(); ++i) {
    const arm::JointInfo& j = model.joints()[i];
    const arm::BodyInertia& b = model.bodies()[i + 1];
    X_BL = X_BL * j.X_PJ;
    joints.push_back({{"name", j.name},           {"child_link", j.child_link},
                      {"axis", vec(X_BL.linear() * j.axis_J)},
                      {"lower", j.lower},          {"upper", j.upper},
                      {"velocity", j.velocity},    {"effort", j.effort},
                      {"mass", b.mass},            {"com", vec(b.p_LC)},
                      {"inertia", rows(b.I_C)}});
  }
  return joints;
}

json srs_json(const arm::SrsReport& r) {
  json violations = json::array();
  for (const arm::SrsViolation& v : r.violations)
    violations.push_back({{"part", v.part}, {"axes", {v.axis_a, v.axis_b}}, {"distance", v.distance},
                          {"message", v.message}});
  json out = {{"ok", r.is_srs}, {"tolerance", r.tolerance}, {"violations", violations}};
  if (r.is_srs) {
    out.update({{"S", vec(r.p_BS)}, {"E", vec(r.p_BE)}, {"W", vec(r.p_BW)}, {"d_bs", r.d_bs},
                {"d_se", r.d_se}, {"d_ew", r.d_ew}, {"d_wf", r.d_wf}});
  }
  return out;
}

json status_json(unsigned status) {
  static const std::pair<unsigned, const char*> kNames[] = {
      {arm::kElbowStretched, "elbow_stretched"},       {arm::kWristAtShoulder, "wrist_at_shoulder"},
      {arm::kSelfMotionBlind, "self_motion_blind"},    {arm::kReferenceParallel, "reference_parallel"},
      {arm::kTaskSingular, "task_singular"},           {arm::kNotActivated, "not_activated"}};
  json out = json::array();
  for (const auto& [bit, name] : kNames)
    if (status & bit) out.push_back(name);
  return out;
}

// The transported reference activated here (psi = 0), and psi against the fixed joint-1 axis.
json arm_angle_json(const arm::ArmModel& model, arm::ArmData& data) {
  arm::ArmAngleReference fixed = arm::make_arm_angle_reference(model, {arm::ArmAngleReferenceKind::kFixed});
  arm::update_arm_angle(model, data, fixed);
  const json psi_fixed = (data.arm_angle.status & arm::kReferenceParallel) ? json(nullptr) : json(data.arm_angle.psi);
  arm::ArmAngleReference reference = arm::make_arm_angle_reference(model);
  arm::update_arm_angle(model, data, reference);
  const arm::ArmAngleData& a = data.arm_angle;
  return {{"reference", "transported"}, {"S", vec(a.p_BS)}, {"E", vec(a.p_BE)},
          {"W", vec(a.p_BW)},           {"rho", a.rho},     {"w", a.w_norm},
          {"psi", a.psi},               {"psi_fixed", psi_fixed},
          {"J_N", vec(a.J_N.transpose())}, {"k", vec(a.k)}, {"J_N_k", a.jn_k},
          {"n_q", vec(a.n_q)},          {"manipulability", a.manipulability},
          {"status", status_json(a.status)}};
}

json describe_chain(const std::string& urdf, const arm::ArmModel& model) {
  return {{"robot", model.name()},         {"urdf", urdf},
          {"base_frame", model.base().name}, {"tip_frame", model.tip().name},
          {"gravity", vec(model.gravity_B())}, {"joints", chain_json(model)},
          {"srs", srs_json(model.srs())}};
}

void describe_configuration(const arm::ArmModel& model, const arm::Vector7& q, json& out) {
  arm::ArmData data(model);
  arm::forward_kinematics(model, data, q);
  arm::tip_jacobian(model, data);
  arm::mass_matrix(model, data);
  arm::gravity_torques(model, data);
  out["q"] = vec(q);
  out["tip_pose"] = {{"position", vec(data.X_BT.translation())}, {"rotation", rows(data.X_BT.linear())}};
  out["jacobian"] = rows(data.J_BT);
  out["mass_matrix"] = rows(data.M);
  out["gravity_torques"] = vec(data.g);
  out["arm_angle"] = model.srs().is_srs ? arm_angle_json(model, data) : json(nullptr);
}

std::string text_vector(const json& v, const char* format = "%10.6f") {
  std::string s;
  char buf[32];
  for (const json& x : v) {
    std::snprintf(buf, sizeof buf, format, x.is_null() ? NAN : x.get<double>());
    s += buf;
  }
  return s;
}

void print_matrix(const char* title, const json& m) {
  std::printf("%s\n", title);
  for (const json& row : m) std::printf("  %s\n", text_vector(row).c_str());
}

void print_text(const json& d) {
  std::printf("robot %s (%s)\nbase frame %s, tip frame %s, gravity %s m/s^2\n\n", d["robot"].get<std::string>().c_str(),
              d["urdf"].get<std::string>().c_str(), d["base_frame"].get<std::string>().c_str(),
              d["tip_frame"].get<std::string>().c_str(), text_vector(d["gravity"], "%7.3f").c_str());
  std::printf("joints (axis in base frame at q = 0; limits in deg, rad/s, N m; mass of the body it moves):\n");
  int i = 1;
  for (const json& j : d["joints"]) {
    std::printf("  %d %-16s axis%s  [%8.2f, %8.2f]  %6.3f  %7.1f  %7.3f kg\n", i++, j["name"].get<std::string>().c_str(),
                text_vector(j["axis"], "%7.3f").c_str(), j["lower"].get<double>() * 180 / M_PI,
                j["upper"].get<double>() * 180 / M_PI, j["velocity"].get<double>(),
                j["effort"].get<double>(), j["mass"].get<double>());
  }
  const json& srs = d["srs"];
  if (srs["ok"].get<bool>()) {
    std::printf("\nS-R-S: yes (tolerance %g m)\n  S%s\n  E%s\n  W%s\n  d_bs %.4f  d_se %.4f  d_ew %.4f  d_wf %.4f m\n",
                srs["tolerance"].get<double>(), text_vector(srs["S"]).c_str(), text_vector(srs["E"]).c_str(),
                text_vector(srs["W"]).c_str(), srs["d_bs"].get<double>(), srs["d_se"].get<double>(),
                srs["d_ew"].get<double>(), srs["d_wf"].get<double>());
  } else {
    std::printf("\nS-R-S: no\n");
    for (const json& v : srs["violations"])
      std::printf("  %s: %s\n", v["part"].get<std::string>().c_str(), v["message"].get<std::string>().c_str());
  }
  if (!d.contains("q")) return;
  std::printf("\nat q =%s rad\n", text_vector(d["q"], "%9.4f").c_str());
  std::printf("tip position p_BT%s\n", text_vector(d["tip_pose"]["position"]).c_str());
  print_matrix("tip rotation R_BT", d["tip_pose"]["rotation"]);
  print_matrix("tip Jacobian J_BT (rows: tip-point velocity, angular velocity, in B)", d["jacobian"]);
  print_matrix("mass matrix M", d["mass_matrix"]);
  std::printf("gravity torques g%s\n", text_vector(d["gravity_torques"]).c_str());
  const json& a = d["arm_angle"];
  if (a.is_null()) return;
  std::printf("arm angle (transported reference, activated here so psi = 0):\n");
  std::printf("  rho %.6f m  |w| %.6f m  psi against joint-1 axis %s rad  J_N k %.6f  status %s\n",
              a["rho"].get<double>(), a["w"].get<double>(),
              a["psi_fixed"].is_null() ? "undefined" : std::to_string(a["psi_fixed"].get<double>()).c_str(),
              a["J_N_k"].get<double>(), a["status"].empty() ? "ok" : a["status"].dump().c_str());
  std::printf("  J_N%s\n  n_q%s\n", text_vector(a["J_N"]).c_str(), text_vector(a["n_q"]).c_str());
}

}  // namespace

int robot_command(int argc, char** argv) {
  const Args args(argc, argv, {"--tip", "--q"}, {"--json"});
  if (args.help()) {
    std::fputs(kUsage, stdout);
    return 0;
  }
  if (!args.error().empty()) return usage_error("robot", args.error(), kUsage);
  if (args.positional().size() != 1)
    return usage_error("robot", "expected one URDF file, got " + std::to_string(args.positional().size()) + " arguments",
                       kUsage);
  const std::string urdf = args.positional().front();
  UrdfErrors urdf_errors;
  console_bridge::useOutputHandler(&urdf_errors);
  struct Restore {
    ~Restore() { console_bridge::restorePreviousOutputHandler(); }
  } restore;
  try {
    arm::LoadOptions options;
    options.tip_frame = args.value("--tip").value_or("");
    const arm::ArmModel model = arm::ArmModel::from_urdf_file(urdf, options);
    json d = describe_chain(urdf, model);
    const bool seven = model.dof() == arm::kDof;
    if (seven) {
      arm::Vector7 q = arm::Vector7::Zero();
      if (const auto text = args.value("--q")) {
        std::string error;
        const std::vector<double> values = parse_q(*text, error);
        if (!error.empty()) return usage_error("robot", error, kUsage);
        q = Eigen::Map<const arm::Vector7>(values.data());
      }
      describe_configuration(model, q, d);
    }
    if (args.has("--json"))
      std::printf("%s\n", d.dump(2).c_str());
    else
      print_text(d);
    // The chain is worth printing, but the rest needs the 7-joint path: still bad input.
    if (!seven) {
      std::fprintf(stderr, "selfmotion robot: arm '%s': expected %d joints for the 7-joint path, got %d\n",
                   model.name().c_str(), arm::kDof, model.dof());
      return 2;
    }
  } catch (const arm::ModelError& e) {
    const std::string detail = urdf_errors.first().empty() ? "" : " (urdfdom: " + urdf_errors.first() + ")";
    std::fprintf(stderr, "selfmotion robot: %s%s\n", e.what(), detail.c_str());
    return 2;
  }
  return 0;
}

}  // namespace selfmotion::cli
