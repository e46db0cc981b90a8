#pragma once

/// @file
/// What the raw readings of a version-1 board mean in SI units, and back (PROTOCOL.md,
/// "Units and calibration"). The defaults are the paper's prototype (Cerone et al. 2010,
/// "Prototype description") where the paper gives a number, and said assumptions elsewhere;
/// both ends of the link use this one description.

#include <cstdint>
#include <numbers>

namespace riderless::board {

struct Calibration {
  double period_s = 0.01;  ///< the board's sampling period (the paper's 10 ms)

  double gyro_rad_s_per_count = 0.01 * std::numbers::pi / 180.0;  ///< 0.01 °/s
  double accel_m_s2_per_count = 0.001;  ///< version 2's lateral accelerometer: 1 mm/s²

  // Steer: the servo's potentiometer, 1.1–2.0 V over ±30° (paper), on a 12-bit 0–5 V ADC.
  double steer_range_rad = 30.0 * std::numbers::pi / 180.0;
  double steer_v_low = 1.1;   ///< V at −steer_range_rad
  double steer_v_high = 2.0;  ///< V at +steer_range_rad
  double adc_v_max = 5.0;     ///< V at full scale (4095); 0 V at 0
  int adc_full_scale = 4095;

  // Roll pendulum (the paper's initial roll): 2.5 V upright, 40 mV/° (assumed).
  double pendulum_v_zero = 2.5;
  double pendulum_v_per_rad = 0.040 * 180.0 / std::numbers::pi;

  // Rear-wheel encoder: 36 plates (paper) on a 0.35 m wheel (assumed: a 28" city wheel).
  int encoder_plates = 36;
  double wheel_radius_m = 0.35;

  // Servo: torque-controlled, ±2.5 A current limit = ±1.5 N·m (paper): 0.6 N·m/A.
  double torque_per_amp = 0.6;

  double SteerVoltsToRad(double volts) const {
    const double mid = 0.5 * (steer_v_low + steer_v_high);
    return (volts - mid) * (2.0 * steer_range_rad) / (steer_v_high - steer_v_low);
  }
  double SteerRadToVolts(double rad) const {
    const double mid = 0.5 * (steer_v_low + steer_v_high);
    return mid + rad * (steer_v_high - steer_v_low) / (2.0 * steer_range_rad);
  }
  double AdcToVolts(double counts) const { return counts / adc_full_scale * adc_v_max; }
  double VoltsToAdc(double volts) const { return volts / adc_v_max * adc_full_scale; }
  double SteerFromAdc(std::uint16_t counts) const { return SteerVoltsToRad(AdcToVolts(counts)); }
  double PendulumFromAdc(std::uint16_t counts) const {
    return (AdcToVolts(counts) - pendulum_v_zero) / pendulum_v_per_rad;
  }
  double GyroFromCounts(std::int16_t counts) const { return counts * gyro_rad_s_per_count; }
  double AccelFromCounts(std::int16_t counts) const { return counts * accel_m_s2_per_count; }
  /// Travel per encoder plate, m.
  double PlateSpacing() const { return 2.0 * std::numbers::pi * wheel_radius_m / encoder_plates; }
  double CurrentToTorque(std::int16_t ma) const { return ma * 1e-3 * torque_per_amp; }
  double TorqueToCurrentMa(double torque) const { return torque / torque_per_amp * 1e3; }
};

}  // namespace riderless::board
