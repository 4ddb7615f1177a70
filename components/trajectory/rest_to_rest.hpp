// Rest-to-rest timing of the trajectory component.
//
// The 7th-order polynomial s(u) = 35 u^4 - 84 u^5 + 70 u^6 - 20 u^7 takes u in [0, 1] to s in
// [0, 1] with zero first, second and third derivatives at both ends (the paper's task profile,
// section 4). TimeScaling lets the task time T advance at a rate sigma in [0, 1] that ramps
// between 0 and 1 along the same polynomial, so a hold or a resume keeps the reference's position,
// velocity and acceleration continuous. Everything here is allocation-free and noexcept.
#pragma once

namespace selfmotion::trajectory {

// s and its derivatives with respect to u.
struct Septic {
  double s = 0, ds = 0, dds = 0, ddds = 0;
};

// The polynomial at u; u is clamped to [0, 1], so outside it s is 0 or 1 and the derivatives 0.
Septic septic(double u) noexcept;

// The integral of s from 0 to u (u clamped to [0, 1]); septic_integral(1) = 1/2.
double septic_integral(double u) noexcept;

// Task time T(t) for a rate sigma(t) that ramps from its current value to a target over ramp_s.
// T is integrated in closed form, so the published velocity is the exact derivative of the
// published position. A new target during a ramp starts a new ramp from the current rate
// (sigma stays continuous; its derivative restarts from zero).
class TimeScaling {
 public:
  struct State {
    double T = 0;          // task time, s
    double sigma = 0;      // dT/dt
    double sigma_dot = 0;  // d^2T/dt^2, 1/s
  };

  explicit TimeScaling(double ramp_s = 0.5) noexcept : default_ramp_(ramp_s), ramp_(ramp_s) {}

  // Task time T at real time t, advancing at a constant `sigma`.
  void reset(double t, double sigma, double T = 0) noexcept;
  // From real time t on, ramps sigma from its value at t to `target`, over the default ramp or
  // over `ramp_s` (an emergency stop is quicker than a hold).
  void set_target(double t, double target) noexcept { set_target(t, target, default_ramp_); }
  void set_target(double t, double target, double ramp_s) noexcept;
  // The task time and its rate at real time t (t before the last change is treated as that change).
  State at(double t) const noexcept;

  double target() const noexcept { return to_; }
  double ramp_s() const noexcept { return default_ramp_; }

 private:
  double default_ramp_;
  double ramp_;  // of the change in progress
  double t0_ = 0, T0_ = 0, from_ = 1, to_ = 1;
};

}  // namespace selfmotion::trajectory
