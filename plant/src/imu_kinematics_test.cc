#include "riderless/plant/imu_kinematics.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <vector>

#include <gtest/gtest.h>

namespace riderless::plant {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

// A smooth motion: roll and steer oscillating, speed rising.
struct Motion {
  double A_phi = 3 * kDeg, w_phi = 6.0;
  double A_delta = 3 * kDeg, w_delta = 4.0, p_delta = 0.7;
  double v0 = 2.0, accel = 0.4;
  double phi(double t) const { return A_phi * std::sin(w_phi * t); }
  double phi_ddot(double t) const { return -A_phi * w_phi * w_phi * std::sin(w_phi * t); }
  double delta(double t) const { return A_delta * std::sin(w_delta * t + p_delta); }
  double delta_dot(double t) const { return A_delta * w_delta * std::cos(w_delta * t + p_delta); }
  double delta_ddot(double t) const { return -w_delta * w_delta * delta(t); }
  double v(double t) const { return v0 + accel * t; }
  FrameMotion At(double t) const {
    return {phi(t), phi_ddot(t), delta(t), delta_dot(t), delta_ddot(t), v(t), accel};
  }
};

// The derivation checked independently of it: the mount point's position in the ground
// frame (x forward at t = 0, y right, z down) from the rear contact's path (heading from the
// yaw-rate relation, integrated with RK4), differentiated twice numerically; its specific
// force projected on the frame's lateral axis.
TEST(ImuKinematicsTest, LateralSpecificForceMatchesTheMountPointsAcceleration) {
  const ImuMount m;
  const Motion mo;
  // Integrate [ψ, x, y] of the rear contact.
  constexpr double kStep = 1e-4;
  constexpr int kSteps = 30000;  // 3 s
  std::vector<std::array<double, 3>> path(kSteps + 1);
  std::array<double, 3> s{0, 0, 0};
  auto f = [&](double t, const std::array<double, 3>& q) {
    return std::array<double, 3>{YawRate(m, mo.v(t), mo.delta(t), mo.delta_dot(t)),
                                 mo.v(t) * std::cos(q[0]), mo.v(t) * std::sin(q[0])};
  };
  path[0] = s;
  for (int k = 0; k < kSteps; ++k) {
    const double t = k * kStep;
    auto add = [](const std::array<double, 3>& a, const std::array<double, 3>& b, double h) {
      return std::array<double, 3>{a[0] + h * b[0], a[1] + h * b[1], a[2] + h * b[2]};
    };
    const auto k1 = f(t, s);
    const auto k2 = f(t + kStep / 2, add(s, k1, kStep / 2));
    const auto k3 = f(t + kStep / 2, add(s, k2, kStep / 2));
    const auto k4 = f(t + kStep, add(s, k3, kStep));
    for (int i = 0; i < 3; ++i) s[i] += kStep / 6 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]);
    path[k + 1] = s;
  }
  auto point = [&](int k) {
    const double t = k * kStep, psi = path[k][0], phi = mo.phi(t);
    const double ex[2] = {std::cos(psi), std::sin(psi)}, ey[2] = {-std::sin(psi), std::cos(psi)};
    return std::array<double, 3>{path[k][1] + m.ahead * ex[0] + m.height * std::sin(phi) * ey[0],
                                 path[k][2] + m.ahead * ex[1] + m.height * std::sin(phi) * ey[1],
                                 -m.height * std::cos(phi)};
  };
  constexpr int kDiff = 100;  // 10 ms central differences
  double worst = 0, scale = 0;
  for (int k = kDiff; k + kDiff <= kSteps; k += 500) {
    const auto p0 = point(k - kDiff), p1 = point(k), p2 = point(k + kDiff);
    const double h = kDiff * kStep;
    double a[3];
    for (int i = 0; i < 3; ++i) a[i] = (p2[i] - 2 * p1[i] + p0[i]) / (h * h);
    const double t = k * kStep, psi = path[k][0], phi = mo.phi(t);
    // Specific force a − g⃗ (g⃗ = +g along z, down), on y_b = cos φ·e_y + sin φ·e_z.
    const double fy_b = (a[0] * -std::sin(psi) + a[1] * std::cos(psi)) * std::cos(phi) +
                        (a[2] - m.gravity) * std::sin(phi);
    const double model = LateralSpecificForce(m, mo.At(t));
    worst = std::max(worst, std::abs(fy_b - model));
    scale = std::max(scale, std::abs(model));
  }
  EXPECT_GT(scale, 0.5);               // the terms are not small here (m/s²)
  EXPECT_LT(worst, 0.01 * scale) << "worst " << worst << " of " << scale;
}

TEST(ImuKinematicsTest, InAStraightRunAtRestItReadsGravityAlongTheLean) {
  const ImuMount m;
  FrameMotion s;
  s.phi = 5 * kDeg;
  EXPECT_NEAR(LateralSpecificForce(m, s), -m.gravity * std::sin(5 * kDeg), 1e-12);
  EXPECT_NEAR(UpSpecificForce(m, s), m.gravity * std::cos(5 * kDeg), 1e-12);
}

// Balanced in a steady turn the lean and the centripetal term cancel: a lone accelerometer
// reads ~0 whatever the lean, and the inverse needs a_y to recover it.
TEST(ImuKinematicsTest, TheInverseRecoversTheRollGivenTheLateralAcceleration) {
  const ImuMount m;
  for (double phi : {-20 * kDeg, -2 * kDeg, 0.0, 1 * kDeg, 25 * kDeg}) {
    for (double a_y : {-3.0, 0.0, 0.7, 4.0}) {
      const double f = a_y * std::cos(phi) - m.gravity * std::sin(phi);
      EXPECT_NEAR(RollFromLateralSpecificForce(m, f, a_y), phi, 1e-12) << phi << " " << a_y;
    }
  }
  FrameMotion turn;
  turn.v = 3.0;
  turn.delta = 2 * kDeg;
  const double a_y = LateralAcceleration(m, turn);
  turn.phi = std::atan(a_y / m.gravity);  // balanced for a point at the mount
  EXPECT_NEAR(LateralSpecificForce(m, turn), 0.0, 1e-12);
  EXPECT_GT(turn.phi, 1 * kDeg);
}

}  // namespace
}  // namespace riderless::plant
