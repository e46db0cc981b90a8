#include "riderless/plant/inertial_sensors.h"

#include <cmath>

namespace riderless::plant {

// A stream of its own (the chain's other noise keeps its sequence when these are added).
InertialSensors::InertialSensors(const SensorConfig& config)
    : c_(config), rng_(config.seed ^ 0x9e3779b97f4a7c15ull), bias_(config.gyro_bias) {}

void InertialSensors::Reset() {
  rng_.seed(c_.seed ^ 0x9e3779b97f4a7c15ull);
  unit_.reset();
  bias_ = c_.gyro_bias;
  vib_1_ = vib_2_ = 0;
}

double InertialSensors::Gyro(double dt, double phi_dot) {
  if (dt > 0 && c_.gyro_bias_walk > 0) bias_ += c_.gyro_bias_walk * std::sqrt(dt) * unit_(rng_);
  if (dt > 0) bias_ += c_.gyro_bias_drift * dt;
  return (1.0 + c_.gyro_scale_error) * phi_dot + bias_ + c_.gyro_noise * unit_(rng_);
}

double InertialSensors::Accelerometer(const FrameMotion& motion) {
  const double eps = c_.accel_mount_tilt;
  const double f = LateralSpecificForce(c_.mount, motion) * std::cos(eps) +
                   UpSpecificForce(c_.mount, motion) * std::sin(eps);
  // Vibration is the frame's oscillating displacement, so its acceleration has no mean and
  // no power at low frequency: the second difference of white noise (power ∝ ω⁴ near DC,
  // most of it near the 50 Hz Nyquist band, where frame modes are), scaled to its rms.
  const double n = unit_(rng_);
  const double vibration = (n - 2.0 * vib_1_ + vib_2_) / std::sqrt(6.0);
  vib_2_ = vib_1_;
  vib_1_ = n;
  const double reading = (1.0 + c_.accel_scale_error) * f + c_.accel_bias +
                         c_.accel_noise * unit_(rng_) + c_.accel_vibration * motion.v * vibration;
  return c_.accel_resolution > 0 ? std::round(reading / c_.accel_resolution) * c_.accel_resolution
                                 : reading;
}

}  // namespace riderless::plant
