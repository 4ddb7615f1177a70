// The pieces of the paper's avoidance law that are pure functions (AVOIDANCE.md §4-5), kept
// apart so that tests check them against analytic cases.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <string>

namespace selfmotion::plugins {

// Virtual repulsion of eqs. 18-20, eq. 19 corrected so that f is continuous at d_lim:
//   f = 0 (d >= d_safe),  K (1/d - 1/d_safe) (d_lim < d < d_safe),  f_max (d <= d_lim).
struct Repulsion {
  double K = 6.0;        // N m
  double d_safe = 0.05;  // m
  double d_lim = 0.01;   // m
  double f_max() const { return K * (d_safe - d_lim) / (d_safe * d_lim); }
  double operator()(double d) const {
    if (d >= d_safe) return 0.0;
    if (d <= d_lim) return f_max();
    return K * (1.0 / d - 1.0 / d_safe);
  }
};

// Table 1's maps from the arm angle to the null-space coordinate, normalised so o'(0) = 1.
enum class OFunction { kSimple, kClassic, kEuler };

inline bool parse_o_function(const std::string& name, OFunction& out) {
  if (name == "simple") out = OFunction::kSimple;
  else if (name == "classic") out = OFunction::kClassic;
  else if (name == "euler") out = OFunction::kEuler;
  else return false;
  return true;
}

struct ODerivatives {
  double o, d1, d2;  // o(psi), o'(psi), o''(psi)
};

inline ODerivatives o_function(OFunction f, double psi) {
  switch (f) {
    case OFunction::kSimple: return {psi, 1.0, 0.0};
    case OFunction::kClassic: return {std::sin(psi), std::cos(psi), -std::sin(psi)};
    case OFunction::kEuler: return {2.0 * std::sin(psi / 2), std::cos(psi / 2), -0.5 * std::sin(psi / 2)};
  }
  return {psi, 1.0, 0.0};
}

// The largest |psi| where o' stays well away from zero (it vanishes at pi/2 for classic, pi for
// Euler): beyond it the law holds psi.
inline double o_function_limit(OFunction f) {
  switch (f) {
    case OFunction::kSimple: return 1e9;
    case OFunction::kClassic: return 1.3;
    case OFunction::kEuler: return 2.8;
  }
  return 1e9;
}

// The generalised force of one witness on the arm angle, Q_i = f c . (u x (p - S)) [N m]:
// c the unit direction from the obstacle point to the arm point, u the unit shoulder-wrist
// axis, S the shoulder. Self-motion moves an arm-plane point p by dp/dpsi = u x (p - S).
inline double witness_torque(double f, const Eigen::Vector3d& p_arm, const Eigen::Vector3d& p_obstacle,
                             const Eigen::Vector3d& u, const Eigen::Vector3d& p_S, double* lever = nullptr) {
  const Eigen::Vector3d diff = p_arm - p_obstacle;
  const double n = diff.norm();
  const Eigen::Vector3d dp_dpsi = u.cross(p_arm - p_S);
  if (lever) *lever = dp_dpsi.norm();
  if (n < 1e-12 || f == 0.0) return 0.0;  // touching: no direction to push along
  return f * (diff / n).dot(dp_dpsi);
}

// psi_ddot that makes x_N = rho0 o(psi) obey M_N x_ddot + D_N x_dot + K_N x = f_N (M_N > 0).
inline double mass_damper_psi_ddot(double f_N, double M_N, double D_N, double K_N, double rho0, const ODerivatives& o,
                                   double psi_dot) {
  const double x_N = rho0 * o.o;
  const double x_N_dot = rho0 * o.d1 * psi_dot;
  return ((f_N - D_N * x_N_dot - K_N * x_N) / (M_N * rho0) - o.d2 * psi_dot * psi_dot) / o.d1;
}

// M_N = 0: track x_N_dot = (f_N - K_N x_N) / D_N with a first-order loop of gain k_v.
inline double damper_psi_ddot(double f_N, double D_N, double K_N, double k_v, double rho0, const ODerivatives& o,
                              double psi_dot) {
  const double x_N = rho0 * o.o;
  const double x_N_dot = rho0 * o.d1 * psi_dot;
  const double x_N_ddot = k_v * ((f_N - K_N * x_N) / D_N - x_N_dot);
  return (x_N_ddot / rho0 - o.d2 * psi_dot * psi_dot) / o.d1;
}

}  // namespace selfmotion::plugins
