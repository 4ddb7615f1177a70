#include "rest_to_rest.hpp"

#include <algorithm>

namespace selfmotion::trajectory {

Septic septic(double u) noexcept {
  u = std::clamp(u, 0.0, 1.0);
  const double v = 1.0 - u;
  Septic r;
  // Factored forms: the derivatives vanish exactly (not just to rounding) at u = 0 and u = 1.
  // Clamped: rounding near u = 1 must not push s past 1 (sigma below 0 would run time backwards).
  r.s = std::min(1.0, u * u * u * u * (35.0 + u * (-84.0 + u * (70.0 - 20.0 * u))));
  r.ds = 140.0 * u * u * u * v * v * v;
  r.dds = 420.0 * u * u * v * v * (1.0 - 2.0 * u);
  r.ddds = 840.0 * u * v * (1.0 - 5.0 * u + 5.0 * u * u);
  return r;
}

double septic_integral(double u) noexcept {
  u = std::clamp(u, 0.0, 1.0);
  const double u5 = u * u * u * u * u;
  return u5 * (7.0 + u * (-14.0 + u * (10.0 - 2.5 * u)));
}

void TimeScaling::reset(double t, double sigma, double T) noexcept {
  t0_ = t;
  T0_ = T;
  from_ = to_ = sigma;
}

void TimeScaling::set_target(double t, double target, double ramp_s) noexcept {
  if (target == to_) return;
  const State now = at(t);
  ramp_ = ramp_s;
  t0_ = std::max(t, t0_);
  T0_ = now.T;
  from_ = now.sigma;
  to_ = target;
}

TimeScaling::State TimeScaling::at(double t) const noexcept {
  const double tau = std::max(0.0, t - t0_);
  const double delta = to_ - from_;
  State st;
  if (tau < ramp_) {
    const double u = tau / ramp_;
    const Septic sp = septic(u);
    st.sigma = from_ + delta * sp.s;
    st.sigma_dot = delta * sp.ds / ramp_;
    st.T = T0_ + from_ * tau + delta * ramp_ * septic_integral(u);
  } else {
    // After the ramp: the integral of s over the ramp is ramp/2, then the rate is `to_`.
    st.sigma = to_;
    st.T = T0_ + from_ * tau + delta * (tau - 0.5 * ramp_);
  }
  return st;
}

}  // namespace selfmotion::trajectory
