#pragma once

/// @file
/// The plant as the periodic loop sees it, in the style of a ros2_control hardware
/// interface: the loop reads the state, writes the steering torque, and advances one period.
/// Behind it: the simulated bicycle (BicycleSimulator), and the gateway to a real bicycle's
/// board over a serial link (HardwareGateway), where read() returns the state from the latest
/// sensor frame, write() sends the torque frame and advance() waits for the board's next frame.
///
/// Every method here runs in the real-time loop: implementations must not allocate or lock
/// in read(), write() or advance(), and block on nothing but what paces the loop (the
/// gateway's advance() waits on the serial line, as the simulator's caller waits on a timer).

#include <cstdint>
#include <limits>
#include <string_view>

namespace riderless::plant {

/// What the plant reports at the start of a period. With the sensor chain on, the angles,
/// rates and speed are the *measured* values; otherwise the exact simulated state.
struct PlantState {
  double t = 0.0;          ///< time since the start of the run, s
  double phi = 0.0;        ///< roll angle, rad (positive: leaning right)
  double delta = 0.0;      ///< steer angle, rad (positive: steering right)
  double phi_dot = 0.0;    ///< roll rate, rad/s
  double delta_dot = 0.0;  ///< steer rate, rad/s
  double v = 0.0;          ///< forward speed, m/s
  std::uint64_t period = 0;  ///< index of the period this state starts
  bool fallen = false;     ///< the run is over: |φ| reached the fall angle
  /// A hardware gateway lost its board: no measurement this period (the angles, rates and
  /// speed are NaN). The simulator never sets it.
  bool link_lost = false;
  /// The gateway's frames refused or lost on the link so far (0 for the simulator).
  std::uint64_t link_errors = 0;
};

/// What happened to a torque passed to write().
enum class CommandStatus {
  kApplied,    ///< within the actuator limit, applied as given
  kSaturated,  ///< finite and plausible but beyond the actuator limit: clamped to it
  kRejected,   ///< non-finite or implausibly large: not applied; the last valid torque holds
};

/// What happened over one completed period, for the recorder and the summary. A hardware
/// gateway reports the measured state in `x` and NaN for what it cannot know (t_phi).
struct PeriodRecord {
  std::uint64_t period = 0;
  double t = 0.0;          ///< start of the period, s
  double x[4] = {0, 0, 0, 0};  ///< state [φ, δ, φ̇, δ̇] at t (true state for the simulator)
  double v = 0.0;          ///< speed at t, m/s
  double u_cmd = 0.0;      ///< last torque passed to write() for this period (may be NaN)
  /// Torque acting at the period's end, N·m: held over the whole period unless a command
  /// arrived part-way (then `u_before` held until `command_at`).
  double u_applied = 0.0;
  double u_before = 0.0;   ///< torque before the period's first command arrived, N·m
  double command_at = 0.0;  ///< when in the period (s from t) the torque changed; 0: at t
  double t_phi = 0.0;      ///< mean roll-torque disturbance over the period, N·m
  bool saturated = false;  ///< the valid command exceeded the actuator limit
  double phi_end = 0.0;    ///< roll at the end of the period, rad (true value for the simulator)
  CommandStatus status = CommandStatus::kApplied;  ///< of the last write() for this period
  /// The gyro's bias at t as it truly is (the simulator's sensor chain; NaN where no one knows
  /// it) and as the estimator had it then (NaN without an estimator), rad/s: for the record's
  /// estimate columns.
  double gyro_bias = std::numeric_limits<double>::quiet_NaN();
  double gyro_bias_estimate = std::numeric_limits<double>::quiet_NaN();
};

class Plant {
 public:
  virtual ~Plant() = default;
  Plant(const Plant&) = delete;
  Plant& operator=(const Plant&) = delete;

  /// The state at the start of the current period. **Real-time path.**
  virtual PlantState read() = 0;

  /// The steering torque (N·m) to hold over the current period (zero-order hold). May be
  /// called more than once before advance(); the last call wins. If it is not called at all,
  /// the previous period's torque holds. **Real-time path.**
  virtual CommandStatus write(double steer_torque) = 0;

  /// The same torque, arriving `delay_s` after the start of the current period: the torque
  /// that held before (the previous period's last) acts until then, this one after. A later
  /// call supersedes what an earlier one set from its own arrival on (so write(u) is
  /// write_at(u, 0): the last call wins); calls with increasing delays make a piecewise
  /// constant torque. A delay ≥ period() acts from the next period's start; a negative or NaN
  /// one is 0. The default ignores the delay: right for a plant where the torque reaches the
  /// actuator when it is written (the hardware gateway: the board applies the frame as it
  /// arrives). **Real-time path.**
  virtual CommandStatus write_at(double steer_torque, double delay_s) {
    (void)delay_s;
    return write(steer_torque);
  }

  /// Ends the current period: the simulator integrates over it, the hardware gateway waits for
  /// the bicycle's next frame. Does nothing once the plant reports fallen. **Real-time path.**
  virtual void advance() = 0;

  /// The period advance() last completed (all zero before the first advance()).
  virtual const PeriodRecord& last_period() const = 0;

  /// The period, s (10 ms for the prototype).
  virtual double period() const = 0;

  /// Short identifier for logs, e.g. "sim:paper".
  virtual std::string_view name() const = 0;

 protected:
  Plant() = default;
};

}  // namespace riderless::plant
