// inverse_dynamics: the baseline of the paper's comparison (eq. 12): the same Cartesian inner
// loop and extended inverse dynamics as nullspace_avoidance, with the arm angle held where it
// was at start (psi_ddot_des = -kd_psi psi_dot - kp_psi psi) and no avoidance. In the paper's
// scene its elbow hits the panel.
#include "selfmotion/control/extended_inverse_dynamics.hpp"

namespace selfmotion::plugins {

class InverseDynamics final : public control::ControlLaw {
 public:
  static PluginManifest manifest() {
    ManifestBuilder m("inverse_dynamics", PluginKind::kControlLaw,
                      "baseline: inverse dynamics with the arm angle held (eq. 12), no avoidance");
    m.param_double("kp_psi", 100.0, 0.0, 1e6, "1/s^2", "arm-angle stiffness")
        .param_double("kd_psi", 20.0, 0.0, 1e4, "1/s", "arm-angle damping")
        .diagnostic("psi", "rad", "the arm angle");
    control::ExtendedInverseDynamics::declare_params(m);
    return m.build();
  }

  Status configure(const arm::ArmModel& model, const Parameters& p, spdlog::logger&) override {
    kp_psi_ = p.get_double("kp_psi");
    kd_psi_ = p.get_double("kd_psi");
    return core_.configure(model, p);
  }

  void start(const control::ControlInput& in, const control::Vector7&) noexcept override { core_.start(in); }

  void update(const control::ControlInput& in, control::ControlOutput& out) noexcept override {
    core_.prepare(in);
    const double psi_ddot_des = -kd_psi_ * core_.psi_dot() - kp_psi_ * core_.psi();
    core_.finish(in, psi_ddot_des, 1.0, out);
    out.d_min = in.has_distance ? in.d_min : 0.0;
    out.diagnostics[0] = core_.psi();
  }

 private:
  control::ExtendedInverseDynamics core_;
  double kp_psi_ = 100.0, kd_psi_ = 20.0;
};

}  // namespace selfmotion::plugins

SELFMOTION_CONTROL_LAW(selfmotion::plugins::InverseDynamics);
