#include "riderless/plant/imu_kinematics.h"

#include <algorithm>
#include <cmath>

namespace riderless::plant {

double YawRate(const ImuMount& m, double v, double delta, double delta_dot) {
  return (v * delta + m.trail * delta_dot) * std::cos(m.steer_axis_tilt) / m.wheelbase;
}

double SteerLateralAcceleration(const ImuMount& m, const FrameMotion& s) {
  const double k = std::cos(m.steer_axis_tilt) / m.wheelbase;
  const double yaw_rate = (s.v * s.delta + m.trail * s.delta_dot) * k;
  const double yaw_accel = (s.v_dot * s.delta + s.v * s.delta_dot + m.trail * s.delta_ddot) * k;
  return s.v * yaw_rate + m.ahead * yaw_accel;
}

double LateralAcceleration(const ImuMount& m, const FrameMotion& s) {
  return SteerLateralAcceleration(m, s) + m.height * s.phi_ddot;
}

double LateralSpecificForce(const ImuMount& m, const FrameMotion& s) {
  return LateralAcceleration(m, s) * std::cos(s.phi) - m.gravity * std::sin(s.phi);
}

double UpSpecificForce(const ImuMount& m, const FrameMotion& s) {
  return LateralAcceleration(m, s) * std::sin(s.phi) + m.gravity * std::cos(s.phi);
}

double RollFromLateralSpecificForce(const ImuMount& m, double f_lat, double a_y) {
  // a_y·cos φ − g·sin φ = r·sin(β − φ) with r = √(a_y² + g²), β = atan2(a_y, g).
  const double r = std::hypot(a_y, m.gravity);
  return std::atan2(a_y, m.gravity) - std::asin(std::clamp(f_lat / r, -1.0, 1.0));
}

}  // namespace riderless::plant
